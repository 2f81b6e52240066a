// pbrt_spectra.h — pbrt-v4's named spectra and spectrum files.
//
// pbrt-v4's named metal and glass indices ("metal-Cu-eta", "glass-BK7", ...)
// are its measured tables (pbrt_named_spectra.cpp), piecewise linear like a
// spectrum file's pairs; both go to RGB through cie.h by the role of their
// parameter, as sampled spectra, blackbodies and standard illuminants do
// (docs/scene-format.md, "Spectra").
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar::pbrt {

// The (wavelength nm, value) pairs of pbrt-v4's named spectrum `name`,
// interleaved, wavelengths increasing; empty for a name that is not one.
std::vector<double> namedSpectrumPairs(const std::string& name);

// Every name namedSpectrumPairs knows, in its table's order.
std::vector<std::string> namedSpectrumNames();

// The numbers of a text of numbers separated by white space, '#' to the end
// of a line a comment (pbrt-v4's ReadFloatFile: .spd spectra, lens files);
// empty with `why` set at the first word that is not a finite number.
std::vector<double> parseFloatFile(const std::string& text, std::string& why);

// The wavelength/value pairs of a pbrt .spd spectrum file's text: numbers
// separated by white space, '#' to the end of a line a comment. Empty with
// `why` set when the text is not an even, positive count of numbers with
// increasing wavelengths.
std::vector<double> parseSpectrumFile(const std::string& text, std::string& why);

// Reflectance at normal incidence of a conductor with complex IOR eta + i k:
// ((eta-1)^2 + k^2) / ((eta+1)^2 + k^2), per channel.
glm::vec3 fresnelNormalIncidence(const glm::vec3& eta, const glm::vec3& k);

}  // namespace kdar::pbrt
