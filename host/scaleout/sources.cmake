# scaleout/: kdar under mpirun (docs/scale-out.md). MPI is optional: without
# Open MPI (libopenmpi-dev) kdar builds and runs as one process, and refuses a
# launch with several ranks. -DKDAR_MPI=OFF builds without it on purpose.
option(KDAR_MPI "Distributed renders under mpirun when MPI is found" ON)
if(KDAR_MPI)
  find_package(MPI COMPONENTS C)
endif()
target_sources(kdar_host PRIVATE scaleout/launch.cpp scaleout/fault_report.cpp scaleout/thread_exchange.cpp)
if(KDAR_MPI AND MPI_C_FOUND)
  target_sources(kdar_host PRIVATE scaleout/mpi_session.cpp)
  target_link_libraries(kdar_host PRIVATE MPI::MPI_C)
  set(KDAR_HAVE_MPI ON CACHE INTERNAL "kdar is built with MPI")
  message(STATUS "kdar: MPI found (MPI ${MPI_C_VERSION}): mpirun -n N kdar render ... distributes a render")
else()
  target_sources(kdar_host PRIVATE scaleout/mpi_session_none.cpp)
  set(KDAR_HAVE_MPI OFF CACHE INTERNAL "kdar is built with MPI")
  message(STATUS "kdar: built without MPI (install libopenmpi-dev for mpirun renders); ctest label mpi is skipped")
endif()
