// surface.h — geometry at a hit and on an area light, for shading.h: the
// instance's transform at a time, shading and geometric normals, world areas,
// the area lights' sampling and its density, and texture coordinates. Meshes
// and pbrt-v4's quadrics (the sphere, partial too, the cylinder and the disk,
// intersected in intersect.h) side by side; each quadric's own formulas sit
// in trAnalyticNormal, trAnalyticWorldArea, trSampleQuadric and trQuadricUv.
//
// Needs, supplied by the includer: the buffers kdarInstances, kdarTriangles,
// kdarImages, kdarAreaLights and kdarLightCdf.
#ifndef KDAR_TRACER_SURFACE_H
#define KDAR_TRACER_SURFACE_H
#include "../prelude.h"
#include "scene_abi.h"
#include "tmath.h"
#include "motion.h"
#include "ray.h"
#include "shape_uv.h"

KDAR_FN TrXform trInstanceXformAt(uint i, float time) { return trMotionAt(kdarInstances[i].motion, time); }

KDAR_FN PRECISE vec3 trImageVec3(uint o) { return vec3(kdarImages[o], kdarImages[o + 1u], kdarImages[o + 2u]); }

// Mesh triangle tri's shading normal at barycentrics (b1, b2) in world space
// under x: its vertex normals interpolated, flipped by ReverseOrientation (as
// pbrt-v4's TriangleMesh flips its "N"), unit; zero where the mesh has none or
// they cancel (the hit then shades with its geometric normal, as pbrt's).
KDAR_FN vec3 trInterpolatedNormal(uint inst, uint tri, float b1, float b2, TrXform x) {
    uvec4 id = kdarTriangles[tri].id;
    if (id.y == TR_NONE) return vec3(0.0f, 0.0f, 0.0f);
    PRECISE float b0 = 1.0f - b1 - b2;
    PRECISE vec3 no = (trImageVec3(id.y) * b0 + trImageVec3(id.z) * b1) + trImageVec3(id.w) * b2;
    PRECISE vec3 nw = trXfNormal(x.inv, no);
    if (!(trMaxAbs3(nw) > 1.0e-18f)) return vec3(0.0f, 0.0f, 0.0f);  // its square stays normal
    if (kdarInstances[inst].shade.z != 0u) nw = -nw;
    return trNormalize(nw);
}

// The front-side (not unit) normal of the sphere, cylinder (outward) or disk
// (+z) of instance inst at the object-space point po on it.
KDAR_FN vec3 trAnalyticNormal(uint inst, vec3 po) {
    uint kind = kdarInstances[inst].geom.x;
    if (kind == TR_SHAPE_CYLINDER) return vec3(po.x, po.y, 0.0f);
    if (kind == TR_SHAPE_DISK) return vec3(0.0f, 0.0f, 1.0f);
    return po;
}

// The unit geometric normal ng at world point p of a hit, oriented as pbrt
// orients it (triangle: cross(p1-p0, p2-p0); sphere, cylinder: outward; disk: +z; flipped by
// ReverseOrientation; turned toward the shading normal where the mesh has
// one, pbrt's FaceForward), and the unit shading normal ns (ng where the mesh
// has none).
KDAR_FN void trSurfaceNormals(TrHit hit, vec3 p, float time, OUT(vec3) ng, OUT(vec3) ns) {
    TrXform x = trInstanceXformAt(hit.inst, time);
    PRECISE vec3 no;
    if (hit.tri == TR_NONE) no = trAnalyticNormal(hit.inst, trXfPoint(x.inv, p));
    else no = trCross(trXyz(kdarTriangles[hit.tri].e1), trXyz(kdarTriangles[hit.tri].e2));
    PRECISE vec3 nw = trXfNormal(x.inv, no);
    if (kdarInstances[hit.inst].shade.z != 0u) nw = -nw;
    ng = trNormalize(nw);
    ns = ng;
    if (hit.tri == TR_NONE) return;
    vec3 n = trInterpolatedNormal(hit.inst, hit.tri, hit.u, hit.v, x);
    if (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f) return;
    ns = n;
    if (trDot(ng, ns) < 0.0f) ng = -ng;
}


