#!/usr/bin/env bash
# CPU share of an idle viewer: opens a demo scene under Xvfb, lets the solver
# converge, then reads the process's CPU time over a quiet interval.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
scene="${1:-$root/examples/elephant.json}"
settle="${2:-20}"
window="${3:-10}"
xvfb-run -a -s "-screen 0 1280x720x24" "${MORPHOTEX_BIN:-$root/build/src/cli/morphotex}" view "$scene" >/dev/null 2>&1 &
runner=$!
sleep "$settle"
pid=$(pgrep -n -f " view $scene" || true)
if [ -z "$pid" ]; then echo "the viewer did not start" >&2; kill $runner 2>/dev/null; exit 1; fi
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
hz=$(getconf CLK_TCK)
before=$(ticks "$pid"); sleep "$window"; after=$(ticks "$pid")
kill "$pid" 2>/dev/null || true
wait $runner 2>/dev/null || true
python3 -c "print(f'idle viewer: {100.0 * ($after - $before) / $hz / $window:.1f} % of a core over $window s')"
