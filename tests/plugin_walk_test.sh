#!/usr/bin/env bash
# The README's plugin walk (the ```sh walk block) runs as written, in a
# scratch folder with build/, examples/ and ships/ linked in and the build on
# the PATH, and every claim around it holds: without the plugin no catalog
# effect is accepted and a periodic residual near 15 s is reported; with it,
# wave_yaw is accepted first, its period within 10 %, the validation error
# falls by at least 30 % and nothing periodic is left.
#   tests/plugin_walk_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1; build=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
ln -s "$build" "$scratch/build"; ln -s "$src/examples" "$scratch/examples"; ln -s "$src/ships" "$scratch/ships"
export PATH="$build:$PATH"
cd "$scratch"
commands=$(awk '/^```sh walk$/ {on = 1; next} /^```$/ {on = 0} on' "$src/README.md")
[ -n "$commands" ] || { echo "no walk block in README.md"; exit 1; }
while IFS= read -r cmd; do
  [ -z "$cmd" ] && continue
  echo "== $cmd"
  bash -c "$cmd" > out.txt 2>&1 || { echo "FAILED"; tail -20 out.txt; exit 1; }
done <<< "$commands"
python3 - <<'PY'
import json
a = json.load(open("waves/diagnosis.json")); b = json.load(open("waves-plugin/diagnosis.json"))
assert a["missing_effects"] == [], a["missing_effects"]
per = [u for u in a["unexplained"] if u["kind"] == "periodic"]
assert per and abs(per[0]["period_s"] - 15.0) < 1.5, a["unexplained"]
assert b["missing_effects"] and b["missing_effects"][0] == "wave_yaw", b["missing_effects"]
p = b["final"]["params"]["wave_yaw"]
assert abs(p["period_s"] - 15.0) < 1.5, p
fall = 1 - b["final"]["validation_rms_heading_deg"] / b["base"]["validation_rms_heading_deg"]
assert fall >= 0.3, fall
assert not [u for u in b["unexplained"] if u["kind"] == "periodic"], b["unexplained"]
print(f"walk: periodic {per[0]['period_s']:.2f} s unexplained; with the plugin wave_yaw accepted "
      f"(period {p['period_s']:.3f} s), validation {b['base']['validation_rms_heading_deg']:.3f} -> "
      f"{b['final']['validation_rms_heading_deg']:.3f} deg")
PY
