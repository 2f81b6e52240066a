// wave_crosscheck.cpp — see wave_crosscheck.h.
#include "crosscheck/wave_crosscheck.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <fmt/format.h>

#include "cpu_reference/kdtree/kd_wave.h"
#include "crosscheck/crosscheck.h"
#include "kdar/error.h"

namespace kdar {

namespace {

// The tree owning record r of an array, by the ranges the descriptors allocate.
std::uint32_t treeOfRecord(const kd::Wave& w, std::uint32_t binding, std::size_t r) {
    const std::uint32_t T = w.treeCount();
    std::uint32_t field = KT_SAMPLE_BASE;
    switch (binding) {
        case KD_B_NLO: case KD_B_NHI: case KD_B_NANISO: case KD_B_NSTAT: case KD_B_NLINK:
        case KD_B_HEAPNODE: case KD_B_HEAPKEY: field = KT_NODE_BASE; break;
        case KD_B_TREE: case KD_B_TREEF: return std::uint32_t(std::min<std::size_t>(r, T - 1));
        case KD_B_DPOS: case KD_B_DDAT: case KD_B_DVAL: case KD_B_DAUX:
            return std::uint32_t(std::min<std::size_t>(r / w.params.ip.w, T - 1));
        case KD_B_SIMG: case KD_B_SSPP: field = KT_IMG_BASE; break;
        default: break;
    }
    std::uint32_t t = 0;
    for (std::uint32_t i = 0; i < T; ++i)
        if (w.field(i, field) <= r) t = i;
    return t;
}

const char* recordKind(std::uint32_t binding) {
    switch (binding) {
        case KD_B_NLO: case KD_B_NHI: case KD_B_NANISO: case KD_B_NSTAT: case KD_B_NLINK: return "node";
        case KD_B_HEAPNODE: case KD_B_HEAPKEY: return "heap entry";
        case KD_B_TREE: case KD_B_TREEF: return "tree";
        case KD_B_DPOS: case KD_B_DDAT: case KD_B_DVAL: case KD_B_DAUX: return "dart slot";
        case KD_B_SIMG: case KD_B_SSPP: return "pixel";
        default: return "sample";
    }
}

}  // namespace

std::string formatWaveDifference(const WaveDifference& d) {
    return fmt::format(
        "first difference: stage {}, wave {}, tree {} (subspace {}), {} {} field {}\n"
        "  cpu {} ({})\n  gpu {} ({})\n  ULP distance {}; {} element(s) of {} differ; other arrays that differ: {}\n",
        d.stage, d.wave, d.tree, d.subspace, d.array, d.record, d.field, d.cpuHex, d.cpuValue, d.gpuHex, d.gpuValue,
        d.ulp, d.differing, d.array, d.alsoDiffer.empty() ? "none" : d.alsoDiffer);
}

std::optional<WaveDifference> compareWaves(kd::Wave& cpu, kd::Wave& gpu, const char* stage, std::size_t wave) {
    std::vector<kd::WaveArray> a = cpu.arrays(), b = gpu.arrays();
    std::optional<WaveDifference> result;
    for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k].count != b[k].count)
            throw Error(fmt::format("crosscheck: array {} has {} elements on the CPU, {} on the device", a[k].name,
                                    a[k].count, b[k].count));
        const std::size_t esz = 4;  // every array holds 32-bit words
        if (std::memcmp(a[k].data, b[k].data, a[k].count * esz) == 0) continue;
        if (result) {
            result->alsoDiffer += std::string(result->alsoDiffer.empty() ? "" : ", ") + a[k].name;
            continue;
        }
        WaveDifference d;
        d.stage = stage;
        d.wave = wave;
        d.array = a[k].name;
        std::size_t first = SIZE_MAX;
        for (std::size_t i = 0; i < a[k].count; ++i) {
            if (std::memcmp(static_cast<const char*>(a[k].data) + i * esz, static_cast<const char*>(b[k].data) + i * esz,
                            esz) == 0)
                continue;
            if (first == SIZE_MAX) first = i;
            d.differing++;
        }
        const std::size_t r = first / a[k].stride;
        d.field = std::uint32_t(first % a[k].stride);
        d.record = fmt::format("{} {}", recordKind(a[k].binding), r);
        d.tree = treeOfRecord(cpu, a[k].binding, r);
        d.subspace = cpu.specs[d.tree].subspace;
        std::uint32_t x, y;
        std::memcpy(&x, static_cast<const char*>(a[k].data) + first * 4, 4);
        std::memcpy(&y, static_cast<const char*>(b[k].data) + first * 4, 4);
        d.cpuHex = fmt::format("0x{:08x}", x);
        d.gpuHex = fmt::format("0x{:08x}", y);
        // simg holds float accumulators in its even words (splat.h): show them as floats.
        const bool asFloat = a[k].type == kd::ElemType::F32 || (a[k].binding == KD_B_SIMG && d.field < KD_IMG_DROPPED && d.field % 2 == 0);
        if (asFloat) {
            float fx, fy;
            std::memcpy(&fx, &x, 4);
            std::memcpy(&fy, &y, 4);
            d.cpuValue = fmt::format("{:.9g}", fx);
            d.gpuValue = fmt::format("{:.9g}", fy);
            d.ulp = ulpDistance(fx, fy);
        } else {
            d.cpuValue = std::to_string(x);
            d.gpuValue = std::to_string(y);
            d.ulp = x > y ? x - y : y - x;
        }
        result = d;
    }
    return result;
}

WaveDivergence::WaveDivergence(WaveDifference d)
    : std::runtime_error(formatWaveDifference(d)), d_(std::move(d)) {}

struct CrosscheckBackend::CpuCopy {
    kd::Wave wave;
};

CrosscheckBackend::CrosscheckBackend(WaveBackend& cpu, WaveBackend& device)
    : cpu_(cpu), device_(device), copy_(std::make_unique<CpuCopy>()) {
    device_.setSyncEveryStage(true);
}
CrosscheckBackend::~CrosscheckBackend() = default;

std::string CrosscheckBackend::name() const { return device_.name() + " vs " + cpu_.name(); }
std::uint64_t CrosscheckBackend::maxBufferBytes() const {
    return std::min(cpu_.maxBufferBytes(), device_.maxBufferBytes());
}

void CrosscheckBackend::check(kd::Wave& w, const char* stage) {
    std::optional<WaveDifference> d = compareWaves(copy_->wave, w, stage, waves_);
    ++stages_;
    for (const kd::WaveArray& a : w.arrays()) bytes_ += a.bytes();
    if (d) throw WaveDivergence(*d);
}

void CrosscheckBackend::build(kd::Wave& w) {
    copy_->wave = w;  // the same input for both
    cpu_.build(copy_->wave);
    device_.build(w);
    check(w, "build");
}
kd::RoundStats CrosscheckBackend::rounds(kd::Wave& w) {
    cpu_.rounds(copy_->wave);
    kd::RoundStats st = device_.rounds(w);
    check(w, "rounds");
    return st;
}
void CrosscheckBackend::noise(kd::Wave& w) {
    cpu_.noise(copy_->wave);
    device_.noise(w);
    check(w, "noise");
}
void CrosscheckBackend::splat(kd::Wave& w) {
    cpu_.splat(copy_->wave);
    device_.splat(w);
    check(w, "splat");
    ++waves_;
}

}  // namespace kdar
