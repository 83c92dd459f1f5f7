#!/usr/bin/env bash
# The tools LCM users already have, on nomoto's traffic and recordings (the
# LCM parts inside scripts/netns-run; ctest runs the spy mode inside it, the
# python mode outside, since making its venv needs PyPI):
#   tools_test.sh spy SRC BIN      lcm-spy (scripts/spy) under Xvfb sees our
#       types and draws its window over a live loop (screenshot kept in
#       BIN/spy_screenshot.png); the jar's classes decode a whole recording.
#   tools_test.sh python SRC BIN   the Python example reads a recording with
#       lcm.EventLog and our generated types and plots the heading; its last
#       tick is the CSV's that nomoto convert writes.
set -euo pipefail
mode=$1 src=$2 bin=$3
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# waits up to $1 s for the command in the remaining arguments to succeed
wait_for() { local end=$((SECONDS + $1)); shift; until "$@"; do [ $SECONDS -lt $end ] || return 1; sleep 0.2; done; }

record() {  # a lockstep zigzag in waves recorded by the handshake recorder (in a namespace of its own)
  "$src/scripts/netns-run" "$bin/nomoto" run --processes --clock lockstep --ship "$src/ships/nomoto_freighter.toml" --law hysteresis \
    --delta 10 --psi 10 --duration 120 --sea rms_deg=2,omega=0.6,zeta=0.1 --record "$1" >/dev/null
}

case $mode in
spy)
  export BUILD_DIR=$bin
  jar=$("$src/scripts/spy" --jar)
  # the jar's classes are ours: every message of a recording decodes
  record "$work/run.lcmlog"
  javac -nowarn -cp "/usr/share/java/lcm.jar:$jar" -d "$work" "$src/tests/java/DecodeLog.java"
  java -cp "/usr/share/java/lcm.jar:$jar:$work" DecodeLog "$work/run.lcmlog" | tee "$work/decoded.txt"
  grep -q "SHIP_STATE decoded 1201 undecodable 0" "$work/decoded.txt" || fail "SHIP_STATE: not 1201 decoded ticks"
  grep -q "DISTURBANCE decoded 1201 undecodable 0" "$work/decoded.txt" || fail "DISTURBANCE: not 1201 decoded ticks"
  # lcm-spy on a display of its own, over a live realtime loop
  display=":$((50 + RANDOM % 400))"
  Xvfb "$display" -screen 0 1024x700x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
  pids+=($!)
  wait_for 20 test -e "/tmp/.X11-unix/X${display#:}" || fail "Xvfb did not start"
  "$bin/nomoto" run --processes --clock realtime --ship "$src/ships/nomoto_freighter.toml" --law pid --setpoint 20 \
    --kp 1.5 --ki 0.002 --kd 30 --duration 60 >/dev/null 2>&1 &
  pids+=($!)
  DISPLAY=$display "$src/scripts/spy" >"$work/spy.log" 2>&1 &
  pids+=($!)
  ntypes=$(ls "$src"/lcmtypes/*.lcm | wc -l)
  wait_for 60 grep -q "Found $ntypes LCM types" "$work/spy.log" ||
    { cat "$work/spy.log"; fail "lcm-spy did not find our $ntypes types"; }
  # the window is drawn: its 800 x 600 light-grey pixels lift the mean of the
  # black 1024 x 700 root well above 0
  shot="$bin/spy_screenshot.png"
  drawn() {
    DISPLAY=$display xwd -root -silent >"$work/shot.xwd" || return 1
    xwdtopnm <"$work/shot.xwd" 2>/dev/null | pnmtopng >"$shot" 2>/dev/null || return 1
    local mean
    mean=$(xwdtopnm <"$work/shot.xwd" 2>/dev/null | ppmtopgm | pamsumm -mean -brief 2>/dev/null) || return 1
    awk -v m="$mean" 'BEGIN { exit !(m > 60) }'
  }
  sleep 3  # let the table fill with a few seconds of traffic (the check below waits for the window itself)
  wait_for 30 drawn || fail "no lcm-spy window in the screenshot"
  grep -q "Undecodable\|Exception" "$work/spy.log" && { cat "$work/spy.log"; fail "lcm-spy reported errors"; }
  echo "lcm-spy window drawn; screenshot $shot"
  ;;
python)
  export BUILD_DIR=$bin
  py=$("$src/scripts/python-env")
  record "$work/run.lcmlog"
  "$bin/nomoto" convert "$work/run.lcmlog" --csv "$work/run.csv" >/dev/null
  out=$(PYTHONPATH="$bin/lcmtypes/python" "$py" "$src/examples/python/plot_heading.py" "$work/run.lcmlog" "$work/h.png")
  echo "$out"
  [ "$(head -c 8 "$work/h.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "no PNG written"
  last=$(tail -n 1 "$work/run.csv")
  t=$(echo "$last" | cut -d, -f1) h=$(echo "$last" | cut -d, -f4)
  rows=$(($(wc -l <"$work/run.csv") - 1))
  echo "$out" | grep -q "^$rows ticks of source .*; last t = $t s, heading = $h deg" ||
    fail "the example's last tick is not the CSV's ($rows ticks, t = $t, heading = $h)"
  ;;
*) fail "unknown mode $mode" ;;
esac
echo PASS
