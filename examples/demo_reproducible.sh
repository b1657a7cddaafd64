#!/usr/bin/env bash
# Runs the demo again into the folder of a finished run (after moving that run aside, so every
# path the outputs record is the same) and checks that every output but the logs has the same
# bytes (examples/compare_runs.py).
#   demo_reproducible.sh BIN_DIR OUT_DIR          # the whole demo again (make demo-reproducible)
#   demo_reproducible.sh BIN_DIR OUT_DIR --quick  # the test's check: the first run's trained models
#                                                 # reused, every other stage again, on one thread
set -euo pipefail
bin=$1
out=$2
quick=${3:-}
src=$(cd "$(dirname "$0")/.." && pwd)
[[ -d "$out" ]] || { echo "demo_reproducible: no finished demo run in $out" >&2; exit 1; }
rm -rf "$out.first"
mv "$out" "$out.first"
if [[ $quick == --quick ]]; then
  # The trainings' own reproducibility (same seed, same bytes; resumed = straight) is each trainer's
  # unit test's; this reruns every other stage on them, on one thread where the first run had them all.
  export DEMO_TRAINED="$out.first" DEMO_THREADS=1
elif [[ -n $quick ]]; then
  echo "demo_reproducible: unknown option $quick (--quick or nothing)" >&2; exit 1
fi
bash "$src/examples/demo.sh" "$bin" "$out" > "$out.second.log" 2>&1 || { tail -20 "$out.second.log"; exit 1; }
/usr/bin/python3 "$src/examples/compare_runs.py" "$out.first" "$out"
