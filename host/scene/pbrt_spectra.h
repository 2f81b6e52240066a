// pbrt_spectra.h — the RGB stand-ins kdar uses for pbrt's spectra.
//
// kdar renders in RGB. pbrt-v4's named metal and glass indices ("metal-Cu-eta",
// ...) are approximated by three RGB values (docs/scene-format.md,
// "Approximations"); sampled spectra, spectrum files, blackbodies and the
// standard illuminants go through the CIE observer instead (cie.h).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar::pbrt {

// RGB of a named spectrum; false for a name kdar does not know.
bool namedSpectrumRgb(const std::string& name, glm::vec3& out);

// The wavelength/value pairs of a pbrt .spd spectrum file's text: numbers
// separated by white space, '#' to the end of a line a comment. Empty with
// `why` set when the text is not an even, positive count of numbers with
// increasing wavelengths.
std::vector<double> parseSpectrumFile(const std::string& text, std::string& why);

// Reflectance at normal incidence of a conductor with complex IOR eta + i k:
// ((eta-1)^2 + k^2) / ((eta+1)^2 + k^2), per channel.
glm::vec3 fresnelNormalIncidence(const glm::vec3& eta, const glm::vec3& k);

}  // namespace kdar::pbrt