// pbrt-v4's shading geometry of a triangle hit (Triangle::InteractionFromIntersection),
// world space: dpdu, dpdv of the triangle's (u, v) (a coordinate system about
// ng where the uv are degenerate); with vertex normals (ns their interpolation)
// pbrt's shading frame ss = (ns × dpdu) × ns, ts = ns × dpdu and the normals'
// dndu, dndv; without, dpdu and dpdv themselves and dndu = dndv = 0.
KDAR_FN void trTriangleDerivatives(TrHit hit, float time, vec3 ng, vec3 ns, OUT(vec3) dpdu, OUT(vec3) dpdv,
                                   OUT(vec3) dndu, OUT(vec3) dndv) {
    TrXform x = trInstanceXformAt(hit.inst, time);
    GpuTriangle t = kdarTriangles[hit.tri];
    PRECISE vec3 e1 = trXfVector(x.fwd, trXyz(t.e1));
    PRECISE vec3 e2 = trXfVector(x.fwd, trXyz(t.e2));
    PRECISE vec3 dp02 = -e2;
    PRECISE vec3 dp12 = e1 - e2;
    PRECISE vec2 duv02 = vec2(t.uv01.x - t.uv2.x, t.uv01.y - t.uv2.y);
    PRECISE vec2 duv12 = vec2(t.uv01.z - t.uv2.x, t.uv01.w - t.uv2.y);
    PRECISE float det = duv02.x * duv12.y - duv02.y * duv12.x;
    bool degenerate = !(abs(det) >= 1.0e-9f);
    if (!degenerate) {
        PRECISE float inv = 1.0f / det;
        dpdu = (dp02 * duv12.y - dp12 * duv02.y) * inv;
        dpdv = (dp12 * duv02.x - dp02 * duv12.x) * inv;
        PRECISE vec3 c = trCross(dpdu, dpdv);
        degenerate = !(trMaxAbs3(c) > 0.0f);
    }
    if (degenerate) trTangents(ng, dpdu, dpdv);
    dndu = vec3(0.0f, 0.0f, 0.0f);
    dndv = vec3(0.0f, 0.0f, 0.0f);
    uvec4 id = t.id;
    if (id.y == TR_NONE) return;
    PRECISE vec3 ts = trCross(ns, dpdu);
    if (trMaxAbs3(ts) > 0.0f) {
        dpdu = trCross(ts, ns);
        dpdv = ts;
    } else {
        trTangents(ns, dpdu, dpdv);
    }
    PRECISE vec3 n0 = trXfNormal(x.inv, trImageVec3(id.y));
    PRECISE vec3 n1 = trXfNormal(x.inv, trImageVec3(id.z));
    PRECISE vec3 n2 = trXfNormal(x.inv, trImageVec3(id.w));
    if (kdarInstances[hit.inst].shade.z != 0u) {
        n0 = -n0;
        n1 = -n1;
        n2 = -n2;
    }
    if (!(abs(det) >= 1.0e-32f)) return;  // pbrt's degenerate case takes a frame about the normals' cross: moot here
    PRECISE float inv = 1.0f / det;
    PRECISE vec3 dn1 = n0 - n2;
    PRECISE vec3 dn2 = n1 - n2;
    dndu = (dn1 * duv12.y - dn2 * duv02.y) * inv;
    dndv = (dn2 * duv02.x - dn1 * duv12.x) * inv;
}

// World area of triangle `tri` under x; and of the sphere, cylinder or disk of
// instance inst as its density sees it at object-space unit normal n0: its
// object-space area times the area scale of x there (it is sampled uniformly
// in object-space area, so under a non-uniform scale the density varies).
KDAR_FN PRECISE float trTriangleWorldArea(TrXform x, uint tri) {
    return 0.5f * trLength(trCross(trXfVector(x.fwd, trXyz(kdarTriangles[tri].e1)),
                                   trXfVector(x.fwd, trXyz(kdarTriangles[tri].e2))));
}
// A sphere instance that is not cut by zmin, zmax or phimax.
KDAR_FN bool trIsWholeSphere(uint inst) {
    return trIsWholeSphereAt(kdarInstances[inst].boundsLo.w, uintBitsToFloat(kdarInstances[inst].geom.z),
                             uintBitsToFloat(kdarInstances[inst].geom.w), kdarInstances[inst].boundsHi.w);
}
KDAR_FN PRECISE float trAnalyticWorldArea(TrXform x, uint inst, vec3 n0) {
    vec3 t1;
    vec3 t2;
    trTangents(n0, t1, t2);
    PRECISE float jac = trLength(trCross(trXfVector(x.fwd, t1), trXfVector(x.fwd, t2)));
    PRECISE float r = kdarInstances[inst].boundsLo.w;
    PRECISE float objectArea;
    uint kind = kdarInstances[inst].geom.x;
    if (kind == TR_SHAPE_CYLINDER) {
        PRECISE float height = uintBitsToFloat(kdarInstances[inst].geom.w) - uintBitsToFloat(kdarInstances[inst].geom.z);
        objectArea = (2.0f * TR_PI * kdarInstances[inst].boundsHi.w) * r * height;
    } else if (kind == TR_SHAPE_DISK) {
        PRECISE float ri = uintBitsToFloat(kdarInstances[inst].geom.w);
        objectArea = (TR_PI * kdarInstances[inst].boundsHi.w) * (r * r - ri * ri);
    } else if (trIsWholeSphere(inst)) {
        objectArea = 4.0f * TR_PI * r * r;
    } else {  // a band of the sphere has the area of the cylinder around it (Archimedes)
        PRECISE float height = uintBitsToFloat(kdarInstances[inst].geom.w) - uintBitsToFloat(kdarInstances[inst].geom.z);
        objectArea = (2.0f * TR_PI * kdarInstances[inst].boundsHi.w) * r * height;
    }
    return objectArea * jac;
}

