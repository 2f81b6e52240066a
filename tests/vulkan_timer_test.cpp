// vulkan_timer_test.cpp — timestamp stages (host/vk/timer.h).
#include <gtest/gtest.h>

#include <vector>

#include "kdar/error.h"
#include "vk/buffer.h"
#include "vk/kernel.h"
#include "vk/recorder.h"
#include "vk/timer.h"
#include "vulkan_fixture.h"

using namespace kdar::vk;
using kdar::vk::test::VulkanTest;

namespace {
struct Push {
    uint32_t count, seed;
};
}  // namespace

TEST_F(VulkanTest, TimerReportsStagesInOrderAndAccumulates) {
    ASSERT_TRUE(Timer(*ctx).supported()) << "compute queue without timestamps";
    const uint32_t big = 1u << 20;
    Buffer in(*ctx, big * 4ull, "in"), out(*ctx, big * 16ull, "out");
    Kernel k(*ctx, "selftest", 2, sizeof(Push));
    k.bind(0, in);
    k.bind(1, out);
    Recorder rec(*ctx, "timed");
    Push small{64, 1}, large{big, 2};
    rec.dispatch(k, &large, sizeof large, big / 64);  // JIT outside the timed part
    rec.submitAndWait();
    Timer timer(*ctx);
    timer.begin(rec, "small");
    rec.dispatch(k, &small, sizeof small, 1);
    timer.end(rec, "small");
    timer.begin(rec, "large");
    rec.dispatch(k, &large, sizeof large, big / 64);
    timer.end(rec, "large");
    timer.begin(rec, "small");
    rec.dispatch(k, &small, sizeof small, 1);
    timer.end(rec, "small");
    rec.submitAndWait();
    std::vector<StageTime> t = timer.results();
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].name, "small");
    EXPECT_EQ(t[0].count, 2u);
    EXPECT_EQ(t[1].name, "large");
    EXPECT_EQ(t[1].count, 1u);
    EXPECT_GT(t[1].ms, t[0].ms);  // 16384 groups against 2 groups
    EXPECT_LT(t[1].ms, rec.lastSubmitMs() + 1.0);  // GPU time fits inside the host's wait
    EXPECT_TRUE(timer.results().empty());  // results() empties the timer
}

TEST_F(VulkanTest, TimerMisuseIsAnError) {
    Timer timer(*ctx);
    Recorder rec(*ctx, "misuse");
    EXPECT_THROW(timer.end(rec, "never begun"), kdar::Error);
    timer.begin(rec, "a");
    EXPECT_THROW(timer.begin(rec, "b"), kdar::Error);  // no nesting
    EXPECT_THROW(timer.results(), kdar::Error);        // "a" still open
    timer.end(rec, "a");
    EXPECT_THROW(timer.results(), kdar::Error);  // not submitted yet
    rec.submitAndWait();  // leaves the recorder and timer clean for teardown
}
