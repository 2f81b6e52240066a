// vulkan_selftest_test.cpp — shaders/selftest.comp on the device against the
// same rng.h compiled as C++: bitwise equal on 1M inputs. Also the Kernel's
// binding rules and shared pipelines, and proof that the validation modes of the ctest entries
// (synchronization, GPU-assisted) really are active when requested.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

#include "cpu_reference/glsl_shim.h"
namespace kdar::shader {
using namespace kdar::glsl;
#include "shaders/rng.h"
}  // namespace kdar::shader

#include "kdar/error.h"
#include "shaders/spirv_registry.h"
#include "vk/buffer.h"
#include "vk/kernel.h"
#include "vk/recorder.h"
#include "vk/timer.h"
#include "vulkan_fixture.h"

using namespace kdar::vk;
using kdar::vk::test::contains;
using kdar::vk::test::joinMessages;
using kdar::vk::test::layerFeatureEnabled;
using kdar::vk::test::VulkanTest;

namespace {
struct SelftestPush {
    uint32_t count;
    uint32_t seed;
};
constexpr uint32_t kLocalSize = 64;  // selftest.comp's local_size_x

std::vector<uint32_t> makeInputs(uint32_t n) {
    std::vector<uint32_t> in(n);
    for (uint32_t i = 0; i < n; ++i) in[i] = i * 2654435761u + 0x9e3779b9u * (i >> 7);
    return in;
}

// The C++ twin of selftest.comp's main(), over the same buffers.
std::vector<uint32_t> cpuSelftest(const std::vector<uint32_t>& in, uint32_t seed) {
    using namespace kdar::shader;
    std::vector<uint32_t> out(in.size() * 4);
    for (uint32_t i = 0; i < uint32_t(in.size()); ++i) {
        uvec4 h = pcg4d(uvec4(seed, in[i], i, RNG_MISC));
        out[i * 4 + 0] = h.x;
        out[i * 4 + 1] = h.y;
        out[i * 4 + 2] = h.z;
        out[i * 4 + 3] = floatBitsToUint(rngToUnitFloat(h.w));
    }
    return out;
}

uint32_t groupsFor(uint32_t n) { return (n + kLocalSize - 1) / kLocalSize; }
}  // namespace

TEST_F(VulkanTest, SelftestMatchesCppTwinOnOneMillionInputs) {
    const uint32_t n = 1u << 20, seed = 0xC0FFEEu;
    std::vector<uint32_t> in = makeInputs(n);
    Buffer inBuf(*ctx, n * 4ull, "selftest inputs");
    Buffer outBuf(*ctx, n * 16ull, "selftest outputs");
    inBuf.upload(in.data(), n * 4ull);
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    k.bind(0, inBuf);
    k.bind(1, outBuf);
    Recorder rec(*ctx, "selftest");
    Timer timer(*ctx);
    SelftestPush push{n, seed};
    // First run: pays lavapipe's lazy JIT (or reads the Mesa cache).
    rec.dispatch(k, &push, sizeof push, groupsFor(n));
    rec.submitAndWait();
    double coldMs = rec.lastSubmitMs();
    // Second run, timed.
    rec.fill(outBuf, 0u);
    rec.barrier("clear before the timed run");
    timer.begin(rec, "selftest");
    rec.dispatch(k, &push, sizeof push, groupsFor(n));
    timer.end(rec, "selftest");
    rec.submitAndWait();
    std::vector<StageTime> times = timer.results();

    std::vector<uint32_t> gpu(n * 4ull);
    outBuf.download(gpu.data(), n * 16ull);
    std::vector<uint32_t> cpu = cpuSelftest(in, seed);  // first run touches the pages
    auto t0 = std::chrono::steady_clock::now();
    cpu = cpuSelftest(in, seed);
    double cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    size_t mismatches = 0, first = SIZE_MAX;
    for (size_t i = 0; i < cpu.size(); ++i)
        if (cpu[i] != gpu[i]) {
            ++mismatches;
            if (first == SIZE_MAX) first = i;
        }
    EXPECT_EQ(mismatches, 0u) << "first difference at word " << first << ": cpu " << cpu[first] << " gpu "
                              << gpu[first];
    ASSERT_EQ(times.size(), 1u);
    std::printf("selftest 1M on %s: first submit %.2f ms, warm dispatch %.3f ms (GPU timestamps), "
                "warm submit+wait %.3f ms; C++ -O2 %.3f ms\n",
                ctx->info().name.c_str(), coldMs, times[0].ms, rec.lastSubmitMs(), cpuMs);
    RecordProperty("device_ms", std::to_string(times[0].ms));
    RecordProperty("cpp_ms", std::to_string(cpuMs));
}

