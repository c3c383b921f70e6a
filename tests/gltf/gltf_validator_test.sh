#!/usr/bin/env bash
# result.glb (solve --glb) on the generated default scene, on a photo
# without alpha, with --fill and on a scene of two photos (both on one atlas) passes the Khronos glTF validator with no error and no warning.
# Needs the validator in $GLTF_VALIDATOR (a folder with node_modules/gltf-validator,
# installed by scripts/test.sh); without it the test is skipped (exit 77),
# unless MORPHOTEX_REQUIRE_VALIDATOR=1.
set -euo pipefail
bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
validator="${GLTF_VALIDATOR:-}"
if [[ -z "$validator" || ! -d "$validator/node_modules/gltf-validator" ]] || ! command -v node >/dev/null; then
  echo "gltf-validator not installed (scripts/test.sh installs it into build/gltf-validator)"
  [[ "${MORPHOTEX_REQUIRE_VALIDATOR:-0}" == 1 ]] && exit 1
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" demo "$work/scene" >/dev/null
"$bin" solve "$work/scene/scene.json" --out "$work/result" --glb --iterations 3 --no-preview >/dev/null
"$bin" solve "$work/scene/scene.json" --out "$work/texture-only" --glb --no-deform --no-preview >/dev/null
"$bin" solve "$work/scene/scene.json" --out "$work/filled" --glb --fill --iterations 3 --no-preview >/dev/null
# Two photos: the scene's photo, and a copy of it with every other feature.
cp "$work/scene/photo.png" "$work/scene/again.png"
node -e '
const fs = require("fs"), s = JSON.parse(fs.readFileSync(process.argv[1]));
const two = {mesh: s.mesh, photos: [{image: s.image, features: s.features},
             {image: "again.png", features: s.features.filter((f, i) => i % 2 == 0)}]};
fs.writeFileSync(process.argv[2], JSON.stringify(two));' "$work/scene/scene.json" "$work/scene/two.json"
"$bin" solve "$work/scene/two.json" --out "$work/two" --glb --iterations 3 --no-preview >/dev/null
cp "$here/validate.mjs" "$validator/validate.mjs"
node "$validator/validate.mjs" "$work/result/result.glb" "$work/texture-only/result.glb" "$work/filled/result.glb" "$work/two/result.glb"
