// lens_system.cpp — see lens_system.h. The ray tracing here is pbrt-v4's
// TraceLensesFromFilm / TraceLensesFromScene in double; lens.h is its float
// twin on the devices (the bounds are conservative: pbrt expands them by
// twice the sample spacing).
#include "scene/lens_system.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace kdar {

namespace {

struct Ray {
    glm::dvec3 o, d;
    glm::dvec3 at(double t) const { return o + t * d; }
};

bool quadratic(double a, double b, double c, double& t0, double& t1) {
    if (a == 0.0) return false;
    const double discrim = b * b - 4.0 * a * c;
    if (discrim < 0.0) return false;
    const double root = std::sqrt(discrim);
    const double q = -0.5 * (b < 0.0 ? b - root : b + root);
    t0 = q / a;
    t1 = q != 0.0 ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

// pbrt-v4's IntersectSphericalElement: the hit of the sphere of `radius`
// centred on the axis at zCenter, the nearer or farther by which way the ray
// runs and the sphere bulges; n faces against the ray.
bool intersectElement(double radius, double zCenter, const Ray& r, double& t, glm::dvec3& n) {
    const glm::dvec3 o = r.o - glm::dvec3(0.0, 0.0, zCenter);
    double t0, t1;
    if (!quadratic(glm::dot(r.d, r.d), 2.0 * glm::dot(r.d, o), glm::dot(o, o) - radius * radius, t0, t1)) return false;
    const bool closer = (r.d.z > 0.0) != (radius < 0.0);
    t = closer ? t0 : t1;
    if (t < 0.0) return false;
    n = glm::normalize(o + t * r.d);
    if (glm::dot(n, -r.d) < 0.0) n = -n;
    return true;
}

// pbrt-v4's Refract: wi and n on the same side after the flip; eta = η_t/η_i.
bool refract(glm::dvec3 wi, glm::dvec3 n, double eta, glm::dvec3& wt) {
    double cosI = glm::dot(n, wi);
    if (cosI < 0.0) {
        eta = 1.0 / eta;
        cosI = -cosI;
        n = -n;
    }
    const double sin2T = std::max(0.0, 1.0 - cosI * cosI) / (eta * eta);
    if (sin2T >= 1.0) return false;
    const double cosT = std::sqrt(1.0 - sin2T);
    wt = -wi / eta + (cosI / eta - cosT) * n;
    return true;
}

struct Lens {
    std::vector<glm::dvec4> e;  // front to rear
    double rearZ() const { return e.back().y; }
    double frontZ() const {
        double z = 0.0;
        for (const glm::dvec4& x : e) z += x.y;
        return z;
    }
    double rearRadius() const { return e.back().w; }

    // From the film (camera space: +z toward the scene) out of the front element.
    bool fromFilm(const Ray& camera, Ray* out) const {
        double z = 0.0;
        Ray r{{camera.o.x, camera.o.y, -camera.o.z}, {camera.d.x, camera.d.y, -camera.d.z}};
        for (int i = int(e.size()) - 1; i >= 0; --i) {
            z -= e[size_t(i)].y;
            double t;
            glm::dvec3 n(0.0);
            const bool stop = e[size_t(i)].x == 0.0;
            if (stop) {
                t = (z - r.o.z) / r.d.z;
                if (!(t >= 0.0)) return false;
            } else if (!intersectElement(e[size_t(i)].x, z + e[size_t(i)].x, r, t, n)) {
                return false;
            }
            const glm::dvec3 p = r.at(t);
            if (p.x * p.x + p.y * p.y > e[size_t(i)].w * e[size_t(i)].w) return false;
            r.o = p;
            if (!stop) {
                const double etaI = e[size_t(i)].z;
                const double etaT = i > 0 && e[size_t(i) - 1].z != 0.0 ? e[size_t(i) - 1].z : 1.0;
                glm::dvec3 w;
                if (!refract(glm::normalize(-r.d), n, etaT / (etaI != 0.0 ? etaI : 1.0), w)) return false;
                r.d = w;
            }
        }
        if (out) *out = Ray{{r.o.x, r.o.y, -r.o.z}, {r.d.x, r.d.y, -r.d.z}};
        return true;
    }

    // From the scene into the front element, out of the rear one.
    bool fromScene(const Ray& camera, Ray* out) const {
        double z = -frontZ();
        Ray r{{camera.o.x, camera.o.y, -camera.o.z}, {camera.d.x, camera.d.y, -camera.d.z}};
        for (size_t i = 0; i < e.size(); ++i) {
            double t;
            glm::dvec3 n(0.0);
            const bool stop = e[i].x == 0.0;
            if (stop) {
                t = (z - r.o.z) / r.d.z;
                if (!(t >= 0.0)) return false;
            } else if (!intersectElement(e[i].x, z + e[i].x, r, t, n)) {
                return false;
            }
            const glm::dvec3 p = r.at(t);
            if (p.x * p.x + p.y * p.y > e[i].w * e[i].w) return false;
            r.o = p;
            if (!stop) {
                const double etaI = i == 0 || e[i - 1].z == 0.0 ? 1.0 : e[i - 1].z;
                const double etaT = e[i].z != 0.0 ? e[i].z : 1.0;
                glm::dvec3 w;
                if (!refract(glm::normalize(-r.d), n, etaT / etaI, w)) return false;
                r.d = w;
            }
            z += e[i].y;
        }
        if (out) *out = Ray{{r.o.x, r.o.y, -r.o.z}, {r.d.x, r.d.y, -r.d.z}};
        return true;
    }
};

// pbrt's cardinal points of a ray pair (the principal plane pz, the focal point fz).
void cardinalPoints(const Ray& in, const Ray& out, double& pz, double& fz) {
    fz = -out.at(-out.o.x / out.d.x).z;
    pz = -out.at((in.o.x - out.o.x) / out.d.x).z;
}

double radicalInverse(unsigned base, unsigned long long i) {
    double inv = 1.0 / base, f = inv, r = 0.0;
    for (; i > 0; i /= base, f *= inv) r += double(i % base) * f;
    return r;
}

}  // namespace

bool buildLensSystem(const std::vector<double>& table, double apertureDiameterMm, double focusDistance,
                     double filmDiagonal, LensSystem& out, std::string& why, std::string& note) {
    if (table.empty() || table.size() % 4 != 0) {
        why = fmt::format("{} numbers: a lens file has 4 per interface (curvature radius, thickness, eta, aperture "
                          "diameter)",
                          table.size());
        return false;
    }
    if (table.size() / 4 > size_t(kMaxLensElements)) {
        why = fmt::format("{} interfaces: kdar traces at most {}", table.size() / 4, kMaxLensElements);
        return false;
    }
    Lens lens;
    bool refracts = false;
    for (size_t i = 0; i < table.size(); i += 4) {
        double radius = table[i] / 1000.0, thickness = table[i + 1] / 1000.0, eta = table[i + 2],
               diameter = table[i + 3] / 1000.0;
        if (!(diameter > 0.0) || !(thickness >= 0.0) || !(eta >= 0.0) || !std::isfinite(radius + thickness + eta + diameter)) {
            why = fmt::format("interface {}: the thickness and eta must be >= 0 and the aperture diameter > 0, all finite",
                              i / 4 + 1);
            return false;
        }
        if (radius == 0.0) {  // the aperture stop (compared as the floats both are read as)
            if (float(apertureDiameterMm) > float(table[i + 3]))
                note = fmt::format("aperturediameter {:g} mm is greater than the stop's largest, {:g} mm: clamped (as "
                                   "pbrt-v4 does)",
                                   apertureDiameterMm, diameter * 1000.0);
            else
                diameter = apertureDiameterMm / 1000.0;
        } else {
            refracts = true;
        }
        // The devices trace the float values: so does the set-up.
        lens.e.push_back(glm::dvec4(glm::vec4(float(radius), float(thickness), float(eta), float(diameter / 2.0))));
    }
    if (!refracts) {
        why = "no refracting interface (every curvature radius is 0): nothing focuses";
        return false;
    }
    // pbrt's FocusThickLens: the cardinal points of rays parallel to the axis
    // at height 0.001 · diagonal, traced both ways.
    const double x = 0.001 * filmDiagonal;
    Ray toFilm, toScene;
    const Ray fromScene{{x, 0.0, lens.frontZ() + 1.0}, {0.0, 0.0, -1.0}};
    const Ray fromFilm{{x, 0.0, lens.rearZ() - 1.0}, {0.0, 0.0, 1.0}};
    if (!lens.fromScene(fromScene, &toFilm) || !lens.fromFilm(fromFilm, &toScene)) {
        why = "the thick-lens approximation's rays do not pass the lens (is the aperture stop extremely small?)";
        return false;
    }
    double pz[2], fz[2];
    cardinalPoints(fromScene, toFilm, pz[0], fz[0]);
    cardinalPoints(fromFilm, toScene, pz[1], fz[1]);
    const double f = fz[0] - pz[0], z = -focusDistance;
    if (!std::isfinite(f) || !(std::abs(f) > 0.0)) {
        why = "the lens does not focus: its rays leave parallel (no refractive power)";
        return false;
    }
    // pbrt's delta = (pz1 − z + pz0 − √(A·B)) / 2, A = pz1 − z − pz0, B = A − 4f,
    // written as pz0 + 2f / (1 + √(B/A)): the same value without the
    // cancellation that loses it for a focus distance far beyond the lens
    // (1e20: "infinity").
    const double A = pz[1] - z - pz[0], B = A - 4.0 * f;
    if (!(A * B > 0.0) || !(A > 0.0)) {
        why = fmt::format("focusdistance {:g} is too short for this lens (pbrt-v4 refuses it too)", focusDistance);
        return false;
    }
    const double delta = pz[0] + 2.0 * f / (1.0 + std::sqrt(B / A));
    lens.e.back().y = double(float(lens.e.back().y + delta));
    if (!(lens.e.back().y > 0.0)) {
        why = fmt::format("focused at {:g}, the film would lie inside the lens", focusDistance);
        return false;
    }
    // pbrt's BoundExitPupil per film radius bin: the rear element's plane
    // sampled (a (0, 2)-sequence over 1.5 × its radius), the bounds of the
    // points a ray from the bin's segment on the film passes through, grown
    // by twice the sample spacing. pbrt takes 2^20 samples a bin; kdar 2^14
    // (its spacing, and so the growth, 8 × pbrt's).
    // A bin where none passes (a tiny pupil) is searched again with 2^18.
    const double rear = lens.rearRadius(), half = filmDiagonal / 2.0;
    out.exitPupilBounds.clear();
    bool any = false;
    for (int bin = 0; bin < kExitPupilBins; ++bin) {
        const double x0 = double(bin) / kExitPupilBins * half, x1 = double(bin + 1) / kExitPupilBins * half;
        glm::dvec2 lo(1e300), hi(-1e300);
        unsigned long long samples = 0;
        for (int pass = 0; pass < 2 && hi.x < lo.x; ++pass) {
            samples = pass == 0 ? 1ull << 14 : 1ull << 18;
            for (unsigned long long i = 0; i < samples; ++i) {
                const double t = (double(i) + 0.5) / double(samples);
                const glm::dvec3 pFilm((1.0 - t) * x0 + t * x1, 0.0, 0.0);
                const glm::dvec3 pRear(-1.5 * rear + 3.0 * rear * radicalInverse(2, i),
                                       -1.5 * rear + 3.0 * rear * radicalInverse(3, i), lens.rearZ());
                if (pRear.x >= lo.x && pRear.x <= hi.x && pRear.y >= lo.y && pRear.y <= hi.y) continue;
                if (!lens.fromFilm(Ray{pFilm, pRear - pFilm}, nullptr)) continue;
                lo = glm::min(lo, glm::dvec2(pRear));
                hi = glm::max(hi, glm::dvec2(pRear));
            }
        }
        if (hi.x < lo.x) {
            out.exitPupilBounds.push_back(glm::vec4(1.0f, 1.0f, 0.0f, 0.0f));  // empty
            continue;
        }
        const double grow = 2.0 * std::sqrt(2.0) * 3.0 * rear / std::sqrt(double(samples));
        out.exitPupilBounds.push_back(glm::vec4(float(lo.x - grow), float(lo.y - grow), float(hi.x + grow), float(hi.y + grow)));
        any = true;
    }
    if (!any) {
        why = "no ray from the film passes the lens system";
        return false;
    }
    out.elements.clear();
    for (const glm::dvec4& e : lens.e) out.elements.push_back(glm::vec4(e));
    return true;
}

}  // namespace kdar
