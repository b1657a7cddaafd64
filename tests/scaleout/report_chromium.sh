#!/usr/bin/env bash
# navforge report on a finished demo run, opened in headless Chromium: every plot must load and
# the page must raise no error (the page's own check, read from the DOM Chromium dumps after
# loading it); a screenshot goes beside the report for a person to look at.
#   report_chromium.sh BIN_DIR DEMO_OUT_DIR
set -euo pipefail
bin=$(cd "$1" && pwd)
demo=$(cd "$2" && pwd)
report="$demo.report"
rm -rf "$report"
"$bin/navforge" report "$demo" -o "$report"
for f in index.html plots/path_edges.png plots/path_distance.png plots/instruction_words.png plots/teacher_actions.png \
         plots/stage_seconds.png plots/pretrain_both.png plots/pretrain_mlm.png; do
  [[ -s "$report/$f" ]] || { echo "missing: $report/$f"; exit 1; }
done
# The demo's four contact sheets (a bedroom, a kitchen, a living room, a flight), each on the page.
sheets=$(cd "$demo" && ls views_*.png)
[[ $(wc -w <<< "$sheets") -eq 4 ]] || { echo "expected 4 contact sheets in $demo, found: $sheets"; exit 1; }
for f in $sheets; do
  cmp -s "$demo/$f" "$report/plots/$f" || { echo "contact sheet $f not in the report"; exit 1; }
done
grep -c 'alt="The 36 views of ' "$report/index.html" | grep -qx 4 || { echo "the page does not show the 4 contact sheets"; exit 1; }
browser=(chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --virtual-time-budget=5000)
dom=$("${browser[@]}" --dump-dom "file://$report/index.html" 2> "$report/chromium.log")
status=$(grep -o '<p id="status"[^<]*' <<< "$dom" || true)
echo "page status: $status"
grep -q 'data-ok="yes"' <<< "$status" || { echo "the page did not load every plot without errors"; exit 1; }
plots=$(grep -c '<img class="plot"' "$report/index.html")
grep -q "plots $plots/$plots, errors 0" <<< "$status" || { echo "expected $plots plots loaded"; exit 1; }
"${browser[@]}" --window-size=1100,3200 --screenshot="$report/screenshot.png" "file://$report/index.html" \
  2>> "$report/chromium.log" > /dev/null
[[ -s "$report/screenshot.png" ]] || { echo "no screenshot"; exit 1; }
# Bad input: named, exit 1.
set +e
out=$("$bin/navforge" report "$demo/no-such-folder" 2>&1); rc=$?
set -e
[[ $rc -eq 1 && $out == *no-such-folder* ]] || { echo "bad input not reported: rc $rc: $out"; exit 1; }
echo "report_chromium: $plots plots loaded, no errors; screenshot $report/screenshot.png"
