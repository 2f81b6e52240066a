// embree_tracer.cpp — see embree_tracer.h.
#include "tracer/shader_kernels.h"  // first: see its header
#include "tracer/embree_tracer.h"

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "kdar/error.h"
#include "tracer/embree_device.h"
#include "tracer/shared_tracer.h"

namespace kdar {
namespace {

// Embree's most (RTC_MAX_TIME_STEP_COUNT): with 33 a light rotating 120° over
// the shutter came out 1.5 % dark (its shadow rays met the interpolated
// instance short of the point the exact rule sampled), with 129 within 0.01 %.
constexpr unsigned kSampledSteps = RTC_MAX_TIME_STEP_COUNT;

// Embree's RayK::valid(): |origin| and |direction| components at most
// FLT_LARGE (1.844e18), finite tnear/tfar. Its release build asserts on this
// and aborts the process; kdar refuses such a ray with an error instead (a
// lens radius or a translation beyond 1.8e18 produces one).
constexpr float kEmbreeLargest = 1.844e18f;

void requireEmbreeAccepts(const shader::TrRay& r) {
    auto inRange = [](const glm::vec3& v) {
        return std::fabs(v.x) <= kEmbreeLargest && std::fabs(v.y) <= kEmbreeLargest && std::fabs(v.z) <= kEmbreeLargest;
    };
    if (inRange(r.o) && inRange(r.d) && std::isfinite(r.tmin) && !std::isnan(r.tmax)) return;
    throw Error("a ray outside the range Embree traces (origin or direction component beyond 1.8e18, or not finite): "
                "the scene's coordinates are too large for single precision (scale the scene down)");
}

void setTransform(RTCGeometry inst, unsigned step, const shader::TrAffine& a) {
    float m[12] = {a.r0.x, a.r0.y, a.r0.z, a.r0.w, a.r1.x, a.r1.y,
                   a.r1.z, a.r1.w, a.r2.x, a.r2.y, a.r2.z, a.r2.w};
    rtcSetGeometryTransform(inst, step, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, m);
}

// pbrt's cylinder, disk and partial sphere have no Embree primitive: a user geometry whose
// bounds are the object box and whose test is the shared tracer's
// trRayCylinder / trRayDisk / trRayPartialSphere, on the object-space ray Embree's instance made
// (the traversal and the transform stay Embree's own). The user pointer is the
// shape's GpuInstance.
const shader::GpuInstance& quadricOf(void* user) { return *static_cast<const shader::GpuInstance*>(user); }

bool quadricHit(const shader::GpuInstance& g, const glm::vec3& o, const glm::vec3& d, float tmin, float tmax,
                float& t) {
    const float a = glm::uintBitsToFloat(g.geom.z), b = glm::uintBitsToFloat(g.geom.w);
    if (g.geom.x == TR_SHAPE_DISK) return shader::trRayDisk(o, d, g.boundsLo.w, a, b, g.boundsHi.w, tmin, tmax, t);
    if (g.geom.x == TR_SHAPE_SPHERE)
        return shader::trRayPartialSphere(o, d, g.boundsLo.w, a, b, g.boundsHi.w, tmin, tmax, t);
    return shader::trRayCylinder(o, d, g.boundsLo.w, a, b, g.boundsHi.w, tmin, tmax, t);
}

// Embree's intersection context extended with what an alpha mask's test
// needs (Embree hands the context to filters and user geometries).
struct AlphaContext {
    RTCIntersectContext ctx;  // first: Embree sees this
    shader::TrRay ray;        // the world ray, whose bits the test hashes
    const SharedTracer* masks;
    const GpuScene* gpu;
};
static_assert(std::is_standard_layout_v<AlphaContext>);
const AlphaContext& alphaOf(const RTCIntersectContext* c) { return *reinterpret_cast<const AlphaContext*>(c); }

// A masked mesh's hits: those its alpha ignores are rejected (Embree goes on).
void alphaFilter(const RTCFilterFunctionNArguments* args) {
    const AlphaContext& c = alphaOf(args->context);
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned inst = RTCHitN_instID(args->hit, N, i, 0);
        const unsigned tri = c.gpu->triangleSlot[c.gpu->instances[inst].geom.z + RTCHitN_primID(args->hit, N, i)];
        if (c.masks->alphaIgnores(inst, tri, RTCHitN_u(args->hit, N, i), RTCHitN_v(args->hit, N, i), glm::vec3(0.0f),
                                  c.ray))
            args->valid[i] = 0;
    }
}

// The nearest root in (tmin, tmax) that instance inst's alpha mask keeps: a
// masked-out root gives way to the next (two at most), as in bvh_traverse.h.
bool quadricKeptHit(const shader::GpuInstance& g, const AlphaContext& c, unsigned inst, const glm::vec3& o,
                    const glm::vec3& d, float tmin, float tmax, float& t) {
    for (int root = 0; root < 2; ++root) {
        if (!quadricHit(g, o, d, tmin, tmax, t)) return false;
        if (!c.masks->alphaIgnores(inst, TR_NONE, 0.0f, 0.0f, o + d * t, c.ray)) return true;
        tmin = t;
    }
    return false;
}

void quadricBounds(const RTCBoundsFunctionArguments* args) {
    const shader::GpuInstance& g = quadricOf(args->geometryUserPtr);
    const float r = g.boundsLo.w, a = glm::uintBitsToFloat(g.geom.z), b = glm::uintBitsToFloat(g.geom.w);
    // cylinder, partial sphere: z in [zmin, zmax] = [a, b]; disk: the plane z = height = a
    const float zhi = g.geom.x == TR_SHAPE_DISK ? a : b;
    *args->bounds_o = RTCBounds{-r, -r, a, 0.0f, r, r, zhi, 0.0f};
}

void quadricIntersect(const RTCIntersectFunctionNArguments* args) {
    const shader::GpuInstance& g = quadricOf(args->geometryUserPtr);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned N = args->N;
        glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
        glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
        float t = 0.0f;
        if (!quadricKeptHit(g, alphaOf(args->context), args->context->instID[0], o, d, RTCRayN_tnear(ray, N, i),
                            RTCRayN_tfar(ray, N, i), t))
            continue;
        RTCRayN_tfar(ray, N, i) = t;
        RTCHitN_u(hit, N, i) = 0.0f;
        RTCHitN_v(hit, N, i) = 0.0f;
        // (kdar's shading takes its normal from the shape, not from Embree)
        RTCHitN_Ng_x(hit, N, i) = 0.0f;
        RTCHitN_Ng_y(hit, N, i) = 0.0f;
        RTCHitN_Ng_z(hit, N, i) = 1.0f;
        RTCHitN_primID(hit, N, i) = args->primID;
        RTCHitN_geomID(hit, N, i) = args->geomID;
        RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
    }
}

