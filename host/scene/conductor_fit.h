// conductor_fit.h — a conductor given by spectra (eta(λ), k(λ)) as kdar's
// per-channel complex index.
//
// pbrt-v4 evaluates a conductor's Fresnel term wavelength by wavelength, and
// its film records, under white light (the sRGB colour space's illuminant
// D65, which "rgb L" lights are), channel c of the RGB of the spectrum
// F(cos θ, λ) at every angle. kdar's Fresnel term is one complex index per
// channel, so the index is fitted: per channel the (eta_c, k_c) whose Fresnel
// curve over cos θ ∈ [0, 1] is closest, in least squares at 33 angles, to the
// film's curve. Sampling the spectra at one wavelength per channel (630, 532,
// 465 nm) misses that a channel sees a band of wavelengths: copper's red
// channel reflects 0.955 at normal incidence on pbrt's film, 0.924 at 630 nm;
// over all angles the sampled curves are off by up to 0.031 (copper), 0.070
// (brass), 0.090 (gold), the fitted ones by 0.004, 0.003 and 0.025 (gold's
// red is outside the sRGB gamut, 1.02 at normal incidence: clamped to 1).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scene/cie.h"

namespace kdar::pbrt {

struct ConductorFit {
    glm::vec3 eta{1.0f}, k{0.0f};
    // The largest difference between the fitted Fresnel curves and the film's,
    // over the angles and channels fitted.
    double maxError = 0.0;
};

// The unpolarised Fresnel reflectance of a conductor of index eta + i k at
// incidence cosine cosI (pbrt-v4's FrComplex), in double.
double fresnelComplex(double cosI, double eta, double k);

// Channel c's Fresnel reflectance at cosI as pbrt-v4's film records it under D65.
glm::dvec3 filmFresnel(const SpectrumFn& eta, const SpectrumFn& k, double cosI);

// A tabulated index (wavelength/value pairs) as a spectrum held at its end
// values beyond its wavelengths (pbrt's tables stop inside the visible range:
// MgO at 767 nm, where its zero would be an index of 0).
SpectrumFn heldAtEnds(const std::vector<double>& pairs);

// The per-channel index fitted to the film's curves, started from the spectra
// at the channel wavelengths.
ConductorFit fitConductor(const SpectrumFn& eta, const SpectrumFn& k);

// fitConductor of two tabulated spectra (held at their ends) divided by
// `relativeTo`, remembered: a scene's many conductors of one metal are fitted
// once (a fit takes about 10 ms). Safe to call from several threads.
ConductorFit fitConductorTables(const std::vector<double>& etaPairs, const std::vector<double>& kPairs,
                                double relativeTo);

}  // namespace kdar::pbrt
