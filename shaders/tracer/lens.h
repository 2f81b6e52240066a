// lens.h — pbrt-v4's RealisticCamera on the devices: a ray from a film point
// toward a point of the exit pupil's bounds (the lens dimensions u, v),
// traced through the lens system's spherical interfaces and its aperture
// stop from the rear to the front (TraceLensesFromFilm), weighted by
// cos⁴θ · (the bounds' area) / (rear distance)², the film's irradiance
// estimate pbrt-v4 uses. The elements, focus and bounds come from the host
// (host/scene/lens_system.cpp, which traces the same way in double).
//
// Lens space is camera space with z negated (the film at z = 0, the lens
// toward −z). kdarImages holds, at kdarCamera.lensSystem.x, 4 floats an
// interface front to rear (curvature radius, thickness, eta, aperture
// radius), and at lensSystem.z the exit pupil bounds (x0, y0, x1, y1) by film
// radius (scene_abi.h). Needs the buffers kdarCamera and kdarImages.
#ifndef KDAR_TRACER_LENS_H
#define KDAR_TRACER_LENS_H
#include "../prelude.h"
#include "scene_abi.h"
#include "tmath.h"
#include "intersect.h"
#include "bsdf.h"

#define TR_MAX_LENS_ELEMENTS 64u  // lens_system.h kMaxLensElements: the host refuses more

KDAR_FN vec4 trLensFloat4(uint o) {
    return vec4(kdarImages[o], kdarImages[o + 1u], kdarImages[o + 2u], kdarImages[o + 3u]);
}

// Traces the lens-space ray (o, d) from the film out of the front element;
// false where an element or the stop stops it, or light reflects totally.
KDAR_FN bool trTraceLensesFromFilm(INOUT(vec3) o, INOUT(vec3) d) {
    uint first = kdarCamera.lensSystem.x;
    uint count = min(kdarCamera.lensSystem.y, TR_MAX_LENS_ELEMENTS);
    PRECISE float z = 0.0f;
    for (uint k = 0u; k < count; k = k + 1u) {
        uint i = count - 1u - k;
        vec4 e = trLensFloat4(first + 4u * i);
        z = z - e.y;
        PRECISE float t = 0.0f;
        vec3 n = vec3(0.0f, 0.0f, 1.0f);
        bool isStop = e.x == 0.0f;
        if (isStop) {
            t = (z - o.z) / d.z;
            if (!(t >= 0.0f)) return false;
        } else {
            // pbrt's IntersectSphericalElement: the nearer root where the ray
            // runs toward +z and the element bulges toward it, else the farther.
            float tn = 0.0f;
            float tf = 0.0f;
            PRECISE vec3 oc = vec3(o.x, o.y, o.z - (z + e.x));
            if (!trSphereRoots(oc, d, e.x, tn, tf)) return false;
            bool closer = (d.z > 0.0f) != (e.x < 0.0f);
            t = closer ? tn : tf;
            if (!(t >= 0.0f)) return false;
            n = trNormalize(oc + d * t);
            if (trDot(n, -d) < 0.0f) n = -n;
        }
        PRECISE vec3 p = o + d * t;
        if (p.x * p.x + p.y * p.y > e.w * e.w) return false;
        o = p;
        if (!isStop) {
            float etaI = e.z != 0.0f ? e.z : 1.0f;
            float etaT = 1.0f;
            if (i > 0u) {
                float before = kdarImages[first + 4u * (i - 1u) + 2u];
                if (before != 0.0f) etaT = before;
            }
            vec3 w;
            if (!trRefract(trNormalize(-d), n, etaT / etaI, w)) return false;
            d = w;
        }
    }
    return true;
}

// The camera-space ray of image point (sx, sy) and lens sample (su, sv), and
// its weight (0: vignetted, or no ray from there passes the lens).
KDAR_FN void trRealisticCameraRay(float sx, float sy, float su, float sv, OUT(vec3) o, OUT(vec3) d,
                                  OUT(float) weight) {
    GpuCamera cam = kdarCamera;
    o = vec3(0.0f, 0.0f, 0.0f);
    d = vec3(0.0f, 0.0f, 1.0f);
    weight = 0.0f;
    // pbrt's film point: the whole film's physical extent, x mirrored.
    PRECISE float fx = cam.crop.x + sx * cam.crop.z;
    PRECISE float fy = cam.crop.y + sy * cam.crop.w;
    PRECISE float px = -((fx - 0.5f) * cam.realistic.x);
    PRECISE float py = (fy - 0.5f) * cam.realistic.y;
    // The exit pupil's bounds at this film radius, turned to the film point's azimuth.
    PRECISE float r = sqrt(px * px + py * py);
    uint bins = cam.lensSystem.w;
    uint bin = min(uint(r / cam.realistic.z * float(bins)), bins - 1u);
    vec4 b = trLensFloat4(cam.lensSystem.z + 4u * bin);
    if (!(b.x < b.z) || !(b.y < b.w)) return;
    PRECISE float lx = trLerp(b.x, b.z, su);
    PRECISE float ly = trLerp(b.y, b.w, sv);
    PRECISE float area = (b.z - b.x) * (b.w - b.y);
    PRECISE float sinT = r != 0.0f ? py / r : 0.0f;
    PRECISE float cosT = r != 0.0f ? px / r : 1.0f;
    PRECISE vec3 pupil = vec3(cosT * lx - sinT * ly, sinT * lx + cosT * ly, cam.realistic.w);
    PRECISE vec3 film = vec3(px, py, 0.0f);
    PRECISE vec3 dFilm = pupil - film;
    // Lens space: z negated.
    PRECISE vec3 lo = vec3(film.x, film.y, -film.z);
    PRECISE vec3 ld = vec3(dFilm.x, dFilm.y, -dFilm.z);
    if (!trTraceLensesFromFilm(lo, ld)) return;
    o = vec3(lo.x, lo.y, -lo.z);
    d = trNormalize(vec3(ld.x, ld.y, -ld.z));
    PRECISE float c = trNormalize(dFilm).z;
    PRECISE float c2 = c * c;
    weight = c2 * c2 * area / (cam.realistic.w * cam.realistic.w);
}

#endif
