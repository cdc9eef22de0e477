#!/usr/bin/env bash
# Remakes configs/demo/checkpoint.safetensors, log.jsonl and synth_options.json (what its data was
# rendered with; the demo says when today's synth differs), the starting point of
# `rag6d demo` (docs/design-decisions.md): the demo's data (24 scenes x 50 training images, which
# the demo renders again) and `rag6d train` with configs/demo/run.json for STEPS steps (default: the
# shipped checkpoint's) on one thread.
# Usage: scripts/make-demo-checkpoint.sh WORK_DIR [STEPS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rag6d="${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d"
work="${1:?usage: scripts/make-demo-checkpoint.sh WORK_DIR [STEPS]}"
steps="${2:-$(sed -n 's/.*"steps": *\([0-9]*\).*/\1/p' "$root/configs/demo/README.md" | head -1)}"
mkdir -p "$work"
cd "$work"
"$rag6d" --threads 1 objects --out data --resolution 24
"$rag6d" --threads 1 synth --models data/models --out data --scenes 24 --images 50 --width 320 --height 240
sed "s/\"steps\": 100000/\"steps\": $steps/" "$root/configs/demo/run.json" > run.json
"$rag6d" --threads 1 train --config run.json
cp run/checkpoint.safetensors run/log.jsonl "$root/configs/demo/"
cp data/train/synth_options.json "$root/configs/demo/"
echo "wrote $root/configs/demo/checkpoint.safetensors ($steps steps), log.jsonl and synth_options.json"
