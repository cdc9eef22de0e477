#!/usr/bin/env bash
# The end-to-end experiment of docs/results.md, run by hand (hours on 2 cores, not in CI):
# train RAG-6DPose and the SurfEmb ablation on `rag6d synth` renders of the 8 LM-O CAD models, then
# evaluate both on the 20 real LM-O test images of ../shared/data (GT boxes, MSSD and MSPD: there is
# one real depth image, so no VSD) and on a synthetic test split of the same objects (all three errors).
#   scripts/lmo_experiment.sh [OUT [MINUTES]]      default: lmo-experiment, 60 minutes of training
# Both trainings run side by side with one thread each. Rerunning resumes: finished synthetic scenes
# are kept, training continues from the checkpoints for another MINUTES.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mkdir -p "${1:-lmo-experiment}" && cd "${1:-lmo-experiment}" && pwd)"
minutes="${2:-60}"
lmo="$(cd "${RAG6D_SHARED_DATA:-$root/../shared/data}/lmo" && pwd)"
rag6d="${RAG6D_BUILD_DIR:-$root/build}/apps/rag6d"
[ -x "$rag6d" ] || "$root/scripts/build.sh"

# Synthetic training and test scenes of the real LM-O models at LM-O's camera.
"$rag6d" synth --models "$lmo/models" --out "$out/data" --scenes 24 --images 40 --objects-per-image 6 --seed 1
"$rag6d" synth --models "$lmo/models" --out "$out/data" --split test --scenes 2 --images 10 --objects-per-image 6 \
  --seed 99

# configs/lmo-synth.json for the full model; the ablation differs in the variant and the run folder;
# the real-image configs differ in the dataset root (the same models, KB and checkpoints).
cp "$root/configs/lmo-synth.json" "$out/rag6d.json"
sed 's/"variant": "rag6d"/"variant": "surfemb"/; s/"out": "run_rag6d"/"out": "run_surfemb"/' \
  "$root/configs/lmo-synth.json" > "$out/surfemb.json"
for variant in rag6d surfemb; do
  sed "s|\"root\": \"data\"|\"root\": \"$lmo\"|" "$out/$variant.json" > "$out/${variant}_real.json"
done
"$rag6d" kb --config "$out/rag6d.json"

for variant in rag6d surfemb; do
  resume=""
  [ -f "$out/run_$variant/checkpoint.safetensors" ] && resume="--resume"
  OMP_NUM_THREADS=1 "$rag6d" --quiet train --config "$out/$variant.json" --minutes "$minutes" $resume \
    > "$out/train_$variant.log" 2>&1 &
done
wait

# The targets of the 20 test images whose RGB is in the shared data.
python3 - "$lmo" "$out/lmo_targets_20.json" <<'EOF'
import json, os, sys
lmo, path = sys.argv[1:]
have = {int(f[:6]) for f in os.listdir(os.path.join(lmo, "test", "000002", "rgb"))}
targets = [t for t in json.load(open(os.path.join(lmo, "test_targets_bop19.json"))) if t["im_id"] in have]
json.dump(targets, open(path, "w"))
EOF

for variant in rag6d surfemb; do
  checkpoint="$out/run_$variant/checkpoint.safetensors"
  real="$out/${variant}-synth_lmo-test.csv"
  "$rag6d" infer --config "$out/${variant}_real.json" --checkpoint "$checkpoint" --targets "$out/lmo_targets_20.json" \
    --out "$real" --overlays 4 | tee "$out/infer_${variant}_real.log"
  "$rag6d" eval --dataset "$lmo" --split test --results "$real" --targets "$out/lmo_targets_20.json" \
    --errors mssd,mspd --out "$out/scores_${variant}_real.json"
  synthetic="$out/${variant}-synth_lmosynth-test.csv"
  "$rag6d" infer --config "$out/$variant.json" --checkpoint "$checkpoint" --out "$synthetic" --overlays 4 |
    tee "$out/infer_${variant}_synthetic.log"
  "$rag6d" eval --dataset "$out/data" --split test --results "$synthetic" --out "$out/scores_${variant}_synthetic.json"
done
