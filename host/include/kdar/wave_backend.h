// wave_backend.h — where stage 2 and reconstruction of the kd-tree sampler run.
//
// renderKdTree (sampler.h) plans the waves (stage 1, subspaces, budgets and the
// buffer layout are always computed on the CPU) and hands each wave to a
// backend stage by stage. A wave arrives with its initial samples; after each
// call it holds exactly what the CPU reference leaves after that stage:
//   build   initial trees, heaps (kdBuild; on the CPU for every backend)
//   rounds  kd_select → kd_throw → kd_trace → kd_insert until no tree throws
//   noise   kd_noise     verdicts in sout
//   splat   kd_splat_samples → kd_splat_leaves → kd_splat_pixels:
//           per-pixel accumulator records (splat.h), descriptor counters
// A device backend may keep the wave resident between calls and copy it back
// only after splat (syncEveryStage = false); the crosscheck asks for a copy
// after every stage. Backends: CpuWaveBackend (below), VulkanWaveBackend
// (host/vk_kdtree/).
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "kdar/integrand.h"

namespace kdar {

namespace kd {
class Wave;
struct RoundStats;
}  // namespace kd

class WaveBackend {
public:
    virtual ~WaveBackend() = default;
    virtual std::string name() const = 0;
    // Largest single buffer a wave may have (bytes): the planner splits waves so
    // that no array of a wave exceeds it (Vulkan: maxStorageBufferRange).
    virtual std::uint64_t maxBufferBytes() const { return std::numeric_limits<std::uint64_t>::max(); }

    virtual void build(kd::Wave& w) = 0;
    virtual kd::RoundStats rounds(kd::Wave& w) = 0;
    virtual void noise(kd::Wave& w) = 0;
    virtual void splat(kd::Wave& w) = 0;

    // A device backend copies the wave back after every stage when on (the
    // crosscheck; renderKdTree sets it to --validate); the CPU works in place anyway.
    virtual void setSyncEveryStage(bool /*on*/) {}

    // Device time of the stages so far, seconds (0 where not measured).
    virtual double deviceSeconds(const char* /*stage*/) const { return 0.0; }

    // True when build, rounds, noise and splat run cpu_reference/'s loops on the
    // wave in place (they call Wave::observer): the accuracy shadow needs that.
    virtual bool runsCpuReference() const { return false; }
};

// The CPU reference: the kernels of shaders/kdtree/ as C++ (cpu_reference/kdtree/),
// darts evaluated by `f` one tree-round batch at a time.
class CpuWaveBackend final : public WaveBackend {
public:
    explicit CpuWaveBackend(const Integrand& f) : f_(f) {}
    std::string name() const override { return "cpu"; }
    // The kernels index arrays with 32-bit integers on the CPU too.
    std::uint64_t maxBufferBytes() const override { return std::uint64_t(1) << 32; }
    void build(kd::Wave& w) override;
    kd::RoundStats rounds(kd::Wave& w) override;
    void noise(kd::Wave& w) override;
    void splat(kd::Wave& w) override;
    bool runsCpuReference() const override { return true; }

private:
    const Integrand& f_;
};

}  // namespace kdar
