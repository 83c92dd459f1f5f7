#!/usr/bin/env bash
# The diagnosis report renders in a real browser: nomoto diagnose on the
# other simulator's rudder-bias campaign writes DIR/report.html; headless
# Chromium loads it, runs its script, and the DOM it dumps must show every
# image loaded (data-loaded="yes", none missing), the sections, and the
# findings in the user's words (the helm as an angle and a side; K' and T'
# for the length and speed given; the verdicts: what the ladder achieved,
# nothing unexplained, what cannot be tested), the validation plot's log
# scale and the rudder beside the heading said in words; a screenshot must be
# written.
#   tests/report_test.sh NOMOTO DATA_DIR
set -euo pipefail
nomoto=$1; data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$nomoto" diagnose "$data"/d01_*.csv --out "$tmp/diag" --length 150 --speed 8 > "$tmp/summary.txt"
grep -q "missing effects: rudder_bias" "$tmp/summary.txt"
chrome=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chrome" ] || { echo "no chromium (scripts/setup installs it)"; exit 1; }
flags=(--headless --disable-gpu --no-sandbox --allow-file-access-from-files --virtual-time-budget=10000
       --user-data-dir="$tmp/profile")
"$chrome" "${flags[@]}" --dump-dom "file://$tmp/diag/report.html" > "$tmp/dom.html" 2> "$tmp/chrome.log"
imgs=$(grep -o '<img ' "$tmp/dom.html" | wc -l)
loaded=$(grep -o 'data-loaded="yes"' "$tmp/dom.html" | wc -l)
echo "report: $imgs images, $loaded loaded"
[ "$imgs" -ge 4 ] || { echo "expected at least 4 images"; exit 1; }
[ "$imgs" -eq "$loaded" ] || { echo "images missing:"; grep -o '<img[^>]*>' "$tmp/dom.html"; exit 1; }
grep -q 'data-images-missing="0"' "$tmp/dom.html"
for s in "The ladder" "Final parameters" "Where the final model still fails" "rudder_bias.bias_deg" \
         "the rudder's neutral sits 1.00 deg to port" "nondimensional (L = 150 m, U = 8 m/s): K' = 0.8437, T' = 1.867" \
         "<h2>In words</h2>" "the ladder took the error on the held-out manoeuvres from " \
         "nothing is left unexplained: the residual is at the heading noise (0.05 deg)" \
         "not testable with these data: propeller_race (the speed falls by less than 10 %" \
         "the bars are on a log scale, from " "the rudder angle (grey, right axis)"; do
  grep -qF "$s" "$tmp/dom.html" || { echo "section missing: $s"; exit 1; }
done
# every effect's words (each accepted effect of a final model) and the verdicts: tests/report_words_test.cpp
"$chrome" "${flags[@]}" --window-size=1200,3000 --screenshot="$tmp/shot.png" "file://$tmp/diag/report.html" 2>> "$tmp/chrome.log"
[ "$(stat -c %s "$tmp/shot.png")" -gt 20000 ] || { echo "screenshot too small"; exit 1; }
echo "report renders; every image loads"