TEST_F(VulkanTest, KernelRejectsWrongUse) {
    EXPECT_THROW(Kernel(*ctx, "no_such_kernel", 1, 0), kdar::Error);
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    Buffer a(*ctx, 256, "a");
    EXPECT_THROW(k.bind(2, a), kdar::Error);        // no binding 2
    EXPECT_THROW(k.bind(0, a, 0, 512), kdar::Error);  // range leaves the buffer
    Recorder rec(*ctx, "wrong use");
    SelftestPush push{1, 1};
    k.bind(0, a);
    try {
        rec.dispatch(k, &push, sizeof push, 1);
        FAIL() << "dispatch with binding 1 unbound";
    } catch (const kdar::Error& e) {
        EXPECT_TRUE(contains(e.what(), "binding 1 was never bound")) << e.what();
    }
    k.bind(1, a);
    EXPECT_THROW(rec.dispatch(k, &push, 4, 1), kdar::Error);  // push size mismatch
    const uint32_t tooMany = ctx->info().maxComputeWorkGroupCount[0];
    if (tooMany < UINT32_MAX) {
        EXPECT_THROW(rec.dispatch(k, &push, sizeof push, tooMany + 1), kdar::Error);
    }
}

// vk/pipeline.h: the pipeline is made once per device and key (SPIR-V content,
// bindings, push bytes) and shared; each Kernel keeps its own bindings and sets.
TEST_F(VulkanTest, KernelsOfOneShaderShareOnePipelineAndKeepTheirOwnBindings) {
    const uint32_t n = 1024;
    std::vector<uint32_t> in = makeInputs(n);
    Buffer inBuf(*ctx, n * 4, "inputs");
    Buffer outA(*ctx, n * 16, "out A"), outB(*ctx, n * 16, "out B");
    inBuf.upload(in.data(), n * 4);
    std::optional<Kernel> first(std::in_place, *ctx, "selftest", 2, uint32_t(sizeof(SelftestPush)));
    Kernel second(*ctx, "selftest", 2, sizeof(SelftestPush));
    EXPECT_EQ(first->pipeline(), second.pipeline());
    EXPECT_EQ(first->layout(), second.layout());
    // Same words at another address: the key is the content, not the pointer.
    const kdar::SpirvBlob* blob = kdar::findSpirv("selftest");
    ASSERT_NE(blob, nullptr);
    std::vector<uint32_t> copy(blob->code, blob->code + blob->sizeBytes / 4);
    Kernel fromCopy(*ctx, kdar::SpirvBlob{"selftest copy", copy.data(), blob->sizeBytes}, 2, sizeof(SelftestPush));
    EXPECT_EQ(fromCopy.pipeline(), second.pipeline());
    Kernel otherLayout(*ctx, "selftest", 3, sizeof(SelftestPush));  // another set layout: another pipeline
    EXPECT_NE(otherLayout.pipeline(), second.pipeline());

    first->bind(0, inBuf);
    first->bind(1, outA);
    second.bind(0, inBuf);
    second.bind(1, outB);
    Recorder rec(*ctx, "shared pipeline");
    SelftestPush pa{n, 5u}, pb{n, 6u};
    rec.dispatch(*first, &pa, sizeof pa, groupsFor(n));
    rec.dispatch(second, &pb, sizeof pb, groupsFor(n));
    rec.submitAndWait();
    first.reset();  // the pipeline lives on for the other kernel
    rec.dispatch(second, &pb, sizeof pb, groupsFor(n));
    rec.submitAndWait();
    std::vector<uint32_t> a(n * 4), b(n * 4);
    outA.download(a.data(), n * 16);
    outB.download(b.data(), n * 16);
    EXPECT_EQ(a, cpuSelftest(in, 5u));
    EXPECT_EQ(b, cpuSelftest(in, 6u));
}

TEST_F(VulkanTest, RebindingBetweenDispatchesKeepsBothResults) {
    const uint32_t n = 4096;
    std::vector<uint32_t> in = makeInputs(n);
    Buffer inBuf(*ctx, n * 4, "inputs");
    Buffer outA(*ctx, n * 16, "out A"), outB(*ctx, n * 16, "out B");
    inBuf.upload(in.data(), n * 4);
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    Recorder rec(*ctx, "ping-pong");
    k.bind(0, inBuf);
    k.bind(1, outA);
    SelftestPush pa{n, 1u}, pb{n, 2u};
    rec.dispatch(k, &pa, sizeof pa, groupsFor(n));
    k.bind(1, outB);  // recorded dispatch above must still write A
    rec.dispatch(k, &pb, sizeof pb, groupsFor(n));
    rec.submitAndWait();
    EXPECT_EQ(k.descriptorSetCount(), 2u);
    k.bind(1, outA);  // a combination seen before reuses its set
    rec.dispatch(k, &pa, sizeof pa, groupsFor(n));
    rec.submitAndWait();
    EXPECT_EQ(k.descriptorSetCount(), 2u);
    std::vector<uint32_t> a(n * 4), b(n * 4);
    outA.download(a.data(), n * 16);
    outB.download(b.data(), n * 16);
    EXPECT_EQ(a, cpuSelftest(in, 1u));
    EXPECT_EQ(b, cpuSelftest(in, 2u));
}

