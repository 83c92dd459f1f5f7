#!/usr/bin/env bash
# The README runs as written: every command of its ```sh blocks, in order, in
# a scratch folder (with ships/ linked in), with this build tree's binaries on
# the PATH. The LCM ones (run --processes, setpoint) run inside
# scripts/netns-run; a realtime run is shortened to 5 s; scripts/setup and
# scripts/test are skipped (scripts/demo runs, writing into the scratch folder).
#   tests/readme_test.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
src=$1; build=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
ln -s "$src/ships" "$scratch/ships"
export PATH="$build:$PATH"
cd "$scratch"
commands=$(awk '/^```sh$/ {on = 1; next} /^```$/ {on = 0} on' "$src/README.md")
n=0; failed=0
while IFS= read -r line; do
  cmd=${line%%  #*}                     # a trailing comment
  cmd=$(echo "$cmd" | sed 's/[[:space:]]*$//')
  [ -z "$cmd" ] && continue
  case "$cmd" in
    scripts/setup*|scripts/test*|export\ PATH=*) echo "skip: $cmd"; continue ;;
    scripts/demo*) cmd="BUILD_DIR='$build' DEMO_DIR='$scratch/demo' '$src/$cmd'" ;;
  esac
  if [[ "$cmd" == *"--clock realtime"* ]]; then
    cmd=$(echo "$cmd" | sed -E 's/--duration [0-9.]+/--duration 5/')
  fi
  if [[ "$cmd" == *"--processes"* || "$cmd" == "nomoto setpoint"* ]]; then
    cmd="'$src/scripts/netns-run' $cmd"
  fi
  n=$((n + 1))
  echo "== $cmd"
  if ! bash -c "$cmd" > "$scratch/out.txt" 2>&1; then
    echo "FAILED (exit $?): $line"
    tail -20 "$scratch/out.txt"
    failed=$((failed + 1))
  fi
done <<< "$commands"
echo "$n commands from the README, $failed failed"
[ "$n" -gt 10 ] && [ "$failed" -eq 0 ]
