#!/usr/bin/env bash
# The floor under lockstep's steps a second here: build/bench/lcm_ring's three
# processes answering each other over LCM udpm (four messages a step, no
# work), ROUNDS times without and with the kernel's delivery by channel, each
# round in its own private network namespace (scripts/netns-run).
#   bench/lcm_ring.sh [BUILD_DIR] [ROUNDS] [STEPS]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
rounds=${2:-5}
steps=${3:-30000}
ring="$build/bench/lcm_ring"
for i in $(seq "$rounds"); do
  for f in "" --filter; do
    "$here/scripts/netns-run" sh -c "
      '$ring' 1 0 $f 2>/dev/null & a=\$!; '$ring' 2 0 $f 2>/dev/null & b=\$!
      '$ring' 0 $steps $f; kill \$a \$b; wait 2>/dev/null || true"
  done
done
