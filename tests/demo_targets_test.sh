#!/usr/bin/env bash
# The demo builds what README's later sections need after it (issue 39,
# finding 1): every file that `cmake --install build` installs from the
# build tree (README, "Build, test, install"; the plugin walk installs
# first) is built by the demo's targets (`scripts/demo --targets`), from
# ninja's own graph: each such file is a target or an input of one. (That
# each program README's commands start is among them, the README test
# checks by running README with the demo's programs alone.)
#   tests/demo_targets_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1; build=$2
targets=$("$src/scripts/demo" --targets)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ninja -C "$build" -t commands $targets > "$tmp/demo.commands"  # every command the demo's build runs
ninja -C "$build" -t targets all | sed 's/: .*//' > "$tmp/outputs"
python3 - "$build" "$tmp" "$build/cmake_install.cmake" <<'PY'
import os, re, subprocess, sys
build, tmp, script = sys.argv[1:]
def norm(p):
    return os.path.normpath(p if os.path.isabs(p) else os.path.join(build, p))
demo = set(open(f"{tmp}/demo.commands").read().splitlines())
outputs = {norm(l.strip()): l.strip() for l in open(f"{tmp}/outputs") if l.strip()}
installed = set()
for block in re.findall(r"file\(INSTALL[^)]*\)", open(script).read()):  # (a block may span lines)
    installed |= {norm(p) for p in re.findall(r'"(/[^"]+)"', block) if p.startswith(build + "/")}
missing, checked = [], 0
for p in sorted(installed):
    # the file ninja makes, or for a folder one file ninja makes in it (a file made at configure time is always there)
    made = [outputs[p]] if p in outputs else [o for q, o in outputs.items() if q.startswith(p + "/")][:1]
    if not made:
        continue
    checked += 1
    own = subprocess.run(["ninja", "-C", build, "-t", "commands", made[0]], capture_output=True, text=True).stdout
    last = own.strip().splitlines()[-1] if own.strip() else ""
    if last and last not in demo:
        missing.append(os.path.relpath(p, build))
if missing:
    print("FAILED: cmake --install after scripts/demo alone needs what the demo does not build:")
    for m in missing: print("  " + m)
    sys.exit(1)
print(f"the demo's targets build all {checked} files and folders cmake --install takes from the build tree")
PY
