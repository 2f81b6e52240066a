// render_space.cpp — naming and building render spaces (DESIGN.md §2).
#include "kdar/render_space.h"

namespace kdar {

const char* dimName(Dim d) {
    switch (d) {
        case Dim::X: return "x";
        case Dim::Y: return "y";
        case Dim::Time: return "t";
        case Dim::LensU: return "u";
        case Dim::LensV: return "v";
        case Dim::LightS: return "ls";
        case Dim::LightT: return "lt";
    }
    return "?";
}

RenderSpace makeRenderSpace(bool time, bool lens, bool light) {
    RenderSpace s;
    s.dims = {Dim::X, Dim::Y};
    s.reasons = {"image plane", "image plane"};
    if (time) {
        s.dims.push_back(Dim::Time);
        s.reasons.push_back("shutter time");
    }
    if (lens) {
        s.dims.insert(s.dims.end(), {Dim::LensU, Dim::LensV});
        s.reasons.insert(s.reasons.end(), {"lens aperture", "lens aperture"});
    }
    if (light) {
        s.dims.insert(s.dims.end(), {Dim::LightS, Dim::LightT});
        s.reasons.insert(s.reasons.end(), {"area light position", "area light position"});
    }
    return s;
}

}  // namespace kdar
