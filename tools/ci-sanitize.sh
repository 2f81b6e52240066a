#!/usr/bin/env bash
# tools/ci-sanitize.sh — the CPU test suite (ctest label "cpu": unit, truth,
# extremes and CLI tests) under AddressSanitizer and UndefinedBehaviorSanitizer,
# in a second build tree, build-asan/ (docs/fuzzing.md, "Sanitizers"). Run by
# .ci/run after the plain tests; any report fails the test that caused it.
#
# The sanitized build is -O1 (CMakeLists.txt), so it stays short on two cores;
# only the targets the label needs are built (kdar_cpu_tests, tests/CMakeLists.txt).
# It is built with clang (installed for the fuzzers, tools/install-deps.sh): on
# two cores clang builds it in 3.2 min where GCC 12 takes 4.9, and the renderer
# is compiled, warned about and sanitized by a second compiler.
# The cpu tests that run `kdar ... --device lavapipe` (their names say
# Lavapipe) leave LeakSanitizer an 18-byte report with no kdar frame, from
# Mesa's lavapipe driver (allocated at load, unloaded before the leak check):
# they run with leak detection off, and every other check on.
set -euo pipefail
cd "$(dirname "$0")/.."
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
# lavapipe's JIT cache: the plain build's (warm after its tests), when there is one.
mesa_cache=()
[ -d build/mesa-shader-cache ] && mesa_cache=("-DKDAR_MESA_SHADER_CACHE_DIR=$PWD/build/mesa-shader-cache")
cmake -S . -B build-asan -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DKDAR_SANITIZE=ON \
  "${mesa_cache[@]}" >/dev/null
cmake --build build-asan --target kdar_cpu_tests
lavapipe_leak='Lavapipe'
ctest --test-dir build-asan -L cpu -E "$lavapipe_leak" --output-on-failure -j2
ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" ctest --test-dir build-asan -L cpu -R "$lavapipe_leak" --output-on-failure -j2
