#!/usr/bin/env bash
# result.glb (solve --glb) on the generated default scene and on a photo
# without alpha passes the Khronos glTF validator with no error and no warning.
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
cp "$here/validate.mjs" "$validator/validate.mjs"
node "$validator/validate.mjs" "$work/result/result.glb" "$work/texture-only/result.glb"
