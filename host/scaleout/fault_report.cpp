// fault_report.cpp — see fault_report.h.
#include "scaleout/fault_report.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace kdar::scaleout {

namespace {

constexpr size_t kMax = 8192;
char g_text[2][kMax];
std::atomic<int> g_current{0};
std::atomic<bool> g_armed{false};
constexpr int kSignals[] = {SIGTERM, SIGINT, SIGHUP};
struct sigaction g_previous[3];

void store(const std::string& message) {
    const int next = 1 - g_current.load();
    const size_t n = std::min(message.size(), kMax - 1);
    std::memcpy(g_text[next], message.data(), n);
    g_text[next][n] = '\0';
    g_current.store(next);
}

extern "C" void onStop(int sig) {
    const char* text = g_text[g_current.load()];
    ssize_t ignored = ::write(2, text, std::strlen(text));
    (void)ignored;
    for (int i = 0; i < 3; ++i)
        if (kSignals[i] == sig) {
            ::sigaction(sig, &g_previous[i], nullptr);
            break;
        }
    ::raise(sig);  // the previous handler (temp files removed), or the default: the process ends
}

}  // namespace

void armFaultReport(const std::string& message) {
    store(message);
    if (g_armed.exchange(true)) return;
    for (int i = 0; i < 3; ++i) {
        ::sigaction(kSignals[i], nullptr, &g_previous[i]);
        if (g_previous[i].sa_handler == SIG_IGN) continue;
        struct sigaction sa {};
        sa.sa_handler = onStop;
        ::sigemptyset(&sa.sa_mask);
        ::sigaction(kSignals[i], &sa, nullptr);
    }
}

void updateFaultReport(const std::string& message) { store(message); }

void disarmFaultReport() {
    if (!g_armed.exchange(false)) return;
    for (int i = 0; i < 3; ++i)
        if (g_previous[i].sa_handler != SIG_IGN) ::sigaction(kSignals[i], &g_previous[i], nullptr);
}

}  // namespace kdar::scaleout
