#!/usr/bin/env bash
# Runs the demo again into the folder of a finished run (after moving that run aside, so every
# path the outputs record is the same) and checks that every output but the logs has the same
# bytes (examples/compare_runs.py).
#   demo_reproducible.sh BIN_DIR OUT_DIR
set -euo pipefail
bin=$1
out=$2
src=$(cd "$(dirname "$0")/.." && pwd)
[[ -d "$out" ]] || { echo "demo_reproducible: no finished demo run in $out" >&2; exit 1; }
rm -rf "$out.first"
mv "$out" "$out.first"
bash "$src/examples/demo.sh" "$bin" "$out" > "$out.second.log" 2>&1 || { tail -20 "$out.second.log"; exit 1; }
/usr/bin/python3 "$src/examples/compare_runs.py" "$out.first" "$out"