void quadricOccluded(const RTCOccludedFunctionNArguments* args) {
    const shader::GpuInstance& g = quadricOf(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned N = args->N;
        RTCRayN* ray = args->ray;
        glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
        glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
        float t = 0.0f;
        if (quadricKeptHit(g, alphaOf(args->context), args->context->instID[0], o, d, RTCRayN_tnear(ray, N, i),
                           RTCRayN_tfar(ray, N, i), t))
            RTCRayN_tfar(ray, N, i) = -std::numeric_limits<float>::infinity();
    }
}

RTCScene childScene(const Shape& s, const shader::GpuInstance& gpuInstance) {
    RTCDevice dev = embreeDevice();
    RTCScene child = rtcNewScene(dev);
    // A masked whole sphere too: kdar's test applies the mask (Embree's sphere has other u, v).
    const bool partialSphere = s.kind == ShapeKind::Sphere &&
                               (s.zmin > -s.radius || s.zmax < s.radius || s.phimaxTurns < 1.0f || s.alphaTexture >= 0);
    if (s.kind == ShapeKind::Cylinder || s.kind == ShapeKind::Disk || partialSphere) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(g, 1);
        rtcSetGeometryUserData(g, const_cast<shader::GpuInstance*>(&gpuInstance));
        rtcSetGeometryBoundsFunction(g, quadricBounds, nullptr);
        rtcSetGeometryIntersectFunction(g, quadricIntersect);
        rtcSetGeometryOccludedFunction(g, quadricOccluded);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(child, g, 0);
        rtcReleaseGeometry(g);
    } else if (s.kind == ShapeKind::Sphere) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, 1));
        v[0] = v[1] = v[2] = 0.0f;
        v[3] = s.radius;
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(child, g, 0);
        rtcReleaseGeometry(g);
    } else if (!s.mesh.triangles.empty()) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        size_t nv = s.mesh.positions.size(), nt = s.mesh.triangles.size();
        float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, nv));
        for (size_t i = 0; i < nv; ++i) {
            v[3 * i] = s.mesh.positions[i].x;
            v[3 * i + 1] = s.mesh.positions[i].y;
            v[3 * i + 2] = s.mesh.positions[i].z;
        }
        unsigned* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, nt));
        for (size_t i = 0; i < nt; ++i) {
            idx[3 * i] = s.mesh.triangles[i].x;
            idx[3 * i + 1] = s.mesh.triangles[i].y;
            idx[3 * i + 2] = s.mesh.triangles[i].z;
        }
        if (s.alphaTexture >= 0) {
            rtcSetGeometryIntersectFilterFunction(g, alphaFilter);
            rtcSetGeometryOccludedFilterFunction(g, alphaFilter);
        }
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(child, g, 0);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(child);
    return child;
}

}  // namespace

