#!/usr/bin/env bash
# Benchmarks of the three LCM processes (not tests), each run inside its own
# private network namespace (scripts/netns-run):
#   lockstep throughput without and with the handshake recorder, and
#   realtime loop latency at 10 Hz and 50 Hz (DURATION seconds each, default 600).
#   bench/loop_processes.sh [BUILD_DIR] [DURATION]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
dur=${2:-600}
ship="$here/ships/nomoto_freighter.toml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== lockstep throughput, 36001 steps (1 h of ship time), no recorder"
for i in 1 2 3; do
  "$here/scripts/netns-run" "$build/nomoto" run --processes --ship "$ship" --law hysteresis --delta 10 \
    --duration 3600 2>&1 | grep "lockstep done"
done
echo "== lockstep throughput, 36001 steps, signed loop (--key: every message signed and verified)"
"$build/nomoto" keygen "$tmp/rig.key" >/dev/null
for i in 1 2 3; do
  "$here/scripts/netns-run" "$build/nomoto" run --processes --ship "$ship" --law hysteresis --delta 10 \
    --duration 3600 --key "$tmp/rig.key" 2>&1 | grep "lockstep done"
done
echo "== lockstep throughput, 36001 steps, handshake recorder (nomoto-record)"
for i in 1 2 3; do
  "$here/scripts/netns-run" "$build/nomoto" run --processes --ship "$ship" --law hysteresis --delta 10 \
    --duration 3600 --record "$tmp/run$i.lcmlog" 2>&1 | grep -E "lockstep done|sequence gaps"
done
# Hardware-in-the-loop practice: the loop's processes run with real-time
# priority where allowed (root: SCHED_FIFO 50), so other work on the machine
# cannot delay them. RT= (empty) runs them at normal priority.
RT=${RT-$(if [ "$(id -u)" -eq 0 ] && command -v chrt >/dev/null; then echo "chrt -f 50"; fi)}
echo "== realtime priority: ${RT:-none}"
for hz in 10 50; do
  dt=$(python3 -c "print(1/$hz)")
  echo "== the bare timer at $hz Hz for $dur s (the floor under the ship's tick lateness)"
  $RT "$build/bench/timer_jitter" "$hz" "$dur"
  echo "== realtime $hz Hz for $dur s: loop latency (ship publishes k -> receives the rudder state answering k)"
  "$here/scripts/netns-run" sh -c "
    $RT '$build/nomoto-gear' --clock realtime --publish-hz $hz 2>/dev/null & g=\$!
    $RT '$build/nomoto-pilot' --clock realtime --law pid --setpoint 10 --kp 1.5 --ki 0.002 --kd 30 2>/dev/null & p=\$!
    $RT '$build/nomoto-ship' --clock realtime --dt $dt --ship '$ship' --duration $dur 2>&1 | grep -E 'latency|lateness'
    kill \$g \$p; wait"
done
