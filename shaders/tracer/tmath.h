// tmath.h — vector helpers and sampling warps for the tracer, exact ops only.
//
// dot, cross, normalize and lerp in the fixed order of VULKAN-FACTS.md; sin/cos
// only on [-pi/4, pi/4] by Taylor polynomials (error < 3e-9, below float
// resolution), which is all the concentric disk map needs. Pure functions:
// include at namespace scope in C++.
#ifndef KDAR_TRACER_TMATH_H
#define KDAR_TRACER_TMATH_H
#include "../prelude.h"

KDAR_FN vec3 trXyz(vec4 v) { return vec3(v.x, v.y, v.z); }

KDAR_FN PRECISE float trDot(vec3 a, vec3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }

KDAR_FN PRECISE vec3 trCross(vec3 a, vec3 b) {
    PRECISE float x = a.y * b.z - a.z * b.y;
    PRECISE float y = a.z * b.x - a.x * b.z;
    PRECISE float z = a.x * b.y - a.y * b.x;
    return vec3(x, y, z);
}

KDAR_FN float trMaxAbs3(vec3 v) { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

// v / m (m > 0, finite), quotients below FLT_MIN flushed to 0 (no denormals).
// With m = the largest |component|: components in [-1, 1], one of them +-1.
KDAR_FN PRECISE vec3 trDivided(vec3 v, float m) {
    PRECISE float x = v.x / m;
    PRECISE float y = v.y / m;
    PRECISE float z = v.z / m;
    if (abs(x) < 1.17549435e-38f) x = 0.0f;
    if (abs(y) < 1.17549435e-38f) y = 0.0f;
    if (abs(z) < 1.17549435e-38f) z = 0.0f;
    return vec3(x, y, z);
}

// |v| and v / |v| from |v|^2 where that is a normal finite float (the common
// case: the same bits as sqrt(dot)); where |v|^2 overflows (|v| > 1.8e19: the
// cross product of two edges 5e9 long, a focal point at 1e20) or falls below
// FLT_MIN (|v| < 1.1e-19), v is first divided by its largest component, so the
// result is as exact there as elsewhere. NaN, +-inf and the zero vector give 0.
KDAR_FN PRECISE float trLength(vec3 v) {
    PRECISE float len2 = trDot(v, v);
    if (len2 >= 1.17549435e-38f && len2 <= 3.40282347e38f) return sqrt(len2);
    if (!(len2 >= 0.0f)) return 0.0f;
    PRECISE float m = trMaxAbs3(v);
    if (!(m > 0.0f && m <= 3.40282347e38f)) return 0.0f;
    PRECISE vec3 w = trDivided(v, m);
    return m * sqrt(trDot(w, w));  // inf where |v| itself overflows
}

KDAR_FN PRECISE vec3 trNormalize(vec3 v) {
    PRECISE float len2 = trDot(v, v);
    if (len2 >= 1.17549435e-38f && len2 <= 3.40282347e38f) {
        PRECISE float len = sqrt(len2);
        return vec3(v.x / len, v.y / len, v.z / len);
    }
    if (!(len2 >= 0.0f)) return vec3(0.0f, 0.0f, 0.0f);
    PRECISE float m = trMaxAbs3(v);
    if (!(m > 0.0f && m <= 3.40282347e38f)) return vec3(0.0f, 0.0f, 0.0f);
    PRECISE vec3 w = trDivided(v, m);
    PRECISE float len = sqrt(trDot(w, w));
    return vec3(w.x / len, w.y / len, w.z / len);
}

KDAR_FN PRECISE float trLerp(float a, float b, float t) { return a * (1.0f - t) + b * t; }

// log2 x for x > 0 (values below FLT_MIN taken as FLT_MIN), arithmetic only:
// x = 2^e · m, m in [√½, √2), ln m = 2 atanh z = 2(z + z³/3 + … + z¹³/13),
// z = (m − 1)/(m + 1) (|z| ≤ 0.172: the series' next term is below 1e-12).
KDAR_FN PRECISE float trLog2(float x) {
    if (x < 1.17549435e-38f) x = 1.17549435e-38f;
    uint bits = floatBitsToUint(x);
    int e = int((bits >> 23u) & 0xFFu) - 127;
    float m = uintBitsToFloat((bits & 0x007FFFFFu) | 0x3F800000u);
    if (m > 1.41421356f) {
        m = m * 0.5f;
        e = e + 1;
    }
    PRECISE float z = (m - 1.0f) / (m + 1.0f);
    PRECISE float z2 = z * z;
    PRECISE float p = 1.0f / 13.0f;
    p = p * z2 + 1.0f / 11.0f;
    p = p * z2 + 1.0f / 9.0f;
    p = p * z2 + 1.0f / 7.0f;
    p = p * z2 + 1.0f / 5.0f;
    p = p * z2 + 1.0f / 3.0f;
    p = p * z2 + 1.0f;
    PRECISE float lnm = 2.0f * z * p;
    return float(e) + lnm * 1.44269504f;
}

KDAR_FN PRECISE vec4 trLerp4(vec4 a, vec4 b, float t) {
    PRECISE float s = 1.0f - t;
    PRECISE float x = a.x * s + b.x * t;
    PRECISE float y = a.y * s + b.y * t;
    PRECISE float z = a.z * s + b.z * t;
    PRECISE float w = a.w * s + b.w * t;
    return vec4(x, y, z, w);
}

KDAR_FN float trAxis(vec3 v, uint axis) { return axis == 0u ? v.x : (axis == 1u ? v.y : v.z); }

// Direction reciprocal for the slab test: never infinite, never zero.
KDAR_FN PRECISE float trSafeRcp(float d) {
    if (abs(d) < 1.0e-20f) return d < 0.0f ? -1.0e20f : 1.0e20f;
    return 1.0f / d;
}

// sin and cos of x for |x| <= pi/4 (Taylor to x^9 / x^10, Horner).
KDAR_FN PRECISE vec2 trSinCosQuarter(float x) {
    PRECISE float x2 = x * x;
    PRECISE float s = x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f +
                                                            x2 * (1.0f / 362880.0f)))));
    PRECISE float c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f +
                                   x2 * (1.0f / 40320.0f + x2 * (-1.0f / 3628800.0f)))));
    return vec2(s, c);
}

