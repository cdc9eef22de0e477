#!/usr/bin/env bash
# Installs the Debian packages rag6d builds against; only what is missing, quiet when all is there.
# --tests adds what the test suite needs beyond the build: headless Chromium (the report test
# opens `rag6d report`'s page in it).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev          # core kernels (GEMM through Eigen::Map)
  libopencv-dev          # PnP, image I/O, drawing, augmentation
  libassimp-dev          # mesh formats (PLY, OBJ, ...)
  libtinygltf-dev        # glTF / GLB meshes
  libmeshoptimizer-dev   # mesh simplification (the training crops' ground-truth renders)
  libosmesa6-dev         # offscreen OpenGL renderer
  nlohmann-json3-dev     # configs, BOP JSON, safetensors headers
  catch2                 # unit tests (v2)
  pybind11-dev python3-dev python3-numpy  # the Python module (python/), for /usr/bin/python3
  libopenmpi-dev openmpi-bin  # optional: data-parallel training (mpirun -np K rag6d train)
  python3-torch python3-numpy # the PyTorch twin's parity tests (tools/rag6d_twin; skipped without)
)

if [ "${1:-}" = "--tests" ]; then packages+=(chromium); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
