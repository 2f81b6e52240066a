// trace_features.h — the TR_F_* features (shaders/tracer/features.h) that a
// flattened scene may reach: the specialization of kd_trace's pipeline.
#pragma once

#include <cstdint>
#include <string>

namespace kdar {

struct GpuScene;

// Conservative: a feature is left out only where nothing in the scene can
// reach its code (so the specialized kernel computes the whole one's bits).
std::uint32_t traceFeatures(const GpuScene& scene);

// "quadrics, area-lights, motion" — for logs and `kdar info`.
std::string traceFeatureNames(std::uint32_t features);

}  // namespace kdar
