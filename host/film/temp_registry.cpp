// temp_registry.cpp — see temp_registry.h. A fixed table of paths: the signal
// handler may read it at any moment, so a slot is filled before it is marked
// ready and marked free before it is reused.
#include "film/temp_registry.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace kdar {
namespace {

constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
enum : int { kFree = 0, kFilling = 1, kReady = 2 };

struct Slot {
    std::atomic<int> state{kFree};
    char path[kPathMax];
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the handler reads the slots' state");

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

// While a SignalsHeld lives the handler only notes the signal (whichever
// thread it lands on); the holder acts on it when it ends.
std::atomic<bool> g_holding{false};
std::atomic<int> g_deferred{0};
static_assert(std::atomic<bool>::is_always_lock_free);

void removeTempFilesAndDie(int sig) {
    for (Slot& s : g_slots)
        if (s.state.load() == kReady) ::unlink(s.path);
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

extern "C" void onTerminatingSignal(int sig) {
    if (g_holding.load()) {
        g_deferred.store(sig);
        return;
    }
    removeTempFilesAndDie(sig);
}

void installHandlers() {
    for (int sig : kSignals) {
        struct sigaction old {};
        ::sigaction(sig, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // e.g. SIGHUP under nohup: stays ignored
        struct sigaction sa {};
        sa.sa_handler = onTerminatingSignal;
        ::sigemptyset(&sa.sa_mask);
        for (int other : kSignals) ::sigaddset(&sa.sa_mask, other);
        ::sigaction(sig, &sa, nullptr);
    }
}

}  // namespace

int registerTempFile(const std::string& path) {
    static std::once_flag once;
    std::call_once(once, installHandlers);
    if (path.size() >= kPathMax) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = kFree;
        if (!g_slots[i].state.compare_exchange_strong(expected, kFilling)) continue;
        std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
        g_slots[i].state.store(kReady);
        return i;
    }
    return -1;
}

void unregisterTempFile(int slot) {
    if (slot >= 0 && slot < kSlots) g_slots[slot].state.store(kFree);
}

SignalsHeld::SignalsHeld() { g_holding.store(true); }

SignalsHeld::~SignalsHeld() {
    g_holding.store(false);
    if (const int sig = g_deferred.exchange(0)) removeTempFilesAndDie(sig);
}

}  // namespace kdar
