// vulkan_extremes_test.cpp — the Vulkan kd-tree path at the edge of the
// device's buffer range (ctest labels "vulkan;extremes", issue 12): an image
// one past what one binding of maxStorageBufferRange (128 MiB on lavapipe) can
// hold in sub-image records renders in several waves, on the real limit, not
// a lowered test limit (kd_random_crosscheck_test.cpp covers that cheaply),
// and gives the CPU reference's image bit for bit; and every kd-tree parameter
// at both ends of its range (kd_parameter_extremes.h) at D = 7, bit-identical
// to the CPU reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "cpu_reference/kdtree/kd_wave.h"
#include "crosscheck/render_crosscheck.h"
#include "kdar/sampler.h"
#include "scene/derive_space.h"
#include "tracer/synthetic_scene.h"
#include "vk_kdtree/vulkan_render_device.h"
#include "kd_parameter_extremes.h"
#include "vulkan_fixture.h"

using namespace kdar;
using kdar::vk::test::VulkanTest;

class VulkanExtremes : public VulkanTest {};

TEST_F(VulkanExtremes, ImageBeyondOneBindingRendersInWavesBitIdenticalToTheCpu) {
    const std::uint64_t range = ctx->info().maxStorageBufferRange;
    if (range > (std::uint64_t(128) << 20))
        GTEST_SKIP() << "maxStorageBufferRange " << range << ": an image past it would take minutes here";
    SyntheticSceneOptions so;
    so.areaLight = false;  // D = 2: the cheapest kernels, the same buffers
    const Scene scene = makeSyntheticScene(so);
    const RenderSpace space = deriveRenderSpace(scene);
    ASSERT_EQ(space.D(), 2);
    // Sub-image records of the whole image (KD_IMG_WORDS words a pixel) one
    // row past the range: at 1 spp every pixel is in some subspace's sub-image.
    const std::uint64_t recordBytes = KD_IMG_WORDS * sizeof(std::uint32_t);
    const int side = int(std::ceil(std::sqrt(double(range / recordBytes)))) + 1;
    ASSERT_GT(std::uint64_t(side) * side * recordBytes, range);
    SamplerSettings s;
    s.width = side;
    s.height = side;
    s.spp = 1;
    s.memBytes = std::size_t(4) << 30;  // --mem never splits the waves: only the binding range does
    auto dev = VulkanRenderDevice::onContext(*ctx, scene, space, s.width, s.height, s.seed);
    ASSERT_EQ(dev->waveBackend().maxBufferBytes(), range);
    const RenderResult gpu = renderKdTree(dev->stage1Integrand(), s, dev->waveBackend());
    const RenderResult cpu = renderKdTree(dev->stage1Integrand(), s);  // CPU reference, no binding limit
    EXPECT_EQ(cpu.stats.get("waves"), 1.0);
    EXPECT_GE(gpu.stats.get("waves"), 2.0);
    EXPECT_EQ(gpu.stats.get("samples"), double(side) * side);
    EXPECT_FALSE(firstImageDifference(cpu.image, gpu.image).has_value());
}

TEST_F(VulkanExtremes, EveryKdTreeParameterAtBothEndsIsBitIdenticalToTheCpuAtD7) {
    SyntheticSceneOptions so;
    so.triangles = 60;
    so.spheres = 6;
    so.moving = true;
    Scene scene = makeSyntheticScene(so);
    scene.camera.lensRadius = 0.2f;
    const RenderSpace space = deriveRenderSpace(scene);
    ASSERT_EQ(space.D(), 7);
    for (const kdar::test::KdParameterExtreme& c : kdar::test::kdParameterExtremes()) {
        SamplerSettings s;
        s.width = 16;
        s.height = 12;
        s.spp = 4;
        s.u0 = 16;  // several subspaces, so that waves and borders are exercised
        c.set(s);
        auto dev = VulkanRenderDevice::onContext(*ctx, scene, space, s.width, s.height, s.seed);
        const RenderResult gpu = renderKdTree(dev->stage1Integrand(), s, dev->waveBackend());
        const RenderResult cpu = renderKdTree(dev->stage1Integrand(), s);
        EXPECT_EQ(gpu.stats.get("samples"), double(s.width) * s.height * s.spp) << c.name;
        const auto diff = firstImageDifference(cpu.image, gpu.image);
        EXPECT_FALSE(diff.has_value()) << c.name << ": the Vulkan image differs from the CPU reference's";
    }
}
