#!/usr/bin/env bash
# Builds everything and runs the whole test suite (ctest). This is the README's test command.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh" --tests
"$root/scripts/build.sh" "$@"
build="${RAG6D_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