TEST_F(VulkanTest, ManyDispatchesInOneSubmissionRunInOrder) {
    // Each dispatch overwrites the same output; barriers order them, so the
    // last seed wins. Also measures lavapipe's per-dispatch cost.
    const uint32_t n = 64, rounds = 200;
    std::vector<uint32_t> in = makeInputs(n);
    Buffer inBuf(*ctx, n * 4, "inputs"), out(*ctx, n * 16, "out");
    inBuf.upload(in.data(), n * 4);
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    k.bind(0, inBuf);
    k.bind(1, out);
    Recorder rec(*ctx, "many");
    SelftestPush p{n, 0u};
    rec.dispatch(k, &p, sizeof p, 1);  // warm the pipeline
    rec.submitAndWait();
    double emptyMs = 0;
    for (int i = 0; i < 20; ++i) {
        rec.submitAndWait();
        emptyMs += rec.lastSubmitMs() / 20;
    }
    for (uint32_t r = 0; r < rounds; ++r) {
        p.seed = r;
        rec.dispatch(k, &p, sizeof p, 1);
        rec.barrier("next round overwrites the output");
    }
    rec.submitAndWait();
    std::vector<uint32_t> got(n * 4);
    out.download(got.data(), n * 16);
    EXPECT_EQ(got, cpuSelftest(in, rounds - 1));
    std::printf("empty submit+wait %.1f us; %u dispatches+barriers in one submission %.1f us each\n",
                emptyMs * 1e3, rounds, rec.lastSubmitMs() * 1e3 / rounds);
}

TEST_F(VulkanTest, SyncValidationCatchesMissingBarrier) {
    if (!ctx->validationRequested() || !layerFeatureEnabled("SYNCHRONIZATION_VALIDATION"))
        GTEST_SKIP() << "synchronization validation not requested";
    // Dispatch 1 writes `racy`, dispatch 2 reads it as its input without a
    // barrier: read-after-write. (Layer 1.3.239 does not flag two dispatches
    // that only write the same buffer, so the test uses the read that
    // stage 2's trace -> insert handoff would do.)
    const uint32_t n = 64;
    Buffer inBuf(*ctx, n * 4, "inputs"), racy(*ctx, n * 16, "racy"), out(*ctx, n * 16, "out");
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    Recorder rec(*ctx, "missing barrier");
    SelftestPush p{n, 1u};
    k.bind(0, inBuf);
    k.bind(1, racy);
    rec.dispatch(k, &p, sizeof p, 1);
    k.bind(0, racy);
    k.bind(1, out);
    rec.dispatch(k, &p, sizeof p, 1);  // no rec.barrier(): deliberate
    rec.submitAndWait();
    std::string all = joinMessages(*ctx);
    EXPECT_TRUE(contains(all, "SYNC-HAZARD-READ-AFTER-WRITE")) << all;
    ctx->clearValidationMessages();
}

TEST_F(VulkanTest, GpuAssistedValidationCatchesOutOfBoundsWrite) {
    if (!ctx->validationRequested() || !layerFeatureEnabled("GPU_ASSISTED"))
        GTEST_SKIP() << "GPU-assisted validation not requested";
    // A 64-byte output for 64 invocations that write 16 bytes each: an
    // out-of-bounds SSBO write. Only run under GPU-AV, whose instrumentation
    // reports and skips the access. (Layer 1.3.239 checks accesses against the
    // buffer's size; a bind() of a shorter range inside a larger buffer was
    // NOT reported in our measurement.)
    const uint32_t n = 64;
    Buffer inBuf(*ctx, n * 4, "inputs"), out(*ctx, 64, "too small out");
    Kernel k(*ctx, "selftest", 2, sizeof(SelftestPush));
    k.bind(0, inBuf);
    k.bind(1, out);
    Recorder rec(*ctx, "out of bounds");
    SelftestPush p{n, 1u};
    rec.dispatch(k, &p, sizeof p, 1);
    rec.submitAndWait();
    std::string all = joinMessages(*ctx);
    EXPECT_TRUE(contains(all, "out of bounds")) << "GPU-AV reported: " << all;
    ctx->clearValidationMessages();
}
