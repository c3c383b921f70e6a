#!/usr/bin/env bash
# Renders a landmarks file for checking by eye: photo and mesh side by side,
# zoomed, on a 10-pixel grid, each landmark numbered in both.
#   tools/landmark-sheet.sh LANDMARKS OUT.png [ZOOM]
set -euo pipefail
spec=$1 out=$2 zoom=${3:-4}
tool=${MORPHOTEX_LANDMARKS:-build/tools/morphotex_landmarks}
labels=()
n=0
while read -r px py rx ry; do
  read -r lx ly mx my < <(awk -v a="$px" -v b="$py" -v c="$rx" -v d="$ry" \
    'BEGIN { printf "%d %d %d %d\n", a + 6, b - 4, c + 6, d - 4 }')
  labels+=(-annotate "+$lx+$ly" "$n" -annotate "+$mx+$my" "$n")
  n=$((n + 1))
done < <("$tool" render "$spec" "$out" --zoom "$zoom")
convert "$out" -fill yellow -stroke black -strokewidth 0.6 -pointsize 15 "${labels[@]}" "$out"
