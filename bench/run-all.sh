#!/usr/bin/env bash
# Every benchmark, one after the other (numbers for notes; tests never depend
# on them): the in-process loop, the fits, nomoto fit against scipy, and the
# three LCM processes (lockstep throughput, realtime latency; DURATION s each)
# and the bare LCM ring under them.
# With --pvs PATH (a clone of PythonVehicleSimulator), also nomoto against
# its frigate's hour, side by side (bench/vs_pvs.sh).
#   bench/run-all.sh [--pvs PVS_CLONE] [BUILD_DIR] [DURATION]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
pvs=""
if [ "${1:-}" = "--pvs" ]; then pvs=$2; shift 2; fi
build=${1:-$here/build}
dur=${2:-60}
if [ -n "$pvs" ]; then
  echo "=== nomoto against PythonVehicleSimulator (bench/vs_pvs.sh)"
  "$here/bench/vs_pvs.sh" "$build" "$pvs"
fi
echo "=== in-process closed loop (build/bench/loop_bench)"
"$build/bench/loop_bench" --benchmark_min_time=1
echo "=== fits (build/bench/fit_bench)"
"$build/bench/fit_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
echo "=== nomoto fit against scipy (bench/fit_vs_scipy.sh)"
"$here/bench/fit_vs_scipy.sh" "$build"
echo "=== the diagnosis (bench/diagnose_bench.sh)"
"$here/bench/diagnose_bench.sh" "$build"
echo "=== campaigns the size of real ones (bench/diagnose_campaigns.sh)"
"$here/bench/diagnose_campaigns.sh" "$build"
echo "=== the floor under lockstep: a bare three-process LCM ring (bench/lcm_ring.sh)"
"$here/bench/lcm_ring.sh" "$build" 3
echo "=== LCM processes (bench/loop_processes.sh, $dur s realtime)"
"$here/bench/loop_processes.sh" "$build" "$dur"
