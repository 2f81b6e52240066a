// max_component_test.cpp — pbrt-v4's Film "maxcomponentvalue" (shading.h
// trClampToMaxComponent), on both tracers, against the closed form of pbrt's
// RGBFilm::AddSample: a camera sample whose largest CIE XYZ component (the
// default cie1931 sensor's value) exceeds m is scaled by m / that component.
// The XYZ of a linear sRGB value is computed here in double from the published
// sRGB / D65 matrix (IEC 61966-2-1), not from kdar's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "kdar/error.h"
#include "kdar/sampler.h"
#include "render_scene_text.h"
#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/scene_integrand.h"

namespace kdar {
namespace {

const TracerKind kTracers[] = {TracerKind::Shared, TracerKind::Embree};

double largestXyz(double r, double g, double b) {
    const double X = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
    const double Y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double Z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
    return std::max(X, std::max(Y, Z));
}

// A sky of radiance L seen everywhere; with `half`, a black quad hides the
// image's left half (the camera at z = -1, fov 90, sees exactly [-1, 1]^2 at z = 0).
std::string skyScene(const std::string& film, const std::string& L, bool half) {
    return "LookAt 0 0 -1  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\n"
           "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8 " + film + "\n"
           "WorldBegin\nLightSource \"infinite\" \"rgb L\" [" + L + "]\n" +
           (half ? "Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
                   "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  0 -1 0  0 1 0  -1 1 0] "
                   "\"integer indices\" [0 2 1 0 3 2]\n"
                 : "");
}

RenderResult render(const std::string& text, int res, int spp, TracerKind tracer) {
    return test::renderSceneText(text, "clamp.pbrt", res, res, spp, tracer, 5);
}

TEST(FilmMaxComponent, ASampleAboveTheClampIsScaledToItsLargestXyzComponent) {
    // (10, 2, 1): X = 5.0202 is the largest component; m = 3 scales by 3 / X.
    const double k = 3.0 / largestXyz(10.0, 2.0, 1.0);
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render(skyScene("\"float maxcomponentvalue\" 3", "10 2 1", false), 8, 2, tracer);
        for (size_t p = 0; p < r.image.rgb.size(); p += 3) {
            EXPECT_NEAR(r.image.rgb[p], 10.0 * k, 10.0 * k * 1e-6);
            EXPECT_NEAR(r.image.rgb[p + 1], 2.0 * k, 2.0 * k * 1e-6);
            EXPECT_NEAR(r.image.rgb[p + 2], 1.0 * k, 1.0 * k * 1e-6);
        }
        // A blue sky's largest component is Z: (0.1, 0.2, 4) has Z = 3.8260.
        const double kz = 2.0 / largestXyz(0.1, 0.2, 4.0);
        const RenderResult b = render(skyScene("\"float maxcomponentvalue\" 2", "0.1 0.2 4", false), 8, 2, tracer);
        EXPECT_NEAR(b.image.rgb[2], 4.0 * kz, 4.0 * kz * 1e-6);
        EXPECT_NEAR(b.image.rgb[0], 0.1 * kz, 0.1 * kz * 1e-6);
        // Below the clamp (and without one) the values are untouched, bit for bit.
        const RenderResult below = render(skyScene("\"float maxcomponentvalue\" 5.1", "10 2 1", false), 8, 2, tracer);
        const RenderResult none = render(skyScene("", "10 2 1", false), 8, 2, tracer);
        EXPECT_EQ(below.image.rgb, none.image.rgb);
        EXPECT_EQ(none.image.rgb[0], 10.0f);
    }
}

TEST(FilmMaxComponent, ASampleFarAboveTheClampKeepsItsColourAtTheClamp) {
    // 8e37 / 1 and 1e9 / 1e-30: the scale m / largest is below the normal floats,
    // the clamped value is not (a white sky's largest component is Z = 1.089 L).
    const double white = 1.0 / largestXyz(1.0, 1.0, 1.0);
    for (TracerKind tracer : kTracers) {
        const RenderResult big = render(skyScene("\"float maxcomponentvalue\" 1", "8e37 8e37 8e37", false), 8, 1, tracer);
        EXPECT_NEAR(big.image.rgb[0], white, white * 1e-6);
        const RenderResult tiny = render(skyScene("\"float maxcomponentvalue\" 1e-30", "1e9 1e9 1e9", false), 8, 1, tracer);
        EXPECT_NEAR(tiny.image.rgb[2], 1e-30 * white, 1e-30 * white * 1e-6);
    }
}

TEST(FilmMaxComponent, TheClampActsOnEachSampleNotOnThePixel) {
    // One pixel whose left half is black: with the clamp per sample the pixel is
    // the sky's fraction f of the clamped value (largest XYZ = f m, f ~ 1/2 over
    // 256 samples, sd 0.03); a clamp of the pixel's mean would give exactly m.
    for (TracerKind tracer : kTracers) {
        const RenderResult r = render(skyScene("\"float maxcomponentvalue\" 1", "1000 1000 1000", true), 1, 256, tracer);
        const double largest = largestXyz(r.image.rgb[0], r.image.rgb[1], r.image.rgb[2]);
        EXPECT_GT(largest, 0.4);
        EXPECT_LT(largest, 0.6);
    }
}

TEST(FilmMaxComponent, AValueThatIsNotPositiveOrIsBelowTheNormalFloatsIsAnError) {
    const std::string W = "WorldBegin\n";
    for (const char* v : {"0", "-2", "1e-39"}) {
        try {
            parseSceneString(std::string("Film \"rgb\" \"float maxcomponentvalue\" ") + v + "\n" + W, "clamp.pbrt");
            ADD_FAILURE() << v << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("clamp.pbrt:1"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("maxcomponentvalue"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace kdar
