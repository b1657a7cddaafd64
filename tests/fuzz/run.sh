#!/usr/bin/env bash
# Runs every fuzz target of BUILD for SECONDS each on its checked-in seeds (tests/fuzz/corpus/T, and
# tests/fuzz/found/T: the inputs earlier long runs found, merge_seeds.sh)
# and a working corpus that grows across runs (WORK/corpus/T; WORK is $FUZZ_WORK, else BUILD),
# and prints a line per target:
# wall and CPU seconds (the fuzzer's own user + system time, less than the wall time when other
# work shares the cores), executions, the coverage reached (libFuzzer's cov: instrumented edges,
# and ft: features, from its last status line), corpus size, and the outcome. A crash, a sanitizer report,
# a timeout (> 10 s on one input) or an out-of-memory (> 2 GB) leaves its input in
# WORK/findings/T and fails the run.
#   tests/fuzz/run.sh BUILD SECONDS [TARGET ...]
set -uo pipefail
build=$1
seconds=$2
shift 2
work=${FUZZ_WORK:-$build}
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
((${#targets[@]})) || targets=(shard manifest dataset connectivity r2r house tsv hdf5 tokenizers trajectories sim python)
for t in "${targets[@]}"; do
  [[ -x "$build/bin/fuzz_$t" ]] || { echo "run.sh: no fuzz target $build/bin/fuzz_$t (make fuzz-build builds them)" >&2; exit 1; }
done
failed=0
# children_cpu sets $cpu_now to the CPU seconds of the children this shell has waited for: bash's
# `times`, second line, run in this shell (a command substitution is a fork, whose children's
# times start at zero), hence a file and a global.
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
children_cpu() {
  times > "$times_file"
  cpu_now=$(awk 'NR == 2 { split($1, u, /[ms]/); split($2, s, /[ms]/); printf "%d", u[1] * 60 + u[2] + s[1] * 60 + s[2] }' "$times_file")
}
printf '%-13s %8s %8s %12s %7s %7s %8s  %s\n' target wall_s cpu_s executions cov ft corpus outcome
for t in "${targets[@]}"; do
  mkdir -p "$work/corpus/$t" "$work/findings/$t"
  log="$work/findings/$t.log"
  start=$(date +%s)
  children_cpu; cpu_before=$cpu_now
  # The working corpus first (libFuzzer adds to the first folder), then the seeds and what earlier
  # long runs found (merge_seeds.sh).
  seeds=("$here/corpus/$t")
  [[ ! -d "$here/found/$t" ]] || seeds+=("$here/found/$t")
  "$build/bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/findings/$t/" "$work/corpus/$t" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  took=$(($(date +%s) - start))
  children_cpu; cpu=$((cpu_now - cpu_before))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  status=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$status")
  size=$(ls "$work/corpus/$t" | wc -l)
  if ((rc == 0)); then
    outcome="clean"
  else
    outcome="FAILED (exit $rc, $log): $(grep -m1 -E 'ERROR|SUMMARY|deadly|Timeout|out-of-memory' "$log" | cut -c1-100)"
    failed=1
  fi
  printf '%-13s %8s %8s %12s %7s %7s %8s  %s\n' "$t" "$took" "$cpu" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$size" "$outcome"
done
exit $failed
