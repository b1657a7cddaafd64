#!/usr/bin/env bash
# Runs every fuzz target of BUILD for SECONDS each on its checked-in seeds (tests/fuzz/corpus/T)
# and a working corpus that grows across runs (BUILD/corpus/T), and prints a line per target:
# executions, corpus size, and the outcome. A crash, a sanitizer report, a timeout (> 10 s on
# one input) or an out-of-memory (> 2 GB) leaves its input in BUILD/findings/T and fails the run.
#   tests/fuzz/run.sh BUILD SECONDS [TARGET ...]
set -uo pipefail
build=$1
seconds=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
((${#targets[@]})) || targets=(shard manifest dataset connectivity r2r house tsv hdf5 tokenizers trajectories sim)
failed=0
printf '%-13s %8s %12s %8s  %s\n' target seconds executions corpus outcome
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t" "$build/findings/$t"
  log="$build/findings/$t.log"
  start=$(date +%s)
  "$build/bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$t/" "$build/corpus/$t" "$here/corpus/$t" > "$log" 2>&1
  rc=$?
  took=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(ls "$build/corpus/$t" | wc -l)
  if ((rc == 0)); then
    outcome="clean"
  else
    outcome="FAILED (exit $rc): $(grep -m1 -E 'ERROR|SUMMARY|deadly|Timeout|out-of-memory' "$log" | cut -c1-100)"
    failed=1
  fi
  printf '%-13s %8s %12s %8s  %s\n' "$t" "$took" "${execs:-?}" "$size" "$outcome"
done
exit $failed