// sin and cos of the angle t turns (t in [0, 1]): reduced to the first
// octant of its quadrant, trSinCosQuarter there, then mirrored and rotated
// (arithmetic only: the same bits on both devices).
KDAR_FN PRECISE vec2 trSinCosTurns(float t) {
    PRECISE float q4 = t * 4.0f;
    PRECISE float quadrant = floor(q4);
    PRECISE float f = q4 - quadrant;  // within the quadrant, [0, 1)
    PRECISE vec2 sc;
    if (f <= 0.5f) {
        sc = trSinCosQuarter(f * 1.57079632679490f);
    } else {
        PRECISE vec2 m = trSinCosQuarter((1.0f - f) * 1.57079632679490f);
        sc = vec2(m.y, m.x);
    }
    uint k = uint(quadrant) & 3u;
    if (k == 1u) return vec2(sc.y, -sc.x);
    if (k == 2u) return vec2(-sc.x, -sc.y);
    if (k == 3u) return vec2(-sc.y, sc.x);
    return sc;
}

// Shirley–Chiu concentric map [0,1)^2 → unit disk (pbrt's SampleUniformDiskConcentric).
KDAR_FN PRECISE vec2 trConcentricDisk(float u, float v) {
    PRECISE float ox = 2.0f * u - 1.0f;
    PRECISE float oy = 2.0f * v - 1.0f;
    if (ox == 0.0f && oy == 0.0f) return vec2(0.0f, 0.0f);
    if (abs(ox) > abs(oy)) {
        PRECISE vec2 sc = trSinCosQuarter(0.785398163397448f * (oy / ox));
        PRECISE float px = ox * sc.y;
        PRECISE float py = ox * sc.x;
        return vec2(px, py);
    }
    // theta = pi/2 - pi/4 (ox/oy): cos theta = sin phi, sin theta = cos phi.
    PRECISE vec2 sc = trSinCosQuarter(0.785398163397448f * (ox / oy));
    PRECISE float px = oy * sc.x;
    PRECISE float py = oy * sc.y;
    return vec2(px, py);
}

