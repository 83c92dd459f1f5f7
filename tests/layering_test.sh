#!/usr/bin/env bash
# The processes of the loop (nomoto-ship, -gear, -pilot, -record) link
# neither the fit (libnomoto_ident) nor the diagnosis (libnomoto_diagnose,
# libnomoto_report): the LCM part reads recordings through io alone.
#   tests/layering_test.sh BIN_DIR
set -euo pipefail
bin=$1
bad=0
for p in nomoto-ship nomoto-gear nomoto-pilot nomoto-record; do
  libs=$(ldd "$bin/$p" | grep -o 'libnomoto_[a-z]*' | sort -u | tr '\n' ' ')
  [ -n "$libs" ] || { echo "$p: ldd lists no nomoto library" >&2; exit 1; }
  for forbidden in libnomoto_ident libnomoto_diagnose libnomoto_report libnomoto_analysis; do
    if grep -qw "$forbidden" <<< "$libs"; then echo "$p links $forbidden ($libs)" >&2; bad=1; fi
  done
  echo "$p: $libs"
done
exit $bad
