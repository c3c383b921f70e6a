#!/usr/bin/env bash
# Frame time of the viewer's render loop (median and 99th percentile) while
# the solver runs without end, and idle, on the 30 k vertex lion, under Xvfb
# with Mesa's software renderer; the upload time of a snapshot; and the time
# the scene takes to settle in the viewer (settle_ms) beside the command
# line's solve of the same scene on the one thread the viewer gives its solver.
# Usage: scripts/bench-viewer.sh [frames] [subdivisions]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/fetch-assets.sh" >/dev/null
out=$(mktemp -d)
# $2: subdivisions of the lion (1: 29,920 vertices; 3: 476,305)
"$root/build/bench/morphotex_make_lion_scene" "$root/assets/fetched/cgal/lion.off" "$out" "${2:-1}" >/dev/null
xvfb-run -a -s "-screen 0 1600x900x24" "$root/build/src/cli/morphotex" view "$out/scene.json" --benchmark-frames "${1:-300}"
"$root/build/src/cli/morphotex" solve "$out/scene.json" --out "$out/cli" --no-preview --threads 1 |
  awk '/^iteration/ { for (i = 1; i < NF; i++) if ($(i + 1) == "ms") { total += $i; break } }
       END { printf "command line, 1 thread: %.0f ms to settle\n", total }'
rm -rf "$out"
