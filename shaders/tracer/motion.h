// motion.h — affine transforms and the motion rule of scene.h, exact ops only.
//
// TrAffine holds the rows of a 3×4 matrix [A | T]. trMotionAt evaluates an
// instance's or the camera's GpuMotion at an absolute time: fraction
// f = clamp((time - start) / (end - start)), T and S by lerp, R by nlerp (q1 was
// sign-fixed on the host), A = R · S, and the inverse by the adjugate. Static
// motions return the host's matrices untouched. Pure: namespace scope in C++.
#ifndef KDAR_TRACER_MOTION_H
#define KDAR_TRACER_MOTION_H
#include "../prelude.h"
#include "scene_abi.h"
#include "features.h"
#include "tmath.h"

struct TrAffine {
    vec4 r0;
    vec4 r1;
    vec4 r2;
};

struct TrXform {
    TrAffine fwd;  // object → world
    TrAffine inv;  // world → object
};

KDAR_FN PRECISE vec3 trXfPoint(TrAffine m, vec3 p) {
    PRECISE float x = ((m.r0.x * p.x + m.r0.y * p.y) + m.r0.z * p.z) + m.r0.w;
    PRECISE float y = ((m.r1.x * p.x + m.r1.y * p.y) + m.r1.z * p.z) + m.r1.w;
    PRECISE float z = ((m.r2.x * p.x + m.r2.y * p.y) + m.r2.z * p.z) + m.r2.w;
    return vec3(x, y, z);
}

KDAR_FN PRECISE vec3 trXfVector(TrAffine m, vec3 v) {
    PRECISE float x = (m.r0.x * v.x + m.r0.y * v.y) + m.r0.z * v.z;
    PRECISE float y = (m.r1.x * v.x + m.r1.y * v.y) + m.r1.z * v.z;
    PRECISE float z = (m.r2.x * v.x + m.r2.y * v.y) + m.r2.z * v.z;
    return vec3(x, y, z);
}

// Normal transform: transpose of the inverse's linear part, applied to n.
KDAR_FN PRECISE vec3 trXfNormal(TrAffine inv, vec3 n) {
    PRECISE float x = (inv.r0.x * n.x + inv.r1.x * n.y) + inv.r2.x * n.z;
    PRECISE float y = (inv.r0.y * n.x + inv.r1.y * n.y) + inv.r2.y * n.z;
    PRECISE float z = (inv.r0.z * n.x + inv.r1.z * n.y) + inv.r2.z * n.z;
    return vec3(x, y, z);
}

// Inverse of [A | T]: rows of A^-1 are the adjugate's rows / det, translation -A^-1 T.
// A singular A gives the zero matrix (every ray then misses the instance).
KDAR_FN TrAffine trInvertAffine(TrAffine m) {
    PRECISE vec3 a0 = trXyz(m.r0);
    PRECISE vec3 a1 = trXyz(m.r1);
    PRECISE vec3 a2 = trXyz(m.r2);
    PRECISE vec3 c0 = trCross(a1, a2);  // columns of the adjugate
    PRECISE vec3 c1 = trCross(a2, a0);
    PRECISE vec3 c2 = trCross(a0, a1);
    PRECISE float det = trDot(a0, c0);
    TrAffine r;
    if (det == 0.0f || isnan(det) || isinf(det)) {
        r.r0 = vec4(0.0f, 0.0f, 0.0f, 0.0f);
        r.r1 = r.r0;
        r.r2 = r.r0;
        return r;
    }
    PRECISE vec3 i0 = vec3(c0.x / det, c1.x / det, c2.x / det);
    PRECISE vec3 i1 = vec3(c0.y / det, c1.y / det, c2.y / det);
    PRECISE vec3 i2 = vec3(c0.z / det, c1.z / det, c2.z / det);
    PRECISE vec3 t = vec3(m.r0.w, m.r1.w, m.r2.w);
    PRECISE float w0 = -trDot(i0, t);
    PRECISE float w1 = -trDot(i1, t);
    PRECISE float w2 = -trDot(i2, t);
    r.r0 = vec4(i0.x, i0.y, i0.z, w0);
    r.r1 = vec4(i1.x, i1.y, i1.z, w1);
    r.r2 = vec4(i2.x, i2.y, i2.z, w2);
    return r;
}

