#!/usr/bin/env bash
# The main job: builds rag6d and runs it. Until the demo command lands this prints `rag6d --help`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
"${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d" --help
