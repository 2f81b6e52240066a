// compare.h — error metrics between a test image and a reference (the
// `kdar compare A.exr B.exr` command and the benchmark). Definitions in
// docs/output.md; all sums over the 3·W·H RGB values in double, in a fixed
// order, so results are deterministic.
#pragma once

#include <cstddef>
#include <string>

#include "kdar/image.h"

namespace kdar {

struct CompareResult {
    double mse = 0.0;     // mean (t−r)² over RGB values
    double relMse = 0.0;  // mean (t−r)²/(r²+0.01) over RGB values
    double psnr = 0.0;    // 10·log10(1/mse), peak 1; +inf when mse == 0
    bool identical = false;      // bitwise equal RGB, same AOV names, bitwise equal AOVs
    size_t differingPixels = 0;  // pixels whose RGB differ bitwise
    double maxAbsDiff = 0.0;     // max |t−r| over finite RGB pairs
    int width = 0, height = 0;
    size_t nonFiniteValues = 0;  // RGB pairs with NaN/Inf in either: excluded from
                                 // mse/relMse/psnr/maxAbsDiff (when every pair is
                                 // non-finite: mse = relMse = +inf, psnr = −inf)
    bool sameChannels = true;    // both images carry the same AOV names
};

// Throws kdar::Error when the sizes differ or a buffer is inconsistent.
CompareResult compareImages(const Image& test, const Image& reference);

// Reads both EXRs and compares them; errors name the files.
CompareResult compareFiles(const std::string& testPath, const std::string& referencePath);

// The multi-line text `kdar compare` prints (ends with "bitwise identical: yes|no\n").
std::string formatCompare(const CompareResult& r);

// One JSON object; an infinite psnr/mse is written as null.
std::string compareJson(const CompareResult& r);

}  // namespace kdar
