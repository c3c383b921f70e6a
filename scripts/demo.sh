#!/usr/bin/env bash
# The first command of the README: installs what is missing, builds, writes the
# generated default scene (a bent tube and a photo of it in another pose) and
# solves it. Prints where the result and its picture are.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
bin="$root/build/src/cli/morphotex"
demo="$root/build/demo"
mkdir -p "$demo"
"$bin" demo "$demo/scene"
"$bin" solve "$demo/scene/scene.json" --out "$demo/result"
echo "result: $demo/result/result.obj (open it in MeshLab or Blender)"
echo "picture: $demo/result/preview.png (photo | input mesh | result seen as the photo | result from the side)"
