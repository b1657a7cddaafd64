#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/, checked in) from the small
# line world of tests/fuzz/world with navforge's own tools: a feature store (import-tsv), a
# triplet set, pre-training shards, and hand-written inputs for the rest.
#   tests/fuzz/make_seeds.sh BIN_DIR
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
corpus=$here/corpus
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rm -rf "$corpus"
for t in shard manifest dataset connectivity r2r house tsv hdf5 tokenizers trajectories sim python; do mkdir -p "$corpus/$t"; done

# A feature store of the three viewpoints, 36 views of 2 floats each (the TSV importer's input).
/usr/bin/python3 - "$work/line.tsv" "$corpus/tsv/two_views.tsv" <<'PY'
import base64, struct, sys
rows = []
for i, vp in enumerate("abc"):
    feats = struct.pack("<72f", *[(i + k) / 10 for k in range(72)])
    rows.append(f"line\t{vp}\t640\t480\t60\t" + base64.b64encode(feats).decode() + "\r\n")
open(sys.argv[1], "w", newline="").write("".join(rows))
two = [f"line\t{vp}\t640\t480\t60\t" + base64.b64encode(struct.pack("<8f", *range(8))).decode() + "\r\n" for vp in "ab"]
open(sys.argv[2], "w", newline="").write("".join(two))
PY
"$bin/feature-store" import-tsv "$work/line.tsv" --fp16 -o "$work/store" > /dev/null
"$bin/make-triplets" --instructions "$here/world/split.json" --connectivity "$here/world" --features "$work/store" \
  --threads 1 -o "$work/triplets" > /dev/null 2>&1
"$bin/pretrain-shards" --triplets "$work/triplets" --bert-vocab "$src/examples/data/bert-base-uncased-vocab.txt" \
  --per-shard 8 --seed 1 --threads 1 -o "$work/pretrain" > /dev/null 2>&1

cp "$work/store/features-00000.safetensors" "$corpus/shard/features.safetensors"
cp "$work/triplets/triplets-00000.safetensors" "$corpus/shard/triplets.safetensors"
cp "$work/triplets/instructions.safetensors" "$corpus/shard/instructions.safetensors"
for d in store triplets pretrain; do cp "$work/$d/manifest.json" "$corpus/manifest/$d.json"; done
# Datasets: manifest, then the folder's files in the order fuzz_dataset.cpp names them.
sep=$'\n@@\n'
{ cat "$work/store/manifest.json"; printf '%s' "$sep"; cat "$work/store/features-00000.safetensors"; } > "$corpus/dataset/store"
{ cat "$work/triplets/manifest.json"; printf '%s' "$sep$sep"; cat "$work/triplets/triplets-00000.safetensors"; printf '%s' "$sep$sep"
  cat "$work/triplets/instructions.safetensors"; } > "$corpus/dataset/triplets"
{ cat "$work/pretrain/manifest.json"; printf '%s' "$sep$sep$sep"; cat "$work/pretrain/pretrain-00000.safetensors"; printf '%s' "$sep"
  cat "$work/pretrain/instructions.safetensors"; } > "$corpus/dataset/pretrain"

cp "$here/world/line_connectivity.json" "$corpus/connectivity/"
printf '[{"image_id": "a", "pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "included": true, "visible": [false], "unobstructed": [false], "height": 1.5}]' \
  > "$corpus/connectivity/one.json"
cp "$here/world/split.json" "$corpus/r2r/"
printf '[{"distance": 5.0, "scan": "s", "path_id": 7, "heading": 0.5, "path": ["a", "b"], "instructions": ["go", "turn left"], "extra": {"k": [1, 2]}}]' \
  > "$corpus/r2r/extra.json"
# a small house (2 floors, 2 rooms each, few objects): the fuzzer mutates a short file faster
"$bin/make-houses" --houses 1 --seed 3 --floors 2 --rooms 2 --object-density 0.3 --threads 1 -o "$work/houses" > /dev/null 2>&1
cp "$work"/houses/*/*_house.json "$work"/houses/*/*_lighting.json "$corpus/house/"
printf '\x02scan_a\x02\x03\x04\x24\x00' > "$corpus/hdf5/one_dataset"
printf '\x03\x06line_a\x03\x01\x24\x02\x01\x07\x04line\x01a\x01\x02\x00\x00' > "$corpus/hdf5/attributes"
printf 'walk past the table and stop at the door.' > "$corpus/tokenizers/plain"
printf 'Turn LEFT... then wait; go up the stairs (two) and stop. Ça va?' > "$corpus/tokenizers/mixed"
printf '[{"instr_id": "1_0", "trajectory": [["a", 1.57, 0.0], ["b", 1.57, 0.0], ["c", 1.57, 0.0]]}]' \
  > "$corpus/trajectories/oracle.json"
printf '[{"instr_id": "1_0", "trajectory": [["a", 0, 0]]}]' > "$corpus/trajectories/stay.json"
printf '\x01\x01\x00\x00\x01\x00\x01\x01\x01\x02\x01\x01\x01\x01\x02\x01\x01\x01' > "$corpus/sim/episode_then_move"
printf '\x02\x00\x01\x00\x02\x00\x01\x01\x01\x01\x00\x01\x01\x01\x01\x01\x00\x01\x01' > "$corpus/sim/batch_two"
# fuzz_python: 4 bytes a call (call << 1 | thread, then a, b, c; tests/fuzz/fuzz_python.cpp).
# Rendering off: graph path, discretized, init, newEpisode, makeAction, getState, on thread 0;
# then the same simulator moved and read from thread 1.
printf '\x00\x01\x00\x00\x04\x00\x00\x00\x0a\x01\x00\x00\x14\x00\x00\x00\x18\x01\x00\x80\x1e\x02\x00\x80\x20\x00\x00\x00\x1f\x02\x00\x80\x21\x00\x00\x00' > "$corpus/python/render_off_two_threads"
# Rendering on (the start-up skyboxes), an 8x6 camera, a batch of 2 on the list API.
printf '\x00\x01\x00\x00\x02\x01\x00\x00\x04\x01\x00\x00\x06\x00\x00\x00\x0c\x01\x00\x00\x12\x00\x00\x00\x16\x01\x02\x80\x1c\x02\x02\x80\x20\x00\x00\x00\x21\x00\x00\x00' > "$corpus/python/render_on_batch_two"
echo "make_seeds: $(find "$corpus" -type f | wc -l) seeds in $corpus ($(du -sh "$corpus" | cut -f1))"
