#!/usr/bin/env bash
# The README's test command (and CI's): installs, fetches the real assets,
# builds, and runs every test.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/fetch-assets.sh"
cd "$root/build"
export MORPHOTEX_REQUIRE_ASSETS=1 # the demo tests fail, not skip, without the assets
ctest --output-on-failure -j "$(nproc)" --timeout 600
