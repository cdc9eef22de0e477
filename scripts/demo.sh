#!/usr/bin/env bash
# The main job: installs what is missing, builds rag6d, and runs its demo (the whole pipeline on the
# built-in objects, about 10 minutes on 2 cores). Extra arguments go to `rag6d demo`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
"${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d" demo "$@"
