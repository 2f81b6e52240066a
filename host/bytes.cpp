// bytes.cpp — see kdar/bytes.h.
#include "kdar/bytes.h"

#include <fmt/format.h>

namespace kdar {

std::string formatBytes(double bytes) {
    if (bytes >= 1024.0 * 1024.0 * 1024.0) return fmt::format("{:.2f} GiB", bytes / (1024.0 * 1024.0 * 1024.0));
    if (bytes >= 1024.0 * 1024.0) return fmt::format("{:.1f} MiB", bytes / (1024.0 * 1024.0));
    if (bytes >= 1024.0) return fmt::format("{:.1f} KiB", bytes / 1024.0);
    return fmt::format("{:.0f} B", bytes);
}

std::string formatBytesExact(unsigned long long bytes) {
    return fmt::format("{} ({} bytes)", formatBytes(double(bytes)), bytes);
}

}  // namespace kdar
