// vulkan_crosscheck_test.cpp — `kdar crosscheck` end to end (exit code and
// output), and the report of a difference (compareSampleValues on values
// altered on purpose: index, pixel, field, hex values, ULP distance).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <filesystem>
#include <vector>

#include "crosscheck/crosscheck.h"
#include "film/exr_io.h"
#include "run_cli.h"
#include "temp_dir.h"
#include "vulkan_fixture.h"

using kdar::vk::test::contains;
using kdar::vk::test::testDeviceName;

namespace {

using kdar::test::CliRun;
CliRun kdarCli(const std::string& args) { return kdar::test::runKdar(args); }


}  // namespace

TEST(VulkanCrosscheckCli, EveryBundledSceneIsBitIdenticalStageByStage) {
    for (const char* scene :
         {"default", "motion_balls", "pool_dof", "soft_shadows", "pinhole_static", "street", "detailed_dof"}) {
        CliRun r = kdarCli(std::string("crosscheck ") + KDAR_SOURCE_DIR + "/scenes/" + scene + ".pbrt --res 24x16 " +
                           "--spp 4 --seed 3 --darts 3 --u0 4 --waves 2 --trace-samples 512 --device " +
                           testDeviceName());
        EXPECT_EQ(r.exitCode, 0) << scene << "\n" << r.output;
        for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical",
                                  "image:  bit-identical"})
            EXPECT_TRUE(contains(r.output, stage)) << scene << ": no '" << stage << "'\n" << r.output;
        EXPECT_TRUE(contains(r.output, "\nbit-identical on ")) << r.output;
    }
}

// The steered stage 2 plans its second generation after the first is thrown;
// a tree of thousands of strata (the default scene at 160x120 has subspaces of
// about 2000 pixels) would loop past lavapipe's limit in kd_gen_plan, so there
// the host runs that pass (vulkan_wave_backend.cpp planOnHost): the render
// neither fails nor loses a bit.
TEST(VulkanCrosscheckCli, ALargeTreesSecondGenerationIsPlannedWithinLavapipesLoopLimit) {
    CliRun r = kdarCli(std::string("crosscheck ") + KDAR_SOURCE_DIR + "/scenes/default.pbrt --res 160x120 --spp 4 " +
                       "--trace-samples 64 --device " + testDeviceName());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "image:  bit-identical")) << r.output;
}

