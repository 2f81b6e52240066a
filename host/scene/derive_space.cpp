// derive_space.cpp — render space from the scene alone, never from a flag.
#include "scene/derive_space.h"

#include <algorithm>

#include <fmt/format.h>

namespace kdar {

namespace {

// Motion matters only if the transform changes inside the open shutter.
bool movesDuringShutter(const AnimatedTransform& at, const Camera& cam) {
    if (!at.animated()) return false;
    if (!(cam.shutterClose > cam.shutterOpen)) return false;
    float lo = std::max(at.startTime, cam.shutterOpen);
    float hi = std::min(at.endTime, cam.shutterClose);
    // Outside [startTime, endTime] the transform is clamped (constant), so only
    // the overlap of the open shutter with the motion interval sees movement.
    return hi > lo;
}

}  // namespace

RenderSpace deriveRenderSpace(const Scene& scene) {
    std::string timeReason;
    if (movesDuringShutter(scene.camera.cameraToWorld, scene.camera))
        timeReason = "the camera moves during the shutter";
    for (const Shape& s : scene.shapes) {
        if (!timeReason.empty()) break;
        if (movesDuringShutter(s.objectToWorld, scene.camera))
            timeReason = fmt::format("the shape at {} moves during the shutter", s.where);
    }
    bool lens = scene.camera.lensRadius > 0.0f || scene.camera.realistic;
    std::string lightReason;
    int areaLights = scene.areaLightCount();
    if (areaLights > 0) {
        for (const Shape& s : scene.shapes)
            if (s.isAreaLight()) {
                lightReason = fmt::format("{} area light{} (first at {})", areaLights,
                                          areaLights == 1 ? "" : "s", s.where);
                break;
            }
    }

    RenderSpace space = makeRenderSpace(!timeReason.empty(), lens, !lightReason.empty());
    for (int i = 0; i < space.D(); ++i) {
        switch (space.dims[i]) {
            case Dim::Time: space.reasons[i] = timeReason; break;
            case Dim::LensU:
            case Dim::LensV:
                space.reasons[i] = scene.camera.realistic ? std::string("a realistic camera's exit pupil")
                                                          : fmt::format("lens radius {} > 0", scene.camera.lensRadius);
                break;
            case Dim::LightS:
            case Dim::LightT: space.reasons[i] = lightReason; break;
            default: space.reasons[i] = "image plane, always present"; break;
        }
    }
    return space;
}

}  // namespace kdar
