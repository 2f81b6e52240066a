// bvh_traverse.h — the shared tracer: closest-hit and any-hit queries over the
// flattened scene (scene_abi.h). Top level: a loop over the instances with a
// world-bound test (bounds cover the whole motion); then the ray is taken into
// object space at its time (the object-space direction is not renormalised, so
// t is the same number in both spaces) and either tested against the sphere,
// the cylinder or the disk or walked down the instance's BVH with a fixed-size stack, near child first.
//
// A hit that an alpha mask ignores (alpha.h) does not count: the walk goes on
// past it (a quadric's farther root is tried), as pbrt-v4 traces on from it.
//
// Reads kdarInfo, kdarInstances, kdarNodes, kdarTriangles, and for alpha
// masks kdarTexOps, kdarImages. GLSL: declare those buffers, then include.
// C++: include ray.h, intersect.h, motion.h and shape_uv.h at namespace scope,
// then include this file inside a struct whose members are those names
// (host/tracer/shader_kernels.h).
#ifndef KDAR_TRACER_BVH_TRAVERSE_H
#define KDAR_TRACER_BVH_TRAVERSE_H
#include "../prelude.h"
#include "scene_abi.h"
#include "features.h"
#include "ray.h"
#include "intersect.h"
#include "motion.h"
#include "alpha.h"

KDAR_FN TrAffine trInstanceInverse(uint i, float time) {
    TrAffine inv;
    if (!TR_HAS(TR_F_MOTION) || kdarInstances[i].motion.times.w == 0.0f) {
        inv.r0 = kdarInstances[i].motion.inv[0];
        inv.r1 = kdarInstances[i].motion.inv[1];
        inv.r2 = kdarInstances[i].motion.inv[2];
        return inv;
    }
    return trMotionAt(kdarInstances[i].motion, time).inv;
}

// Tests ray (tmin, hit.t) against instance i; updates hit on a closer hit.
// anyHit: return at the first hit found.
KDAR_FN bool trIntersectInstance(uint i, TrRay ray, bool anyHit, INOUT(TrHit) hit) {
    TrAffine inv = trInstanceInverse(i, ray.time);
    PRECISE vec3 o = trXfPoint(inv, ray.o);
    PRECISE vec3 d = trXfVector(inv, ray.d);
    bool found = false;
    uint kind = kdarInstances[i].geom.x;
    if (TR_HAS(TR_F_QUADRICS) && kind != TR_SHAPE_TRIANGLES) {
        float ts = 0.0f;
        bool hitIt = false;
        float tmin = ray.tmin;
        // Two roots at most: a masked-out nearer one gives way to the farther.
        for (uint root = 0u; root < 2u; root = root + 1u) {
            if (kind == TR_SHAPE_SPHERE) {
                hitIt = trRayPartialSphere(o, d, kdarInstances[i].boundsLo.w, uintBitsToFloat(kdarInstances[i].geom.z),
                                           uintBitsToFloat(kdarInstances[i].geom.w), kdarInstances[i].boundsHi.w,
                                           tmin, hit.t, ts);
            } else if (kind == TR_SHAPE_DISK) {
                hitIt = trRayDisk(o, d, kdarInstances[i].boundsLo.w, uintBitsToFloat(kdarInstances[i].geom.z),
                                  uintBitsToFloat(kdarInstances[i].geom.w), kdarInstances[i].boundsHi.w, tmin, hit.t,
                                  ts);
            } else {
                hitIt = trRayCylinder(o, d, kdarInstances[i].boundsLo.w, uintBitsToFloat(kdarInstances[i].geom.z),
                                      uintBitsToFloat(kdarInstances[i].geom.w), kdarInstances[i].boundsHi.w, tmin,
                                      hit.t, ts);
            }
            if (!hitIt) break;
            PRECISE vec3 po = o + d * ts;
            if (!trAlphaIgnores(i, TR_NONE, 0.0f, 0.0f, po, ray)) break;
            hitIt = false;
            tmin = ts;
        }
        if (hitIt) {
            hit.t = ts;
            hit.inst = i;
            hit.prim = 0u;
            hit.tri = TR_NONE;
            hit.u = 0.0f;
            hit.v = 0.0f;
            found = true;
        }
        return found;
    }
    uint node = kdarInstances[i].geom.y;
    if (!TR_HAS(TR_F_TRIANGLES) || node == TR_NONE) return false;
    PRECISE vec3 invD = vec3(trSafeRcp(d.x), trSafeRcp(d.y), trSafeRcp(d.z));
    uint stack[TR_BVH_STACK];
    int sp = 0;
    while (true) {
        if (trRayBox(o, invD, trXyz(kdarNodes[node].lo), trXyz(kdarNodes[node].hi), ray.tmin, hit.t)) {
            uvec4 meta = kdarNodes[node].meta;
            if (meta.y == 0u) {
                uint left = node + 1u;
                bool flip = trAxis(d, meta.z) < 0.0f;
                if (sp < TR_BVH_STACK) {
                    stack[sp] = flip ? left : meta.x;
                    sp = sp + 1;
                }
                node = flip ? meta.x : left;
                continue;
            }
            for (uint k = 0u; k < meta.y; k = k + 1u) {
                uint tri = meta.x + k;
                float tt = 0.0f;
                float bu = 0.0f;
                float bv = 0.0f;
                if (trRayTriangle(o, d, trXyz(kdarTriangles[tri].p0), trXyz(kdarTriangles[tri].e1),
                                  trXyz(kdarTriangles[tri].e2), ray.tmin, hit.t, tt, bu, bv) &&
                    !trAlphaIgnores(i, tri, bu, bv, vec3(0.0f, 0.0f, 0.0f), ray)) {
                    hit.t = tt;
                    hit.inst = i;
                    hit.prim = kdarTriangles[tri].id.x;
                    hit.tri = tri;
                    hit.u = bu;
                    hit.v = bv;
                    found = true;
                    if (anyHit) return true;
                }
            }
        }
        if (sp == 0) break;
        sp = sp - 1;
        node = stack[sp];
    }
    return found;
}

KDAR_FN bool trTraverse(TrRay ray, bool anyHit, INOUT(TrHit) hit) {
    hit.t = ray.tmax;
    hit.inst = TR_NONE;
    hit.prim = TR_NONE;
    hit.tri = TR_NONE;
    hit.u = 0.0f;
    hit.v = 0.0f;
    PRECISE vec3 invD = vec3(trSafeRcp(ray.d.x), trSafeRcp(ray.d.y), trSafeRcp(ray.d.z));
    bool found = false;
    for (uint i = 0u; i < kdarInfo.counts.x; i = i + 1u) {
        if (!trRayBox(ray.o, invD, trXyz(kdarInstances[i].boundsLo), trXyz(kdarInstances[i].boundsHi),
                      ray.tmin, hit.t))
            continue;
        if (trIntersectInstance(i, ray, anyHit, hit)) {
            found = true;
            if (anyHit) return true;
        }
    }
    return found;
}

KDAR_FN bool trBvhClosest(TrRay ray, INOUT(TrHit) hit) { return trTraverse(ray, false, hit); }

KDAR_FN bool trBvhOccluded(TrRay ray) {
    TrHit hit;
    return trTraverse(ray, true, hit);
}

#endif
