// texture.h — texture programs (pbrt-v4's imagemap, checkerboard, scale, mix,
// constant; and the square root by which a textured roughness becomes an
// alpha) evaluated at a surface point's (u, v).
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

// The value of the texture program [first, first + count) at (u, v).
KDAR_FN vec3 trEvalTexture(uint first, uint count, vec2 uv) {
    vec3 reg[TR_TEX_REGISTERS];
    uint n = min(count, TR_TEX_REGISTERS);
    for (uint i = 0u; i < n; i = i + 1u) {
        GpuTexOp o = kdarTexOps[first + i];
        uint kind = o.op.x;
        PRECISE vec3 v = trXyz(o.value);
        if (kind == TR_TEX_IMAGE || kind == TR_TEX_CHECKERBOARD) {
            PRECISE float s = o.map.x * uv.x + o.map.z;
            PRECISE float t = o.map.y * uv.y + o.map.w;
            if (kind == TR_TEX_IMAGE) v = trTexImage(o, s, t);
            else v = trCheckerOdd(s, t) ? reg[o.op.z] : reg[o.op.y];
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
