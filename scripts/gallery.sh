#!/usr/bin/env bash
# Regenerates the README's pictures from the project's own output.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/build/src/cli/morphotex"
tmp=$(mktemp -d)
"$bin" demo "$tmp/scene" >/dev/null
"$bin" solve "$tmp/scene/scene.json" --out "$tmp/result" >/dev/null
"$bin" solve "$tmp/scene/scene.json" --out "$tmp/texture-only" --no-deform >/dev/null
cp "$tmp/result/preview.png" "$root/docs/images/default-scene.png"
cp "$tmp/texture-only/preview.png" "$root/docs/images/default-scene-texture-only.png"
run="xvfb-run -a -s '-screen 0 1600x900x24' $bin view $tmp/scene/scene.json --solve --size 960x600"
eval "$run --view global --screenshot $root/docs/images/viewer-global.png" >/dev/null
eval "$run --view back --screenshot $root/docs/images/viewer-back.png" >/dev/null
rm -rf "$tmp"
echo "pictures in docs/images/"
