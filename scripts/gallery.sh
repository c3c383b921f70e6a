#!/usr/bin/env bash
# Regenerates the README's pictures and demo table from the project's own
# output: the viewer window on the elephant; for each demo in examples/, the
# input photo, the texture-only result (--no-deform) and the textured-and-
# deformed result as the photo sees them, and the result turned about the
# vertical, by the viewer's scripted capture; then N, P, iterations and
# milliseconds per iteration (Google Benchmark) and the reprojection errors
# (report.json), next to the paper's Table 1. Needs the build (scripts/setup.sh).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/build/src/cli/morphotex"
out="$root/docs/images"
command -v import >/dev/null || { # import: ImageMagick itself (a convert alone may be another program)
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends imagemagick
}
"$root/scripts/fetch-assets.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
capture() { xvfb-run -a -s "-screen 0 1600x900x24" "$bin" view "$@" --size 420x360 >/dev/null; }

# The generated default scene (the README's command-line preview).
"$bin" demo "$tmp/scene" >/dev/null
"$bin" solve "$tmp/scene/scene.json" --out "$tmp/result" >/dev/null
"$bin" solve "$tmp/scene/scene.json" --out "$tmp/texture-only" --no-deform >/dev/null
cp "$tmp/result/preview.png" "$out/default-scene.png"
cp "$tmp/texture-only/preview.png" "$out/default-scene-texture-only.png"

