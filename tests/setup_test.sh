#!/usr/bin/env bash
# scripts/setup talks (issue 39, finding 3): it announces its three steps
# with their expected times before it starts, says each one done with its
# time, and ends with its total. Run where everything is present (the
# build's venv and signalk-server, made by the set-up that built this tree):
# it checks, installs nothing, and says so.
#   tests/setup_test.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
src=$1; build=$2
out=$(BUILD_DIR="$build" "$src/scripts/setup" 2>&1)
rc=$?
echo "$out"
fail=0
expect() {  # a regular expression the output must match
  if ! grep -qE -- "$1" <<< "$out"; then echo "FAILED: no line matching: $1"; fail=1; fi
}
[ "$rc" -eq 0 ] || { echo "FAILED: scripts/setup exit $rc"; fail=1; }
expect '^setup: 3 steps: \[1\] the Debian packages \(.*min.*\), \[2\] .*PyPI.*\(.*min.*\), \[3\] signalk-server.*\(.* s the first time\)$'
expect '^setup: \[1/3\] all [0-9]+ Debian packages present$'
expect '^python-env: all [0-9]+ pinned packages present in '
for n in 1 2 3; do expect "^setup: \[$n/3\] done in [0-9]+ s$"; done
expect '^setup: ready in [0-9]+ s$'
# the pip step lists its packages as it takes them (the script, read: nothing to run here)
grep -qF 'Collecting|Installing collected|Successfully installed' "$src/scripts/python-env" ||
  { echo "FAILED: scripts/python-env shows no progress of pip"; fail=1; }
exit $fail
