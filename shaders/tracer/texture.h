// texture.h — texture programs (pbrt-v4's imagemap, checkerboard, scale, mix,
// constant, directionmix, dots, fbm, wrinkled, windy, marble; and the square root by
// which a textured roughness becomes an alpha) evaluated at a surface point
// (TrTexCtx: its (u, v), its world point, its geometric normal).
//
// The host flattens each material's texture tree into a program of at most
// TR_TEX_REGISTERS ops (GpuTexOp, scene_abi.h): op i writes register i from
// its parameters and earlier registers; the last register is the value. No
// recursion, a bounded loop, the same on both devices.
//
// Image lookups are pbrt-v4's Image::Bilerp at the finest level (kdar has no
// ray differentials: the pixel's own sampling integrates the texture): t is
// flipped (image rows run top down), x = s·w − ½, y = t·h − ½, the four texels
// around (x, y) weighted by their overlaps, wrapped (repeat), clamped or black
// beyond the edges. Checkerboards are point-sampled: tex1 where
// floor(s) + floor(t) is even. Texels are linear RGB, decoded on the host.
//
// Needs, supplied by the includer: the buffers kdarTexOps and kdarImages.
#ifndef KDAR_TRACER_TEXTURE_H
#define KDAR_TRACER_TEXTURE_H
#include "../prelude.h"
#include "scene_abi.h"
#include "tmath.h"
#include "noise.h"

// Where a texture is evaluated: the surface's (u, v), world point and
// geometric normal (either side). Alpha masks pass p = n = 0 (the host allows
// them uv-mapped textures only).
struct TrTexCtx {
    vec2 uv;
    vec3 p;
    vec3 n;
};

KDAR_FN TrTexCtx trTexCtx(vec2 uv, vec3 p, vec3 n) {
    TrTexCtx c;
    c.uv = uv;
    c.p = p;
    c.n = n;
    return c;
}

// p in op o's texture space (the rows toTexX..Z of an affine map).
KDAR_FN PRECISE vec3 trTexPoint(GpuTexOp o, vec3 p) {
    return vec3(trDot(trXyz(o.toTexX), p) + o.toTexX.w, trDot(trXyz(o.toTexY), p) + o.toTexY.w,
                trDot(trXyz(o.toTexZ), p) + o.toTexZ.w);
}

// pbrt-v4's TextureMapping2D of op o at c (texture.h's header).
KDAR_FN PRECISE vec2 trTexMap2D(GpuTexOp o, TrTexCtx c) {
    uint mapping = o.mapping.x;
    if (mapping == TR_TEX_MAP_UV) return vec2(o.map.x * c.uv.x + o.map.z, o.map.y * c.uv.y + o.map.w);
    PRECISE vec3 q = trTexPoint(o, c.p);
    if (mapping == TR_TEX_MAP_PLANAR)
        return vec2(o.map.z + trDot(q, trXyz(o.planeS)), o.map.w + trDot(q, trXyz(o.planeT)));
    PRECISE float phi = trAngleTurns(q.x, q.y);  // atan2(y, x) in turns, [0, 1]
    if (mapping == TR_TEX_MAP_CYLINDRICAL)        // (π + atan2(y, x))/2π: atan2 in (−π, π]
        return vec2(phi > 0.5f ? phi - 0.5f : phi + 0.5f, q.z);
    // Spherical: θ/π of the direction from the origin, φ/2π in [0, 1) (0 at the origin).
    if (phi >= 1.0f) phi = 0.0f;
    PRECISE float rho = sqrt(q.x * q.x + q.y * q.y);
    return vec2(2.0f * trAngleTurns(q.z, rho), phi);
}

