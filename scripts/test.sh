#!/usr/bin/env bash
# The README's test command (and CI's): installs, fetches the real assets,
# builds, runs the core, io and command-line tests again under AddressSanitizer
# + UndefinedBehaviorSanitizer, runs each fuzz harness briefly, installs the
# Khronos glTF validator (npm), and runs every
# test of the Release build.
#   MORPHOTEX_FUZZ_RUNS (default 20000): inputs per fuzz harness, from a fixed
#   seed; MORPHOTEX_FUZZ_SECONDS (default 60) caps each; 0 seconds skips fuzzing
#   MORPHOTEX_SKIP_SANITIZERS=1: skips the sanitizer build (a quick local run)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/fetch-assets.sh"

# The Khronos glTF validator, from the npm registry, for the test that result.glb passes it.
if ! command -v npm >/dev/null; then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends nodejs npm
fi
mkdir -p "$root/build/gltf-validator"
cp "$root/tests/gltf/package.json" "$root/build/gltf-validator/package.json"
npm install --prefix "$root/build/gltf-validator" --no-audit --no-fund --loglevel=error >/dev/null
export MORPHOTEX_REQUIRE_VALIDATOR=1

if [[ "${MORPHOTEX_SKIP_SANITIZERS:-0}" != 1 ]]; then
  echo "test: core, io and command-line tests under ASan + UBSan (build-asan/)"
  cmake -S "$root" -B "$root/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMORPHOTEX_SANITIZE=ON \
    -DMORPHOTEX_BUILD_VIEWER=OFF -DMORPHOTEX_BUILD_BENCH=OFF >/dev/null
  cmake --build "$root/build-asan" --parallel "$(nproc)" --target core_tests io_tests cli_tests morphotex
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  for suite in core_tests io_tests cli_tests; do
    MORPHOTEX_BIN="$root/build-asan/src/cli/morphotex" "$root/build-asan/tests/$suite" --gtest_brief=1
  done
  unset ASAN_OPTIONS UBSAN_OPTIONS
fi

seconds="${MORPHOTEX_FUZZ_SECONDS:-60}"
if [[ "$seconds" != 0 ]]; then
  MORPHOTEX_FUZZ_RUNS="${MORPHOTEX_FUZZ_RUNS:-20000}" "$root/scripts/fuzz.sh" "$seconds"
fi

cd "$root/build"
export MORPHOTEX_REQUIRE_ASSETS=1 # the demo tests fail, not skip, without the assets
ctest --output-on-failure -j "$(nproc)" --timeout 600
