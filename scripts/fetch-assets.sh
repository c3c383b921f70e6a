#!/usr/bin/env bash
# Fetches the real third-party data the benchmarks and demos use, from Debian's
# packages, into assets/fetched/ (git-ignored). Nothing fetched is committed;
# assets/SOURCES.md records where each file comes from and its licence.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dest="$root/assets/fetched"
cache="$dest/.debs"
mkdir -p "$dest/cgal" "$cache"

fetch_deb() { # package -> path of its .deb in the cache
  local pkg="$1"
  local deb
  deb=$(ls "$cache"/"${pkg}"_*.deb 2>/dev/null | head -n1 || true)
  if [[ -z "$deb" ]]; then
    (cd "$cache" && apt-get download "$pkg" >/dev/null 2>&1) || {
      apt-get update -qq >/dev/null 2>&1 || true
      (cd "$cache" && apt-get download "$pkg" >/dev/null)
    }
    deb=$(ls "$cache"/"${pkg}"_*.deb | head -n1)
  fi
  echo "$deb"
}

cgal_meshes=(lion cow camel elephant man bull cylinder homer)
need=0
for m in "${cgal_meshes[@]}"; do [[ -f "$dest/cgal/$m.off" ]] || need=1; done
if [[ $need == 1 ]]; then
  echo "fetch-assets: libcgal-demo (CGAL's data.tar.gz)"
  deb=$(fetch_deb libcgal-demo)
  tmp=$(mktemp -d)
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" ./usr/share/doc/libcgal-dev/data.tar.gz
  members=()
  for m in "${cgal_meshes[@]}"; do members+=("data/meshes/$m.off"); done
  tar -xzf "$tmp/usr/share/doc/libcgal-dev/data.tar.gz" -C "$tmp" "${members[@]}"
  for m in "${cgal_meshes[@]}"; do mv "$tmp/data/meshes/$m.off" "$dest/cgal/$m.off"; done
  rm -rf "$tmp"
fi
# Photographic cut-outs with an alpha silhouette (tuxpaint-stamps-default).
stamps=(elephant.png bovines/bull.png bovines/cow.png camel/camel.png camel/dromedary.png cats/tiger_sumatran.png cats/lion-2.png)
need=0
for f in "${stamps[@]}"; do [[ -f "$dest/tuxpaint/$(basename "$f")" ]] || need=1; done
if [[ $need == 1 ]]; then
  echo "fetch-assets: tuxpaint-stamps-default (animal photos)"
  deb=$(fetch_deb tuxpaint-stamps-default)
  tmp=$(mktemp -d)
  members=()
  for f in "${stamps[@]}"; do members+=("./usr/share/tuxpaint/stamps/animals/mammals/$f"); done
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" "${members[@]}"
  mkdir -p "$dest/tuxpaint"
  for f in "${stamps[@]}"; do mv "$tmp/usr/share/tuxpaint/stamps/animals/mammals/$f" "$dest/tuxpaint/"; done
  rm -rf "$tmp"
fi

# Photos (python3-skimage's data folder).
photos=(coffee.png astronaut.png)
need=0
for f in "${photos[@]}"; do [[ -f "$dest/skimage/$f" ]] || need=1; done
if [[ $need == 1 ]]; then
  echo "fetch-assets: python3-skimage (photos)"
  deb=$(fetch_deb python3-skimage)
  tmp=$(mktemp -d)
  members=()
  for f in "${photos[@]}"; do members+=("./usr/lib/python3/dist-packages/skimage/data/$f"); done
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" "${members[@]}"
  mkdir -p "$dest/skimage"
  for f in "${photos[@]}"; do mv "$tmp/usr/lib/python3/dist-packages/skimage/data/$f" "$dest/skimage/"; done
  rm -rf "$tmp"
fi
echo "fetch-assets: ready in $dest"
