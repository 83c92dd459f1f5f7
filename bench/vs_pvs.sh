#!/usr/bin/env bash
# nomoto against PythonVehicleSimulator (PVS), side by side on this machine in
# one run (numbers for notes; tests never depend on them). PVS's frigate, a
# nonlinear Nomoto ship under its own heading autopilot, one hour (9 m/s, a
# 30 deg heading, 36,000 steps of 0.1 s), is the yardstick; each nomoto figure
# is printed with its ratio to that hour:
#   - the PID hour: the freighter, a 30 deg course change, --csv (in process);
#   - the same hour in waves (--sea rms_deg=5,omega=0.6,zeta=0.1);
#   - the README's `nomoto keep` study (three laws x 10 seeds x 1 h in a seaway);
#   - lockstep over LCM, three processes, the PID hour (steps/s; in a private
#     network namespace, scripts/netns-run).
# nomoto's times are the best of 3 runs (PVS's, one run: a minute or more).
# PVS runs in its own venv (numpy and matplotlib, pinned; PVS's lib imports
# matplotlib), made here on first use.
#   bench/vs_pvs.sh BUILD_DIR PVS_CLONE     (git clone https://github.com/cybergalactic/PythonVehicleSimulator)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -ne 2 ]; then echo "usage: bench/vs_pvs.sh BUILD_DIR PVS_CLONE" >&2; exit 2; fi
build=$(cd "$1" && pwd)
pvs=$(cd "$2" && pwd)
[ -f "$pvs/src/python_vehicle_simulator/vehicles/frigate.py" ] || { echo "vs_pvs: $pvs is not a PythonVehicleSimulator clone" >&2; exit 2; }
venv=${NOMOTO_PVS_VENV:-$here/build/venv-pvs}
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check numpy==2.4.6 matplotlib==3.11.2 >&2
ship="$here/ships/nomoto_freighter.toml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pid=(--law pid --setpoint 30 --kp 1.5 --ki 0.002 --kd 30 --duration 3600)
# best wall time [s] of 3 runs of a command (its output discarded)
best() {
  local b=""
  for _ in 1 2 3; do
    local s e
    s=$(date +%s.%N)
    "$@" > /dev/null 2>&1
    e=$(date +%s.%N)
    b=$(python3 -c "a, b = '$b', $e - $s; print(b if not a else min(float(a), b))")
  done
  echo "$b"
}
echo "== PythonVehicleSimulator $(git -C "$pvs" rev-parse --short HEAD 2>/dev/null || echo '?'): the frigate's hour"
pvs_out=$("$venv/bin/python" "$here/bench/pvs_frigate.py" "$pvs")
echo "   $pvs_out"
pvs_s=${pvs_out%% s;*}
pid_s=$(best "$build/nomoto" run --ship "$ship" "${pid[@]}" --csv "$tmp/pid.csv")
waves_s=$(best "$build/nomoto" run --ship "$ship" "${pid[@]}" --sea rms_deg=5,omega=0.6,zeta=0.1 --csv "$tmp/waves.csv")
keep_s=$(best "$build/nomoto" keep --ship "$ship" --sea rms_deg=5,omega=0.6,zeta=0.1 \
  --wind steady_deg=1,gust_rms_deg=1,gust_tau_s=30 --sensor-noise heading_deg=0.05 --seeds 10 \
  --compare 'plain: --law deadband --band 1 --gain 1' --compare 'lowpass: --law deadband --band 1 --gain 1 --lowpass 10' \
  --compare 'pid: --law pid --kp 1.5 --ki 0.002 --kd 30' --json "$tmp/keep.json")
lock=""
for _ in 1 2 3; do
  l=$("$here/scripts/netns-run" "$build/nomoto" run --processes --clock lockstep --ship "$ship" "${pid[@]}" 2>&1 |
      sed -n 's/.*(\([0-9]*\) steps\/s).*/\1/p')
  lock="$lock ${l:-?}"
done
integrator=$("$build/nomoto" run --ship "$ship" "${pid[@]}" | sed -n 's/.*solver steps (\(.*\)),.*/\1/p')
python3 - "$pvs_s" "$pid_s" "$waves_s" "$keep_s" "$integrator" $lock <<'PY'
import sys
pvs, pid, waves, keep = map(float, sys.argv[1:5])
integ, lock = sys.argv[5], sys.argv[6:]
print(f"{'measure':58s} {'seconds':>9s} {'x PVS hour':>11s}")
print(f"{'PVS frigate, heading autopilot, 1 h (36,000 steps)':58s} {pvs:9.3f} {1:11.0f}")
print(f"{'nomoto run, PID hour (' + integ + ')':58s} {pid:9.3f} {pvs / pid:11.0f}")
print(f"{'nomoto run, PID hour in waves':58s} {waves:9.3f} {pvs / waves:11.0f}")
print(f"{'nomoto keep, 3 laws x 10 seeds x 1 h in a seaway':58s} {keep:9.3f} {pvs / keep:11.1f}")
print(f"lockstep over LCM, three processes, the PID hour: {' '.join(lock)} steps/s")
PY
