// fault_report.h — what rank 0 prints when mpirun stops it because another
// rank ended early (it died, or aborted on an error): which shares it had
// received and which it had not, and that no output was written.
//
// mpirun ends every rank with SIGTERM (then SIGKILL) when one dies; the
// handler can only write(2) a message prepared beforehand, so the message is
// kept up to date as shares arrive, in two buffers swapped atomically.
#pragma once

#include <string>

namespace kdar::scaleout {

// Installs handlers for SIGTERM, SIGINT and SIGHUP that write the current
// message to stderr and then do what the previous handler did.
void armFaultReport(const std::string& message);
void updateFaultReport(const std::string& message);
void disarmFaultReport();  // the previous handlers again

}  // namespace kdar::scaleout
