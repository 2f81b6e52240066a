// cie.h — spectra to kdar's RGB as pbrt-v4's film sees them.
//
// pbrt-v4 renders spectrally and its default sensor ("cie1931") records the
// CIE 1931 XYZ of the light reaching it, written as linear sRGB (Rec. 709
// primaries, D65 white). kdar renders in RGB, so a spectrum in a scene is
// turned into that RGB once, when the scene is loaded:
//   - an emission spectrum (a light's L or I: blackbody, sampled, a standard
//     illuminant) by its XYZ at luminance Y = 1 — pbrt divides every light's
//     scale by its spectrum's luminance (SpectrumToPhotometric);
//   - a reflectance (or an index) by its XYZ under the colour space's
//     illuminant D65 over D65's own luminance, so that 1 everywhere is white
//     (1, 1, 1), as pbrt's RGB ↔ spectrum conversions are built.
// The tables are the CIE's, as Debian's colord-data ships them
// (/usr/share/colord: the 1931 2° observer every 5 nm over 360–830 nm, the
// standard illuminants); they are read once, when a scene first needs them,
// and a missing package is an error that says which to install.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar::pbrt {

// A spectrum: its value at a wavelength in nm.
using SpectrumFn = std::function<double(double)>;

// What a spectrum is, which decides its RGB: a light's emission (at luminance
// 1), a reflectance (under illuminant D65), or an index of refraction or
// absorption (its values at kdar's channel wavelengths 630, 532 and 465 nm:
// an index is no colour to project; the Fresnel term that pbrt evaluates per
// wavelength kdar evaluates per channel).
enum class SpectrumRole { Reflectance, Illuminant, Index };

// The RGB of spectrum s in its role.
glm::vec3 spectrumRgb(const SpectrumFn& s, SpectrumRole role);

// Linear sRGB of an emission spectrum at luminance 1 (NaN components where
// its luminance is 0: the caller reports that it emits nothing).
glm::vec3 illuminantRgb(const SpectrumFn& s);

// Linear sRGB of a reflectance-like spectrum under illuminant D65.
glm::vec3 reflectanceRgb(const SpectrumFn& s);

// CIE 1931 xy chromaticity of an emission spectrum.
glm::dvec2 chromaticity(const SpectrumFn& s);

// pbrt's named standard illuminants "stdillum-X" (X = A, D50, D65, F1 … F12,
// …, from colord's CIE-X.sp); nullopt for another name.
std::optional<SpectrumFn> standardIlluminant(const std::string& pbrtName);

// Every name standardIlluminant knows ("stdillum-A", …), for suggestions.
std::vector<std::string> standardIlluminantNames();

// A piecewise-linear spectrum through (λ, value) pairs, ascending λ, zero
// outside them (pbrt-v4's PiecewiseLinearSpectrum).
SpectrumFn piecewiseLinear(std::vector<double> pairs);

// pbrt-v4's BlackbodySpectrum: Planck's law at T kelvin over its peak value.
SpectrumFn blackbody(double kelvin);

// pbrt-v4's Spectra::D(T): the CIE daylight illuminant at the correlated colour
// temperature T·1.4388/1.4380 (T on the old scale of the second radiation
// constant, so D(6500) is D65's), S0 + M1·S1 + M2·S2 of the CIE's 10 nm daylight
// components (CIE 015, Colorimetry; linear between, as pbrt's 5 nm table is);
// below 4000 K, where the daylight locus is not defined, a blackbody at it.
SpectrumFn daylight(double kelvin);

// pbrt-v4's white balance of its default sensor (Film "whitebalance" T with
// "cie1931"): von Kries in Bradford's LMS from the white of daylight(T) to the
// output colour space's white (the xy of the D65 spectrum, sRGB's), as a matrix
// on kdar's linear sRGB: XYZ -> balanced -> sRGB. T's white at luminance 1
// becomes (1, 1, 1).
glm::dmat3 whiteBalanceRgb(double kelvin);

}  // namespace kdar::pbrt
