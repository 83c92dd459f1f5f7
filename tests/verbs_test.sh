#!/usr/bin/env bash
# The verbs `nomoto --help` lists and the README's table of verbs ("The CLI")
# are the same set: a verb added or renamed in one place only fails here.
#   tests/verbs_test.sh NOMOTO_CLI README
set -euo pipefail
cli=$1 readme=$2
help=$("$cli" --help | awk '/^Subcommands:/ {on = 1; next} on && NF {print $1}' | sort)
table=$(awk '/^## The CLI/ {on = 1} on && /^\| `[a-z-]+` \|/ {gsub(/[|` ]/, "", $2); print $2} /^## / && !/The CLI/ {on = 0}' "$readme" | sort)
[ -n "$help" ] || { echo "no verbs in '$cli --help'" >&2; exit 1; }
[ -n "$table" ] || { echo "no table of verbs under '## The CLI' in $readme" >&2; exit 1; }
if [ "$help" != "$table" ]; then
  echo "the verbs of '$cli --help' and of the README's table differ:" >&2
  diff <(echo "$help") <(echo "$table") | sed 's/^</  only in --help:/; s/^>/  only in the README:/' | grep only >&2
  exit 1
fi
echo "$(echo "$help" | wc -l) verbs, the same in --help and the README"
