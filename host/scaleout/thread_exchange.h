// thread_exchange.h — the workers of a distributed kd-tree render as threads
// of one process: one per Vulkan device (`--device` with several devices), and
// the tests' stand-in for mpirun. The same protocol as the MPI exchange
// (subspace_exchange.h), over a mutex and a condition variable.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "kdar/subspace_exchange.h"

namespace kdar::scaleout {

class ThreadExchangeHub {
public:
    explicit ThreadExchangeHub(int workers);
    ~ThreadExchangeHub();
    int workers() const { return int(ends_.size()); }
    SubspaceExchange& worker(int w);
    // Worker w failed (its thread caught `message`): every worker waiting in
    // ready() or receive() throws instead of waiting for it.
    void abandon(int w, const std::string& message);

    // Runs body(w, exchange) on `workers` threads and joins them; rethrows the
    // first failure (in worker order) that was not a consequence of another.
    static void run(int workers, const std::function<void(int, SubspaceExchange&)>& body);

    class End;

private:
    friend class End;
    std::mutex m_;
    std::condition_variable cv_;
    int readyCount_ = 0;
    std::vector<uint64_t> fingerprints_;
    std::vector<std::vector<uint8_t>> inbox_;
    std::vector<bool> sent_;
    bool abandoned_ = false;
    std::string why_;
    std::vector<std::unique_ptr<End>> ends_;
};

}  // namespace kdar::scaleout
