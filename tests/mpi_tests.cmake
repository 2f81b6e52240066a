# kdar_mpi_tests: `mpirun -n N kdar render` end to end (ctest label "mpi";
# docs/scale-out.md). Built only where CMake found MPI and mpirun; otherwise
# one test of the label says so and is skipped.
if(KDAR_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  add_executable(kdar_mpi_tests mpi_render_test.cpp)
  target_link_libraries(kdar_mpi_tests PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(kdar_mpi_tests PRIVATE
    KDAR_CLI="$<TARGET_FILE:kdar>"
    KDAR_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    KDAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(kdar_mpi_tests kdar)
  # Each test runs mpirun with up to 4 ranks of kdar, each using every core:
  # beside other tests (or another mpirun) on 2 cores they spent 5-10x their
  # time descheduled (the label's tests took 215 s of ctest slots at -j2, 44 s
  # one at a time). PROCESSORS 2 and one lock: an MPI test has the machine's
  # two ctest slots to itself, and no two run at once on a larger -j.
  kdar_discover_tests(kdar_mpi_tests "mpi"
    PROPERTIES ENVIRONMENT "${KDAR_MESA_CACHE}" PROCESSORS 2 RESOURCE_LOCK mpirun)
else()
  add_test(NAME mpi_not_built COMMAND sh -c
    "echo 'kdar was built without MPI (install libopenmpi-dev openmpi-bin and reconfigure): the mpi tests are skipped'; exit 77")
  set_tests_properties(mpi_not_built PROPERTIES LABELS "mpi" SKIP_RETURN_CODE 77)
endif()
