#!/usr/bin/env bash
# The ground-truth deformation table of docs/accuracy.md, stamped with the
# commit and the date it was measured on: CGAL's cow, camel and homer posed
# by a bend, a twist, a taper and a growth, solved from P true features
# (default 24), every mode, with and without the outline term.
#   scripts/accuracy.sh [P ...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/fetch-assets.sh" >/dev/null
bin="$root/build/bench/morphotex_deformation_accuracy"
[[ -x "$bin" ]] || { echo "accuracy: build first (scripts/setup.sh)" >&2; exit 2; }
commit=$(git -C "$root" rev-parse --short HEAD)
git -C "$root" diff --quiet HEAD -- src bench || commit="$commit (with local changes)"
for p in "${@:-24}"; do
  echo "Measured by \`scripts/accuracy.sh $p\` at commit $commit, $(date -u +%Y-%m-%d), on"
  echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores."
  echo
  "$bin" "$p"
  echo
done