// Uniform point on the unit sphere: concentric disk lifted by the equal-area map
// z = 1 - 2 r^2, xy = 2 d sqrt(1 - r^2).
KDAR_FN PRECISE vec3 trUniformSphere(float u, float v) {
    PRECISE vec2 d = trConcentricDisk(u, v);
    PRECISE float r2 = d.x * d.x + d.y * d.y;
    PRECISE float k = 2.0f * sqrt(max(1.0f - r2, 0.0f));
    PRECISE float x = d.x * k;
    PRECISE float y = d.y * k;
    PRECISE float z = 1.0f - 2.0f * r2;
    return vec3(x, y, z);
}

// Cosine-weighted direction about +z (Malley's method).
KDAR_FN PRECISE vec3 trCosineHemisphere(float u, float v) {
    PRECISE vec2 d = trConcentricDisk(u, v);
    PRECISE float r2 = d.x * d.x + d.y * d.y;
    PRECISE float z = sqrt(max(1.0f - r2, 0.0f));
    return vec3(d.x, d.y, z);
}

// Fresnel reflectance of a conductor of complex index eta + i·k at incidence
// cosine cosI (pbrt-v4's FrComplex), complex arithmetic spelled out in reals:
// sin²θt = sin²θi / (eta + ik)², cosθt its principal square root of 1 − sin²θt,
// R = (|r∥|² + |r⊥|²) / 2. Square roots only (no transcendental built-in).
KDAR_FN PRECISE float trFrComplex(float cosI, float eta, float k) {
    PRECISE float c = min(max(cosI, 0.0f), 1.0f);
    if (!(c > 0.0f)) return 1.0f;  // grazing: the limit (0/0 for an index-matched eta 1, k 0)
    PRECISE float sin2I = 1.0f - c * c;
    PRECISE float e2r = eta * eta - k * k;  // (eta + ik)² = e2r + i e2i
    PRECISE float e2i = 2.0f * eta * k;
    PRECISE float n2 = e2r * e2r + e2i * e2i;
    PRECISE float wr = 1.0f - sin2I * e2r / n2;  // 1 − sin²θt = wr + i wi
    PRECISE float wi = sin2I * e2i / n2;
    PRECISE float m = sqrt(wr * wr + wi * wi);
    PRECISE float tr = sqrt(max(0.5f * (m + wr), 0.0f));  // cosθt = tr + i ti
    PRECISE float ti = sqrt(max(0.5f * (m - wr), 0.0f));
    if (wi < 0.0f) ti = -ti;
    PRECISE float ar = eta * c - tr;  // r∥ = (η cosθi − cosθt) / (η cosθi + cosθt)
    PRECISE float ai = k * c - ti;
    PRECISE float br = eta * c + tr;
    PRECISE float bi = k * c + ti;
    PRECISE float pr = eta * tr - k * ti;  // η cosθt
    PRECISE float pi = eta * ti + k * tr;
    PRECISE float cr = c - pr;  // r⊥ = (cosθi − η cosθt) / (cosθi + η cosθt)
    PRECISE float dr = c + pr;
    PRECISE float parl = (ar * ar + ai * ai) / (br * br + bi * bi);
    PRECISE float perp = (cr * cr + pi * pi) / (dr * dr + pi * pi);
    return 0.5f * (parl + perp);
}

// The dielectric Fresnel reflectance (unpolarised) for light meeting an
// interface at cosI >= 0 from the side of index 1 into relative index eta
// (pbrt-v4's FrDielectric); 1 at total internal reflection.
KDAR_FN PRECISE float trFrDielectric(float cosI, float eta) {
    PRECISE float c = min(max(cosI, 0.0f), 1.0f);
    PRECISE float sin2T = (1.0f - c * c) / (eta * eta);
    if (!(sin2T < 1.0f)) return 1.0f;
    PRECISE float cosT = sqrt(1.0f - sin2T);
    PRECISE float parl = (eta * c - cosT) / (eta * c + cosT);
    PRECISE float perp = (c - eta * cosT) / (c + eta * cosT);
    return 0.5f * (parl * parl + perp * perp);
}

