// bytes.h — sizes in messages and reports: one formatter for the whole program.
#pragma once

#include <string>

namespace kdar {

// Binary units with the precision a reader needs: "512 B", "64.0 KiB",
// "12.5 MiB", "1.50 GiB".
std::string formatBytes(double bytes);
// formatBytes and the exact count, for limits a byte decides:
// "128.0 MiB (134217732 bytes)".
std::string formatBytesExact(unsigned long long bytes);

}  // namespace kdar
