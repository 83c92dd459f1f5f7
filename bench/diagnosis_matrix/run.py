#!/usr/bin/env python3
"""Diagnose the drawn campaigns with nomoto.study_diagnoses, one result JSON
per campaign (resumable: a campaign whose result is there is skipped).

    run.py --campaigns DIR/campaigns --results DIR/results [--first K] [--serial] [--workers 2]

On a dask.distributed.LocalCluster of --workers worker processes of one
thread each (--serial: no cluster, one campaign after the other, here). Each
campaign is one study_diagnoses call of one campaign (full=True,
refusals="row"), so its result is written the moment it is done; as many
calls are in flight as there are workers. A refusal (the library raising
ValueError or RuntimeError on the campaign's data) is stored as "refused"
with its message; anything else that goes wrong (a worker lost, a crash) as
"error". The seconds the diagnosis took on its worker, and the wall time of
the call, are stored with it.

The package is a build tree's (--build, default $BUILD_DIR or the clone's
build/): BUILD/python/nomoto; where its _study.py predates study_diagnoses'
full= and refusals=, an overlay (RESULTS/.nomoto-pkg) of it with the clone's
_study.py. --label names the library under test in runs.jsonl (a commit, a
build); the build's source tree and its commit are recorded there too.
"""
from __future__ import annotations

import argparse
import datetime
import glob
import json
import os
import platform
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

HERE = os.path.dirname(os.path.abspath(__file__))
CLONE = os.path.abspath(os.path.join(HERE, "..", ".."))


def overlay(build: str, dest: str) -> str | None:
    """The build tree's package (BUILD/python/nomoto) to import. Where its _study.py predates
    study_diagnoses(full=, refusals=), dest/nomoto: the build's files with the clone's _study.py in its place
    (symlinks)."""
    built = os.path.join(build, "python", "nomoto")
    if not os.path.isdir(built):
        return None
    with open(os.path.join(built, "_study.py")) as f:
        if "refusals" in f.read():
            return os.path.join(build, "python")
    pkg = os.path.join(dest, "nomoto")
    os.makedirs(pkg, exist_ok=True)
    for f in os.listdir(pkg):
        os.unlink(os.path.join(pkg, f))
    for f in os.listdir(built):
        src = os.path.join(CLONE, "python", "nomoto", f) if f == "_study.py" else os.path.join(built, f)
        os.symlink(src, os.path.join(pkg, f))
    return dest


def build_source(build: str) -> str | None:
    """The source tree a CMake build was configured from."""
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return None


def git_state(tree: str = CLONE) -> dict:
    def git(*a):
        p = subprocess.run(["git", "-C", tree, *a], capture_output=True, text=True)
        return p.stdout.strip() if p.returncode == 0 else None
    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": git("rev-parse", "HEAD"), "dirty_files": dirty.splitlines() if dirty else []}


def campaigns_in(folder: str, first: int | None) -> list:
    dirs = sorted(d for d in glob.glob(os.path.join(folder, "c[0-9][0-9][0-9][0-9]")) if
                  os.path.exists(os.path.join(d, "truth.json")))
    if first is not None:
        dirs = [d for d in dirs if int(os.path.basename(d)[1:]) < first]
    return dirs


def files_of(cdir: str) -> list:
    with open(os.path.join(cdir, "truth.json")) as f:
        truth = json.load(f)
    return [os.path.join(cdir, x["name"]) for x in truth["files"]]


def write_json(path: str, obj) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, default=_plain)
    os.replace(tmp, path)


def _plain(x):
    try:
        import numpy as np
        if isinstance(x, np.generic):
            return x.item()
    except ImportError:
        pass
    return str(x)


