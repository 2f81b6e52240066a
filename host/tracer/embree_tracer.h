// embree_tracer.h — the same queries as SharedTracer through Embree 3
// (rtcIntersect1 / rtcOccluded1), one instanced child scene per Shape, with
// Embree's instance motion blur. The motion rule matches ours exactly when an
// instance's rotation does not change (2 time steps: Embree lerps the matrices,
// which equals T lerp · R · S lerp); a changing rotation is sampled from our
// rule at 129 time steps (Embree's most) that Embree interpolates linearly
// (docs/tracers.md). Alpha masks (shaders/tracer/alpha.h) are tested by a
// filter function on a masked mesh and inside kdar's own quadric test, with
// the world ray's bits, as the shared tracer tests them.
#pragma once

#include <memory>
#include <vector>

#include <embree3/rtcore.h>

#include "scene/scene.h"
#include "tracer/gpu_scene.h"

namespace kdar {

class SharedTracer;

class EmbreeTracer {
public:
    // Keeps a reference to `gpu` (triangle slots), which must outlive the tracer.
    EmbreeTracer(const Scene& scene, const GpuScene& gpu);
    ~EmbreeTracer();
    EmbreeTracer(const EmbreeTracer&) = delete;
    EmbreeTracer& operator=(const EmbreeTracer&) = delete;

    bool closest(const shader::TrRay& ray, shader::TrHit& hit) const;
    bool occluded(const shader::TrRay& ray) const;
    // How many instances are exact (2 steps) / sampled (129 steps) in Embree.
    int exactMotionCount() const { return exactMotion_; }
    int sampledMotionCount() const { return sampledMotion_; }

private:
    float embreeTime(float time) const;
    const GpuScene& gpu_;
    // Evaluates alpha masks (alpha.h) for Embree's filters and quadric tests.
    std::unique_ptr<SharedTracer> masks_;
    RTCScene top_ = nullptr;
    std::vector<RTCScene> children_;
    float t0_ = 0.0f, invSpan_ = 0.0f;
    int exactMotion_ = 0, sampledMotion_ = 0;
};

}  // namespace kdar
