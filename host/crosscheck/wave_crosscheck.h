// wave_crosscheck.h — the kd-tree sampler's device backend against the CPU
// reference, stage by stage, bitwise (`kdar crosscheck`, DESIGN.md §5).
//
// CrosscheckBackend is a WaveBackend that runs every stage of every wave twice
// on the same input: on the CPU reference (a copy of the wave, darts evaluated
// by the C++ shared tracer) and on the device backend (which copies the wave
// back after every stage). After each stage all KD_BINDINGS arrays of the two
// waves are compared element by element; the first difference is reported as
// stage, wave, tree, subspace, array, record, field, both values in hex and
// their ULP distance, and the run stops (WaveDivergence). The render then goes
// on with the device's wave, so a clean run's image is the device path's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>

#include "kdar/wave_backend.h"

namespace kdar {

struct WaveDifference {
    std::string stage;       // "build", "rounds", "noise", "splat"
    std::size_t wave = 0;
    std::uint32_t tree = 0, subspace = 0;
    std::string array;       // "spos", "nstat", ...
    std::string record;      // "sample 1234", "node 17", "tree 3", "dart slot 9", "pixel 5"
    std::uint32_t field = 0; // element within the record
    std::string cpuHex, gpuHex, cpuValue, gpuValue;
    std::uint64_t ulp = 0;   // floats: ULP distance; integers: |a - b|
    std::size_t differing = 0;  // elements of that array that differ
    std::string alsoDiffer;     // the other arrays that differ after this stage
};

std::string formatWaveDifference(const WaveDifference& d);

// Elementwise comparison of two waves of the same plan; nullopt when identical.
std::optional<WaveDifference> compareWaves(kd::Wave& cpu, kd::Wave& gpu, const char* stage, std::size_t wave);

class WaveDivergence : public std::runtime_error {
public:
    explicit WaveDivergence(WaveDifference d);
    const WaveDifference& difference() const { return d_; }

private:
    WaveDifference d_;
};

class CrosscheckBackend final : public WaveBackend {
public:
    // cpu: the CPU reference (CpuWaveBackend over the shared tracer); device:
    // the backend under test. Both must outlive this object.
    CrosscheckBackend(WaveBackend& cpu, WaveBackend& device);
    ~CrosscheckBackend() override;
    std::string name() const override;
    std::uint64_t maxBufferBytes() const override;
    void build(kd::Wave& w) override;
    kd::RoundStats rounds(kd::Wave& w) override;
    void noise(kd::Wave& w) override;
    void splat(kd::Wave& w) override;

    std::size_t wavesCompared() const { return waves_; }
    std::size_t stagesCompared() const { return stages_; }
    std::uint64_t bytesCompared() const { return bytes_; }

private:
    void check(kd::Wave& w, const char* stage);
    WaveBackend& cpu_;
    WaveBackend& device_;
    struct CpuCopy;
    std::unique_ptr<CpuCopy> copy_;
    std::size_t waves_ = 0, stages_ = 0;
    std::uint64_t bytes_ = 0;
};

}  // namespace kdar