EmbreeTracer::EmbreeTracer(const Scene& scene, const GpuScene& gpu)
    : gpu_(gpu), masks_(std::make_unique<SharedTracer>(gpu)) {
    RTCDevice dev = embreeDevice();
    top_ = rtcNewScene(dev);
    t0_ = gpu.timeMin;
    invSpan_ = gpu.timeMax > gpu.timeMin ? 1.0f / (gpu.timeMax - gpu.timeMin) : 0.0f;
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
        const Shape& s = scene.shapes[i];
        RTCScene child = childScene(s, gpu.instances[i]);
        children_.push_back(child);
        RTCGeometry inst = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, child);
        const shader::GpuMotion& m = gpu.instances[i].motion;
        if (m.times.w == 0.0f) {
            rtcSetGeometryTimeStepCount(inst, 1);
            shader::TrAffine fwd;
            fwd.r0 = m.fwd[0];
            fwd.r1 = m.fwd[1];
            fwd.r2 = m.fwd[2];
            setTransform(inst, 0, fwd);
        } else {
            bool sameRange = m.times.x == gpu.timeMin && m.times.y == gpu.timeMax;
            if (m.q0 == m.q1 && sameRange) {
                rtcSetGeometryTimeStepCount(inst, 2);
                setTransform(inst, 0, shader::trMotionAt(m, m.times.x).fwd);
                setTransform(inst, 1, shader::trMotionAt(m, m.times.y).fwd);
                ++exactMotion_;
            } else {
                rtcSetGeometryTimeStepCount(inst, kSampledSteps);
                for (unsigned k = 0; k < kSampledSteps; ++k) {
                    float time = gpu.timeMin + (gpu.timeMax - gpu.timeMin) * float(k) / float(kSampledSteps - 1);
                    setTransform(inst, k, shader::trMotionAt(m, time).fwd);
                }
                ++sampledMotion_;
            }
        }
        rtcCommitGeometry(inst);
        rtcAttachGeometryByID(top_, inst, unsigned(i));
        rtcReleaseGeometry(inst);
    }
    rtcCommitScene(top_);
    RTCError err = rtcGetDeviceError(dev);
    if (err != RTC_ERROR_NONE) throw Error("Embree: scene build failed (error " + std::to_string(int(err)) + ")");
}

EmbreeTracer::~EmbreeTracer() {
    if (top_) rtcReleaseScene(top_);
    for (RTCScene c : children_) rtcReleaseScene(c);
}

float EmbreeTracer::embreeTime(float time) const {
    float f = (time - t0_) * invSpan_;
    return f > 0.0f ? (f < 1.0f ? f : 1.0f) : 0.0f;
}

bool EmbreeTracer::closest(const shader::TrRay& ray, shader::TrHit& hit) const {
    requireEmbreeAccepts(ray);
    AlphaContext ctx{{}, ray, masks_.get(), &gpu_};
    rtcInitIntersectContext(&ctx.ctx);
    RTCRayHit rh;
    rh.ray.org_x = ray.o.x;
    rh.ray.org_y = ray.o.y;
    rh.ray.org_z = ray.o.z;
    rh.ray.dir_x = ray.d.x;
    rh.ray.dir_y = ray.d.y;
    rh.ray.dir_z = ray.d.z;
    rh.ray.tnear = ray.tmin;
    rh.ray.tfar = ray.tmax;
    rh.ray.time = embreeTime(ray.time);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(top_, &ctx.ctx, &rh);
    hit.t = ray.tmax;
    hit.inst = TR_NONE;
    hit.prim = TR_NONE;
    hit.tri = TR_NONE;
    hit.u = hit.v = 0.0f;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.inst = rh.hit.instID[0];
    const shader::GpuInstance& g = gpu_.instances[hit.inst];
    if (g.geom.x != TR_SHAPE_TRIANGLES) {  // sphere, cylinder, disk
        hit.prim = 0u;
    } else {
        hit.prim = rh.hit.primID;
        hit.tri = gpu_.triangleSlot[g.geom.z + rh.hit.primID];
        hit.u = rh.hit.u;
        hit.v = rh.hit.v;
    }
    return true;
}

bool EmbreeTracer::occluded(const shader::TrRay& ray) const {
    requireEmbreeAccepts(ray);
    AlphaContext ctx{{}, ray, masks_.get(), &gpu_};
    rtcInitIntersectContext(&ctx.ctx);
    RTCRay r;
    r.org_x = ray.o.x;
    r.org_y = ray.o.y;
    r.org_z = ray.o.z;
    r.dir_x = ray.d.x;
    r.dir_y = ray.d.y;
    r.dir_z = ray.d.z;
    r.tnear = ray.tmin;
    r.tfar = ray.tmax;
    r.time = embreeTime(ray.time);
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(top_, &ctx.ctx, &r);
    return r.tfar < 0.0f;
}

}  // namespace kdar