// Path tracing (Integrator "path"): every lobe's bounce, both MIS strategies,
// a constant and an image infinite light (its importance sampling and its
// lookup on a miss), goniometric and projection lights, Russian roulette,
// textured reflectances, roughnesses and mix amounts, media between a coat
// and its base, bump mapping, normal maps, anisotropic lobes, alpha masks (on area lights too),
// the film's clamp, bit for bit on the device.
TEST(VulkanCrosscheckCli, APathTracedSceneIsBitIdentical) {
    kdar::test::TempDir dir("kdar-path-xc");
    kdar::Image sky(16, 16);
    for (int t = 0; t < 256; ++t)
        for (int c = 0; c < 3; ++c) sky.rgb[size_t(t) * 3 + c] = t == 100 ? 50.0f : 0.1f * float(1 + (t + c) % 5);
    kdar::writeExr(dir.file("sky.exr"), sky);
    kdar::Image wood(5, 3);  // a texture, and one of its rows beyond 1 (clamped as a reflectance)
    for (size_t t = 0; t < wood.rgb.size(); ++t) wood.rgb[t] = t < 15 ? 0.05f * float(t % 11) + 0.1f : 1.7f;
    kdar::writeExr(dir.file("wood.exr"), wood);
    kdar::Image gonio(8, 8);  // a goniometric light's intensities, one texel dark
    for (size_t t = 0; t < gonio.rgb.size(); ++t) gonio.rgb[t] = t / 3 == 20 ? 0.0f : 0.2f + 0.01f * float(t % 37);
    kdar::writeExr(dir.file("gonio.exr"), gonio);
    kdar::Image nmap(4, 4);  // a normal map: leaning normals, encoded as 0.5 + 0.5 n
    for (int t = 0; t < 16; ++t) {
        const float a = 0.15f * float(t % 4) - 0.2f, b = 0.1f * float(t / 4) - 0.15f;
        const float c = std::sqrt(1.0f - a * a - b * b);
        nmap.rgb[size_t(t) * 3] = 0.5f + 0.5f * a;
        nmap.rgb[size_t(t) * 3 + 1] = 0.5f + 0.5f * b;
        nmap.rgb[size_t(t) * 3 + 2] = 0.5f + 0.5f * c;
    }
    kdar::writeExr(dir.file("nmap.exr"), nmap);
    std::FILE* f = std::fopen(dir.file("path.pbrt").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("LookAt 0 1.5 -4  0 0.5 0  0 1 0\n"
               "Camera \"perspective\" \"float fov\" 45 \"float lensradius\" 0.05 \"float focaldistance\" 4\n"
               "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 20 \"string filename\" \"p.exr\"\n"
               "  \"float cropwindow\" [0 1 0.2 1]\n"  // pbrt's crop: rows 4 … 19, a 24 x 16 image
               "  \"float maxcomponentvalue\" 3\n"   // clamps the sky's bright texel and the lights' glints
               "Integrator \"path\" \"integer maxdepth\" 6\n"
               "WorldBegin\n"
               "LightSource \"infinite\" \"rgb L\" [0.2 0.25 0.3]\n"
               "AttributeBegin\n Rotate -90 1 0 0\n LightSource \"infinite\" \"string filename\" \"sky.exr\"\n"
               "  \"point3 portal\" [0 0 0  0 0 1  0 1 1  0 1 0]\nAttributeEnd\n"  // light only through its square at x = 0, from x > 0
               // A spotlight under a non-uniform scale (its cone measured in its own space).
               "AttributeBegin\n Scale 1.5 1 0.7\n LightSource \"spot\" \"point3 from\" [0.5 2.5 -1.5] \"point3 to\" [0 0 0.5]\n"
               "  \"float coneangle\" 25 \"float conedeltaangle\" 10 \"rgb I\" [4 3 2]\nAttributeEnd\n"
               // pbrt-v4's goniometric (with "power") and projection lights, turned.
               "AttributeBegin\n Translate 0.3 2.2 -0.8\n Rotate 30 1 0 0\n"
               " LightSource \"goniometric\" \"string filename\" \"gonio.exr\" \"rgb I\" [1 0.8 0.6] \"float power\" 20\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate -1 2 -2\n Rotate 60 1 0 0\n"
               " LightSource \"projection\" \"string filename\" \"wood.exr\" \"float fov\" 40 \"float scale\" 6\n"
               "AttributeEnd\n"
               "AttributeBegin\n"
               "AreaLightSource \"diffuse\" \"rgb L\" [6 6 6]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-0.5 3 -0.5  0.5 3 -0.5  0.5 3 0.5  -0.5 3 0.5] "
               "\"integer indices\" [0 1 2 0 2 3] \"float alpha\" 0.6\n"  // its light masked by the points' hash
               "AttributeEnd\n"
               // Shading normals (interpolated, leaning) on a diffuse wall, bump-mapped by an image.
               "Texture \"bumps\" \"float\" \"imagemap\" \"string filename\" \"gonio.exr\" \"float uscale\" 3 \"float scale\" 0.2\n"
               "AttributeBegin\n Material \"diffuse\" \"rgb reflectance\" [0.6 0.6 0.5] \"texture displacement\" \"bumps\"\n"
               " Shape \"trianglemesh\" \"point3 P\" [-3 0 3  3 0 3  3 3 3  -3 3 3] \"integer indices\" [0 2 1 0 3 2] "
               "\"normal N\" [0.5 0 -1  -0.5 0 -1  -0.2 -0.3 -1  0.2 0.3 -1]\nAttributeEnd\n"
               // Brushed metal: an anisotropic conductor oriented by a mesh's dpdu (its uv
               // turned), bump-mapped (one evaluation of the derivatives serves both).
               "AttributeBegin\n Material \"conductor\" \"float uroughness\" 0.3 \"float vroughness\" 0.01 "
               "\"texture displacement\" \"bumps\"\n"
               " Shape \"trianglemesh\" \"point3 P\" [1.5 0 2.5  2.5 0 2.5  2.5 1.5 2.5  1.5 1.5 2.5] "
               "\"integer indices\" [0 2 1 0 3 2] \"point2 uv\" [0 0  0 1  1 1  1 0]\nAttributeEnd\n"
               // Textures: a checkerboard of an image and a constant on the floor
               // (mesh uv), an image on a sphere (the sphere's uv), a scaled mix.
               "Texture \"wood\" \"spectrum\" \"imagemap\" \"string filename\" \"wood.exr\" \"float uscale\" 3\n"
               "Texture \"floor\" \"spectrum\" \"checkerboard\" \"texture tex1\" \"wood\" \"rgb tex2\" [0.7 0.7 0.7] "
               "\"float uscale\" 8 \"float vscale\" 8\n"
               "Texture \"amt\" \"float\" \"imagemap\" \"string filename\" \"wood.exr\" \"string wrap\" \"clamp\"\n"
               "Texture \"blend\" \"spectrum\" \"mix\" \"texture tex1\" \"wood\" \"rgb tex2\" [0.1 0.6 0.2] "
               "\"texture amount\" \"amt\"\n"
               // A roughness of smooth squares (0) and the image (alphas beyond 1 among them).
               "Texture \"rough\" \"float\" \"checkerboard\" \"float tex1\" 0 \"texture tex2\" \"amt\" "
               "\"float uscale\" 6 \"float vscale\" 6\n"
               "Material \"diffuse\" \"texture reflectance\" \"floor\" \"string normalmap\" \"nmap.exr\"\n"
               "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] \"point2 uv\" [0 0 1 0 1 1 0 1] "
               "\"integer indices\" [0 2 1 0 3 2]\n"
               "AttributeBegin\n Translate -1.6 0.4 0.8\n Material \"coateddiffuse\" \"texture reflectance\" \"blend\"\n"
               " Shape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n"
               // A thin dielectric pane of a dispersive glass (each path one channel).
               "AttributeBegin\n Translate -0.3 0 -2.6\n Material \"thindielectric\" \"spectrum eta\" \"glass-F11\"\n"
               " Shape \"trianglemesh\" \"point3 P\" [0 0 0  0.6 0 0  0.6 0.8 0  0 0.8 0] \"integer indices\" [0 1 2 0 2 3]\n"
               "AttributeEnd\n"
               // Exact quadrics: a partial cylinder of coated conductor, an
               // emitting tube, an annulus light (phimax 300) facing down, a
               // textured disk on the floor (the disk's uv).
               "AttributeBegin\n Translate 1.6 0 0.8\n Rotate -90 1 0 0\n"
               " Material \"coatedconductor\" \"float interface.roughness\" 0.05 \"texture conductor.roughness\" \"amt\"\n"
               "  \"rgb albedo\" [0.5 0.5 0.5] \"float g\" -0.2 \"float thickness\" 0.1 \"string normalmap\" \"nmap.exr\"\n"
               " Shape \"cylinder\" \"float radius\" 0.3 \"float zmin\" 0 \"float zmax\" 0.8 \"float phimax\" 270\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate -2 0 1\n Rotate -90 1 0 0\n AreaLightSource \"diffuse\" \"rgb L\" [1 3 2]\n"
               " Shape \"cylinder\" \"float radius\" 0.05 \"float zmin\" 0 \"float zmax\" 1.2\nAttributeEnd\n"
               "AttributeBegin\n Translate 1 2.5 -1\n Rotate 90 1 0 0\n AreaLightSource \"diffuse\" \"rgb L\" [3 2 1]\n"
               " Shape \"disk\" \"float radius\" 0.4 \"float innerradius\" 0.1 \"float phimax\" 300 \"texture alpha\" \"amt\"\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate 0.2 0.01 -1.8\n Rotate -90 1 0 0\n Material \"diffuse\" \"texture reflectance\" \"floor\"\n"
               "  \"string normalmap\" \"nmap.exr\"\n"
               " Shape \"disk\" \"float radius\" 0.5\nAttributeEnd\n"
               // A partial sphere (a textured, bump-mapped bowl: zmax 0.1, phimax 300).
               "AttributeBegin\n Translate -0.9 0.6 -1.6\n Rotate -90 1 0 0\n Material \"diffuse\" \"texture reflectance\" \"floor\"\n"
               "  \"texture displacement\" \"bumps\"\n"
               " Shape \"sphere\" \"float radius\" 0.35 \"float zmax\" 0.1 \"float phimax\" 300 \"texture alpha\" \"amt\"\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate -0.6 0.5 0\n"
               " Material \"conductor\" \"texture reflectance\" \"wood\" \"texture roughness\" \"rough\"\n"
               " Shape \"sphere\" \"float radius\" 0.5\nAttributeEnd\n"
               "AttributeBegin\n Translate 0.6 0.5 0.5\n"
               " Material \"coateddiffuse\" \"rgb reflectance\" [0.2 0.3 0.8] \"float roughness\" 0.05\n"
               " Shape \"sphere\" \"float radius\" 0.5\nAttributeEnd\n"
               // Smooth coats (pbrt's default roughness 0): over a diffuse base
               // (with two walks of a thicker layer), and over a mirror (a delta material).
               "AttributeBegin\n Translate -0.9 0.25 0.2\n"
               " Material \"coateddiffuse\" \"rgb reflectance\" [0.8 0.7 0.2] \"float thickness\" 0.3 \"integer nsamples\" 2\n"
               "  \"rgb albedo\" [0.6 0.7 0.8] \"float g\" 0.4\n"
               " Shape \"sphere\" \"float radius\" 0.25\nAttributeEnd\n"
               // (the mirror's index from a texture per hit, under a dispersive coat)
               "AttributeBegin\n Translate 0.9 0.25 -0.4\n Material \"coatedconductor\" \"texture reflectance\" \"wood\" "
               "\"spectrum interface.eta\" \"glass-BAF10\"\n"
               " Shape \"sphere\" \"float radius\" 0.25\nAttributeEnd\n"
               // Transmission, delta lobes and mixes: smooth and rough glass, a
               // mirror, a diffuse transmitter, a mix of glass and diffuse.
               "MakeNamedMaterial \"glass\" \"string type\" \"dielectric\"\n"
               // (frosted: anisotropic, oriented by the sphere's dpdu)
               "MakeNamedMaterial \"frosted\" \"string type\" \"dielectric\" \"float uroughness\" 0.1 "
               "\"float vroughness\" 0.02\n"
               "AttributeBegin\n Translate 0 0.3 -1\n NamedMaterial \"glass\"\n"
               " Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
               "AttributeBegin\n Translate -1.2 0.3 -1\n NamedMaterial \"frosted\"\n"
               " Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
               "AttributeBegin\n Translate 1.2 0.3 -1\n Material \"conductor\" \"rgb reflectance\" [0.9 0.9 0.9]\n"
               " Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
               "AttributeBegin\n Translate 0 0.2 -2\n"
               " Material \"diffusetransmission\" \"rgb transmittance\" [0.6 0.5 0.4]\n"
               " Shape \"trianglemesh\" \"point3 P\" [-0.4 0 0  0.4 0 0  0.4 0.6 0  -0.4 0.6 0] "
               "\"integer indices\" [0 1 2 0 2 3] \"texture alpha\" \"amt\"\nAttributeEnd\n"
               // Alpha masks: a whole sphere half cut away (a checkerboard of 1 and 0), a constant 0.5.
               "Texture \"half\" \"float\" \"checkerboard\" \"float tex1\" 1 \"float tex2\" 0 \"float uscale\" 2 "
               "\"float vscale\" 0\n"
               "AttributeBegin\n Translate 1.8 0.4 -0.6\n Shape \"sphere\" \"float radius\" 0.35 \"texture alpha\" \"half\"\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate -1.9 0.3 -0.5\n Shape \"sphere\" \"float radius\" 0.3 \"float alpha\" 0.5\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate 0.6 0.2 -1.8\n"
               " Material \"mix\" \"string materials\" [\"glass\" \"frosted\"] \"texture amount\" \"amt\"\n"
               " Shape \"sphere\" \"float radius\" 0.2\nAttributeEnd\n"
               // pbrt-v4's point mappings and procedural textures (texture.h, noise.h):
               // wrinkled bumps in a moved texture space, an image mapped spherically,
               // a windy roughness, directionmix, planar dots blended by fbm, a
               // cylindrical checkerboard and a 3D one.
               "AttributeBegin\n Translate 0 0 0.3\n Scale 0.25 0.25 0.25\n"
               " Texture \"grain\" \"float\" \"wrinkled\" \"integer octaves\" 4\n"
               " Texture \"cells\" \"spectrum\" \"checkerboard\" \"integer dimension\" 3 \"rgb tex1\" [0.8 0.3 0.2]\n"
               " Texture \"sph\" \"spectrum\" \"imagemap\" \"string filename\" \"wood.exr\" \"string mapping\" \"spherical\"\n"
               "AttributeEnd\n"
               "Texture \"gs\" \"float\" \"scale\" \"texture tex\" \"grain\" \"float scale\" 0.05\n"
               "Texture \"wind\" \"float\" \"windy\"\n"
               "Texture \"fb\" \"float\" \"fbm\" \"float roughness\" 0.6 \"integer octaves\" 5\n"
               "Texture \"dm\" \"spectrum\" \"directionmix\" \"texture tex1\" \"wood\" \"rgb tex2\" [0.2 0.5 0.3]\n"
               "Texture \"spots\" \"spectrum\" \"dots\" \"string mapping\" \"planar\" \"vector3 v1\" [3 0 0] "
               "\"vector3 v2\" [0 3 0] \"float udelta\" 0.2 \"rgb inside\" [0.9 0.8 0.1]\n"
               "Texture \"spotmix\" \"spectrum\" \"mix\" \"texture tex1\" \"spots\" \"rgb tex2\" [0.1 0.1 0.6] "
               "\"texture amount\" \"fb\"\n"
               "Texture \"rings\" \"spectrum\" \"checkerboard\" \"string mapping\" \"cylindrical\" \"texture tex1\" \"cells\" "
               "\"rgb tex2\" [0.1 0.2 0.9]\n"
               "Texture \"marb\" \"spectrum\" \"marble\" \"float scale\" 3 \"float variation\" 0.6\n"
               "AttributeBegin\n Translate -1.5 1.3 0.6\n Material \"diffuse\" \"texture reflectance\" \"sph\" "
               "\"texture displacement\" \"gs\"\n Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
               "AttributeBegin\n Translate 1.5 1.3 0.6\n Material \"conductor\" \"texture reflectance\" \"dm\" "
               "\"texture uroughness\" \"wind\" \"float vroughness\" 0.05\n Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
               "AttributeBegin\n Translate 0 1.4 1.2\n Material \"coateddiffuse\" \"texture reflectance\" \"marb\" "
               "\"texture thickness\" \"fb\" \"rgb albedo\" [0.3 0.4 0.5]\n"
               " Shape \"sphere\" \"float radius\" 0.25\nAttributeEnd\n"
               "AttributeBegin\n Material \"diffuse\" \"texture reflectance\" \"spotmix\"\n"
               " Shape \"trianglemesh\" \"point3 P\" [-1 1.8 2.5  1 1.8 2.5  1 2.6 2.5  -1 2.6 2.5] \"integer indices\" [0 2 1 0 3 2]\n"
               "AttributeEnd\n"
               "AttributeBegin\n Translate -2.4 0 1.5\n Rotate -90 1 0 0\n Material \"diffuse\" \"texture reflectance\" \"rings\"\n"
               " Shape \"cylinder\" \"float radius\" 0.2 \"float zmin\" 0 \"float zmax\" 0.7\nAttributeEnd\n",
               f);
    std::fclose(f);
    CliRun r = kdarCli("crosscheck " + dir.file("path.pbrt") + " --spp 4 --seed 5 --darts 3 --u0 4 --waves 2 --device " +
                       testDeviceName());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical", "image:  bit-identical"})
        EXPECT_TRUE(contains(r.output, stage)) << "no '" << stage << "'\n" << r.output;
}

// pbrt-v4's orthographic camera (a window off centre, depth of field, moving
// geometry for the velocity AOV, a spot and an area light): every stage
// bit-identical.
TEST(VulkanCrosscheckCli, AnOrthographicCameraIsBitIdentical) {
    kdar::test::TempDir dir("kdar-ortho");
    std::FILE* f = std::fopen(dir.file("ortho.pbrt").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("LookAt 0.5 3 -4  0 0 0  0 1 0\n"
               "Camera \"orthographic\" \"float screenwindow\" [-2.5 1.5 -1.2 1.8] \"float lensradius\" 0.15 "
               "\"float focaldistance\" 4.5\n"
               "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 18 \"string filename\" \"o.exr\"\n"
               "WorldBegin\n"
               "LightSource \"spot\" \"point3 from\" [0 4 0] \"point3 to\" [0 0 0] \"float coneangle\" 40 \"rgb I\" [9 9 9]\n"
               "AttributeBegin\n AreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\n"
               " Shape \"trianglemesh\" \"point3 P\" [-0.5 2 -0.5  0.5 2 -0.5  0.5 2 0.5  -0.5 2 0.5] "
               "\"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n"
               "Material \"diffuse\" \"rgb reflectance\" [0.5 0.6 0.4]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] \"integer indices\" [0 2 1 0 3 2]\n"
               "AttributeBegin\n ActiveTransform StartTime\n Translate -0.5 0.4 0\n ActiveTransform EndTime\n"
               " Translate 0.5 0.6 0\n ActiveTransform All\n Material \"conductor\" \"float roughness\" 0.1\n"
               " Shape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n",
               f);
    std::fclose(f);
    CliRun r = kdarCli("crosscheck " + dir.file("ortho.pbrt") + " --spp 4 --seed 3 --u0 8 --device " + testDeviceName());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical", "image:  bit-identical"})
        EXPECT_TRUE(contains(r.output, stage)) << "no '" << stage << "'\n" << r.output;
}

// pbrt-v4's spherical camera, both mappings (moving geometry for the velocity
// AOV, an area light and a rough conductor): every stage bit-identical.
TEST(VulkanCrosscheckCli, ASphericalCameraIsBitIdenticalInBothMappings) {
    kdar::test::TempDir dir("kdar-spherical");
    for (const char* mapping : {"equalarea", "equirectangular"}) {
        SCOPED_TRACE(mapping);
        const std::string path = dir.file(std::string(mapping) + ".pbrt");
        std::FILE* f = std::fopen(path.c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fprintf(f,
                     "Translate 0 -0.5 0\n"
                     "Camera \"spherical\" \"string mapping\" \"%s\"\n"
                     "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 12 \"string filename\" \"s.exr\"\n"
                     "WorldBegin\n"
                     "AttributeBegin\n AreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\n"
                     " Shape \"trianglemesh\" \"point3 P\" [-1 3 -1  1 3 -1  1 3 1  -1 3 1] "
                     "\"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n"
                     "Material \"diffuse\" \"rgb reflectance\" [0.5 0.6 0.4]\n"
                     "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] \"integer indices\" [0 2 1 0 3 2]\n"
                     "AttributeBegin\n ActiveTransform StartTime\n Translate -0.5 0.4 2\n ActiveTransform EndTime\n"
                     " Translate 0.5 0.6 2\n ActiveTransform All\n Material \"conductor\" \"float roughness\" 0.1\n"
                     " Shape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n",
                     mapping);
        std::fclose(f);
        CliRun r = kdarCli("crosscheck " + path + " --spp 4 --seed 3 --u0 8 --device " + testDeviceName());
        EXPECT_EQ(r.exitCode, 0) << r.output;
        for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical", "image:  bit-identical"})
            EXPECT_TRUE(contains(r.output, stage)) << "no '" << stage << "'\n" << r.output;
    }
}

// pbrt-v4's realistic camera: rays through a lens system of two spherical
// interfaces and a stop (lens.h), a crop window, a moving camera; every
// stage bit-identical.
TEST(VulkanCrosscheckCli, ARealisticCameraIsBitIdentical) {
    kdar::test::TempDir dir("kdar-realistic-xc");
    std::FILE* lens = std::fopen(dir.file("lens.dat").c_str(), "w");
    ASSERT_NE(lens, nullptr);
    std::fputs("# radius thickness eta diameter (mm)\n35 4 1.6 24\n-60 3 1 24\n0 30 0 16\n", lens);
    std::fclose(lens);
    std::FILE* f = std::fopen(dir.file("realistic.pbrt").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("LookAt 0 1 -4  0 0.5 0  0 1 0\n"
               "ActiveTransform EndTime\n Translate 0.05 0 0\nActiveTransform All\n"
               "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 4 "
               "\"float aperturediameter\" 12\n"
               "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 18 \"float diagonal\" 30 "
               "\"float cropwindow\" [0.1 0.9 0 1] \"string filename\" \"r.exr\"\n"
               "WorldBegin\n"
               "LightSource \"infinite\" \"rgb L\" [0.3 0.3 0.3]\n"
               "AttributeBegin\n AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
               " Shape \"trianglemesh\" \"point3 P\" [-1 3 -1  1 3 -1  1 3 1  -1 3 1] \"integer indices\" [0 1 2 0 2 3]\n"
               "AttributeEnd\n"
               "Material \"diffuse\" \"rgb reflectance\" [0.5 0.6 0.4]\n"
               "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] \"integer indices\" [0 2 1 0 3 2]\n"
               "AttributeBegin\n Translate 0 0.5 0\n Material \"conductor\" \"float roughness\" 0.1\n"
               " Shape \"sphere\" \"float radius\" 0.5\nAttributeEnd\n",
               f);
    std::fclose(f);
    CliRun r = kdarCli("crosscheck " + dir.file("realistic.pbrt") + " --spp 4 --seed 3 --u0 8 --device " +
                       testDeviceName());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    for (const char* stage : {"trace:  bit-identical", "stage1: bit-identical", "waves:  bit-identical", "image:  bit-identical"})
        EXPECT_TRUE(contains(r.output, stage)) << "no '" << stage << "'\n" << r.output;
}

TEST(VulkanCrosscheckCli, TraceSamplesCapsTheTraceCheck) {
    CliRun r = kdarCli(std::string("crosscheck ") + KDAR_SOURCE_DIR + "/scenes/soft_shadows.pbrt --res 20x10 " +
                       "--spp 2 --trace-samples 123 --device " + testDeviceName());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "trace:  bit-identical (123 random-sampler samples")) << r.output;
}

TEST(VulkanCrosscheckCli, KdTreeRenderOnLavapipeEqualsTheCpuSharedTracerBitForBit) {
    kdar::test::TempDir dir("kdar-kd-lavapipe");
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/motion_balls.pbrt --res 32x24 --spp 4 --darts 2";
    const std::string lv = (dir.path / "lv.exr").string(), cpu = (dir.path / "cpu.exr").string();
    CliRun a = kdarCli("render " + scene + " --device lavapipe --validate -o " + lv);  // host copies each stage
    ASSERT_EQ(a.exitCode, 0) << a.output;
    EXPECT_TRUE(contains(a.output, "kdtree on llvmpipe")) << a.output;
    CliRun b = kdarCli("render " + scene + " --device cpu --tracer shared -o " + cpu);
    ASSERT_EQ(b.exitCode, 0) << b.output;
    CliRun same = kdarCli("compare " + lv + " " + cpu + " --require-identical");
    EXPECT_EQ(same.exitCode, 0) << same.output;
}

TEST(VulkanCrosscheckCli, BadArgumentsFailClearly) {
    CliRun bad = kdarCli(std::string("crosscheck ") + KDAR_SOURCE_DIR + "/scenes/default.pbrt --res 40by30");
    EXPECT_EQ(bad.exitCode, 1) << bad.output;
    EXPECT_TRUE(contains(bad.output, "expected WIDTHxHEIGHT")) << bad.output;
    CliRun missing = kdarCli("crosscheck /no/such/scene.pbrt --device lavapipe");
    EXPECT_EQ(missing.exitCode, 1) << missing.output;
    EXPECT_TRUE(contains(missing.output, "/no/such/scene.pbrt")) << missing.output;
}

TEST(VulkanCrosscheckCli, NoDeviceOfTheKindIsAClearError) {
    // Only meaningful where no GPU is present (lavapipe-only machines, CI).
    if (kdar::vk::test::gpuPresent()) GTEST_SKIP() << "a GPU is present";
    CliRun r = kdarCli(std::string("crosscheck ") + KDAR_SOURCE_DIR + "/scenes/default.pbrt --res 8x8 --device gpu");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "crosscheck needs a Vulkan device (--device gpu)")) << r.output;
}

