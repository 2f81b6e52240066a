// render_space.h — the dimensions of the space samples live in (DESIGN.md §2).
//
// D and the list of dimensions follow from the scene alone: x, y always; t when
// something moves during the shutter; u, v when the lens has an aperture;
// ls, lt when there are area lights. A sample is a point in [0,1)^D stored in
// this order.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace kdar {

enum class Dim { X, Y, Time, LensU, LensV, LightS, LightT };

constexpr int kMaxDims = 7;

const char* dimName(Dim d);  // "x", "y", "t", "u", "v", "ls", "lt"

struct RenderSpace {
    std::vector<Dim> dims;              // 2..7 entries, in the order above
    std::vector<std::string> reasons;   // one per entry: why it is present

    int D() const { return int(dims.size()); }
    // Index of a dimension in a sample, or -1 when the scene does not have it.
    int indexOf(Dim d) const {
        for (int i = 0; i < D(); ++i)
            if (dims[i] == d) return i;
        return -1;
    }
    bool has(Dim d) const { return indexOf(d) >= 0; }
};

// A render space of the given dimensions (x and y are always added first).
RenderSpace makeRenderSpace(bool time, bool lens, bool light);

}  // namespace kdar
