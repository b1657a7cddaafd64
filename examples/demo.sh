#!/usr/bin/env bash
# make demo: the whole pipeline on a world the project generates itself.
#   examples/demo.sh BIN_DIR OUT_DIR
# 15 synthetic houses (one or two floors, typed rooms, furniture, lights; OBJ meshes) -> navigation graphs built
# from the meshes (Matterport connectivity format) -> skyboxes ray cast from the meshes ->
# sample-paths (R2R format) -> train-backbone (a torchvision ResNet-18 trained on the train houses'
# views and labels) -> featurize (36 views per viewpoint through it, on libtorch) -> a feature store
# -> template instructions (rooms, turns,
# furniture) -> train-speaker -> synth-instructions on held-out houses -> BLEU -> make-triplets ->
# pretrain-shards -> exports -> pre-training the tiny PREVALENT encoder -> encode -> the EnvDrop follower
# (from scratch, and PREVALENT fine-tuned) -> eval-nav -> the report.
set -euo pipefail
bin=${1:-build/bin}
out=${2:-demo-out}
rm -rf "$out"
mkdir -p "$out"
t0=$(date +%s.%N)

src=$(cd "$(dirname "$0")/.." && pwd)
threads=${DEMO_THREADS:-$(nproc)}
# DEMO_TRAINED=<a finished demo run in this same folder, moved aside>: its trained models (the
# backbone, the speaker, the two encoders, the followers) are copied instead of trained again, and
# every other stage runs on them: make test's demo_reproducible (examples/demo_reproducible.sh --quick).
trained=${DEMO_TRAINED:-}
reused() {  # reused PATH...: with DEMO_TRAINED, copies these outputs from that run and succeeds
  [[ -n $trained ]] || return 1
  local p
  for p; do mkdir -p "$(dirname "$p")" && cp -a "$trained/${p#"$out/"}" "$p"; done
}
# Each section's wall time goes to timings.txt (a log: not compared between runs), for the report.
timings="$out/timings.txt"
: > "$timings"
section() {  # section TITLE: ends the previous section's timing, starts this one
  local now
  now=$(date +%s.%N)
  if [[ -n ${section_name:-} ]]; then
    awk -v n="$section_name" -v a="$section_t" -v b="$now" 'BEGIN { printf "%s\t%.2f\n", n, b - a }' >> "$timings"
  fi
  section_name=$1
  section_t=$now
  [[ -z $1 ]] || echo "== $1"
}

section "1. synthetic world: 15 houses of 1-2 floors (OBJ meshes + labels JSON + lighting) -> graphs from the meshes -> skyboxes"
# Plain walls and white light by default: make-houses' wall patterns and light colours hide the
# room colours the instructions name from a CNN trained on only 12 houses (on the full world the
# follower is then under twice a random walk's SR; docs/featurize.md). The full world is one make
# variable away: make demo HOUSE_ARGS="--floors 1-3 --rooms 4-7" (make-houses' defaults).
"$bin/make-houses" --houses 15 ${HOUSE_ARGS:---floors 1-2 --rooms 3-4 --material-variation 0 --lighting-variation 0} \
  --seed 1 --threads "$threads" -o "$out/world/houses"
"$bin/mesh-graph" --meshes "$out/world/houses" --seed 1 --threads "$threads" -o "$out/world/graphs" \
  2> "$out/world/graphs_report.txt"
cat "$out/world/graphs_report.txt"
"$bin/render-skyboxes" --connectivity "$out/world/graphs" --meshes "$out/world/houses" --face-size 128 \
  --threads "$threads" -o "$out/world/images"
world="$out/world/graphs"

section "2. sample-paths: every R2R-like pair (4-6 edges, >= 5 m) of the first 12 houses"
head -n 12 "$world/scans.txt" > "$out/train_scans.txt"
tail -n 3 "$world/scans.txt" > "$out/unseen_scans.txt"
"$bin/sample-paths" --connectivity "$world" --scans-file "$out/train_scans.txt" --all --seed 1 \
  -o "$out/paths_train.json" --stats

section "3. sample-paths: 500 paths on the 3 held-out houses, in 2 shards"
for s in 0 1; do
  "$bin/sample-paths" --connectivity "$world" --scans-file "$out/unseen_scans.txt" -n 500 --seed 1 \
    --path-id-base 2000000 --shard $s --num-shards 2 -o "$out/paths_unseen.$s.json"
done

