#!/usr/bin/env bash
# fuzz/ci.sh — the bounded fuzz step of .ci/run (docs/fuzzing.md): builds the
# three libFuzzer targets with clang in build-fuzz/ and runs each for
# KDAR_FUZZ_SECONDS (default 20) from a copy of the committed seed corpus, so
# that the checkout is never modified. Exits 1 on the first crash, sanitizer
# report, leak, timeout (-timeout=5) or out-of-memory; the input that did it
# is kept under build-fuzz/artifacts/ and the fuzzer's report is printed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${KDAR_FUZZ_SECONDS:-20}

cmake -S . -B build-fuzz -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DKDAR_FUZZ=ON >/dev/null
cmake --build build-fuzz --target kdar_fuzzers

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p build-fuzz/artifacts
for target in pbrt ply exr; do
  mkdir "$work/$target"
  cp fuzz/corpus/"$target"/* "$work/$target/"
  dict=()
  [ -f "fuzz/$target.dict" ] && dict=("-dict=$root/fuzz/$target.dict")
  log="$work/$target.log"
  # Run inside $work: libFuzzer may write scratch files to its working directory.
  if ! (cd "$work" && "$root/build-fuzz/kdar_fuzz_$target" "$work/$target" "${dict[@]}" \
          -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
          -artifact_prefix="$root/build-fuzz/artifacts/$target-") >"$log" 2>&1; then
    tail -n 80 "$log"
    echo "fuzz: kdar_fuzz_$target failed; the input is in build-fuzz/artifacts/ (docs/fuzzing.md: reproduce)" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  echo "fuzz: kdar_fuzz_$target: $runs runs in ${seconds} s ($rate/s), no findings"
done
