// mpi_session_none.cpp — MpiSession in a build without MPI: one process, and a
// refusal when mpirun started several.
#include <fmt/format.h>

#include "kdar/error.h"
#include "scaleout/mpi_session.h"

namespace kdar::scaleout {

bool builtWithMpi() { return false; }

MpiSession::MpiSession(int*, char***) {
    const Launch l = launchFromEnvironment();
    if (l.size > 1)
        throw Error(fmt::format("started as rank {} of {} by an MPI launcher, but this kdar was built without MPI "
                                "(install libopenmpi-dev and rebuild: CMake finds it); every rank would render the "
                                "whole image into the same file",
                                l.rank, l.size));
    setCurrentSession(this);
}

MpiSession::~MpiSession() { setCurrentSession(nullptr); }

SubspaceExchange& MpiSession::exchange() { throw Error("this kdar was built without MPI"); }

int MpiSession::fail(const std::string&) { return 1; }

bool MpiSession::isPeerFailure(const std::exception&) { return false; }

}  // namespace kdar::scaleout
