#!/usr/bin/env bash
# Demonstrates crash safety on the built-in objects (docs/reliability.md):
#  (a) `rag6d train` is killed with SIGKILL at random moments, ROUNDS times; after each kill the
#      checkpoint must be complete (safetensors structure, step metadata) and `--resume` must load it
#      and advance the step; a last resume runs to train.steps and the log has every step once.
#  (b) `rag6d synth` is killed mid-run ROUNDS times; after each kill `rag6d check` must find the
#      split valid (every listed image has its rgb, depth and mask files); the rerun completes it.
#   scripts/crash_safety.sh [ROUNDS]      (default 5; uses build/apps/rag6d, RAG6D_BUILD_DIR to change)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rounds="${1:-5}"
rag6d="${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d"
[ -x "$rag6d" ] || { echo "crash_safety: $rag6d not found: build first (scripts/build.sh)"; exit 1; }
work="$(mktemp -d /tmp/rag6d_crash_safety.XXXXXX)"
trap 'rm -rf "$work"' EXIT
run() { "$rag6d" --quiet --threads 1 "$@"; }

# Kills "$@" with SIGKILL after a random 0.5 .. max_ms ms.
run_and_kill() {
  local max_ms="$1"
  shift
  "$rag6d" --quiet --threads 1 "$@" >"$work/killed.log" 2>&1 &
  local pid=$!
  local ms=$((500 + RANDOM % (max_ms - 500)))
  sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  echo "$ms"
}

# The step of a checkpoint after checking that the file is a complete safetensors file
# (header length, JSON header, tensors tiling the data to the last byte); -1 when there is none.
checkpoint_step() {
  python3 - "$1" <<'PY'
import json, os, struct, sys
path = sys.argv[1]
if not os.path.exists(path):
    print(-1); sys.exit(0)
with open(path, "rb") as f:
    blob = f.read()
n = struct.unpack("<Q", blob[:8])[0]
header = json.loads(blob[8:8 + n])
end = max([v["data_offsets"][1] for k, v in header.items() if k != "__metadata__"] + [0])
assert 8 + n + end == len(blob), f"{path}: {len(blob)} bytes, the header describes {8 + n + end}"
assert header["__metadata__"]["format"] == "rag6d-checkpoint-1", f"{path}: not a checkpoint"
print(int(header["__metadata__"]["step"]))
PY
}

echo "== setup in $work: built-in objects, a small train split, the tiny network's knowledge bases"
run objects --out "$work/data" --resolution 8 >/dev/null
run synth --models "$work/data/models" --out "$work/data" --scenes 2 --images 3 --width 160 --height 120 \
  --objects-per-image 3 >/dev/null
steps=$((rounds * 6 + 10))
python3 - "$root/configs/tiny.json" "$work/run.json" "$steps" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["dataset"] = {"root": "data", "min_px_count_visib": 100}
c["kb"].update({"out": "kb", "points": 64})
c["train"] = {"out": "run", "batch": 2, "steps": int(sys.argv[3]), "n_pos": 32, "n_neg": 32, "checkpoint_every": 2,
              "log_every": 1, "workers": 1, "lr": 1e-3, "warmup_steps": 1}
json.dump(c, open(sys.argv[2], "w"), indent=1)
PY
run kb --config "$work/run.json" >/dev/null
checkpoint="$work/run/checkpoint.safetensors"

echo "== (a) rag6d train: $rounds random SIGKILLs, then --resume (train.steps $steps, checkpoint every 2 steps)"
previous=-1
for round in $(seq 1 "$rounds"); do
  resume=()
  [ -e "$checkpoint" ] && resume=(--resume)
  ms="$(run_and_kill 6000 train --config "$work/run.json" "${resume[@]}")"
  step="$(checkpoint_step "$checkpoint")"
  temporaries="$(find "$work/run" -name '*.tmp.*' 2>/dev/null | wc -l)"
  echo "  round $round: killed after ${ms} ms; checkpoint step $step (complete), $temporaries interrupted temporaries"
  if [ "$step" -ge 0 ] && [ "$step" -lt "$previous" ]; then echo "crash_safety: the checkpoint went back"; exit 1; fi
  previous="$step"
done
[ "$previous" -ge 0 ] || { echo "crash_safety: no checkpoint after $rounds rounds (the kills came too early)"; exit 1; }
out="$(run train --config "$work/run.json" --resume)"
echo "  final resume: $out"
case "$out" in "trained steps $previous..$steps "*) ;; *) echo "crash_safety: the resume did not continue at step $previous"; exit 1 ;; esac
[ "$(checkpoint_step "$checkpoint")" -eq "$steps" ] || { echo "crash_safety: the final checkpoint is not at step $steps"; exit 1; }
python3 - "$work/run/log.jsonl" "$steps" <<'PY'
import json, sys
steps = [json.loads(l)["step"] for l in open(sys.argv[1]) if '"loss"' in l]
assert steps == list(range(int(sys.argv[2]))), f"log steps {steps}"
print(f"  log.jsonl: steps 0..{len(steps) - 1}, each once")
PY
[ -z "$(find "$work/run" -name '*.tmp.*')" ] || { echo "crash_safety: temporaries left in the run folder"; exit 1; }

echo "== (b) rag6d synth: $rounds random SIGKILLs mid-run, rag6d check after each, then the rerun completes"
synth=(synth --models "$work/data/models" --out "$work/synth" --scenes 40 --images 4 --width 320 --height 240
  --objects-per-image 3)
for round in $(seq 1 "$rounds"); do
  ms="$(run_and_kill 3000 "${synth[@]}")"
  scenes="$(find "$work/synth/train" -mindepth 1 -maxdepth 1 -name '[0-9]*' 2>/dev/null | wc -l)"
  partial="$(find "$work/synth/train" -mindepth 1 -maxdepth 1 -name '.*partial' 2>/dev/null | wc -l)"
  check="(no split yet)"
  if [ -d "$work/synth/train" ] && ! check="$(run check --dataset "$work/synth" 2>&1)"; then
    echo "$check"
    echo "crash_safety: the killed synth left an invalid dataset"
    exit 1
  fi
  echo "  round $round: killed after ${ms} ms; $scenes complete scenes, $partial partial (hidden); check: $check"
done
run "${synth[@]}"
run check --dataset "$work/synth"
echo "crash_safety: all checks passed"
