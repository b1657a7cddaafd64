#!/usr/bin/env bash
# make demo: the pipeline as far as it is built, on a world the project generates itself.
#   examples/demo.sh BIN_DIR OUT_DIR
# Today: grid-shaped synthetic houses with painted skyboxes -> navigation graphs (Matterport
# connectivity format) -> sample-paths (R2R format) with its statistics -> featurize (36 views
# per viewpoint through a randomly initialised ResNet-18 exported to ONNX) -> a feature store.
# Later stages join as they land.
set -euo pipefail
bin=${1:-build/bin}
out=${2:-demo-out}
rm -rf "$out"
mkdir -p "$out"
t0=$(date +%s.%N)

src=$(cd "$(dirname "$0")/.." && pwd)
threads=$(nproc)

echo "== 1. synthetic world: 12 grid houses (connectivity JSON + skyboxes) -> $out/world"
"$bin/make-grid-world" --houses 12 --min-side 5 --max-side 9 --exclude-fraction 0.05 --seed 1 \
  --skyboxes 64 --threads "$threads" -o "$out/world"

echo "== 2. sample-paths: every R2R-like pair (4-6 edges, >= 5 m) of the first 9 houses"
head -n 9 "$out/world/scans.txt" > "$out/train_scans.txt"
tail -n 3 "$out/world/scans.txt" > "$out/unseen_scans.txt"
"$bin/sample-paths" --connectivity "$out/world" --scans-file "$out/train_scans.txt" --all --seed 1 \
  -o "$out/paths_train.json" --stats

echo "== 3. sample-paths: 500 paths on the 3 held-out houses, in 2 shards"
for s in 0 1; do
  "$bin/sample-paths" --connectivity "$out/world" --scans-file "$out/unseen_scans.txt" -n 500 --seed 1 \
    --path-id-base 2000000 --shard $s --num-shards 2 -o "$out/paths_unseen.$s.json"
done

echo "== 4. featurize: every included viewpoint -> 36 views of 128x96 -> random ResNet-18 (ONNX) -> feature store"
mkdir -p "$out/models"
/usr/bin/python3 "$src/tests/reference/export_resnet.py" --arch resnet18 --seed 0 --onnx "$out/models/resnet18.onnx"
"$bin/featurize" --connectivity "$out/world" --images "$out/world/images" --model "$out/models/resnet18.onnx" \
  --preset torchvision --width 128 --height 96 --input-size 64x48 --per-shard 128 --threads "$threads" \
  -o "$out/features"
"$bin/featurize" --connectivity "$out/world" --images "$out/world/images" --dump-views grid000:grid000_r02_c02 \
  --width 320 --height 240 -o "$out/features_grid000_r02_c02_views.png"
"$bin/feature-store" info "$out/features"

t1=$(date +%s.%N)
echo
echo "== demo summary"
echo "houses:               $(wc -l < "$out/world/scans.txt") (9 train, 3 held out)"
echo "train paths:          $(grep -c '"path_id"' "$out/paths_train.json")"
echo "held-out paths:       $(cat "$out"/paths_unseen.*.json | grep -c '"path_id"')"
echo "feature store:        $("$bin/feature-store" info "$out/features" | sed 's/^[^:]*: //')"
echo "views of a viewpoint: $out/features_grid000_r02_c02_views.png"
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "time:                 %.1f s\n", b - a }'
echo "outputs:              $out/"
echo "not built yet:        speaker, make-triplets, pretrain-shards, rendered houses (README: Status)"
