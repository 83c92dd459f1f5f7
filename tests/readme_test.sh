#!/usr/bin/env bash
# The README runs as written, and says what the programs print:
#  1. every command of its ```sh blocks runs, in order, in one scratch folder
#     (as the tour does: ship files found by name, no ships/ link), with this
#     demo's binaries alone (below) and scripts/ (netns-run) on the PATH. LCM lines
#     that are not already inside netns-run run inside it; a realtime run is
#     shortened to 10 s; scripts/setup and scripts/test are skipped
#     (scripts/demo runs twice in a row, writing into the scratch folder: the
#     second run must start the demo's folder afresh);
#  2. every output shown in a ```text block is compared with the real one,
#     line by line. A block right after a ```sh block is the output of that
#     block's last command; a line "$ CMD" starts the output of CMD (a
#     command run above, or run here). A line "..." stands for any number of
#     lines; the lines shown must be consecutive in the real output
#     otherwise. Before its first and after its last shown line an output may
#     hold more. Output is stdout; trailing blanks are ignored. A number may
#     differ by one unit of its last printed digit (CPUs' libm differ in the
#     last bit, and an ill-conditioned fit carries that to the printed
#     digits); anything else must be as shown.
# Also: the clone stays clean (the tour writes into its scratch folder).
#   tests/readme_test.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
src=$1; build=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# The programs on the PATH are the demo's alone: copies of what `scripts/demo`
# builds (`scripts/demo --targets`), in a prefix of their own with the clone's
# ship files as an install has them, so that every later section runs as from
# a fresh clone after the demo, with nothing else built.
bin="$scratch/.demo-prefix/bin"
mkdir -p "$bin" "$scratch/.demo-prefix/share/nomoto"
ln -s "$src/ships" "$scratch/.demo-prefix/share/nomoto/ships"
for t in $("$src/scripts/demo" --targets); do
  f="$build/$t"
  # a CMake target whose file has another name (nomoto_cli -> nomoto): ninja's phony input
  [ -x "$f" ] && [ -f "$f" ] || f="$build/$(ninja -C "$build" -t query "$t" | awk '/input: phony/{getline; print $1; exit}')"
  if [ -f "$f" ] && [ -x "$f" ]; then cp "$f" "$bin/"; fi  # (the programs; the man pages are no program)
done
export PATH="$bin:$src/scripts:$PATH"
cd "$scratch"
mkdir -p "$scratch/.outputs"
# the files the commands leave in the clone (untracked ones: edits to tracked files during a run are the developer's)
untracked() { git -C "$src" status --porcelain --untracked-files=all 2>/dev/null | grep '^??' || true; }
status_before=$(untracked)

# --- 1. run the commands, keeping each one's stdout --------------------------
n=0; failed=0
declare -A output_of   # README command line -> file with its stdout
last_cmd=""
run_one() {  # LINE (as in the README, without its comment) -> runs it, sets output_of
  local line=$1 cmd=$1
  case "$cmd" in
    scripts/setup*|scripts/test*|export\ PATH=*|cd\ *) echo "skip: $cmd"; return 0 ;;
    scripts/demo*) cmd="BUILD_DIR='$build' DEMO_DIR='$scratch/demo' '$src/$cmd' && BUILD_DIR='$build' DEMO_DIR='$scratch/demo' '$src/$cmd'" ;;
  esac
  if [[ "$cmd" == *"--clock realtime"* ]]; then
    cmd=$(echo "$cmd" | sed -E 's/--duration [0-9.]+/--duration 10/')
  fi
  if [[ ( "$cmd" == *"--processes"* || "$cmd" == "nomoto setpoint"* ) && "$cmd" != netns-run* ]]; then
    cmd="netns-run $cmd"
  fi
  n=$((n + 1))
  local f="$scratch/.outputs/$n.out"
  echo "== $cmd"
  bash -c "$cmd" > "$f" 2> "$scratch/.outputs/$n.err"
  local rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "FAILED (exit $rc): $line"
    tail -n 20 "$f" "$scratch/.outputs/$n.err"
    failed=$((failed + 1))
  fi
  output_of["$line"]=$f
}