// atan(b)·2/π for b in [0, 1]: pbrt-v4's degree-6 polynomial (off by at most
// 4.1e-6 quarter turns, at b = 0). Arithmetic only, the same bits on both devices.
KDAR_FN PRECISE float trAtanQuarterTurns(float b) {
    return 0.406758566246788489601959989e-5f +
           b * (0.636226545274016134946890922156f +
                b * (0.61572017898280213493197203466e-2f +
                     b * (-0.247333733281268944196501420480f +
                          b * (0.881770664775316294736387951347e-1f +
                               b * (0.419038818029165735901852432784e-1f +
                                    b * (-0.251390972343483509333252996350e-1f))))));
}

// The angle of (x, y) from +x, counter-clockwise, in turns [0, 1]:
// trAtanQuarterTurns in the first octant, mirrored into the other seven.
KDAR_FN PRECISE float trAngleTurns(float x, float y) {
    PRECISE float ax = abs(x);
    PRECISE float ay = abs(y);
    PRECISE float a = max(ax, ay);
    PRECISE float b = min(ax, ay);
    if (a == 0.0f) b = 0.0f;
    else b = b / a;
    PRECISE float q = trAtanQuarterTurns(b);
    if (ax < ay) q = 1.0f - q;  // quarter turns within the quadrant
    if (x < 0.0f) q = 2.0f - q;
    if (y < 0.0f) q = 4.0f - q;
    return q * 0.25f;
}

// pbrt-v4's sphere (u, v) of an object-space point: u = φ/2π with φ = atan2(y, x)
// in [0, 2π), v = 1 − θ/π with θ the angle from +z.
KDAR_FN PRECISE vec2 trSphereUv(vec3 p) {
    PRECISE float u = trAngleTurns(p.x, p.y);
    if (u >= 1.0f) u = 0.0f;
    PRECISE float rho = sqrt(p.x * p.x + p.y * p.y);
    PRECISE float v = 1.0f - 2.0f * trAngleTurns(p.z, rho);
    return vec2(u, v);
}

// Orthonormal tangents of a unit normal (Duff et al. 2017), division by >= 1 only.
KDAR_FN void trTangents(vec3 n, OUT(vec3) t1, OUT(vec3) t2) {
    PRECISE float sgn = n.z >= 0.0f ? 1.0f : -1.0f;
    PRECISE float a = -1.0f / (sgn + n.z);
    PRECISE float b = n.x * n.y * a;
    PRECISE float t1x = 1.0f + sgn * n.x * n.x * a;
    PRECISE float t1y = sgn * b;
    PRECISE float t1z = -sgn * n.x;
    PRECISE float t2y = sgn + n.y * n.y * a;
    PRECISE float t2z = -n.y;
    t1 = vec3(t1x, t1y, t1z);
    t2 = vec3(b, t2y, t2z);
}

// Local (x along t1, y along t2, z along n) to world.
// v in the frame (t1, t2, n): its components along each (trFromLocal's inverse).
KDAR_FN PRECISE vec3 trToLocal(vec3 v, vec3 t1, vec3 t2, vec3 n) { return vec3(trDot(v, t1), trDot(v, t2), trDot(v, n)); }

KDAR_FN PRECISE vec3 trFromLocal(vec3 l, vec3 t1, vec3 t2, vec3 n) {
    PRECISE float x = (t1.x * l.x + t2.x * l.y) + n.x * l.z;
    PRECISE float y = (t1.y * l.x + t2.y * l.y) + n.y * l.z;
    PRECISE float z = (t1.z * l.x + t2.z * l.y) + n.z * l.z;
    return vec3(x, y, z);
}

// The power heuristic's weight of a strategy of density a against one of b.
KDAR_FN PRECISE float trPowerHeuristic(float a, float b) {
    if (!(a > 0.0f)) return 0.0f;
    PRECISE float q = b / a;
    return 1.0f / (1.0f + q * q);
}

#endif
