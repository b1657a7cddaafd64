#!/usr/bin/env bash
# The pipeline as make rules (examples/synthetic.mk over pipeline/mk/stages.mk):
#  1. from scratch to the pre-training shards;
#  2. run again: nothing to do;
#  3. an input changed: only the stages downstream of it would run;
#  4. killed in the middle of a stage (featurize, after its first shard) and rerun: it finishes,
#     keeps the shards already made, and every output has the bytes of the uninterrupted run.
#   pipeline_make.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$(cd "$1" && pwd)
work=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
mk=(make --no-print-directory -f "$src/examples/synthetic.mk" NAVFORGE_BIN="$bin" OUT="$work/run" HOUSES=4 FACE=48 THREADS=2)

echo "== 1. from scratch"
"${mk[@]}" corpus > "$work/first.log" 2>&1 || { tail -30 "$work/first.log"; exit 1; }
[[ -f "$work/run/pretrain/manifest.json" ]]

echo "== 2. again: up to date"
"${mk[@]}" -q corpus || { echo "make wants to rerun an up-to-date pipeline:"; "${mk[@]}" -n corpus; exit 1; }

echo "== 3. new template instructions: the speaker and what follows, not the world or the features"
touch "$work/run/templates.json"
plan=$("${mk[@]}" -n corpus)
for stage in train-speaker synth-instructions make-triplets pretrain-shards; do
  grep -q "/$stage " <<< "$plan" || { echo "$stage would not rerun:"; echo "$plan"; exit 1; }
done
for stage in make-houses mesh-graph render-skyboxes featurize sample-paths; do
  if grep -q "/$stage " <<< "$plan"; then echo "$stage would rerun needlessly:"; echo "$plan"; exit 1; fi
done

echo "== 4. killed during featurize, then rerun"
mv "$work/run" "$work/run.first"
setsid "${mk[@]}" corpus > "$work/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  compgen -G "$work/run/features.partial/features-*.safetensors" > /dev/null && break
  kill -0 $pid 2> /dev/null || break
  sleep 0.1
done
kill -KILL -- -$pid 2> /dev/null || true
wait $pid 2> /dev/null || true
[[ -f "$work/run/features/manifest.json" ]] && echo "note: featurize had finished before the kill"
shards=$(compgen -G "$work/run/features.partial/features-*.safetensors" | wc -l)
echo "killed with $shards feature shard(s) written"
"${mk[@]}" corpus > "$work/rerun.log" 2>&1 || { tail -30 "$work/rerun.log"; exit 1; }
if [[ $shards -gt 0 ]]; then
  grep -E "featurize: .* [1-9][0-9]* kept from before" "$work/rerun.log" > /dev/null ||
    { echo "the rerun did not keep the shards:"; grep featurize "$work/rerun.log"; exit 1; }
fi
/usr/bin/python3 "$src/examples/compare_runs.py" "$work/run.first" "$work/run"
echo "pipeline_make: up to date when nothing changed, reruns only downstream, resumes after a kill with the same bytes"