def one(nomoto, cdir: str, results: str, client, branches: int, base: str, lock) -> dict:
    cid = os.path.basename(cdir)
    files = files_of(cdir)
    t0 = time.perf_counter()
    out = {"campaign": cid, "files": [os.path.basename(f) for f in files], "base": base, "branches": branches}
    try:
        df = nomoto.study_diagnoses({cid: files}, base=base, branches=branches, client=client, full=True,
                                    refusals="row")
        row = df.iloc[0].to_dict()
        refused = row.get("refused")
        refused = refused if isinstance(refused, str) and refused else None
        out.update(status="refused" if refused else "ok", refused=refused, seconds=row.get("seconds"),
                   diagnosis=row.get("diagnosis") if not refused else None,
                   row={k: v for k, v in row.items() if k not in ("diagnosis", "refused", "seconds")})
    except Exception as e:  # (a worker lost, a crash: not the library's word on the data)
        out.update(status="error", error=f"{type(e).__name__}: {e}", seconds=None, diagnosis=None)
    out["wall_seconds"] = time.perf_counter() - t0
    write_json(os.path.join(results, cid + ".json"), out)
    with lock:
        msg = out.get("row", {}).get("missing_effects") if out["status"] == "ok" else (out.get("refused") or out.get("error"))
        print(f"{cid}: {out['status']} in {out['wall_seconds']:.1f} s: {msg}", flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaigns", required=True)
    ap.add_argument("--results", required=True)
    ap.add_argument("--first", type=int, default=None, help="only campaigns c0000 .. c(K-1)")
    ap.add_argument("--serial", action="store_true", help="no cluster: here, one after the other")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--branches", type=int, default=2)
    ap.add_argument("--base", default="nomoto1")
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", os.path.join(CLONE, "build")))
    ap.add_argument("--label", default="", help="what is under test, for runs.jsonl")
    a = ap.parse_args(argv)
    os.makedirs(a.results, exist_ok=True)
    pkg = overlay(os.path.abspath(a.build), os.path.join(os.path.abspath(a.results), ".nomoto-pkg"))
    if pkg:
        sys.path.insert(0, pkg)
        os.environ["PYTHONPATH"] = pkg + (os.pathsep + os.environ["PYTHONPATH"] if os.environ.get("PYTHONPATH") else "")
    import nomoto
    import inspect
    if "full" not in inspect.signature(nomoto.study_diagnoses).parameters:
        sys.exit(f"run.py: {nomoto.__file__}'s study_diagnoses has no full=/refusals= (python/nomoto/_study.py)")
    todo = [d for d in campaigns_in(a.campaigns, a.first)
            if not os.path.exists(os.path.join(a.results, os.path.basename(d) + ".json"))]
    meta = {"schema": "nomoto.diagnosis_matrix.run/1", "started": datetime.datetime.now().isoformat(timespec="seconds"),
            "label": a.label, "nomoto": nomoto.__file__, "build": os.path.abspath(a.build),
            "build_source": build_source(os.path.abspath(a.build)),
            "git": git_state(build_source(os.path.abspath(a.build)) or CLONE), "host": platform.node(), "cpus": os.cpu_count(),
            "workers": 0 if a.serial else a.workers, "branches": a.branches, "base": a.base, "todo": len(todo)}
    runs_log = os.path.join(a.results, "runs.jsonl")
    with open(runs_log, "a") as f:
        f.write(json.dumps(meta) + "\n")
    print(f"run: {len(todo)} campaigns to diagnose ({'serial' if a.serial else f'{a.workers} workers'}), "
          f"nomoto from {os.path.dirname(nomoto.__file__)}", flush=True)
    lock = threading.Lock()
    if a.serial or not todo:
        for d in todo:
            one(nomoto, d, a.results, None, a.branches, a.base, lock)
        return 0
    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        with ThreadPoolExecutor(max_workers=a.workers) as pool:
            futures = [pool.submit(one, nomoto, d, a.results, client, a.branches, a.base, lock) for d in todo]
            for fu in as_completed(futures):
                fu.result()
    return 0


if __name__ == "__main__":
    sys.exit(main())
