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
# Lavapipe) leave LeakSanitizer an 18-byte report from Mesa's lavapipe driver,
# allocated when it is loaded and never freed. The Vulkan loader unloads the
# driver before the leak check, so the report names no module: those tests run
# with the driver preloaded (LD_PRELOAD, so it stays mapped and the report names
# it) and that one library's leaks suppressed (tools/lsan.supp); every other
# check stays on. Not every test: loading the driver into each of some 450 test
# processes cost more than it saved. The two sets run side by side, so the long
# lavapipe crosscheck does not run after the rest with one core idle.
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
# The driver the Vulkan loader would load (its ICD file names it), if any.
lavapipe=$(sed -n 's/.*"library_path": *"\([^"]*lvp[^"]*\)".*/\1/p' /usr/share/vulkan/icd.d/lvp_icd*.json 2>/dev/null | head -n 1)
preload=()
[ -n "$lavapipe" ] && [ -f "$lavapipe" ] && preload=("LD_PRELOAD=$lavapipe")
lavapipe_tests='Lavapipe'
log=$(mktemp)
trap 'rm -f "$log"' EXIT
env "${preload[@]}" LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp" \
  ctest --test-dir build-asan -L cpu -R "$lavapipe_tests" --output-on-failure -j1 >"$log" 2>&1 &
lavapipe_pid=$!
status=0
ctest --test-dir build-asan -L cpu -E "$lavapipe_tests" --output-on-failure -j2 || status=1
wait "$lavapipe_pid" || status=1
cat "$log"
exit "$status"
