#!/usr/bin/env bash
# The diagnosis on campaigns the size of real ones (numbers for notes; tests
# never depend on them): wall time, fits, what was named and the validation
# error before and after.
#  - 13 zigzags of the Fig. 2 freighter (nomoto2) with a hidden residual helm
#    of 0.8 deg, 500 s each, seeded instrument noise, made here with our
#    simulator (goal: <= 120 s on 2 cores);
#  - with DATA_DIR, the six MARIN KVLCC2 files (marin_kvlcc2_*.csv: two 35 deg
#    turning circles and four zigzags; not in this repository; goal: <= 60 s).
#   bench/diagnose_campaigns.sh [BUILD_DIR] [DATA_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
data=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
report() {  # DIAGNOSIS_JSON START END NAME
  python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); wall = float(sys.argv[3]) - float(sys.argv[2])
b, f = d["base"], d["final"]
print(f"{sys.argv[4]}: {len(d['inputs'])} files, {d['fits']} fits and evaluations, {wall:.1f} s wall "
      f"({1000 * wall / max(d['fits'], 1):.0f} ms per fit); named: {', '.join(d['missing_effects']) or 'nothing'}; "
      f"validation {b['validation_rms_heading_deg']:.3f} -> {f['validation_rms_heading_deg']:.3f} deg "
      f"({f['label']})")
PY
}
seed=0
for z in "10 10" "20 20" "15 5" "10 5" "5 5" "25 25" "20 10" "15 15" "10 2" "20 5" "5 1" "25 10" "15 10"; do
  set -- $z
  seed=$((seed + 1))
  "$build/nomoto" run --ship "$here/ships/nomoto_freighter.toml" --model nomoto2+rudder_bias \
    --param rudder_bias.bias_deg=0.8 --law hysteresis --delta "$1" --psi "$2" --duration 500 \
    --heading-noise 0.05 --yaw-rate-noise 0.02 --seed $seed --csv "$tmp/zz$1_$2.csv" > /dev/null
done
start=$(date +%s.%N)
"$build/nomoto" diagnose "$tmp"/zz*.csv --out "$tmp/d13" > /dev/null
end=$(date +%s.%N)
report "$tmp/d13/diagnosis.json" "$start" "$end" "13 zigzags (hidden helm 0.8 deg)"
if [ -n "$data" ]; then
  shopt -s nullglob
  files=("$data"/marin_kvlcc2_*.csv)
  [ ${#files[@]} -gt 0 ] || { echo "no marin_kvlcc2_*.csv in $data" >&2; exit 2; }
  start=$(date +%s.%N)
  "$build/nomoto" diagnose "${files[@]}" --out "$tmp/marin" --length 320 --speed 7.97 > /dev/null
  end=$(date +%s.%N)
  report "$tmp/marin/diagnosis.json" "$start" "$end" "MARIN KVLCC2"
fi