// [R(q) · S | T] for a unit quaternion q = (x, y, z, w) and rows of S.
KDAR_FN TrAffine trComposeAffine(vec3 t, vec4 q, vec4 s0, vec4 s1, vec4 s2) {
    PRECISE float xx = q.x * q.x;
    PRECISE float yy = q.y * q.y;
    PRECISE float zz = q.z * q.z;
    PRECISE float xy = q.x * q.y;
    PRECISE float xz = q.x * q.z;
    PRECISE float yz = q.y * q.z;
    PRECISE float wx = q.w * q.x;
    PRECISE float wy = q.w * q.y;
    PRECISE float wz = q.w * q.z;
    PRECISE vec3 R0 = vec3(1.0f - 2.0f * (yy + zz), 2.0f * (xy - wz), 2.0f * (xz + wy));
    PRECISE vec3 R1 = vec3(2.0f * (xy + wz), 1.0f - 2.0f * (xx + zz), 2.0f * (yz - wx));
    PRECISE vec3 R2 = vec3(2.0f * (xz - wy), 2.0f * (yz + wx), 1.0f - 2.0f * (xx + yy));
    // Columns of S, so that (R·S)[i][j] = dot(R row i, S column j).
    PRECISE vec3 S0 = vec3(s0.x, s1.x, s2.x);
    PRECISE vec3 S1 = vec3(s0.y, s1.y, s2.y);
    PRECISE vec3 S2 = vec3(s0.z, s1.z, s2.z);
    TrAffine m;
    m.r0 = vec4(trDot(R0, S0), trDot(R0, S1), trDot(R0, S2), t.x);
    m.r1 = vec4(trDot(R1, S0), trDot(R1, S1), trDot(R1, S2), t.y);
    m.r2 = vec4(trDot(R2, S0), trDot(R2, S1), trDot(R2, S2), t.z);
    return m;
}

// The fraction of the motion at an absolute time, clamped to [0, 1].
KDAR_FN PRECISE float trMotionFraction(vec4 times, float time) {
    PRECISE float f = (time - times.x) * times.z;
    if (!(f > 0.0f)) return 0.0f;
    if (f > 1.0f) return 1.0f;
    return f;
}

KDAR_FN TrXform trMotionAt(GpuMotion m, float time) {
    TrXform x;
    if (!TR_HAS(TR_F_MOTION) || m.times.w == 0.0f) {
        x.fwd.r0 = m.fwd[0];
        x.fwd.r1 = m.fwd[1];
        x.fwd.r2 = m.fwd[2];
        x.inv.r0 = m.inv[0];
        x.inv.r1 = m.inv[1];
        x.inv.r2 = m.inv[2];
        return x;
    }
    PRECISE float f = trMotionFraction(m.times, time);
    PRECISE vec4 t = trLerp4(m.t0, m.t1, f);
    PRECISE vec4 q = trLerp4(m.q0, m.q1, f);
    PRECISE float qlen = sqrt((q.x * q.x + q.y * q.y) + (q.z * q.z + q.w * q.w));
    if (qlen > 0.0f) q = vec4(q.x / qlen, q.y / qlen, q.z / qlen, q.w / qlen);
    else q = m.q0;
    x.fwd = trComposeAffine(trXyz(t), q, trLerp4(m.s0[0], m.s1[0], f), trLerp4(m.s0[1], m.s1[1], f),
                            trLerp4(m.s0[2], m.s1[2], f));
    x.inv = trInvertAffine(x.fwd);
    return x;
}

#endif
