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

# extract_files PACKAGE FOLDER_IN_PACKAGE DEST_SUBFOLDER FILE...: copies the
# files (paths below the package's folder) into assets/fetched/DEST_SUBFOLDER,
# downloading the package only when one of them is missing.
extract_files() {
  local pkg="$1" folder="$2" sub="$3"
  shift 3
  local f need=0
  for f in "$@"; do [[ -f "$dest/$sub/$(basename "$f")" ]] || need=1; done
  [[ $need == 1 ]] || return 0
  echo "fetch-assets: $pkg"
  local deb tmp members=()
  deb=$(fetch_deb "$pkg")
  tmp=$(mktemp -d)
  for f in "$@"; do members+=(".$folder/$f"); done
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" "${members[@]}"
  mkdir -p "$dest/$sub"
  for f in "$@"; do mv "$tmp$folder/$f" "$dest/$sub/"; done
  rm -rf "$tmp"
}

# Photographic cut-outs with an alpha silhouette, and photos.
extract_files tuxpaint-stamps-default /usr/share/tuxpaint/stamps/animals/mammals tuxpaint \
  elephant.png bovines/bull.png bovines/cow.png camel/camel.png camel/dromedary.png cats/tiger_sumatran.png cats/lion-2.png
extract_files python3-skimage /usr/lib/python3/dist-packages/skimage/data skimage coffee.png astronaut.png
echo "fetch-assets: ready in $dest"
