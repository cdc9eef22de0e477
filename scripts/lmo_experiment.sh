#!/usr/bin/env bash
# The end-to-end experiment of docs/results.md, run by hand (hours on 2 cores, not in CI):
# train RAG-6DPose and the SurfEmb ablation on `rag6d synth` renders of the 8 LM-O CAD models, then
# evaluate both on the 20 real LM-O test images of ../shared/data (GT boxes, MSSD and MSPD: there is
# one real depth image, so no VSD) and on a synthetic test split of the same objects (all three errors).
#   scripts/lmo_experiment.sh [OUT [MINUTES]]      default: lmo-experiment, 60 minutes of training
#                                                  (0: no training, only the evaluation of the checkpoints)
# Both trainings run side by side with one thread each. Rerunning resumes: finished synthetic scenes
# are kept, training continues from the checkpoints for another MINUTES (with LMO_FINISH_MINUTES,
# at constant lr again before its own decay).
#
# The levers of docs/results.md are set by the environment (all optional):
#   LMO_DATA=DIR        the synthetic LM-O dataset (default OUT/data): runs that differ only in training
#                       settings share one (its train split is rendered once)
#   LMO_SCENES, LMO_IMAGES  training scenes x images per scene (default 200 x 50 = 10,000 images)
#   LMO_SYNTH="..."     the `rag6d synth` scene options of both splits (default: $realistic below);
#                       LMO_SYNTH=plain renders the scenes of the first experiments (procedural textures,
#                       floating objects, default camera and lights)
#   LMO_TEXTURES=DIR    the photographs of scripts/install-textures.sh (default: installed on first use)
#   LMO_CONFIG=FILE     the run config of the RAG-6DPose variant (default configs/lmo-synth.json)
#   LMO_SET='{"train": {...}}'  a JSON object merged into that config (e.g. one augmentation switch)
#   LMO_VARIANTS="rag6d surfemb"  which networks to train and evaluate
#   LMO_FINISH_MINUTES=F  the last F of the MINUTES with the lr falling linearly to 0
#                       (scripts/finish_run.py; the runs' configs become OUT/VARIANT_finish.json)
# OUT/pids lists the training processes while they run (to pause them for a benchmark:
# kill -STOP $(cat OUT/pids), then kill -CONT).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mkdir -p "${1:-lmo-experiment}" && cd "${1:-lmo-experiment}" && pwd)"
minutes="${2:-60}"
phases="$(python3 - "$minutes" "${LMO_FINISH_MINUTES:-0}" <<'EOF'
import sys
try:
    m, f = map(float, sys.argv[1:])
except ValueError:
    sys.exit(f"lmo_experiment.sh: MINUTES ({sys.argv[1]}) and LMO_FINISH_MINUTES ({sys.argv[2]}) must be numbers")
if not 0 <= f <= m:
    sys.exit(f"lmo_experiment.sh: LMO_FINISH_MINUTES={f:g} is not within 0..MINUTES ({m:g})")
print(f"{m - f:g} {f:g}")
EOF
)"  # the constant-lr and the decay minutes
read -r constant finish <<< "$phases"
lmo="$(cd "${RAG6D_SHARED_DATA:-$root/../shared/data}/lmo" && pwd)"
rag6d="${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d"
[ -x "$rag6d" ] || "$root/scripts/build.sh"
data="${LMO_DATA:-$out/data}"
mkdir -p "$data" && data="$(cd "$data" && pwd)"
variants="${LMO_VARIANTS:-rag6d surfemb}"

# Synthetic training and test scenes of the real LM-O models at LM-O's camera (BOP's LM-O parameters:
# depth 346-1500 mm, elevation 0-90 degrees), photographs on the planes and distractors.
if [ "${LMO_SYNTH:-}" = plain ]; then
  scene_options=(--objects-per-image 6)
else
  textures="${LMO_TEXTURES:-$root/data/textures}"
  [ -d "$textures" ] || "$root/scripts/install-textures.sh" "$textures"
  distractors="$data/distractor_objects"  # the built-in procedural objects as distractor CAD models
  [ -f "$distractors/models/models_info.json" ] || "$rag6d" objects --out "$distractors"
  realistic="--objects-per-image 8 --textures $textures --distractor-models $distractors/models --distractors 20
    --camera-distance 346,1500 --elevation 5,89 --roll 45 --cluster 1.5 --walls 1 --resting 0.8
    --temperature 4000,12000"
  read -r -d '' -a scene_options <<< "${LMO_SYNTH:-$realistic}" || true
