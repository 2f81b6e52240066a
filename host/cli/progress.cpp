// progress.cpp — see progress.h.
#include "cli/progress.h"

#include <cstdio>
#include <unistd.h>

namespace kdar::cli {

ProgressBar::ProgressBar() : start_(std::chrono::steady_clock::now()) {
    enabled_ = isatty(fileno(stderr)) != 0;
    if (enabled_) ticker_ = std::thread([this] { run(); });
}

ProgressBar::~ProgressBar() {
    if (!enabled_) return;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    ticker_.join();
    if (drawn_) std::fprintf(stderr, "\r\033[K");
}

void ProgressBar::update(double fraction) {
    double seen = fraction_.load();
    while (fraction > seen && !fraction_.compare_exchange_weak(seen, fraction)) {
    }
}

void ProgressBar::run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
        wake_.wait_for(lock, std::chrono::milliseconds(100));
        if (stop_) break;
        double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        if (elapsed < 1.0) continue;
        double f = fraction_.load();
        const int width = 40;
        int filled = int(f * width);
        char bar[width + 1];
        for (int i = 0; i < width; ++i) bar[i] = i < filled ? '#' : '.';
        bar[width] = 0;
        std::fprintf(stderr, "\r[%s] %5.1f%%  %.1f s", bar, f * 100.0, elapsed);
        std::fflush(stderr);
        drawn_ = true;
    }
}

}  // namespace kdar::cli
