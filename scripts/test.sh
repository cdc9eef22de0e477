#!/usr/bin/env bash
# Builds everything and runs the whole test suite (ctest). This is the README's test command.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" "$@"
build="${RAG6D_BUILD_DIR:-$root/build}"
# Two test programs run at once on every core, so idle OpenMP threads must sleep, not spin.
OMP_WAIT_POLICY=passive ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
