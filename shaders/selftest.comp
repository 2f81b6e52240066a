// selftest.comp — evaluates the shared math headers (rng.h, smath.h) on an
// array of inputs, so that tests can compare them bitwise with their C++ twin
// (tests/shared_math_test.cpp, tests/vulkan_selftest.cpp).
// Invocation i reads in[i] and writes out[i*4 .. i*4+3]: no sharing between
// invocations, so the result cannot depend on scheduling.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "rng.h"

layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer In { uint inputs[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Out { uint outputs[]; };
layout(push_constant) uniform Push { uint count; uint seed; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    uvec4 h = pcg4d(uvec4(pc.seed, inputs[i], i, RNG_MISC));
    outputs[i * 4u + 0u] = h.x;
    outputs[i * 4u + 1u] = h.y;
    outputs[i * 4u + 2u] = h.z;
    outputs[i * 4u + 3u] = floatBitsToUint(rngToUnitFloat(h.w));
}
