// integrand.h — f: [0,1)^D → (RGB, depth, screen velocity), what a sampler samples.
//
// A scene's integrand is a ray tracer (host/tracer/); the library also accepts
// any C++ integrand, so that the sampler can be tested and used without scenes.
#pragma once

#include <cstddef>

#include "kdar/render_space.h"

namespace kdar {

struct SampleValue {
    float rgb[3] = {0.0f, 0.0f, 0.0f};
    float depth = 0.0f;         // camera distance of the first hit; +inf for a miss
    float velocity[2] = {0.0f, 0.0f};  // image-plane motion over the shutter, in pixels
};

class Integrand {
public:
    virtual ~Integrand() = default;
    virtual const RenderSpace& space() const = 0;
    // points: count × D coordinates in [0,1), in RenderSpace order.
    // Must be thread-safe: samplers call it concurrently on disjoint ranges.
    virtual void evaluate(const float* points, std::size_t count, SampleValue* out) const = 0;
    // The same radiance and depth, the velocity 0 or the real one: for callers that
    // read nothing else (the pixel samplers, the kd-tree's darts that go straight
    // to their pixels), so a scene need not reproject every hit over the shutter.
    // The radiance must be the bits evaluate() gives.
    virtual void evaluateRadiance(const float* points, std::size_t count, SampleValue* out) const {
        evaluate(points, count, out);
    }
};

}  // namespace kdar
