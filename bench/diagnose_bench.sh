#!/usr/bin/env bash
# nomoto diagnose on 4 manoeuvres x 5,001 samples (500 s at 0.1 s), full
# catalog, leave-one-out: wall time, fits, time per fit. A first-order ship
# with a hidden residual helm of 0.8 deg, seeded instrument noise.
#   bench/diagnose_bench.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seed=0
for z in "10 10" "20 20" "15 5" "10 5"; do
  set -- $z
  seed=$((seed + 1))
  "$build/nomoto" run --model nomoto1+rudder_bias --param K=0.06 --param T=25 --param rudder_bias.bias_deg=0.8 \
    --law hysteresis --delta "$1" --psi "$2" --duration 500 --heading-noise 0.05 --yaw-rate-noise 0.02 \
    --seed $seed --csv "$tmp/zz$1_$2.csv" > /dev/null
done
start=$(date +%s.%N)
"$build/nomoto" diagnose "$tmp"/*.csv --out "$tmp/diag" > "$tmp/summary.txt"
end=$(date +%s.%N)
python3 - "$tmp/diag/diagnosis.json" "$start" "$end" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); wall = float(sys.argv[3]) - float(sys.argv[2])
print(f"diagnose 4 x 5001 samples, {len(d['ladder'])} candidates, {d['fits']} fits and evaluations: "
      f"{wall:.2f} s wall, {1000 * wall / d['fits']:.1f} ms per fit; missing: {d['missing_effects']}")
PY
