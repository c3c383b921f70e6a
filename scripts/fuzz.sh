#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, ASan + UBSan) into build-fuzz/ and
# runs each for SECONDS seconds (default 600: the 10-minute run of
# docs/reliability.md) on a copy of its seed corpus in tests/fuzz/corpus.
# Exits non-zero on the first crash, leak or sanitizer report; the input that
# caused it is kept under build-fuzz/crashes/.
#   scripts/fuzz.sh [SECONDS] [HARNESS...]   (off obj ply stl photo scene)
#   MORPHOTEX_FUZZ_RUNS=N: at most N inputs per harness from a fixed seed, so
#   that a short run (the test command's) explores the same inputs each time
#   and a change, not luck, decides whether it passes
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-600}"
shift || true
harnesses=("$@")
((${#harnesses[@]})) || harnesses=(off obj ply stl photo scene)

build="${MORPHOTEX_FUZZ_BUILD:-$root/build-fuzz}" # another folder lets a long run go on beside a short one
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMORPHOTEX_BUILD_FUZZERS=ON -DMORPHOTEX_BUILD_TESTS=OFF -DMORPHOTEX_BUILD_BENCH=OFF \
  -DMORPHOTEX_BUILD_VIEWER=OFF >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build" --parallel "$(nproc)" --target "${targets[@]}"

mkdir -p "$build/crashes"
bounded=()
[[ -n "${MORPHOTEX_FUZZ_RUNS:-}" ]] && bounded=(-runs="$MORPHOTEX_FUZZ_RUNS" -seed=1)
for h in "${harnesses[@]}"; do
  corpus="$build/corpus/$h"
  mkdir -p "$corpus"
  cp -n "$root/tests/fuzz/corpus/$h/"* "$corpus/"
  echo "fuzz: $h for ${seconds}s"
  # rss_limit: a decoder that reserves gigabytes for a tiny file is a finding too.
  "$build/tests/fuzz/fuzz_$h" "$corpus" "${bounded[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 \
    -timeout=20 -artifact_prefix="$build/crashes/$h-" -print_final_stats=1 2>"$build/$h.log" ||
    { tail -40 "$build/$h.log"; echo "fuzz: $h FAILED (input in $build/crashes/)"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$h.log" | tr '\n' ' '
  echo
done
echo "fuzz: ${#harnesses[@]} harnesses, ${seconds}s each, 0 crashes"
