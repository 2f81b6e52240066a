// launch.cpp — launchFromEnvironment (mpi_session.h): the variables mpirun
// sets for each process, read without MPI so that a build without it can
// still tell it was launched with several ranks.
#include <algorithm>
#include <cstdlib>
#include <string>

#include "scaleout/mpi_session.h"

namespace kdar::scaleout {

namespace {
int envInt(std::initializer_list<const char*> names, int fallback) {
    for (const char* n : names)
        if (const char* v = std::getenv(n); v && *v) {
            char* end = nullptr;
            const long x = std::strtol(v, &end, 10);
            if (end && *end == '\0' && x >= 0 && x < (1L << 30)) return int(x);
        }
    return fallback;
}
MpiSession* g_current = nullptr;

}  // namespace

MpiSession* MpiSession::current() { return g_current; }
void setCurrentSession(MpiSession* s) { g_current = s; }

Launch launchFromEnvironment() {
    Launch l;
    l.size = std::max(1, envInt({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}, 1));
    l.rank = envInt({"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}, 0);
    l.localSize = std::max(1, envInt({"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"}, 1));
    return l;
}

}  // namespace kdar::scaleout
