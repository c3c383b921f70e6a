#!/usr/bin/env bash
# Frame time of the viewer's render loop (median and 99th percentile) while
# the solver runs without end, and idle, on the 30 k vertex lion, under Xvfb
# with Mesa's software renderer; and the upload time of a snapshot.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/fetch-assets.sh" >/dev/null
out=$(mktemp -d)
"$root/build/bench/morphotex_make_lion_scene" "$root/assets/fetched/cgal/lion.off" "$out" 1 >/dev/null
xvfb-run -a -s "-screen 0 1600x900x24" "$root/build/src/cli/morphotex" view "$out/scene.json" --benchmark-frames "${1:-300}"
rm -rf "$out"
