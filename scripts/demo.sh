#!/usr/bin/env bash
# The main job: installs what is missing, builds the rag6d program, and runs its demo (the whole
# pipeline on the built-in objects, fine-tuning the demo checkpoint of configs/demo/: about 4
# minutes on 2 cores after the build). Extra arguments go to `rag6d demo` (e.g. --from-scratch).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
start=$(date +%s)
"$root/scripts/install-deps.sh"
build="${RAG6D_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${RAG6D_BUILD_TYPE:-Release}" >/dev/null
cmake --build "$build" -j"$(nproc)" --target rag6d  # the program alone: the tests and benchmarks are not needed
built=$(date +%s)
"$build/apps/rag6d" demo "$@"
end=$(date +%s)
echo "scripts/demo.sh: finished in $((end - start)) s (install and build $((built - start)) s, demo $((end - built)) s)"
