#!/usr/bin/env bash
# Opens morphotex's exports as a Blender user does: solves a scene with
# `morphotex solve --glb`, imports result.obj and result.glb into Debian's
# Blender headless (tools/blender_render.py) and renders both side by side.
#   scripts/blender-check.sh [SCENE.json] [OUT.png] [SOLVE FLAGS...]   (e.g. --fill)
# Skips (exit 0, says so) where blender is not installed: apt-get install
# blender python3-numpy (its glTF importer needs numpy).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
scene="${1:-$root/examples/elephant.json}"
picture="${2:-$root/build/blender-check.png}"
extra=("${@:3}")
if ! command -v blender >/dev/null; then
  echo "blender-check: skipped, blender is not installed (sudo apt-get install blender python3-numpy)"
  exit 0
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$root/build/src/cli/morphotex" solve "$scene" --out "$out/result" --glb --no-preview "${extra[@]}" >/dev/null
blender -b --factory-startup --python "$root/tools/blender_render.py" -- "$picture" \
  "$out/result/report.json" "$out/result/result.obj" "$out/result/result.glb" 2>&1 | grep -E "^(result\.|wrote |Error|Traceback)|SystemExit" || true
test -s "$picture" || { echo "blender-check: no picture was rendered" >&2; exit 1; }
echo "blender-check: $picture"