# The whole viewer window on the elephant demo, once the solver has converged;
# opened by a relative name from the source folder, so that the status bar
# shows no path of this machine.
(cd "$root" && xvfb-run -a -s "-screen 0 1600x900x24" bash -c '
  "$1" view "$2" >/dev/null 2>&1 &
  sleep 10
  import -window root "$3"
  kill $!' _ "$bin" "examples/elephant.json" "$out/viewer.png")

# name | orbit degrees | elevation ("" keeps the photo's)
demos=("elephant -50 10" "bull -110 10" "camel -50 10" "bottle 50 25" "man -40 10")
for entry in "${demos[@]}"; do
  read -r name orbit elevation <<<"$entry"
  scene="$root/examples/$name.json"
  "$bin" solve "$scene" --out "$tmp/$name" --no-preview --fill >"$tmp/$name.log"
  "$bin" solve "$scene" --out "$tmp/$name-texture-only" --no-deform --no-preview >/dev/null
  "$bin" solve "$scene" --out "$tmp/$name-features-only" --silhouette 0 --no-preview >/dev/null
  photo=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print((s['photos'][0] if 'photos' in s else s)['image'])" "$scene")
  convert "$root/examples/$photo" -background '#292b30' -alpha remove -resize 420x360 -gravity center \
    -extent 420x360 "$tmp/$name-photo.png"
  capture "$scene" --no-deform --solve --view global --screenshot "$tmp/$name-texture-only.png"
  capture "$scene" --solve --view global --screenshot "$tmp/$name-deformed.png"
  capture "$scene" --solve --view global --orbit "$orbit" --elevation "$elevation" --screenshot "$tmp/$name-turned.png"
  convert "$tmp/$name-photo.png" "$tmp/$name-texture-only.png" "$tmp/$name-deformed.png" "$tmp/$name-turned.png" \
    +append "$out/demo-$name.png"
  echo "gallery: $name done"
done

# The table between the README's markers: timings from the Google Benchmark
# (one thread, the whole alternation to convergence), errors from report.json.
"$root/build/bench/morphotex_bench" --benchmark_filter=BM_DemoSolve --benchmark_format=json >"$tmp/bench.json"
table="$tmp/table.md"
{
  echo "| demo | N | P | iterations | first step | later steps, mean | whole solve | error, texture only | error, deformed |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  python3 - "$tmp" <<'PY'
import json, os, sys
tmp = sys.argv[1]
for b in json.load(open(os.path.join(tmp, "bench.json")))["benchmarks"]:
    name = b["label"]
    deformed = json.load(open(os.path.join(tmp, name, "report.json")))
    texture_only = json.load(open(os.path.join(tmp, name + "-texture-only", "report.json")))
    iterations = f"{b['iterations']:.0f}" + ("" if b["converged"] else " (not converged)")
    print(f"| {name} | {b['N']:,.0f} | {b['P']:.0f} | {iterations} | {b['first_ms']:.0f} ms | {b['later_ms']:.1f} ms "
          f"| {b['real_time']:.0f} ms | {texture_only['reprojection_error']['mean']:.1f} px "
          f"| {deformed['reprojection_error']['mean']:.1f} px |")
PY
  echo
  echo "The paper's Table 1, for comparison (seconds per iteration on its hardware):"
  echo
  echo "| model | N | P | iterations | per iteration |"
  echo "|---|---|---|---|---|"
  echo "| lion | 5,000 | 86 | 12 | 33.77 s |"
  echo "| halfman | 3,243 | 81 | 4 | 15.79 s |"
  echo "| bottle | 1,441 | 40 | 3 | 12.52 s |"
  echo "| woman | 4,865 | 70 | 4 | 15.24 s |"
  echo
  echo "Measured by \`scripts/gallery.sh\` at commit $(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- src || echo ' (with local changes)'),"
  echo "$(date -u +%Y-%m-%d) (Google Benchmark \`BM_DemoSolve\`, one thread) on"
  echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; errors are the mean distance, under the"
  echo "global camera, from each feature's point on the result to its pixel (\`report.json\`)."
  echo
  echo "The photo's outline: the silhouette IoU of the result seen by the global camera with the"
  echo "photo's subject (\`report.json\`'s \`silhouette_iou\`), texture only, deformed by the"
  echo "features alone (\`--outline 0\`) and deformed with the outline term (the default), the"
  echo "mean feature error and the iterations without and with it, and the height over the width"
  echo "of the result seen by the global camera against the subject's (its alpha's bounding box):"
  echo
  echo "| demo | IoU, texture only | IoU, features only | IoU, with outline | error, features only | error, with outline | iterations, features only | with outline | height / width: subject | features only | with outline |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
  python3 - "$tmp" "${demos[@]%% *}" <<'PY'
import json, os, subprocess, sys
tmp = sys.argv[1]
def report(folder):
    return json.load(open(os.path.join(tmp, folder, "report.json")))
def aspect(folder):
    """Height over width of the result's vertices seen by the global camera."""
    camera = report(folder)["global_camera"]
    xs, ys = [], []
    for line in open(os.path.join(tmp, folder, "result.obj")):
        if line.startswith("v "):
            p = [float(t) for t in line.split()[1:4]]
            xs.append(sum(m * q for m, q in zip(camera["M"][0], p)) + camera["c"][0])
            ys.append(sum(m * q for m, q in zip(camera["M"][1], p)) + camera["c"][1])
    return (max(ys) - min(ys)) / (max(xs) - min(xs))
def subject_aspect(folder):
    photo = os.path.join(tmp, folder, "photo.png")
    if not os.path.exists(photo): photo = os.path.join(tmp, folder, "photo0.png") # several photos: the first
    w, h = subprocess.run(["convert", photo, "-alpha", "extract", "-threshold", "50%",
                           "-trim", "-format", "%w %h", "info:"], capture_output=True, text=True, check=True).stdout.split()
    return float(h) / float(w)
def iterations(r):
    return f"{len(r['iterations'])}" + ("" if r["converged"] else " (limit)")
for name in sys.argv[2:]:
    outline, texture_only, plain = report(name), report(name + "-texture-only"), report(name + "-features-only")
    print(f"| {name} | {texture_only['silhouette_iou']:.3f} | {plain['silhouette_iou']:.3f} | {outline['silhouette_iou']:.3f} "
          f"| {plain['reprojection_error']['mean']:.1f} px | {outline['reprojection_error']['mean']:.1f} px "
          f"| {iterations(plain)} | {iterations(outline)} | {subject_aspect(name):.2f} "
          f"| {aspect(name + '-features-only'):.2f} | {aspect(name):.2f} |")
PY
  echo
  echo "What colours the surface (shares of the result's area, \`report.json\`'s \`textured_area\`,"
  echo "\`filled_area\` and \`untextured_area\` with \`--fill\`): the photos (a mirrored photo counts"
  echo "as one), the fill, nothing; and what one photo alone leaves bare:"
  echo
  echo "The seam columns: the mean colour difference across the edges between faces of two photos"
  echo "(0 to 1 per channel, \`report.json\`'s \`colour_levels\`), before and after the levelling; a mirror"
  echo "shares its photo's exposure, so its levels are the identity."
  echo
  echo "| demo | photos | textured by a photo | filled | untextured | untextured, first photo alone without fill | seam difference, before | after |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
  python3 - "$tmp" "${demos[@]%% *}" <<'PY'
import json, os, sys
tmp = sys.argv[1]
for name in sys.argv[2:]:
    r = json.load(open(os.path.join(tmp, name, "report.json")))
    photos = len(r.get("photos", [])) or 1
    textured = r.get("textured_area", 1 - r["filled_area"] - r["untextured_area"]) # one photo: what is left
    first = r["photos"][0]["textured_area"] if "photos" in r else textured
    mirrors = sum(1 for p in r.get("photos", []) if "mirror_of" in p)
    label = f"{photos}" + (f" ({mirrors} mirrored)" if mirrors else "")
    levels = r.get("colour_levels")
    seams = (f"{levels['seam_difference_before']:.3f} | {levels['seam_difference_after']:.3f}" if levels
             else "— | —") # one photo: no seams
    print(f"| {name} | {label} | {100 * textured:.1f} % | {100 * r['filled_area']:.1f} % "
          f"| {100 * r['untextured_area']:.1f} % | {100 * (1 - first):.1f} % | {seams} |")
PY
} >"$table"
python3 - "$root/README.md" "$table" <<'PY'
import sys
readme, table = sys.argv[1], open(sys.argv[2]).read()
text = open(readme).read()
begin, end = "<!-- demo-table:begin -->\n", "<!-- demo-table:end -->"
i, j = text.index(begin) + len(begin), text.index(end)
open(readme, "w").write(text[:i] + table + text[j:])
PY
echo "pictures in docs/images/, table in README.md"
