// pbrt_spectra.h — the RGB stand-ins kdar uses for pbrt's spectra.
//
// kdar renders in RGB. pbrt-v4 scenes may give spectra by name (the built-in
// metal IOR tables "metal-Cu-eta", ...) or as wavelength/value pairs; both are
// approximated here by three RGB values (docs/scene-format.md, "Approximations").
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar::pbrt {

// RGB of a named spectrum; false for a name kdar does not know.
bool namedSpectrumRgb(const std::string& name, glm::vec3& out);

// A piecewise-linear spectrum (lambda0 v0 lambda1 v1 ..., nm, ascending) sampled at
// the representative wavelengths of R, G, B (630, 532, 465 nm), clamped at the ends.
glm::vec3 sampledSpectrumRgb(const std::vector<double>& pairs);

// pbrt-v4's BlackbodySpectrum at temperature T (kelvin, > 0): Planck's law
// normalized to 1 at its peak (Wien's λ_max = 2.8977721e-3 m·K / T), sampled at
// the same three wavelengths.
glm::vec3 blackbodyRgb(double kelvin);

// The wavelength/value pairs of a pbrt .spd spectrum file's text: numbers
// separated by white space, '#' to the end of a line a comment. Empty with
// `why` set when the text is not an even, positive count of numbers with
// increasing wavelengths.
std::vector<double> parseSpectrumFile(const std::string& text, std::string& why);

// Reflectance at normal incidence of a conductor with complex IOR eta + i k:
// ((eta-1)^2 + k^2) / ((eta+1)^2 + k^2), per channel.
glm::vec3 fresnelNormalIncidence(const glm::vec3& eta, const glm::vec3& k);

}  // namespace kdar::pbrt
