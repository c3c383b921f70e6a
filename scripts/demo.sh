#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, fetches the
# demo assets, solves the elephant demo (examples/elephant.json) from the
# command line and opens the viewer on it. Without the assets (no access to
# Debian's archive) it uses the generated default scene instead. With no
# display it falls back to the viewer's scripted capture under Xvfb and
# prints where the picture is.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh" morphotex # only what the demo runs: the tests build with ./scripts/test.sh
bin="$root/build/src/cli/morphotex"
demo="$root/build/demo"
mkdir -p "$demo"
scene="$root/examples/elephant.json"
if ! "$root/scripts/fetch-assets.sh"; then
  echo "demo: the assets could not be fetched; using the generated default scene"
  "$bin" demo "$demo/scene"
  scene="$demo/scene/scene.json"
fi
"$bin" solve "$scene" --out "$demo/result"
echo "result: $demo/result/result.obj (open it in MeshLab or Blender); preview: $demo/result/preview.png"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]] && "$bin" view "$scene"; then
  exit 0
fi
echo "no display: scripted capture under Xvfb"
xvfb-run -a -s "-screen 0 1600x900x24" "$bin" view "$scene" --solve \
  --screenshot "$demo/morphotex-demo.png" --size 1280x800 --view global
echo "picture: $demo/morphotex-demo.png"