section "4. train-backbone on the train houses' views, then featurize: every included viewpoint -> 36 views of 128x96 -> that ResNet-18 (libtorch) -> feature store"
mkdir -p "$out/models"
# No weights can be downloaded here: train-backbone trains a torchvision ResNet-18 (from its own
# seeded torchvision initialisation) on 2 views of each train-house viewpoint (room type, wall
# pattern, object categories; the held-out houses only scored), the stand-in for ImageNet
# pre-training. BACKBONE=random: a random ResNet-18 instead (random batch norms too;
# docs/featurize.md has both demos' numbers).
if [[ ${BACKBONE:-trained} == trained ]]; then
  model="$out/models/backbone.safetensors"
  reused "$model" "$out/models/backbone.txt" ||
  "$bin/train-backbone" --connectivity "$world" --images "$out/world/images" --houses "$out/world/houses" \
    --scans-file "$out/train_scans.txt" --val-scans-file "$out/unseen_scans.txt" --width 128 --height 96 \
    --input-size 64x48 --views 2 --epochs 4 --batch 32 --lr 1e-3 --seed 1 --threads "$threads" \
    -o "$model" 2>&1 | tee "$out/models/backbone.txt"
else
  model="$out/models/resnet18.safetensors"
  /usr/bin/python3 "$src/scripts/resnet_to_safetensors.py" --arch resnet18 --random-seed 0 -o "$model"
fi
"$bin/featurize" --connectivity "$world" --images "$out/world/images" --model "$model" \
  --preset torchvision --width 128 --height 96 --input-size 64x48 --per-shard 128 --threads "$threads" \
  -o "$out/features"
# Contact sheets for the report: the first bedroom, kitchen, living room and step of a flight, at 320x240.
/usr/bin/python3 "$src/scripts/views_by_room.py" "$out/world/houses" "$world" "$world/scans.txt" \
  bedroom kitchen "living room" stairs |
  while read -r which type; do
    "$bin/featurize" --connectivity "$world" --images "$out/world/images" --dump-views "$which" \
      --width 320 --height 240 -o "$out/views_${which%%:*}_${type// /_}.png"
  done
"$bin/feature-store" info "$out/features"

section "5. template instructions (rooms, turns, furniture) for 900 train and 150 held-out paths"
"$bin/sample-paths" --connectivity "$world" --scans-file "$out/train_scans.txt" -n 900 --seed 2 \
  -o "$out/speaker_train_paths.json"
"$bin/sample-paths" --connectivity "$world" --scans-file "$out/unseen_scans.txt" -n 150 --seed 3 \
  --path-id-base 3000000 -o "$out/speaker_unseen_paths.json"
"$bin/make-house-instructions" --houses "$out/world/houses" --connectivity "$world" \
  --paths "$out/speaker_train_paths.json" -k 3 --seed 1 -o "$out/instructions_train.json"
"$bin/make-house-instructions" --houses "$out/world/houses" --connectivity "$world" \
  --paths "$out/speaker_unseen_paths.json" -k 3 --seed 2 -o "$out/instructions_unseen.json"

section "6. train-speaker on the train houses (features from the store), scored on the held-out houses"
# The demo has no val-seen split, so nothing is chosen on validation: the speaker, the encoders and
# the followers are used as their last checkpoints, and the held-out houses' validations only score
# them (best.safetensors is chosen on the held-out houses here, and nothing reads it).
speaker="$out/speaker/last.safetensors"
reused "$out/speaker" ||
"$bin/train-speaker" --connectivity "$world" --features "$out/features" --train "$out/instructions_train.json" \
  --val "$out/instructions_unseen.json" --min-count 1 --iterations 300 --batch 32 --hidden 128 --word-embedding 64 \
  --dropout 0.3 --lr 3e-3 --val-every 150 --log-every 100 --threads "$threads" --seed 1 -o "$out/speaker"

section "7. synth-instructions on the held-out paths (argmax and beam 3), scored against the templates"
"$bin/synth-instructions" --speaker "$speaker" --connectivity "$world" \
  --features "$out/features" --paths "$out/speaker_unseen_paths.json" --mode argmax --threads "$threads" \
  -o "$out/synth_unseen_argmax.json"
"$bin/synth-instructions" --speaker "$speaker" --connectivity "$world" \
  --features "$out/features" --paths "$out/speaker_unseen_paths.json" --mode beam --beam 3 --threads "$threads" \
  -o "$out/synth_unseen_beam.json"
"$bin/eval-speaker" --predictions "$out/synth_unseen_argmax.json" --references "$out/instructions_unseen.json" \
  | tee "$out/speaker_eval_argmax.txt"
