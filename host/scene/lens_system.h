// lens_system.h — pbrt-v4's RealisticCamera set up on the host: the lens
// description file's elements, focused by pbrt's thick-lens approximation,
// and the exit pupil's bounds by distance from the film's centre, in double
// precision (pbrt-v4 cameras.cpp: FocusThickLens, BoundExitPupil). The
// tracers follow rays from the film through the elements in
// shaders/tracer/lens.h.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kdar {

// The most lens interfaces (lens.h's loop bound) and the exit pupil bins (pbrt's 64).
constexpr int kMaxLensElements = 64;
constexpr int kExitPupilBins = 64;

struct LensSystem {
    // Front (scene side) to rear: curvature radius (0: the aperture stop),
    // thickness to the next interface (the last: to the film), eta after it
    // (0: air), aperture radius; metres.
    std::vector<glm::vec4> elements;
    // kExitPupilBins × (x0, y0, x1, y1) on the rear element's plane for film
    // radii [i, i + 1) · diagonal / 2 / kExitPupilBins; empty (x0 > x1): no
    // ray from there gets through.
    std::vector<glm::vec4> exitPupilBounds;
};

// `table`: the file's numbers, 4 per interface (radius, thickness and
// aperture diameter in mm, eta), front to rear. The stop's diameter becomes
// `apertureDiameterMm` unless that exceeds it (then `note` says it was
// clamped, as pbrt warns). Returns false with `why` for a table kdar cannot
// use: not 4 numbers an interface, more than kMaxLensElements, no refracting
// element, a focus distance too short for the lens, a stop so small that no
// ray passes.
bool buildLensSystem(const std::vector<double>& table, double apertureDiameterMm, double focusDistance,
                     double filmDiagonal, LensSystem& out, std::string& why, std::string& note);

}  // namespace kdar
