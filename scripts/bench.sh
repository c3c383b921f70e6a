#!/usr/bin/env bash
# Runs the solver benchmark, one process per mesh size (so that peak memory is
# per size), and prints the markdown table of docs/benchmarks.md.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/fetch-assets.sh" >/dev/null
bin="$root/build/bench/morphotex_bench"
out=$(mktemp -d)
for size in 0 1 2 3 4; do
  "$bin" --benchmark_filter="BM_(FirstStep|Step|StepKeepingDistances)/$size(/|\$)" --benchmark_format=json >"$out/$size.json"
done
commit=$(git -C "$root" rev-parse --short HEAD)
git -C "$root" diff --quiet HEAD -- src bench || commit="$commit (with local changes)"
echo "Measured by \`scripts/bench.sh\` at commit $commit, $(date -u +%Y-%m-%d), on $(lscpu | sed -n 's/^Model name: *//p' | head -1), one thread."
echo
python3 - "$out" <<'PY'
import json, sys, glob, os
rows = {}
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    for b in json.load(open(path))["benchmarks"]:
        name = b["name"]
        kind = "first" if name.startswith("BM_FirstStep/") else ("kept" if name.startswith("BM_StepKeepingDistances/") else "later")
        rows.setdefault(int(b["N"]), {})[kind] = b
print("| vertices | step | geodesic ms | cameras ms | deform ms | alternation ms | visibility ms | peak MiB |")
print("|---:|---|---:|---:|---:|---:|---:|---:|")
for n in sorted(rows):
    for kind in ("first", "later", "kept"):
        b = rows[n].get(kind)
        if not b: continue
        print(f"| {n:,} | {kind} | {b['geodesic_ms']:.1f} | {b['cameras_ms']:.1f} | {b['deform_ms']:.1f} | "
              f"{b['alternation_ms']:.1f} | {b['visibility_ms']:.1f} | {b['peak_MiB']:.0f} |")
PY
rm -rf "$out"