"$bin/eval-speaker" --predictions "$out/synth_unseen_beam.json" --references "$out/instructions_unseen.json" \
  > "$out/speaker_eval_beam.txt"

section "8. make-triplets: the train houses' template + synthesized instructions (merged per path_id), and the held-out houses'"
"$bin/synth-instructions" --speaker "$speaker" --connectivity "$world" \
  --features "$out/features" --paths "$out/speaker_train_paths.json" --mode argmax --threads "$threads" \
  -o "$out/synth_train_argmax.json"
"$bin/make-triplets" --instructions "$out/instructions_train.json" "$out/synth_train_argmax.json" \
  --connectivity "$world" --features "$out/features" --threads "$threads" -o "$out/triplets"
"$bin/make-triplets" --instructions "$out/instructions_unseen.json" \
  --connectivity "$world" --features "$out/features" --threads "$threads" -o "$out/triplets_unseen"

section "9. pretrain-shards: BERT WordPiece, global shuffle, fixed-width shards; every batch read back once"
for t in triplets triplets_unseen; do
  "$bin/pretrain-shards" --triplets "$out/$t" --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" \
    --per-shard 4096 --seed 1 --threads "$threads" -o "$out/pretrain${t#triplets}"
done
"$bin/pretrain-batches" --data "$out/pretrain" --features "$out/features" --batch 96 --batches 0 \
  --threads "$threads" 2>&1 | tee "$out/pretrain_batches.txt"

section "10. the files HAMT, DUET, ScaleVLN and PREVALENT read"
mkdir -p "$out/exports"
for f in prevalent enc duet hamt; do
  "$bin/export-pretrain" --triplets "$out/triplets" --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" \
    --format $f -o "$out/exports/pretrain.$f.$( [[ $f == duet || $f == hamt ]] && echo jsonl || echo json )"
done
"$bin/export-candviews" --connectivity "$world" -o "$out/exports/scanvp_candview_relangles.json"

section "11. pretrain: the tiny PREVALENT encoder on the train houses, scored on the held-out houses;"
echo "       then without the action loss (the paper's ablation); encode the held-out instructions"
# Section 12's follower runs (examples/finetune.mk), one per core, each on one thread: these models
# are too small for two threads to halve a run. The longest (EnvDrop's feedback, three times the
# iterations) needs no encoder, so it starts now on one core while the encoder trains on the other.
# The follower as examples/experiment.mk trains it: no dropout, lr 1e-3 (chosen there on val seen).
# The trained followers (one list for the table, the reuse and section 12), and the two baselines.
followers=(scratch sample aug finetune blind)
encoder="$out/prevalent_both/last.safetensors"  # both losses: the fine-tuned row and encode read it
finetune=(make -s -f "$src/examples/finetune.mk" BIN="$bin" DEMO="$out" OUT="$out/navigation" DEMO_READY= SEEDS=1
          ITERATIONS=150 CONFIGS="random shortest ${followers[*]}" THREADS=1
          DROPOUT=0 FEATURE_DROPOUT=0 LR=1e-3
          PREVALENT_BOTH="$encoder" PREVALENT_MLM="$out/prevalent_mlm/last.safetensors")
# Reused followers: their folders are there, so make runs only run-follower and eval-nav on them.
for c in "${followers[@]}"; do reused "$out/navigation/$c/seed1" "$out/navigation/$c/seed1.txt" || true; done
"${finetune[@]}" "$out/navigation/sample/seed1/last.safetensors" &
sample_run=$!
trap 'kill $sample_run 2>/dev/null || true' EXIT
pretrain_threads=$(( threads > 1 ? threads - 1 : 1 ))
# lr 3e-3, set on a val-seen split of the train houses (150 other paths; docs/pretrain.md): after
# 150 steps the masked-word accuracy there is 0.160 (both losses) and 0.167 (MLM only) against
# 0.139 at 1e-3, where the unigram predictor gets 0.14; 5e-3 gives 0.139.
for loss in both mlm; do
  reused "$out/prevalent_$loss" "$out/prevalent_$loss.txt" ||
  "$bin/pretrain" --config tiny --data "$out/pretrain" --val-data "$out/pretrain_unseen" --features "$out/features" \
    --loss $loss --action-head candidates --steps 150 --batch 32 --lr 3e-3 --eval-every 75 --log-every 50 --seed 1 \
    --threads "$pretrain_threads" \
    -o "$out/prevalent_$loss" | tee "$out/prevalent_$loss.txt"
done
"$bin/encode" --checkpoint "$encoder" --instructions "$out/instructions_unseen.json" \
  --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" --threads "$threads" \
  -o "$out/exports/instruction_features_unseen.safetensors"

section "12. the follower (examples/finetune.mk, one seed): from scratch on the train houses' templates (teacher"
echo "       forcing, and EnvDrop's --feedback sample: imitation + A2C), with speaker augmentation, with PREVALENT's"
echo "       encoder fine-tuned, and blind (features read as zeros); the held-out houses navigated by each (last"
echo "       checkpoint: nothing is selected on them), by a random walk and by the shortest-path oracle, scored by eval-nav"
# The other runs beside the one started in section 11 (on the cores it leaves), then the table.
"${finetune[@]}" -j "$pretrain_threads" $(for c in random shortest "${followers[@]}"; do
  [[ $c == sample ]] || echo "$out/navigation/$c/seed1/unseen.metrics.json"; done)
wait $sample_run
"${finetune[@]}" -j "$threads" "$out/navigation/experiment.tsv"
cat "$out/navigation/experiment.md"

section "13. navforge report: an HTML page of the corpus (plots beside R2R train's when ../shared is there)"
"$bin/navforge" report "$out" -o "$out/report"
section ""

t1=$(date +%s.%N)
echo
echo "== demo summary"
echo "houses:               $(wc -l < "$world/scans.txt") (12 train, 3 held out): $(/usr/bin/python3 -c "
import json, sys
rooms = objects = 0
for s in open(sys.argv[1]).read().split():
    h = json.load(open(f'{sys.argv[2]}/{s}/{s}_house.json')); rooms += len(h['rooms']); objects += len(h['objects'])
print(rooms, 'rooms,', objects, 'objects')" "$world/scans.txt" "$out/world/houses")"
echo "graphs from meshes:   $(awk -F'\t' 'NR > 1 { v += $5; e += $9; t += $11 } END { printf "%d viewpoints, %d edges, %.2f s per house", v, e, t / (NR - 1) }' "$out/world/graphs_report.txt")"
echo "train paths:          $(grep -c '"path_id"' "$out/paths_train.json")"
echo "held-out paths:       $(cat "$out"/paths_unseen.*.json | grep -c '"path_id"')"
echo "feature store:        $("$bin/feature-store" info "$out/features" | sed 's/^[^:]*: //')"
[[ ! -f "$out/models/backbone.txt" ]] ||
  echo "backbone on held-out: $(sed -n 's/^train-backbone: held-out //p' "$out/models/backbone.txt")"
echo "views of viewpoints:  $(cd "$out" && ls views_*.png | tr '\n' ' ')"
echo "speaker BLEU-4 on held-out houses (closest ref): argmax $(sed -n 's/^BLEU (closest.*BLEU-4 \([0-9.]*\).*/\1/p' "$out/speaker_eval_argmax.txt"), beam 3 $(sed -n 's/^BLEU (closest.*BLEU-4 \([0-9.]*\).*/\1/p' "$out/speaker_eval_beam.txt")"
echo "an instruction:       $(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[0]['instructions'][0])" "$out/synth_unseen_beam.json")"
echo "triplets:             $(/usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(m['total_records'], 'from', m['extra']['instructions'], 'instructions')" "$out/triplets/manifest.json") (train houses)"
echo "pre-training shards:  $(/usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(len(m['shards']), 'shards,', m['total_records'], 'records')" "$out/pretrain/manifest.json"); reader: $(sed -n 's/.*: \([0-9.]* batches\/s\).*/\1/p' "$out/pretrain_batches.txt") of 96"
echo "exports:              $(ls "$out/exports" | tr '\n' ' ')"
majority=$(/usr/bin/python3 -c "
import sys; sys.path.insert(0, sys.argv[1])
import numpy as np, navforge_data as nd
a = nd.PretrainReader(sys.argv[2]).column('teacher_action'); print('%.4f' % (np.bincount(a).max() / len(a)))" "$src/python" "$out/pretrain_unseen")
echo "pre-training (tiny, 150 steps) on the held-out houses: $(sed -n 's/^final: loss [0-9.]*, //p' "$out/prevalent_both.txt")"
echo "  without the action loss:                           $(sed -n 's/^final: loss [0-9.]*, //p' "$out/prevalent_mlm.txt")"
echo "  chance: MLM 1/30522; action $majority (always the most common action: STOP or a candidate)"
echo "navigation on the held-out houses, one seed (the 3-seed table: make -f examples/finetune.mk):"
sed 's/^/  /' "$out/navigation/experiment.md"
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "time:                 %.1f s\n", b - a }'
echo "report:               $out/report/index.html"
echo "outputs:              $out/"
