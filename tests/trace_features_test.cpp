// trace_features_test.cpp — which shading features (shaders/tracer/features.h)
// a scene needs: the specialization of the Vulkan trace kernel. Each case adds
// one thing to a scene that needs nothing but a sphere and expects exactly its
// feature to appear, read off the scene text (not off traceFeatures' code).
// That the specialized kernel computes the whole integrand's bits, and that
// leaving a needed feature out changes them, is checked on lavapipe
// (vulkan_trace_test.cpp, TraceSpecializedForItsSceneKeepsTheBits...).
#include <gtest/gtest.h>

#include <string>

#include "scene/derive_space.h"
#include "scene/pbrt_parser.h"
#include "tracer/gpu_scene.h"
#include "tracer/trace_features.h"

using namespace kdar;

namespace {

std::uint32_t featuresOf(const std::string& beforeWorld, const std::string& world) {
 // beforeWorld may give its own camera.
    const bool camera = beforeWorld.find("Camera") != std::string::npos;
    const std::string text = std::string("LookAt 0 0 -5  0 0 0  0 1 0\n") +
                             (camera ? "" : "Camera \"perspective\" \"float fov\" [ 45 ]\n") +
                             "Film \"rgb\" \"integer xresolution\" [ 8 ] \"integer yresolution\" [ 8 ]\n" +
                             beforeWorld + "\nWorldBegin\nLightSource \"point\" \"rgb I\" [ 1 1 1 ] \"point3 from\" [ 0 4 -4 ]\n" +
                             world + "\n";
    const Scene scene = parseSceneString(text, "features.pbrt");
    return traceFeatures(buildGpuScene(scene, deriveRenderSpace(scene), 8, 8));
}

const char* kSphere = "Material \"diffuse\"\nShape \"sphere\" \"float radius\" [ 1 ]";
const char* kQuad = "Shape \"trianglemesh\" \"point3 P\" [ -1 -1 0  1 -1 0  1 1 0  -1 1 0 ] \"integer indices\" [ 0 1 2  0 2 3 ]";

}  // namespace

TEST(TraceFeatures, ADiffuseSphereUnderAPointLightNeedsOnlyQuadrics) {
    EXPECT_EQ(featuresOf("", kSphere), TR_F_QUADRICS) << traceFeatureNames(featuresOf("", kSphere));
}

TEST(TraceFeatures, EachAddedThingBringsExactlyItsFeature) {
    struct Case {
        const char* what;
        std::string beforeWorld, world;
        std::uint32_t added;
    } cases[] = {
        {"a triangle mesh", "", std::string(kSphere) + "\n" + kQuad, TR_F_TRIANGLES},
        {"a coated diffuse", "", "Material \"coateddiffuse\"\nShape \"sphere\"", TR_F_LAYERED},
        {"a coated conductor", "", "Material \"coatedconductor\"\nShape \"sphere\"", TR_F_LAYERED},
        {"maxdepth 5", "Integrator \"path\" \"integer maxdepth\" [ 5 ]", kSphere, TR_F_BOUNCES},
        {"an area light", "",
         std::string(kSphere) + "\nAttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ]\n"
                                "Shape \"sphere\" \"float radius\" [ 0.1 ]\nAttributeEnd",
         TR_F_AREA_LIGHTS},
        {"a moving sphere", "Camera \"perspective\" \"float shutteropen\" [ 0 ] \"float shutterclose\" [ 1 ]",
         "ActiveTransform StartTime\nTranslate 0 0 0\nActiveTransform EndTime\nTranslate 1 0 0\n"
         "ActiveTransform All\n" + std::string(kSphere),
         TR_F_MOTION},
        {"a spot light", "", std::string(kSphere) + "\nLightSource \"spot\" \"point3 from\" [ 0 3 0 ]", TR_F_SHAPED_LIGHTS},
        {"a textured reflectance", "",
         "Texture \"c\" \"spectrum\" \"checkerboard\"\nMaterial \"diffuse\" \"texture reflectance\" \"c\"\nShape \"sphere\"",
         TR_F_TEXTURES},
        {"a dispersive glass", "", "Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"\nShape \"sphere\"",
         TR_F_DISPERSION},
        {"an anisotropic conductor", "",
         "Material \"conductor\" \"float uroughness\" [ 0.1 ] \"float vroughness\" [ 0.3 ]\nShape \"sphere\"",
         TR_F_BUMP_ANISO},
        {"an alpha mask", "", "Material \"diffuse\"\nShape \"sphere\" \"float alpha\" [ 0.5 ]", TR_F_ALPHA},
        {"a mix", "",
         "MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string materials\" [\"a\" \"b\"] \"float amount\" 0.25\n"
         "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"b\" \"string type\" \"diffuse\"\n"
         "NamedMaterial \"m\"\nShape \"sphere\"",
         TR_F_MIX},
    };
    for (const Case& c : cases) {
        const std::uint32_t f = featuresOf(c.beforeWorld, c.world);
        EXPECT_EQ(f, TR_F_QUADRICS | c.added) << c.what << ": " << traceFeatureNames(f);
    }
}

// Things that look like a feature but do not need its code.
TEST(TraceFeatures, WhatDoesNotNeedAFeatureLeavesItOut) {
    // A plain glass has one index: no dispersion; gold's three indices are a
    // conductor's, which shading never splits by channel.
    EXPECT_EQ(featuresOf("", "Material \"dielectric\" \"float eta\" [ 1.5 ]\nShape \"sphere\""), TR_F_QUADRICS);
    EXPECT_EQ(featuresOf("", "Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" "
                             "\"metal-Au-k\"\nShape \"sphere\""),
              TR_F_QUADRICS);
    // maxdepth 1 is direct lighting; a lens alone adds no shading code.
    EXPECT_EQ(featuresOf("Integrator \"path\" \"integer maxdepth\" [ 1 ]", kSphere), TR_F_QUADRICS);
    EXPECT_EQ(featuresOf("Camera \"perspective\" \"float lensradius\" [ 0.1 ] \"float focaldistance\" [ 5 ]", kSphere),
              TR_F_QUADRICS);
    // A shutter with nothing moving is no motion.
    EXPECT_EQ(featuresOf("Camera \"perspective\" \"float shutteropen\" [ 0 ] \"float shutterclose\" [ 1 ]", kSphere),
              TR_F_QUADRICS);
}

TEST(TraceFeatures, NamesListTheBits) {
    EXPECT_EQ(traceFeatureNames(0), "none");
    EXPECT_EQ(traceFeatureNames(TR_F_QUADRICS | TR_F_MOTION), "motion, quadrics");
}
