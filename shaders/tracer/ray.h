// ray.h — the ray and hit records every tracer (shared BVH, Embree) exchanges.
#ifndef KDAR_TRACER_RAY_H
#define KDAR_TRACER_RAY_H
#include "../prelude.h"

// World-space ray o + t d, t in (tmin, tmax); d need not be unit length (t is in
// units of |d|); time is absolute (shutter time).
struct TrRay {
    vec3 o;
    vec3 d;
    float tmin;
    float tmax;
    float time;
};

struct TrHit {
    float t;    // ray parameter of the hit
    uint inst;  // instance (= Scene::shapes index), TR_NONE for a miss
    uint prim;  // triangle index in its Shape's mesh (0 for a sphere)
    uint tri;   // kdarTriangles index of that triangle (TR_NONE for a sphere)
    float u;    // barycentrics: hit = (1-u-v) p0 + u p1 + v p2 (triangles)
    float v;
};

// One point of the render space, by meaning (absent dimensions: 0.5).
struct TrSample {
    float x;
    float y;
    float t;
    float u;
    float v;
    float ls;
    float lt;
};

// What the scene integrand returns for a sample (kdar::SampleValue).
struct TrResult {
    vec3 rgb;
    float depth;    // camera-space z of the first hit; +inf for a miss
    vec2 velocity;  // raster motion (pixels) from shutter open to close
};

#endif
