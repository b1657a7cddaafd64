#!/usr/bin/env bash
# Every stage that scales out, under `mpirun -np 2 --oversubscribe` and as one process, on the
# same inputs and seed: the outputs must be the same bytes. Then the failure and rerun rules:
# a rank that fails fails the run naming its rank, and a rerun keeps the shards already made.
#   mpi_equivalence.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$(cd "$1" && pwd)
work=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { mpirun -np 2 --oversubscribe --mca btl self,vader "$@"; }
same() {  # same <a> <b>: identical files or folders, else show what differs and fail
  if diff -r "$1" "$2" > /dev/null; then echo "same: $1 = $2"; else echo "DIFFERENT: $1 vs $2"; diff -rq "$1" "$2" | head; exit 1; fi
}
fails_naming() {  # fails_naming <text> <command...>: the command must fail and print text
  local log
  if log=$("${@:2}" 2>&1); then echo "expected a failure: ${*:2}"; exit 1; fi
  grep -q "$1" <<< "$log" || { echo "expected '$1' in:"; echo "$log"; exit 1; }
  echo "fails naming '$1': ok"
}

# A small world: 4 houses, graphs, skyboxes, a random ResNet-18, template instructions.
"$bin/make-houses" --houses 4 --floors 1-2 --rooms 3-4 --seed 3 -o houses 2> /dev/null
"$bin/mesh-graph" --meshes houses --seed 1 -o graphs 2> /dev/null
"$bin/render-skyboxes" --connectivity graphs --meshes houses --face-size 48 --threads 2 -o images 2> /dev/null
/usr/bin/python3 "$src/tests/reference/export_resnet.py" --arch resnet18 --seed 0 --onnx resnet18.onnx > /dev/null

echo "== sample-paths"
args=(--connectivity graphs -n 300 --seed 5)
"$bin/sample-paths" "${args[@]}" -o paths.json 2> /dev/null
mpi "$bin/sample-paths" "${args[@]}" -o paths.mpi.json 2> /dev/null
same paths.json paths.mpi.json
ls paths.mpi.json.part-* 2> /dev/null && { echo "parts left behind"; exit 1; }

echo "== featurize"
args=(--connectivity graphs --images images --model resnet18.onnx --preset torchvision --width 64 --height 48
      --input-size 64x48 --per-shard 16 --threads 1)
"$bin/featurize" "${args[@]}" -o features 2> /dev/null
mpi "$bin/featurize" "${args[@]}" -o features.mpi 2> /dev/null
same features features.mpi

echo "== synth-instructions"
"$bin/make-house-instructions" --houses houses --connectivity graphs --paths paths.json -k 2 --seed 1 -o instr.json 2> /dev/null
"$bin/train-speaker" --connectivity graphs --features features --train instr.json --min-count 1 --iterations 20 \
  --batch 16 --hidden 32 --word-embedding 16 --threads 2 --seed 1 -o speaker > /dev/null 2>&1
args=(--speaker speaker/last.safetensors --connectivity graphs --features features --paths paths.json --batch 32 --threads 1)
"$bin/synth-instructions" "${args[@]}" -o synth.json 2> /dev/null
mpi "$bin/synth-instructions" "${args[@]}" -o synth.mpi.json 2> /dev/null
same synth.json synth.mpi.json

echo "== make-triplets"
args=(--instructions instr.json synth.json --connectivity graphs --features features --per-shard 500 --threads 1)
"$bin/make-triplets" "${args[@]}" -o triplets 2> /dev/null
mpi "$bin/make-triplets" "${args[@]}" -o triplets.mpi 2> /dev/null
same triplets triplets.mpi
[[ $(ls triplets/triplets-*.safetensors | wc -l) -ge 3 ]] || { echo "too few shards to test a split"; exit 1; }

echo "== pretrain-shards"
args=(--triplets triplets --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" --per-shard 700 --seed 2 --threads 1)
"$bin/pretrain-shards" "${args[@]}" -o pretrain 2> /dev/null
mpi "$bin/pretrain-shards" "${args[@]}" -o pretrain.mpi 2> /dev/null
same pretrain pretrain.mpi

echo "== a failed rank is named; the rerun keeps what was made"
# Rank 1's first store shard needs this panorama: without it rank 1 fails, rank 0 finishes its part.
vp=$(/usr/bin/python3 -c "
import json; c = json.load(open('graphs/house000_connectivity.json')); print(c[16]['image_id'])")
mv "images/house000/matterport_skybox_images/${vp}_skybox_small.jpg" hidden.jpg
fails_naming "rank 1 of 2" mpi "$bin/featurize" --connectivity graphs --images images \
  --model resnet18.onnx --preset torchvision --width 64 --height 48 --input-size 64x48 --per-shard 16 --threads 1 -o features.failed
[[ -f features.failed/manifest.json ]] && { echo "a failed run wrote a manifest"; exit 1; }
mv hidden.jpg "images/house000/matterport_skybox_images/${vp}_skybox_small.jpg"
log=$(mpi "$bin/featurize" --connectivity graphs --images images --model resnet18.onnx --preset torchvision \
  --width 64 --height 48 --input-size 64x48 --per-shard 16 --threads 1 -o features.failed 2>&1)
grep -q "kept from before" <<< "$log"
grep -E "featurize: .* [1-9][0-9]* kept from before" <<< "$log" > /dev/null || { echo "the rerun kept nothing:"; echo "$log"; exit 1; }
same features features.failed

# make-triplets and pretrain-shards: shard 0 of 2 alone, then the whole run keeps its shards.
"$bin/make-triplets" --instructions instr.json synth.json --connectivity graphs --features features --per-shard 500 \
  --threads 1 --shard 0 --num-shards 2 -o triplets.rerun 2> /dev/null
[[ -d triplets.rerun ]] && { echo "half a run made the folder"; exit 1; }
log=$("$bin/make-triplets" --instructions instr.json synth.json --connectivity graphs --features features \
  --per-shard 500 --threads 1 -o triplets.rerun 2>&1)
grep -E "[1-9][0-9]* kept from an earlier run" <<< "$log" > /dev/null || { echo "$log"; exit 1; }
same triplets triplets.rerun
echo "mpi_equivalence: all stages equal under 2 ranks; failures named; reruns keep their shards"
