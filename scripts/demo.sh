#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, solves the
# generated default scene (a capsule, and a photo of it bent by 60 degrees)
# from the command line, and opens the viewer on it. With no display it falls
# back to the viewer's scripted capture under Xvfb and prints where the picture is.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
bin="$root/build/src/cli/morphotex"
demo="$root/build/demo"
mkdir -p "$demo"
"$bin" demo "$demo/scene"
"$bin" solve "$demo/scene/scene.json" --out "$demo/result"
echo "result: $demo/result/result.obj (open it in MeshLab or Blender); preview: $demo/result/preview.png"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]] && "$bin" view "$demo/scene/scene.json"; then
  exit 0
fi
echo "no display: scripted capture under Xvfb"
xvfb-run -a -s "-screen 0 1600x900x24" "$bin" view "$demo/scene/scene.json" --solve \
  --screenshot "$demo/morphotex-default.png" --size 1280x800 --view global
echo "picture: $demo/morphotex-default.png"
