#!/usr/bin/env bash
# Keeps, checked in, the inputs that the long runs found reaching new code: the inputs of the
# working corpus (WORK/corpus/T, grown by run.sh; WORK is $FUZZ_WORK, else BUILD) that reach an
# edge the seeds (tests/fuzz/corpus/T, written by make_seeds.sh) and the inputs kept before
# (tests/fuzz/found/T) do not. libFuzzer's merge with edge coverage only (-use_counters=0): an input
# is kept for a new edge, not for a new hit count of an old one, which keeps the set small (tsv, after
# a 30-minute run: 70 inputs, 10 KB, for 238 new edges). run.sh and fuzz_smoke start from both folders.
# Prints per target the inputs added and the new edges.
#   tests/fuzz/merge_seeds.sh BUILD [TARGET ...]
set -euo pipefail
build=$1
shift
work=${FUZZ_WORK:-$build}
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
((${#targets[@]})) || targets=(shard manifest dataset connectivity r2r house tsv hdf5 tokenizers trajectories sim python)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${targets[@]}"; do
  [[ -x "$build/bin/fuzz_$t" ]] || { echo "merge_seeds.sh: no fuzz target $build/bin/fuzz_$t" >&2; exit 1; }
  [[ -d "$work/corpus/$t" ]] || { echo "merge_seeds.sh: no working corpus $work/corpus/$t (run.sh grows it)" >&2; exit 1; }
  mkdir -p "$here/found/$t" "$work/findings" "$scratch/$t"
  # The merge's output folder starts with what is checked in; what it adds is what was found.
  cp "$here/corpus/$t"/* "$scratch/$t/"
  cp "$here/found/$t"/* "$scratch/$t/" 2> /dev/null || true
  ls "$scratch/$t" | sort > "$scratch/$t.before"
  log="$work/findings/$t.merge.log"
  "$build/bin/fuzz_$t" -merge=1 -use_counters=0 -timeout=10 -rss_limit_mb=2048 "$scratch/$t" "$work/corpus/$t" \
    > "$log" 2>&1 || { echo "merge_seeds.sh: $t: the merge failed ($log)" >&2; exit 1; }
  added=0
  for f in $(ls "$scratch/$t" | sort | comm -13 "$scratch/$t.before" -); do
    cp "$scratch/$t/$f" "$here/found/$t/$f"
    added=$((added + 1))
  done
  edges=$(sed -n 's/.* \([0-9]*\) new coverage edges.*/\1/p' "$log" | tail -1)
  printf '%-13s %4d inputs added (%d kept in all), %s new edges\n' "$t" "$added" "$(ls "$here/found/$t" | wc -l)" "${edges:-?}"
done