# --- 2. compare a shown output with the real one -----------------------------
compared=0; mismatched=0
check_shown() {  # COMMAND SHOWN_FILE
  local cmd=$1 shown=$2
  local real=${output_of["$cmd"]:-}
  if [ -z "$real" ]; then run_one "$cmd"; real=${output_of["$cmd"]}; fi
  compared=$((compared + 1))
  if ! python3 - "$shown" "$real" "$cmd" <<'PY'
import sys
shown = [l.rstrip() for l in open(sys.argv[1]).read().split("\n")]
real = [l.rstrip() for l in open(sys.argv[2]).read().split("\n")]
cmd = sys.argv[3]
while shown and shown[-1] == "": shown.pop()
import re
NUM = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
def same(s, r):
    # equal, or equal but for numbers one unit apart in the shown number's
    # last printed digit (a last-bit difference between CPUs' libm that an
    # ill-conditioned fit carries to the third digit: 10.4 here, 10.3 there)
    if s == r:
        return True
    ts, tr = NUM.split(s), NUM.split(r)
    ns, nr = NUM.findall(s), NUM.findall(r)
    if ts != tr or len(ns) != len(nr):
        return False
    for a, b in zip(ns, nr):
        if a == b:
            continue
        m = re.fullmatch(r"[-+]?\d+(?:\.(\d+))?(?:e([-+]?\d+))?", a)
        ulp = 10.0 ** (-len(m.group(1) or "") + int(m.group(2) or 0))
        if abs(float(a) - float(b)) > ulp * 1.000001:
            return False
    return True
def match(si, ri, gap):
    # shown[si:] against real[ri:]; gap: any number of real lines may come first
    while si < len(shown):
        if shown[si] == "...":
            gap, si = True, si + 1
            continue
        if gap:
            for k in range(ri, len(real)):
                if same(shown[si], real[k]) and match(si + 1, k + 1, False):
                    return True
            return False
        if ri >= len(real) or not same(shown[si], real[ri]):
            return False
        si, ri = si + 1, ri + 1
    return True
if not match(0, 0, True):
    # the first shown line that cannot be placed, for the message
    print(f"README output of `{cmd}` differs from the program's:")
    print("--- shown in the README"); print("\n".join(shown))
    print("--- printed by the program"); print("\n".join(real))
    sys.exit(1)
PY
  then mismatched=$((mismatched + 1)); fi
}

# Walk the README: sh blocks run, text blocks compared, in document order.
mode=""; block_cmds=(); text=""; text_cmd=""; after_sh=""
flush_text() {
  if [ -n "$text_cmd" ]; then printf '%s' "$text" > "$scratch/.shown"; check_shown "$text_cmd" "$scratch/.shown"; fi
  text=""; text_cmd=""
}
while IFS= read -r raw; do
  line=$raw
  # fences may be indented (a block inside a list item): strip the indent
  stripped=$(echo "$line" | sed -E 's/^[[:space:]]+//')
  if [ -z "$mode" ]; then
    case "$stripped" in
      '```sh') mode=sh; indent=$(( ${#line} - ${#stripped} )); block_cmds=(); continue ;;
      '```text') mode=text; indent=$(( ${#line} - ${#stripped} )); text=""; text_cmd="$after_sh"; continue ;;
      '```'*) mode=other; continue ;;
    esac
    [ -n "$(echo "$line" | tr -d '[:space:]')" ] && after_sh=""
    continue
  fi
  if [ "$stripped" = '```' ]; then
    if [ "$mode" = sh ]; then
      after_sh=""
      [ ${#block_cmds[@]} -gt 0 ] && after_sh=${block_cmds[-1]}
    elif [ "$mode" = text ]; then
      flush_text; after_sh=""
    fi
    mode=""; continue
  fi
  line=${line:$indent}
  case "$mode" in
    sh)
      cmd=${line%%  #*}
      cmd=$(echo "$cmd" | sed 's/[[:space:]]*$//')
      [ -z "$cmd" ] && continue
      run_one "$cmd"
      block_cmds+=("$cmd") ;;
    text)
      if [[ "$line" == '$ '* ]]; then flush_text; text_cmd=${line#\$ }; continue; fi
      text+="$line"$'\n' ;;
  esac
done < "$src/README.md"

echo "$n commands from the README, $failed failed; $compared shown outputs compared, $mismatched differ"
status_after=$(untracked)
dirty=0
if [ "$status_before" != "$status_after" ]; then
  echo "the README's commands left files in the clone (git status):"; diff <(echo "$status_before") <(echo "$status_after"); dirty=1
fi
[ "$n" -gt 10 ] && [ "$failed" -eq 0 ] && [ "$compared" -ge 5 ] && [ "$mismatched" -eq 0 ] && [ "$dirty" -eq 0 ]
