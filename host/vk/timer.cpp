// timer.cpp — timestamp queries (see timer.h).
#include "vk/timer.h"

#include <utility>

#include "kdar/error.h"
#include "vk/check.h"
#include "vk/context.h"
#include "vk/device_state.h"
#include "vk/recorder.h"

namespace kdar::vk {

Timer::Timer(VulkanContext& ctx, std::uint32_t maxPairs)
    : s_(&ctx.state()),
      maxPairs_(maxPairs),
      validBits_(s_->info.timestampValidBits),
      periodNs_(s_->info.timestampPeriodNs) {
    if (!supported()) return;
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2 * maxPairs_;
    vkCheck(s_->vk.vkCreateQueryPool(s_->device, &qi, nullptr, &pool_), "vkCreateQueryPool(timer)");
    s_->setName(VK_OBJECT_TYPE_QUERY_POOL, detail::handleBits(pool_), "kdar stage timer");
}

Timer::Timer(Timer&& o) noexcept
    : s_(std::exchange(o.s_, nullptr)),
      pool_(std::exchange(o.pool_, VK_NULL_HANDLE)),
      maxPairs_(o.maxPairs_),
      validBits_(o.validBits_),
      periodNs_(o.periodNs_),
      pairs_(std::move(o.pairs_)),
      open_(std::exchange(o.open_, false)) {}

Timer& Timer::operator=(Timer&& o) noexcept {
    if (this != &o) {
        release();
        s_ = std::exchange(o.s_, nullptr);
        pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
        maxPairs_ = o.maxPairs_;
        validBits_ = o.validBits_;
        periodNs_ = o.periodNs_;
        pairs_ = std::move(o.pairs_);
        open_ = std::exchange(o.open_, false);
    }
    return *this;
}

Timer::~Timer() { release(); }

void Timer::release() {
    if (s_ && pool_) s_->vk.vkDestroyQueryPool(s_->device, pool_, nullptr);
    pool_ = VK_NULL_HANDLE;
    s_ = nullptr;
}

void Timer::begin(Recorder& rec, const std::string& name) {
    if (!supported()) return;
    if (open_) throw Error("timer: stage '" + name + "' begun while '" + pairs_.back() + "' is still open");
    if (pairs_.size() >= maxPairs_)
        throw Error("timer: more than " + std::to_string(maxPairs_) + " stages before results()");
    uint32_t q = uint32_t(2 * pairs_.size());
    rec.barrier("timer: previous work completes before the stage's start");  // also opens the recording
    // Reset in the same command buffer, right before use: no host reset needed.
    s_->vk.vkCmdResetQueryPool(rec.commandBuffer(), pool_, q, 2);
    s_->vk.vkCmdWriteTimestamp(rec.commandBuffer(), VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, q);
    pairs_.push_back(name);
    open_ = true;
}

void Timer::end(Recorder& rec, const std::string& name) {
    if (!supported()) return;
    if (!open_ || pairs_.back() != name) throw Error("timer: end('" + name + "') without a matching begin");
    uint32_t q = uint32_t(2 * pairs_.size() - 1);
    s_->vk.vkCmdWriteTimestamp(rec.commandBuffer(), VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, q);
    open_ = false;
}

std::vector<StageTime> Timer::results() {
    std::vector<StageTime> out;
    if (!supported() || pairs_.empty()) return out;
    if (open_) throw Error("timer: stage '" + pairs_.back() + "' was never ended");
    uint32_t n = uint32_t(2 * pairs_.size());
    // Each query is {value, availability}: no WAIT flag, so an unsubmitted
    // recorder is an error instead of a hang.
    std::vector<std::uint64_t> raw(2 * size_t(n));
    VkResult r = s_->vk.vkGetQueryPoolResults(s_->device, pool_, 0, n, raw.size() * sizeof(std::uint64_t), raw.data(),
                                              2 * sizeof(std::uint64_t),
                                              VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
    vkCheck(r, "vkGetQueryPoolResults(timer)");
    for (uint32_t i = 0; i < n; ++i)
        if (raw[2 * i + 1] == 0) {
            pairs_.clear();
            throw Error("timer: results() before the recorder holding the stages was submitted and waited for");
        }
    const std::uint64_t mask = validBits_ >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << validBits_) - 1;
    for (size_t p = 0; p < pairs_.size(); ++p) {
        std::uint64_t ticks = (raw[4 * p + 2] - raw[4 * p]) & mask;
        double ms = double(ticks) * periodNs_ * 1e-6;
        StageTime* st = nullptr;
        for (StageTime& s : out)
            if (s.name == pairs_[p]) st = &s;
        if (!st) st = &out.emplace_back(StageTime{pairs_[p], 0.0, 0});
        st->ms += ms;
        ++st->count;
    }
    pairs_.clear();
    return out;
}

}  // namespace kdar::vk
