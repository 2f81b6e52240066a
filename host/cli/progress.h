// progress.h — a progress bar on stderr for renders longer than a second.
//
// Samplers report a fraction from worker threads; a ticker thread redraws the
// bar at most 10 times a second once a second has passed. Off when stderr is
// not a terminal (CI logs, pipes).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace kdar::cli {

class ProgressBar {
public:
    ProgressBar();   // enabled iff stderr is a terminal
    ~ProgressBar();  // clears the line
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    void update(double fraction);  // thread-safe, keeps the maximum seen

private:
    void run();
    bool enabled_ = false;
    std::atomic<double> fraction_{0.0};
    std::chrono::steady_clock::time_point start_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool stop_ = false;
    bool drawn_ = false;
    std::thread ticker_;
};

}  // namespace kdar::cli
