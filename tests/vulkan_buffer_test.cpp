// vulkan_buffer_test.cpp — storage buffers: both memory paths round-trip,
// ranges are checked, and a buffer over maxStorageBufferRange is refused
// clearly (host/vk/buffer.h).
#include <gtest/gtest.h>

#include <vector>

#include "kdar/error.h"
#include "vk/buffer.h"
#include "vk/recorder.h"
#include "vulkan_fixture.h"

using namespace kdar::vk;
using kdar::vk::test::contains;
using kdar::vk::test::VulkanTest;

namespace {
std::vector<uint32_t> pattern(size_t n, uint32_t salt) {
    std::vector<uint32_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = uint32_t(i) * 2654435761u ^ salt;
    return v;
}

void roundTrip(VulkanContext& ctx, BufferMemory mode, size_t words) {
    Buffer buf(ctx, words * 4, "round trip", mode);
    std::vector<uint32_t> in = pattern(words, 0x5eedu), out(words, 0);
    buf.upload(in.data(), words * 4);
    buf.download(out.data(), words * 4);
    EXPECT_EQ(in, out);
    // A partial write in the middle leaves the rest alone.
    std::vector<uint32_t> patch = pattern(100, 0xabcdu);
    buf.upload(patch.data(), 400, 4 * 1000);
    std::copy(patch.begin(), patch.end(), in.begin() + 1000);
    buf.download(out.data(), words * 4);
    EXPECT_EQ(in, out);
    std::vector<uint32_t> part(100, 0);
    buf.download(part.data(), 400, 4 * 1000);
    EXPECT_EQ(part, patch);
}
}  // namespace

TEST_F(VulkanTest, BufferRoundTripDirect) {
    Buffer probe(*ctx, 16, "probe");
    EXPECT_EQ(probe.isMapped(), ctx->info().hostVisibleDeviceLocal);
    roundTrip(*ctx, BufferMemory::Auto, 1 << 18);
}

TEST_F(VulkanTest, BufferRoundTripStagedAcrossChunks) {
    Buffer probe(*ctx, 16, "probe", BufferMemory::Staged);
    EXPECT_FALSE(probe.isMapped());
    roundTrip(*ctx, BufferMemory::Staged, (20u << 20) / 4);  // 20 MiB: more than one 16 MiB staging chunk
}

TEST_F(VulkanTest, BufferLargerThanOneBindingIsRefused) {
    const uint64_t limit = ctx->info().maxStorageBufferRange;
    try {
        Buffer huge(*ctx, limit + 4, "huge samples");
        FAIL() << "a buffer over maxStorageBufferRange was created";
    } catch (const kdar::Error& e) {
        std::string m = e.what();
        EXPECT_TRUE(contains(m, "huge samples")) << m;
        EXPECT_TRUE(contains(m, "maxStorageBufferRange")) << m;
        EXPECT_TRUE(contains(m, std::to_string(limit + 4) + " bytes")) << m;
        EXPECT_TRUE(contains(m, std::to_string(limit) + " bytes")) << m;
    }
    Buffer atLimit(*ctx, limit, "exactly the limit");  // the limit itself is allowed
    EXPECT_EQ(atLimit.size(), limit);
}

TEST_F(VulkanTest, BufferRangeErrorsNameTheBuffer) {
    Buffer buf(*ctx, 64, "small");
    std::vector<uint8_t> data(65, 1);
    try {
        buf.upload(data.data(), 65);
        FAIL() << "upload past the end accepted";
    } catch (const kdar::Error& e) {
        EXPECT_TRUE(contains(e.what(), "'small'")) << e.what();
    }
    EXPECT_THROW(buf.download(data.data(), 8, 60), kdar::Error);
    EXPECT_THROW(buf.upload(data.data(), 1, 65), kdar::Error);
    buf.upload(data.data(), 0, 64);  // empty at the end: fine
}

TEST_F(VulkanTest, BufferFillReachesBothPaths) {
    for (BufferMemory mode : {BufferMemory::Auto, BufferMemory::Staged}) {
        Buffer buf(*ctx, 4096, "filled", mode);
        std::vector<uint32_t> in = pattern(1024, 1u), out(1024, 0);
        buf.upload(in.data(), 4096);
        Recorder rec(*ctx, "fill");
        rec.fill(buf, 0xdeadbeefu, 256, 512);
        rec.submitAndWait();
        buf.download(out.data(), 4096);
        for (size_t i = 64; i < 192; ++i) in[i] = 0xdeadbeefu;
        EXPECT_EQ(in, out);
    }
}

TEST_F(VulkanTest, EmptyBufferIsValid) {
    Buffer empty(*ctx, 0, "empty");
    EXPECT_EQ(empty.size(), 0u);
    EXPECT_NE(empty.handle(), VK_NULL_HANDLE);
    empty.upload(nullptr, 0);
}
