// timer.h — Timer: GPU time per named stage, from timestamp queries.
//
//   timer.begin(rec, "trace"); rec.dispatch(...); timer.end(rec, "trace");
//   rec.submitAndWait();
//   for (auto& st : timer.results()) ...   // {"trace", 1.23 ms, 1}
//
// Both timestamps are taken at BOTTOM_OF_PIPE: a stage's time is from the
// completion of everything before it to the completion of its own commands,
// so stages separated by barriers add up to the command buffer's GPU time.
// Ticks are masked to the queue's timestampValidBits (wrap-around safe) and
// scaled by timestampPeriod. Stages of the same name accumulate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <volk.h>

namespace kdar::vk {

class Recorder;
class VulkanContext;
namespace detail {
struct DeviceState;
}

struct StageTime {
    std::string name;
    double ms = 0.0;
    std::uint32_t count = 0;  // begin/end pairs summed into ms
};

class Timer {
public:
    // Room for maxPairs begin/end pairs between two results() calls.
    explicit Timer(VulkanContext& ctx, std::uint32_t maxPairs = 64);
    Timer(Timer&&) noexcept;
    Timer& operator=(Timer&&) noexcept;
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;
    ~Timer();

    // False when the compute queue has no timestamps (timestampValidBits 0):
    // begin/end then record nothing and results() is empty.
    bool supported() const { return validBits_ != 0; }

    void begin(Recorder& rec, const std::string& name);  // kdar::Error when full or nested
    void end(Recorder& rec, const std::string& name);    // kdar::Error when `name` is not open

    // After the recorder's submitAndWait: the stages in order of first begin,
    // and the timer is empty again. kdar::Error when a query is not yet
    // available (the recorder was not submitted) or a stage is still open.
    std::vector<StageTime> results();

private:
    void release();

    detail::DeviceState* s_ = nullptr;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    std::uint32_t maxPairs_ = 0;
    std::uint32_t validBits_ = 0;
    double periodNs_ = 1.0;
    std::vector<std::string> pairs_;  // name of pair i (queries 2i, 2i+1)
    bool open_ = false;
};

}  // namespace kdar::vk
