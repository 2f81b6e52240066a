// mpi_session.h — kdar under `mpirun` (docs/scale-out.md): the process-wide
// MPI state, the exchange of a distributed kd-tree render, and the way a
// failure on one rank becomes one clear message and no output.
//
// MPI is optional at build time (CMake finds Open MPI or not: KDAR_HAVE_MPI).
// A kdar started by mpirun with more than one rank and built without MPI
// refuses to run, rather than render the whole image N times into one file.
#pragma once

#include <memory>
#include <string>

#include "kdar/subspace_exchange.h"

namespace kdar::scaleout {

// What the launcher's environment says (Open MPI, PMIx or PMI variables),
// whether or not this build has MPI.
struct Launch {
    int size = 1, rank = 0, localSize = 1;
};
Launch launchFromEnvironment();
bool builtWithMpi();
class MpiSession;
void setCurrentSession(MpiSession* s);  // the constructor and destructor call it

class MpiSession {
public:
    // Initialises MPI when the launch has more than one rank; else a no-op. An
    // MPI-less build launched with several ranks throws kdar::Error.
    MpiSession(int* argc, char*** argv);
    ~MpiSession();  // MPI_Finalize when initialised
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    bool distributed() const { return size_ > 1; }
    int rank() const { return rank_; }
    int size() const { return size_; }
    int localSize() const { return localSize_; }

    // The exchange of one render (at most one per session).
    SubspaceExchange& exchange();

    // A kdar::Error on this rank: returns the exit code and prints what the user
    // must see once. Before the ranks agreed on a plan, every rank takes part in
    // that agreement with its failure and rank 0 prints each distinct message
    // (with the ranks that had it); after it, this rank prints its message with
    // its rank, device and subspaces and aborts the job (MPI_Abort), and rank 0
    // says what it had received.
    int fail(const std::string& message);
    // True for the error ready() throws when another rank failed first.
    static bool isPeerFailure(const std::exception& e);

    // The session main() made (nullptr before and after it).
    static MpiSession* current();

private:
    int size_ = 1, rank_ = 0, localSize_ = 1;
    std::unique_ptr<SubspaceExchange> exchange_;
};

}  // namespace kdar::scaleout