TEST(CrosscheckReport, NamesTheFirstDifferenceAndTheMaxUlp) {
    kdar::RenderSpace space = kdar::makeRenderSpace(true, false, false);  // x y t
    const int W = 4, H = 2, spp = 2;
    std::vector<float> points = kdar::randomSamplerPoints(space, W, H, spp, 1u);
    const std::size_t n = points.size() / 3;
    ASSERT_EQ(n, 16u);
    std::vector<kdar::SampleValue> a(n), b(n);
    for (std::size_t i = 0; i < n; ++i) a[i].rgb[0] = b[i].rgb[0] = 0.25f * float(i);
    b[11].depth = std::nextafter(a[11].depth, 1.0f);              // 1 ULP (0 → smallest denormal)
    b[13].velocity[1] = -0.0f;                                    // bits differ, 0 ULP
    b[14].rgb[2] = std::nextafter(std::nextafter(0.0f, 1.0f), 1.0f);
    b[14].rgb[1] = 1.0f;                                          // 0x3F800000 from 0: large ULP
    kdar::CrosscheckReport r = kdar::compareSampleValues(space, points.data(), a.data(), b.data(), n, W, H, spp);
    EXPECT_FALSE(r.identical());
    EXPECT_EQ(r.differing, 3u);
    EXPECT_EQ(r.firstIndex, 11u);
    EXPECT_EQ(r.firstField, 3);  // depth
    EXPECT_EQ(r.pixelX, 1);      // sample 11 = pixel 5 = (1, 1)
    EXPECT_EQ(r.pixelY, 1);
    EXPECT_EQ(r.firstUlp, 1u);
    EXPECT_EQ(r.maxUlp, 0x3F800000u);
    std::string text = kdar::formatCrosscheck(r);
    EXPECT_TRUE(contains(text, "stage trace")) << text;
    EXPECT_TRUE(contains(text, "first differing sample 11 (pixel 1, 1)")) << text;
    EXPECT_TRUE(contains(text, "field depth: C++ 0x00000000 (0) vs Vulkan 0x00000001")) << text;
    EXPECT_TRUE(contains(text, "3 of 16 samples differ; max ULP distance 1065353216")) << text;
    EXPECT_EQ(kdar::ulpDistance(-0.0f, 0.0f), 0u);
    EXPECT_EQ(kdar::ulpDistance(-std::nextafter(0.0f, 1.0f), std::nextafter(0.0f, 1.0f)), 2u);
}

