// thread_exchange.cpp — ThreadExchangeHub (thread_exchange.h).
#include "scaleout/thread_exchange.h"

#include <exception>
#include <thread>

#include <fmt/format.h>

#include "kdar/error.h"

namespace kdar::scaleout {

namespace {
// What a worker throws when another one failed first (run() does not rethrow it).
class Abandoned final : public Error {
public:
    using Error::Error;
};
}  // namespace

class ThreadExchangeHub::End final : public SubspaceExchange {
public:
    End(ThreadExchangeHub& hub, int self) : hub_(hub), self_(self) {}
    int workers() const override { return hub_.workers(); }
    int self() const override { return self_; }
    std::string workerName(int w) const override { return fmt::format("device worker {}", w); }

    void ready(const std::vector<std::vector<uint32_t>>&, uint64_t fingerprint) override {
        std::unique_lock lock(hub_.m_);
        hub_.fingerprints_[size_t(self_)] = fingerprint;
        ++hub_.readyCount_;
        hub_.cv_.notify_all();
        hub_.cv_.wait(lock, [&] { return hub_.abandoned_ || hub_.readyCount_ == hub_.workers(); });
        if (hub_.abandoned_) throw Abandoned(hub_.why_);
        for (uint64_t f : hub_.fingerprints_)
            if (f != fingerprint)
                throw Error(fmt::format("the device workers computed different plans (stage-1 fingerprints {:016x} "
                                        "and {:016x}): a bug, since they share the scene and options",
                                        fingerprint, f));
    }
    void send(const std::vector<uint8_t>& share) override {
        std::lock_guard lock(hub_.m_);
        hub_.inbox_[size_t(self_)] = share;
        hub_.sent_[size_t(self_)] = true;
        hub_.cv_.notify_all();
    }
    void receive(const std::function<void(int, std::vector<uint8_t>&&)>& onShare) override {
        std::vector<bool> taken(size_t(workers()), false);
        for (int got = 1; got < workers(); ++got) {
            std::vector<uint8_t> bytes;
            int from = -1;
            {
                std::unique_lock lock(hub_.m_);
                hub_.cv_.wait(lock, [&] {
                    if (hub_.abandoned_) return true;
                    for (int w = 1; w < workers(); ++w)
                        if (hub_.sent_[size_t(w)] && !taken[size_t(w)]) return true;
                    return false;
                });
                if (hub_.abandoned_) throw Abandoned(hub_.why_);
                for (int w = 1; w < workers() && from < 0; ++w)
                    if (hub_.sent_[size_t(w)] && !taken[size_t(w)]) from = w;
                bytes = std::move(hub_.inbox_[size_t(from)]);
            }
            taken[size_t(from)] = true;
            received_ += bytes.size();
            onShare(from, std::move(bytes));
        }
    }
    std::uint64_t bytesReceived() const override { return received_; }

private:
    ThreadExchangeHub& hub_;
    int self_;
    uint64_t received_ = 0;
};

ThreadExchangeHub::ThreadExchangeHub(int workers)
    : fingerprints_(size_t(workers), 0), inbox_(size_t(workers)), sent_(size_t(workers), false) {
    if (workers < 1) throw Error("ThreadExchangeHub: at least one worker");
    for (int w = 0; w < workers; ++w) ends_.push_back(std::make_unique<End>(*this, w));
}

ThreadExchangeHub::~ThreadExchangeHub() = default;

SubspaceExchange& ThreadExchangeHub::worker(int w) { return *ends_.at(size_t(w)); }

void ThreadExchangeHub::abandon(int w, const std::string& message) {
    std::lock_guard lock(m_);
    if (!abandoned_) why_ = fmt::format("device worker {} failed: {}", w, message);
    abandoned_ = true;
    cv_.notify_all();
}

void ThreadExchangeHub::run(int workers, const std::function<void(int, SubspaceExchange&)>& body) {
    ThreadExchangeHub hub(workers);
    std::vector<std::exception_ptr> errors(static_cast<size_t>(workers));
    std::vector<char> consequence(static_cast<size_t>(workers), 0);  // not vector<bool>: threads write it
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w)
        threads.emplace_back([&, w] {
            try {
                body(w, hub.worker(w));
            } catch (const Abandoned&) {
                consequence[size_t(w)] = 1;
                errors[size_t(w)] = std::current_exception();
            } catch (const std::exception& e) {
                errors[size_t(w)] = std::current_exception();
                hub.abandon(w, e.what());
            }
        });
    for (std::thread& t : threads) t.join();
    for (int w = 0; w < workers; ++w)
        if (errors[size_t(w)] && !consequence[size_t(w)]) std::rethrow_exception(errors[size_t(w)]);
}

}  // namespace kdar::scaleout
