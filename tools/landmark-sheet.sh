#!/usr/bin/env bash
# Renders a landmarks file for checking by eye: photo and mesh side by side,
# zoomed, on a 10-pixel grid, each landmark numbered in both.
#   tools/landmark-sheet.sh LANDMARKS OUT.png [ZOOM]
set -euo pipefail
spec=$1 out=$2 zoom=${3:-4}
tool=${MORPHOTEX_LANDMARKS:-build/tools/morphotex_landmarks}
"$tool" render "$spec" "$out" --zoom "$zoom"
width=$(( ($(identify -format %w "$out") - 8) / 2 ))
labels=()
n=0
while read -r name rx ry px py _; do
  labels+=(-annotate "+$(awk "BEGIN{print int($px*$zoom+6)}")+$(awk "BEGIN{print int($py*$zoom-4)}")" "$n"
           -annotate "+$(awk "BEGIN{print int($rx*$zoom+6+$width+8)}")+$(awk "BEGIN{print int($ry*$zoom-4)}")" "$n")
  n=$((n + 1))
done < <(sed 's/#.*//' "$spec" | awk 'NF >= 5 && $1 != "mesh" && $1 != "image" && $1 != "view" && $1 != "up" && $1 != "frame" && $1 != "param"')
convert "$out" -fill yellow -stroke black -strokewidth 0.6 -pointsize 15 "${labels[@]}" "$out"