// A point po on the sphere, cylinder or disk of instance inst from (ls, lt),
// uniform in object-space area, and its unit front-side normal n0 there.
KDAR_FN void trSampleQuadric(uint inst, float ls, float lt, OUT(vec3) po, OUT(vec3) n0) {
    PRECISE float r = kdarInstances[inst].boundsLo.w;
    uint kind = kdarInstances[inst].geom.x;
    if (kind == TR_SHAPE_CYLINDER) {  // pbrt's: z by lt, φ by ls
        PRECISE vec2 sc = trSinCosTurns(ls * kdarInstances[inst].boundsHi.w);
        n0 = vec3(sc.y, sc.x, 0.0f);
        PRECISE float z = trLerp(uintBitsToFloat(kdarInstances[inst].geom.z),
                                 uintBitsToFloat(kdarInstances[inst].geom.w), lt);
        po = vec3(sc.y * r, sc.x * r, z);
    } else if (kind == TR_SHAPE_DISK) {
        // φ by ls, r² uniform over [ri², r²] by lt: uniform by area over the
        // annulus's sector.
        PRECISE vec2 sc = trSinCosTurns(ls * kdarInstances[inst].boundsHi.w);
        PRECISE float ri = uintBitsToFloat(kdarInstances[inst].geom.w);
        PRECISE float rr = sqrt(trLerp(ri * ri, r * r, lt));
        n0 = vec3(0.0f, 0.0f, 1.0f);
        po = vec3(sc.y * rr, sc.x * rr, uintBitsToFloat(kdarInstances[inst].geom.z));
    } else if (trIsWholeSphere(inst)) {
        n0 = trUniformSphere(ls, lt);
        po = n0 * r;
    } else {  // a partial sphere: z uniform (uniform by area, Archimedes), φ by ls
        PRECISE vec2 sc = trSinCosTurns(ls * kdarInstances[inst].boundsHi.w);
        PRECISE float z = trLerp(uintBitsToFloat(kdarInstances[inst].geom.z),
                                 uintBitsToFloat(kdarInstances[inst].geom.w), lt);
        PRECISE float rho = sqrt(max(r * r - z * z, 0.0f));
        po = vec3(sc.y * rho, sc.x * rho, z);
        n0 = po / r;
    }
}

