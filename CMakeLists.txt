cmake_minimum_required(VERSION 3.25)
project(kdar VERSION 0.1.0 LANGUAGES C CXX)

# Bit-comparability with the shaders (DESIGN.md §5): ISO C++, no contraction,
# no fast-math, no native-arch tuning. GNU mode would otherwise contract a*b+c into FMA.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Release without -DNDEBUG-only surprises: keep -O2 (not -O3) for predictable codegen.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
# The CLI lands at build/kdar.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The whole renderer and its tests under AddressSanitizer and
# UndefinedBehaviorSanitizer (docs/fuzzing.md, "Sanitizers"): any report fails
# the test that caused it. .ci/run runs the "cpu" label this way
# (tools/ci-sanitize.sh); by hand:
#   cmake -S . -B build-asan -G Ninja -DKDAR_SANITIZE=ON && cmake --build build-asan
#   ctest --test-dir build-asan -L cpu
# At -O1: it builds in much less time than -O2 and the reports are as exact.
# (The tests' own files at -O0 were measured: 18 s less to build, 87 s more to
# run, as the shader headers they compile run in them too.)
option(KDAR_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(KDAR_SANITIZE)
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

# A fuzz build (clang, docs/fuzzing.md) holds only the libFuzzer targets: its
# sanitizer and coverage flags are not meant for the renderer, and it needs
# none of the Vulkan stack.
option(KDAR_FUZZ "Build only the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(KDAR_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

find_package(Threads REQUIRED)          # before glslang (VULKAN-FACTS.md)
find_package(Vulkan REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(GTest CONFIG REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/EmbedShaders.cmake)
include(cmake/PrecompiledHeaders.cmake)

add_subdirectory(shaders)        # kdar_shaders: header-only kernel math + embedded SPIR-V
add_subdirectory(cpu_reference)  # kdar_cpu_reference: CPU execution of the kernels
add_subdirectory(host)           # kdar_host library + the kdar CLI

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
