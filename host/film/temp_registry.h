// temp_registry.h — temp files that a terminating signal must not leave
// behind. AtomicOutput registers each temp file while it exists; on SIGINT,
// SIGTERM or SIGHUP the handler unlinks every registered path (unlink is
// async-signal-safe), restores the default action and re-raises, so the exit
// status still says which signal ended the process.
#pragma once

#include <string>

namespace kdar {

// A slot to pass to unregisterTempFile, or -1 if all slots are taken (the file
// is then only removed by its owner). Installs the handlers on first use.
int registerTempFile(const std::string& path);
void unregisterTempFile(int slot);

// Holds SIGINT, SIGTERM and SIGHUP off for its lifetime, in every thread: a
// signal that arrives meanwhile is acted on at its end. For a group of renames
// that must not be cut in half.
class SignalsHeld {
public:
    SignalsHeld();
    ~SignalsHeld();
    SignalsHeld(const SignalsHeld&) = delete;
    SignalsHeld& operator=(const SignalsHeld&) = delete;
};

}  // namespace kdar