// A point on area light j at time `time` from (ls, lt): world point, unit
// emitting-side normal and the area density (per world area) of the choice;
// where on the shape, for its alpha mask: the kdarTriangles index and
// barycentrics (b1, b2) of a mesh's point, or (tri = TR_NONE) a quadric's
// object-space point po.
KDAR_FN bool trSampleAreaLight(uint j, float ls, float lt, float time, OUT(vec3) pl, OUT(vec3) nl,
                               OUT(float) pdfA, OUT(uint) triAt, OUT(vec2) baryAt, OUT(vec3) poAt) {
    uint inst = kdarAreaLights[j].info.x;
    uint count = kdarAreaLights[j].info.z;
    TrXform x = trInstanceXformAt(inst, time);
    PRECISE vec3 nw;
    vec3 ns = vec3(0.0f, 0.0f, 0.0f);  // a mesh's shading normal there: it emits on that side (pbrt's FaceForward)
    PRECISE float area;
    PRECISE float pick = 1.0f;
    triAt = TR_NONE;
    baryAt = vec2(0.0f, 0.0f);
    poAt = vec3(0.0f, 0.0f, 0.0f);
    if (count == 0u) {  // sphere, cylinder, disk: uniform in object-space area, density by the Jacobian
        PRECISE vec3 n0;
        PRECISE vec3 po;
        trSampleQuadric(inst, ls, lt, po, n0);
        poAt = po;
        pl = trXfPoint(x.fwd, po);
        nw = trXfNormal(x.inv, n0);
        area = trAnalyticWorldArea(x, inst, n0);
    } else {  // triangle by area CDF (ls reused within its bucket), point by the sqrt warp
        uint first = kdarAreaLights[j].info.y;
        uint lo = 0u;
        uint hi = count - 1u;
        while (lo < hi) {
            uint mid = (lo + hi) / 2u;
            if (kdarLightCdf[first + mid] > ls) hi = mid;
            else lo = mid + 1u;
        }
        PRECISE float c0 = lo > 0u ? kdarLightCdf[first + lo - 1u] : 0.0f;
        PRECISE float c1 = kdarLightCdf[first + lo];
        pick = c1 - c0;
        if (!(pick > 0.0f)) return false;
        PRECISE float lsr = min((ls - c0) / pick, 0.99999994f);
        uint tri = kdarInstances[inst].geom.z + lo;
        PRECISE vec3 e1 = trXyz(kdarTriangles[tri].e1);
        PRECISE vec3 e2 = trXyz(kdarTriangles[tri].e2);
        PRECISE float su = sqrt(lsr);
        PRECISE float b1 = su * (1.0f - lt);
        PRECISE float b2 = su * lt;
        PRECISE vec3 po = (trXyz(kdarTriangles[tri].p0) + e1 * b1) + e2 * b2;
        triAt = tri;
        baryAt = vec2(b1, b2);
        pl = trXfPoint(x.fwd, po);
        nw = trXfNormal(x.inv, trCross(e1, e2));
        area = trTriangleWorldArea(x, tri);
        ns = trInterpolatedNormal(inst, tri, b1, b2, x);
    }
    if (kdarInstances[inst].shade.z != 0u) nw = -nw;
    if (trDot(nw, ns) < 0.0f) nw = -nw;
    nl = trNormalize(nw);
    if (!(area > 0.0f)) return false;
    pdfA = pick / area;
    return true;
}

// Area density (per world area) with which trSampleAreaLight picks the point p
// of area light j that a ray hit on triangle `tri` (TR_NONE: the sphere, cylinder or disk).
KDAR_FN PRECISE float trAreaLightPdfA(uint j, uint tri, vec3 p, float time) {
    uint inst = kdarAreaLights[j].info.x;
    TrXform x = trInstanceXformAt(inst, time);
    PRECISE float pick = 1.0f;
    PRECISE float area;
    if (kdarAreaLights[j].info.z == 0u) {
        area = trAnalyticWorldArea(x, inst, trNormalize(trAnalyticNormal(inst, trXfPoint(x.inv, p))));
    } else {
        uint first = kdarAreaLights[j].info.y;
        uint k = tri - kdarInstances[inst].geom.z;
        PRECISE float c0 = k > 0u ? kdarLightCdf[first + k - 1u] : 0.0f;
        pick = kdarLightCdf[first + k] - c0;
        area = trTriangleWorldArea(x, tri);
    }
    if (!(area > 0.0f)) return 0.0f;
    return pick / area;
}

// pbrt-v4's (u, v) of the sphere, cylinder or disk of instance inst at the
// object-space point po on it.
KDAR_FN vec2 trQuadricUv(uint inst, vec3 po) {
    return trQuadricUvAt(kdarInstances[inst].geom.x, kdarInstances[inst].boundsLo.w,
                         uintBitsToFloat(kdarInstances[inst].geom.z), uintBitsToFloat(kdarInstances[inst].geom.w),
                         kdarInstances[inst].boundsHi.w, po);
}

