// message_log.h — what the validation layer (and the loader) told us.
//
// The debug-utils messenger of a VulkanContext appends every warning and
// error here, so tests can fail on any message and the CLI can print them.
// The callback may run on any thread the driver uses: guarded by a mutex.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include <volk.h>

namespace kdar::vk {

class MessageLog {
public:
    void add(std::string message);
    std::size_t count() const;
    std::vector<std::string> messages() const;
    void clear();

    // Messages recorded by every log of this process, ever. Lets a test see
    // messages that arrive while a context is being destroyed (leak reports
    // come from vkDestroyDevice), when its own log is already gone.
    static std::size_t processTotal();

    // The messenger's create info, pointing at this log (which must outlive it).
    // Warnings and errors of every type (but the loader's environment notices);
    // info/verbose are not recorded.
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo();

private:
    mutable std::mutex mutex_;
    std::vector<std::string> messages_;
};

}  // namespace kdar::vk
