// accuracy.h — the accuracy shadow's report (SamplerSettings::accuracyShadow;
// docs/limits.md, "Float error, measured by the accuracy shadow").
//
// With the shadow on, the kd-tree sampler's CPU reference recomputes each
// stage's key quantities in double from the float inputs that stage had, and
// compares them with the float results: one row per (stage, quantity). Errors
// are relative (|float − double| / |double|) except where the double value is
// below the row's `tiny` level (a flushed volume, a radius below FLT_MIN):
// those items count in `nearZero` and in `maxAbs` instead. Every item also has
// an a-priori bound (the row's `bound` formula, in units of u = 2^-24, from the
// item's own size); `overBound` counts the items whose error exceeds it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kdar {

struct AccuracyRow {
    std::string stage;       // "setup", "stage1", "border", "plan", "darts", "tree", "splat", "image"
    std::string quantity;    // "radius^2", "leaf error", "weight", "pixel value", ...
    std::string bound;       // the per-item bound, e.g. "(n+2)u"
    std::uint64_t count = 0;     // items compared
    double maxRel = 0.0;         // largest relative error over the items
    std::string whereRel;        // the item that had it
    std::uint64_t nearZero = 0;  // items whose double value is below `tiny`: compared absolutely
    double maxAbs = 0.0;         // largest absolute error over those
    std::string whereAbs;
    double worstRatio = 0.0;     // largest error / its bound over all items (<= 1: within the bounds)
    std::string whereRatio;
    std::uint64_t overBound = 0; // items whose error exceeds their bound
    std::uint64_t skipped = 0;   // items the shadow could not compare (said in docs/limits.md)
};

struct AccuracyReport {
    bool enabled = false;
    std::vector<AccuracyRow> rows;

    const AccuracyRow* find(const std::string& stage, const std::string& quantity) const {
        for (const AccuracyRow& r : rows)
            if (r.stage == stage && r.quantity == quantity) return &r;
        return nullptr;
    }
    std::uint64_t overBound() const {
        std::uint64_t n = 0;
        for (const AccuracyRow& r : rows) n += r.overBound;
        return n;
    }
};

// The report as a fixed-width text table (one line per row, a header line).
std::string formatAccuracyTable(const AccuracyReport& report);

}  // namespace kdar
