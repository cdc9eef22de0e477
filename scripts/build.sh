#!/usr/bin/env bash
# Installs missing dependencies, configures (Release, -O3 -march=native) and builds into build/.
# Extra arguments are passed to cmake at configure time, e.g. -DRAG6D_PORTABLE=ON.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
build="${RAG6D_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${RAG6D_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
