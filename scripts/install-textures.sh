#!/usr/bin/env bash
# Installs DFSG-free Debian packages with photographs and textures and collects a few hundred of their
# images into one folder of JPEGs (at most 1024 px) for `rag6d synth --textures DIR`.
# Usage: scripts/install-textures.sh [DIR]   (default: data/textures below the repository)
# The packages and their licences: docs/synthetic-data.md; per image: DIR/SOURCES.tsv.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/data/textures}"
packages=(ukui-wallpapers mate-backgrounds gnome-backgrounds mypaint-data-extras ufoai-textures
          openarena-081-textures python3-pil)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi
/usr/bin/python3 "$root/scripts/collect_textures.py" "$out"
