#!/usr/bin/env bash
# nomoto fit against scipy's least_squares over an RK4 simulation, on the same
# files: four manoeuvres x 5,000 samples of a first-order ship (K = 0.06 1/s,
# T = 25 s) with seeded noise (0.05 deg heading, 0.02 deg/s yaw rate), model
# nomoto1. Installs numpy and scipy into a venv in BUILD_DIR (benchmark only).
#   bench/fit_vs_scipy.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
venv="$build/bench-venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet numpy scipy
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ship=(--model nomoto1 --param K=0.06 --param T=25)
"$build/nomoto" run "${ship[@]}" --law hysteresis --delta 10 --psi 10 --duration 499.9 --csv "$tmp/zz10.csv" >/dev/null
"$build/nomoto" run "${ship[@]}" --law hysteresis --delta 20 --psi 20 --duration 499.9 --csv "$tmp/zz20.csv" >/dev/null
"$build/nomoto" run "${ship[@]}" --law hysteresis --delta 5 --psi 1 --duration 499.9 --csv "$tmp/mz5_1.csv" >/dev/null
"$build/nomoto" run "${ship[@]}" --programme step --amplitude 35 --duration 499.9 --csv "$tmp/turn35.csv" >/dev/null
"$venv/bin/python" - "$tmp"/*.csv <<'PY'
import csv, sys, numpy as np
rng = np.random.default_rng(2026)
for p in sys.argv[1:]:
    rows = list(csv.DictReader(open(p)))
    for r in rows:
        r["heading_deg"] = f'{float(r["heading_deg"]) + rng.normal(0, 0.05):.6f}'
        r["yaw_rate_degps"] = f'{float(r["yaw_rate_degps"]) + rng.normal(0, 0.02):.6f}'
    with open(p, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys())); w.writeheader(); w.writerows(rows)
PY
echo "== nomoto fit (exact discretisation), 3 runs"
for i in 1 2 3; do
  /usr/bin/time -f "  %e s wall" "$build/nomoto" fit "$tmp"/*.csv --model nomoto1 2>&1 | grep -E "K = |wall|nomoto1.K|nomoto1.T" | tr '\n' ' '; echo
done
echo "== scipy least_squares over RK4"
"$venv/bin/python" "$here/bench/scipy_fit.py" "$tmp"/*.csv