// --device auto: a GPU, else lavapipe (saying so), else the CPU (saying so).
TEST(VulkanDeviceChoiceCli, AutoTakesTheCpuWithoutAGpuAndLavapipeOnlyWhenNamed) {
    if (kdar::vk::test::gpuPresent()) GTEST_SKIP() << "a GPU is present";
    kdar::test::TempDir dir("kdar-auto");
    const std::string scene = std::string(KDAR_SOURCE_DIR) + "/scenes/pinhole_static.pbrt --res 16x12 --spp 2";
    CliRun cpu = kdarCli("render " + scene + " -o " + dir.file("a.exr"));
    ASSERT_EQ(cpu.exitCode, 0) << cpu.output;
    EXPECT_TRUE(contains(cpu.output, "device auto: no Vulkan GPU")) << cpu.output;
    EXPECT_TRUE(contains(cpu.output, "rendering on the CPU")) << cpu.output;
    EXPECT_TRUE(contains(cpu.output, "kdtree on cpu")) << cpu.output;
    CliRun lv = kdarCli("render " + scene + " --device lavapipe -o " + dir.file("b.exr"));
    ASSERT_EQ(lv.exitCode, 0) << lv.output;
    EXPECT_TRUE(contains(lv.output, "kdtree on llvmpipe")) << lv.output;
    // No ICD at all: the loader finds no device; auto renders on the CPU, gpu fails.
    const std::string noIcd = "env VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json ";
    FILE* pipe = popen((noIcd + KDAR_CLI + " render " + scene + " -o " + dir.file("c.exr") + " 2>&1").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buf[512];
    while (fgets(buf, sizeof buf, pipe)) out += buf;
    const int rc = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(rc), 0) << out;
    EXPECT_TRUE(contains(out, "rendering on the CPU")) << out;
    EXPECT_TRUE(contains(out, "kdtree on cpu")) << out;
    pipe = popen((noIcd + KDAR_CLI + " render " + scene + " --device gpu -o " + dir.file("d.exr") + " 2>&1").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    out.clear();
    while (fgets(buf, sizeof buf, pipe)) out += buf;
    EXPECT_EQ(WEXITSTATUS(pclose(pipe)), 1) << out;
    EXPECT_TRUE(contains(out, "--device gpu")) << out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("d.exr")));
}