fi
"$rag6d" synth --models "$lmo/models" --out "$data" --scenes "${LMO_SCENES:-200}" --images "${LMO_IMAGES:-50}" \
  "${scene_options[@]}" --seed 1
"$rag6d" synth --models "$lmo/models" --out "$data" --split test --scenes 2 --images 10 "${scene_options[@]}" \
  --seed 99

# The RAG-6DPose config (LMO_CONFIG with LMO_SET merged, the dataset at LMO_DATA); the ablation
# differs in the variant and the run folder; the real-image configs differ in the dataset root (the
# same models, KB and checkpoints).
changes="${LMO_SET:-}"
python3 - "${LMO_CONFIG:-$root/configs/lmo-synth.json}" "${changes:-{\}}" "$data" "$lmo" "$out" <<'EOF'
import json, sys
base, changes, data, lmo, out = sys.argv[1:]
def merge(a, b):
    for k, v in b.items():
        a[k] = merge(a.get(k, {}), v) if isinstance(v, dict) and isinstance(a.get(k), dict) else v
    return a
config = merge(json.load(open(base)), json.loads(changes))
config["dataset"]["root"] = data
for variant in ("rag6d", "surfemb"):
    c = json.loads(json.dumps(config))
    c["model"]["variant"] = variant
    c["train"]["out"] = f"run_{variant}"
    if variant == "surfemb":  # the ablation has no retrieval to supervise
        c["train"].pop("retrieval_weight", None)
    json.dump(c, open(f"{out}/{variant}.json", "w"), indent=2)
    c["dataset"]["root"] = lmo
    json.dump(c, open(f"{out}/{variant}_real.json", "w"), indent=2)
EOF
"$rag6d" kb --config "$out/rag6d.json"

# train_variants MINUTES CONFIG_SUFFIX: every variant side by side, one thread each.
train_variants() {
  : > "$out/pids"
  for variant in $variants; do
    resume=""
    [ -f "$out/run_$variant/checkpoint.safetensors" ] && resume="--resume"
    "$rag6d" --threads 1 --quiet train --config "$out/$variant$2.json" --minutes "$1" $resume \
      >> "$out/train_$variant.log" 2>&1 &
    echo $! >> "$out/pids"
  done
  wait
  : > "$out/pids"
}
[ "$constant" = 0 ] || train_variants "$constant" ""
if [ "$finish" != 0 ]; then
  for variant in $variants; do python3 "$root/scripts/finish_run.py" "$out/$variant.json" "$finish"; done
  train_variants "$finish" _finish
fi

# The targets of the 20 test images whose RGB is in the shared data.
python3 - "$lmo" "$out/lmo_targets_20.json" <<'EOF'
import json, os, sys
lmo, path = sys.argv[1:]
have = {int(f[:6]) for f in os.listdir(os.path.join(lmo, "test", "000002", "rgb"))}
targets = [t for t in json.load(open(os.path.join(lmo, "test_targets_bop19.json"))) if t["im_id"] in have]
json.dump(targets, open(path, "w"))
EOF

for variant in $variants; do
  checkpoint="$out/run_$variant/checkpoint.safetensors"
  real="$out/${variant}-synth_lmo-test.csv"
  "$rag6d" infer --config "$out/${variant}_real.json" --checkpoint "$checkpoint" --targets "$out/lmo_targets_20.json" \
    --out "$real" --overlays 4 | tee "$out/infer_${variant}_real.log"
  "$rag6d" eval --dataset "$lmo" --split test --results "$real" --targets "$out/lmo_targets_20.json" \
    --errors mssd,mspd --out "$out/scores_${variant}_real.json"
  synthetic="$out/${variant}-synth_lmosynth-test.csv"
  "$rag6d" infer --config "$out/$variant.json" --checkpoint "$checkpoint" --out "$synthetic" --overlays 4 |
    tee "$out/infer_${variant}_synthetic.log"
  "$rag6d" eval --dataset "$data" --split test --results "$synthetic" --out "$out/scores_${variant}_synthetic.json"
done
