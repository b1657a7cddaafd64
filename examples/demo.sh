#!/usr/bin/env bash
# make demo: the pipeline as far as it is built, on a world the project generates itself.
#   examples/demo.sh BIN_DIR OUT_DIR
# Today: grid-shaped synthetic houses -> navigation graphs (Matterport connectivity format) ->
# sample-paths (R2R format) with its statistics. Later stages join as they land.
set -euo pipefail
bin=${1:-build/bin}
out=${2:-demo-out}
rm -rf "$out"
mkdir -p "$out"
t0=$(date +%s.%N)

echo "== 1. synthetic world: 12 grid houses (connectivity JSON) -> $out/world"
"$bin/make-grid-world" --houses 12 --min-side 5 --max-side 9 --exclude-fraction 0.05 --seed 1 -o "$out/world"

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

t1=$(date +%s.%N)
echo
echo "== demo summary"
echo "houses:               $(wc -l < "$out/world/scans.txt") (9 train, 3 held out)"
echo "train paths:          $(grep -c '"path_id"' "$out/paths_train.json")"
echo "held-out paths:       $(cat "$out"/paths_unseen.*.json | grep -c '"path_id"')"
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "time:                 %.1f s\n", b - a }'
echo "outputs:              $out/"
echo "not built yet:        featurize rendering and CNN, speaker, make-triplets, pretrain-shards (README: Status)"