// A texture coordinate reduced to where the wrap mode can still tell values
// apart: repeat → [0, 1); black and clamp → [−1, 2] (beyond one texture width
// the four taps no longer change). NaN → 0.
KDAR_FN PRECISE float trTexWrapCoord(float s, uint wrap) {
    if (!(s < 0.0f) && !(s >= 0.0f)) return 0.0f;
    if (wrap == TR_TEX_WRAP_REPEAT) {
        if (!(abs(s) < 8388608.0f)) return 0.0f;  // beyond 2^23 a float is an integer: fraction 0
        return s - floor(s);
    }
    return min(max(s, -1.0f), 2.0f);
}

// Texel (i, j) of image op o (row j from the top), wrapped: |i| < 2w + 2, |j| < 2h + 2.
KDAR_FN vec3 trTexel(GpuTexOp o, int i, int j) {
    int w = int(o.image.y);
    int h = int(o.image.z);
    if (o.image.w == TR_TEX_WRAP_REPEAT) {
        i = (i + w) % w;
        j = (j + h) % h;
    } else if (o.image.w == TR_TEX_WRAP_CLAMP) {
        i = min(max(i, 0), w - 1);
        j = min(max(j, 0), h - 1);
    } else if (i < 0 || j < 0 || i >= w || j >= h) {
        return vec3(0.0f, 0.0f, 0.0f);
    }
    uint k = o.image.x + 3u * (uint(j) * o.image.y + uint(i));
    return vec3(kdarImages[k], kdarImages[k + 1u], kdarImages[k + 2u]);
}

KDAR_FN vec3 trTexImage(GpuTexOp o, float s, float t) {
    PRECISE float ws = trTexWrapCoord(s, o.image.w);
    PRECISE float wt = trTexWrapCoord(1.0f - t, o.image.w);
    PRECISE float x = ws * float(o.image.y) - 0.5f;
    PRECISE float y = wt * float(o.image.z) - 0.5f;
    PRECISE float fx = floor(x);
    PRECISE float fy = floor(y);
    PRECISE float dx = x - fx;
    PRECISE float dy = y - fy;
    int xi = int(fx);
    int yi = int(fy);
    PRECISE vec3 v = trTexel(o, xi, yi) * ((1.0f - dx) * (1.0f - dy)) + trTexel(o, xi + 1, yi) * (dx * (1.0f - dy));
    v = v + trTexel(o, xi, yi + 1) * ((1.0f - dx) * dy);
    v = v + trTexel(o, xi + 1, yi + 1) * (dx * dy);
    v = v * o.value.x;
    if (o.value.y != 0.0f) v = vec3(1.0f, 1.0f, 1.0f) - v;
    // A float image is pbrt's FloatImageTexture: negative values stay, unless inverted.
    if (o.value.z != 0.0f && o.value.y == 0.0f) return v;
    // pbrt's ClampZero, NaN to 0 by ordered comparisons (min/max of a NaN differ by device).
    return vec3(v.x > 0.0f ? v.x : 0.0f, v.y > 0.0f ? v.y : 0.0f, v.z > 0.0f ? v.z : 0.0f);
}

// The odd squares of a checkerboard: floor(s) + floor(t) odd (NaN and ±inf
// coordinates count as 0).
KDAR_FN bool trCheckerOdd(float s, float t) {
    PRECISE float ss = abs(s) < 3.0e38f ? s : 0.0f;
    PRECISE float tt = abs(t) < 3.0e38f ? t : 0.0f;
    PRECISE float f = floor(ss) + floor(tt);
    PRECISE float halfF = f * 0.5f;
    return halfF != floor(halfF);
}

// The odd cells of a 3D checkerboard: floor(x) + floor(y) + floor(z) odd.
KDAR_FN bool trChecker3DOdd(vec3 q) {
    PRECISE float x = abs(q.x) < 3.0e38f ? q.x : 0.0f;
    PRECISE float y = abs(q.y) < 3.0e38f ? q.y : 0.0f;
    PRECISE float z = abs(q.z) < 3.0e38f ? q.z : 0.0f;
    PRECISE float f = (floor(x) + floor(y)) + floor(z);
    PRECISE float halfF = f * 0.5f;
    return halfF != floor(halfF);
}

