#!/usr/bin/env bash
# The diagnosis benchmark in one command: draw the campaigns, diagnose them,
# score the diagnoses (bench/diagnosis_matrix/README.md).
#   bench/diagnosis_matrix/run-matrix.sh --n 500 --out /tmp/dm [--subset K] [--serial] [--workers 2] [--jobs 1]
#                                        [--build BUILD_DIR] [--tag NAME]
# --n fixes the draw (campaign i is the same for every N); --subset K takes
# its first K. --build diagnoses with another build tree's package (another
# commit); --tag NAME keeps its results apart: OUT/results-NAME, OUT/table-NAME.md. Resumable: campaigns drawn and results written are kept, so
# the same command again goes on where it stopped. The table is printed and
# written to OUT/table.md. Needs the clone's build (scripts/setup,
# scripts/build: BUILD_DIR, default build/) and its venv.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
clone=$(cd "$here/../.." && pwd)
build=${BUILD_DIR:-$clone/build}
py=${PYTHON:-$build/venv/bin/python}
n=500 out= subset= serial= workers=2 jobs=1 tag=
while [ $# -gt 0 ]; do
  case $1 in
    --n) n=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --subset) subset=$2; shift 2 ;;
    --serial) serial=--serial; shift ;;
    --workers) workers=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --tag) tag=-$2; shift 2 ;;
    *) echo "run-matrix.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "run-matrix.sh: give --out DIR" >&2; exit 2; }
k=${subset:-$n}
[ "$k" -le "$n" ] || k=$n
"$py" "$here/draw.py" --n "$n" --subset "$k" --out "$out/campaigns" --jobs "$jobs"
"$py" "$here/run.py" --campaigns "$out/campaigns" --results "$out/results$tag" --first "$k" --build "$build" \
  --label "${tag#-}" --workers "$workers" $serial
"$py" "$here/score.py" --campaigns "$out/campaigns" --results "$out/results$tag" --first "$k" \
  --markdown "$out/table$tag.md" --scores "$out/scores$tag.json"