// pbrt-v4's dpdu, dpdv, dndu, dndv of the sphere, cylinder or disk of
// instance inst at the object-space point po, object space (the shapes'
// InteractionFromIntersection; dndu, dndv by the Weingarten equations, which
// on these shapes reduce to the forms below, of the outward normal whatever
// ReverseOrientation says, as pbrt's). dpdu = phimax·(−y, x, 0) on all three;
// sphere: dpdv = (θ(zmax) − θ(zmin))·(z·x/ρ, z·y/ρ, −ρ), dn = dp/r;
// cylinder: dpdv = (0, 0, zmax − zmin), dndu = dpdu/r, dndv = 0;
// disk: dpdv = (x, y, 0)·(innerradius − radius)/ρ, dndu = dndv = 0.
// On the axis (ρ = 0) dpdv is 0: the callers keep the unperturbed normal.
KDAR_FN void trQuadricDerivatives(uint inst, vec3 po, OUT(vec3) dpdu, OUT(vec3) dpdv, OUT(vec3) dndu,
                                  OUT(vec3) dndv) {
    uint kind = kdarInstances[inst].geom.x;
    PRECISE float phiMax = (2.0f * TR_PI) * kdarInstances[inst].boundsHi.w;
    PRECISE float a = uintBitsToFloat(kdarInstances[inst].geom.z);
    PRECISE float b = uintBitsToFloat(kdarInstances[inst].geom.w);
    PRECISE float r = kdarInstances[inst].boundsLo.w;
    PRECISE float rho = sqrt(po.x * po.x + po.y * po.y);
    dpdu = vec3(-phiMax * po.y, phiMax * po.x, 0.0f);
    dpdv = vec3(0.0f, 0.0f, 0.0f);
    dndu = vec3(0.0f, 0.0f, 0.0f);
    dndv = vec3(0.0f, 0.0f, 0.0f);
    if (kind == TR_SHAPE_CYLINDER) {
        dpdv = vec3(0.0f, 0.0f, b - a);
        dndu = dpdu / r;
        return;
    }
    if (!(rho > 0.0f)) return;
    if (kind == TR_SHAPE_DISK) {
        PRECISE float k = (b - r) / rho;
        dpdv = vec3(po.x * k, po.y * k, 0.0f);
        return;
    }
    PRECISE float t0 = 0.5f;  // θ(−r) and θ(r) in turns: the whole sphere's
    PRECISE float t1 = 0.0f;
    if (!trIsWholeSphere(inst)) {
        t0 = trAngleTurns(a, sqrt(max(r * r - a * a, 0.0f)));
        t1 = trAngleTurns(b, sqrt(max(r * r - b * b, 0.0f)));
    }
    PRECISE float dTheta = (2.0f * TR_PI) * (t1 - t0);
    PRECISE float zr = po.z / rho;
    dpdv = vec3(po.x * zr, po.y * zr, -rho) * dTheta;
    dndu = dpdu / r;
    dndv = dpdv / r;
}

// The shading geometry (dpdu, dpdv, dndu, dndv, world space) of any hit:
// trTriangleDerivatives on a mesh, trQuadricDerivatives under the instance's
// transform (vectors forward, normals by the inverse transpose) on a quadric.
KDAR_FN void trSurfaceDerivatives(TrHit hit, vec3 p, float time, vec3 ng, vec3 ns, OUT(vec3) dpdu, OUT(vec3) dpdv,
                                  OUT(vec3) dndu, OUT(vec3) dndv) {
    if (hit.tri != TR_NONE) {
        trTriangleDerivatives(hit, time, ng, ns, dpdu, dpdv, dndu, dndv);
        return;
    }
    TrXform x = trInstanceXformAt(hit.inst, time);
    vec3 ou;
    vec3 ov;
    vec3 onu;
    vec3 onv;
    trQuadricDerivatives(hit.inst, trXfPoint(x.inv, p), ou, ov, onu, onv);
    dpdu = trXfVector(x.fwd, ou);
    dpdv = trXfVector(x.fwd, ov);
    dndu = trXfNormal(x.inv, onu);
    dndv = trXfNormal(x.inv, onv);
}

// Texture coordinates of a hit at world point p: the mesh's (u, v) at the
// hit's barycentrics (pbrt's (0,0), (1,0), (1,1) where the mesh has none), or
// the sphere's, cylinder's or disk's (trQuadricUv) at the object-space point.
KDAR_FN vec2 trSurfaceUv(TrHit hit, vec3 p, float time) {
    if (hit.tri == TR_NONE) {
        return trQuadricUv(hit.inst, trXfPoint(trInstanceXformAt(hit.inst, time).inv, p));
    }
    return trTriangleUvAt(kdarTriangles[hit.tri].uv01, kdarTriangles[hit.tri].uv2, hit.u, hit.v);
}

#endif
