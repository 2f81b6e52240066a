# PrecompiledHeaders.cmake — kdar_precompile_headers(target [header...]): the
# third-party and standard headers nearly every file of `target` includes,
# parsed once per target rather than once per file (about half of a file's
# compile time was these: measured 2026-12-25 on 2 cores, kdar_tests' 60 files
# 309 -> 150 CPU-s). Never kdar's own headers: their namespace tricks
# (tracer/shader_kernels.h, cpu_reference/kdtree/kernels.h include the shared
# shader headers inside a namespace, once per file) depend on what a file
# includes; nor volk.h (one file defines VOLK_IMPLEMENTATION before it). Each
# target has its own: clang refuses a header precompiled with other
# definitions.
set(KDAR_PCH_COMMON <fmt/format.h> <algorithm> <cmath> <cstdint> <cstdio> <cstring> <filesystem> <fstream>
  <functional> <limits> <map> <memory> <optional> <set> <sstream> <string> <vector>)

# GCC 12 loses the system-header status of a precompiled header's code, so its
# known false positives of -Warray-bounds and -Wstringop-* in the inlined
# std::string ("offset [32, 38] is out of the bounds [0, 32]"), silent without a
# precompiled header, were reported in 30 test files: they are off where the
# header is used. Every other warning stays; clang's own array-bounds check (a
# front-end one, the sanitized build) still runs on the same code.
function(kdar_precompile_headers target)
  target_precompile_headers(${target} PRIVATE ${KDAR_PCH_COMMON} ${ARGN})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread)
  endif()
endfunction()