// The value of the texture program [first, first + count) at c. pointOps
// false (a literal: the compilers then drop that code) leaves out the mappings
// and ops that read c.p or c.n, for programs the host made uv-only (alpha masks).
KDAR_FN vec3 trEvalTexture(uint first, uint count, TrTexCtx c, bool pointOps) {
    vec3 reg[TR_TEX_REGISTERS];
    uint n = min(count, TR_TEX_REGISTERS);
    for (uint i = 0u; i < n; i = i + 1u) {
        GpuTexOp o = kdarTexOps[first + i];
        uint kind = o.op.x;
        PRECISE vec3 v = trXyz(o.value);
        if (pointOps && kind == TR_TEX_CHECKERBOARD && o.mapping.x == TR_TEX_MAP_3D) {
            v = trChecker3DOdd(trTexPoint(o, c.p)) ? reg[o.op.z] : reg[o.op.y];
        } else if (kind == TR_TEX_IMAGE || kind == TR_TEX_CHECKERBOARD || (pointOps && kind == TR_TEX_DOTS)) {
            PRECISE vec2 st = pointOps ? trTexMap2D(o, c)
                                       : vec2(o.map.x * c.uv.x + o.map.z, o.map.y * c.uv.y + o.map.w);
            if (kind == TR_TEX_IMAGE) v = trTexImage(o, st.x, st.y);
            else if (kind == TR_TEX_DOTS) v = trInsidePolkaDot(o.image.x, st.x, st.y) ? reg[o.op.z] : reg[o.op.y];
            else v = trCheckerOdd(st.x, st.y) ? reg[o.op.z] : reg[o.op.y];
        } else if (pointOps && (kind == TR_TEX_FBM || kind == TR_TEX_WRINKLED || kind == TR_TEX_WINDY ||
                                kind == TR_TEX_MARBLE)) {
            // One call of the fractal sum serves them all (the kernels inline
            // each call): fbm, wrinkled (turbulence), marble's FBm of the point
            // times its scale, and windy's two sums, |FBm(0.1 q, ½, 3)| · FBm(q, ½, 6).
            bool windy = kind == TR_TEX_WINDY;
            PRECISE vec3 q = trTexPoint(o, c.p);
            if (kind == TR_TEX_MARBLE) q = q * o.value.y;
            PRECISE float f = 1.0f;
            KDAR_DONT_UNROLL for (uint pass = 0u; pass < (windy ? 2u : 1u); pass = pass + 1u) {
                bool strength = windy && pass == 0u;
                PRECISE vec3 at = strength ? q * 0.1f : q;
                uint octaves = windy ? (strength ? 3u : 6u) : o.mapping.y;
                PRECISE float sum = trFractalNoise(o.image.x, at, windy ? 0.5f : o.value.x, octaves,
                                                   kind == TR_TEX_WRINKLED);
                f = f * (strength ? abs(sum) : sum);
            }
            v = kind == TR_TEX_MARBLE ? trMarbleColorAt(q.y + o.value.z * f) : vec3(f, f, f);
        } else if (pointOps && kind == TR_TEX_DIRECTION_MIX) {
            PRECISE float a = abs(trDot(c.n, trXyz(o.planeS)));
            v = reg[o.op.y] * a + reg[o.op.z] * (1.0f - a);
        } else if (kind == TR_TEX_SCALE) {
            v = reg[o.op.y] * reg[o.op.z];
        } else if (kind == TR_TEX_MIX) {
            PRECISE float a = reg[o.op.w].x;
            v = reg[o.op.y] * (1.0f - a) + reg[o.op.z] * a;
        } else if (kind == TR_TEX_SQRT) {  // a float texture: grey, so one root serves
            PRECISE float x = reg[o.op.y].x;
            PRECISE float r = x > 0.0f ? sqrt(x) : 0.0f;  // NaN and negatives: 0
            v = vec3(r, r, r);
        }
        reg[i] = v;
    }
    return reg[n - 1u];
}

#endif
