"""Studies: a grid of closed-loop runs (ship x law x sea state x speed x
seed), or a fleet's campaigns each diagnosed (study_diagnoses), each task
one run or one diagnosis with its inputs serialised, mapped over a
``dask.distributed.Client`` (``client=None``: here, one after the other),
returning a DataFrame of ``nomoto keep``'s metrics, one row per run. Seeds
are explicit, so a study gives the same numbers on one machine and on forty;
a worker lost mid-study costs its tasks a rerun on another (Dask's
scheduler reschedules them), never a row.
"""
from __future__ import annotations

import itertools
import json
from typing import Any, Iterable, Mapping, Sequence

import pandas as pd

from . import _nomoto

_METRICS = ["rms_heading_deg", "max_heading_deg", "rms_rudder_deg", "reversals_per_min", "rudder_travel_deg_per_h",
            "rate_limited_frac"]


def _run_task(task: dict) -> dict:
    """One run, in whichever process runs it (a Dask worker): its inputs in, its metrics out."""
    from . import Ship  # (imported on the worker)
    ship = Ship(**task["ship"])
    law = dict(task["law"])
    name = law.pop("law")
    m = json.loads(_nomoto.keep_run(ship.build(), name, {k: float(v) for k, v in law.items()}, task["duration"],
                                    task["dt"], task["setpoint"], task["skip"]))
    return {**task["row"], **m}


def _ship_dict(ship) -> dict:
    return dict(path=ship.path, model=ship.model, params=dict(ship.params), sea=ship.sea, wind=ship.wind,
                sensor_noise=ship.sensor_noise)


def _sea_with_seed(sea: Any, seed: int) -> Any:
    if sea is None:
        return {"seed": seed}
    if isinstance(sea, str):
        items = [i for i in sea.split(",") if i and not i.startswith("seed=")]
        return ",".join(items + [f"seed={seed}"])
    d = dict(sea)
    d["seed"] = seed
    return d


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C in a study: still a KeyboardInterrupt, carrying the runs that
    had finished (``partial``: the study's DataFrame of them, with
    ``partial.attrs["partial"] = True``; ``done`` of ``planned`` runs)."""

    def __init__(self, partial: pd.DataFrame, done: int, planned: int):
        super().__init__(f"study interrupted after {done} of {planned} runs: .partial holds the finished runs")
        self.partial, self.done, self.planned = partial, done, planned


class _Cut(KeyboardInterrupt):
    """A Ctrl-C in _map, with the rows of the tasks that had finished (in order)."""

    def __init__(self, rows: list[dict]):
        super().__init__()
        self.rows = rows


def _map(tasks: list[dict], client) -> list[dict]:
    """The tasks' rows in order; a Ctrl-C raises _Cut with the finished ones (the rest cancelled)."""
    if client is None:
        rows = []
        try:
            for t in tasks:
                rows.append(_run_task(t))
        except KeyboardInterrupt:
            raise _Cut(rows) from None
        return rows
    futures = client.map(_run_task, tasks, pure=False)
    try:
        return client.gather(futures)
    except KeyboardInterrupt:
        done = [f.result() for f in futures if f.status == "finished"]
        client.cancel([f for f in futures if f.status != "finished"])
        raise _Cut(done) from None


def study(ship, laws: Mapping[str, Mapping[str, Any]], seas: Mapping[str, Any] | None = None,
          speeds: Sequence[float] | None = None, seeds: Iterable[int] = range(1, 9), duration: float = 3600.0,
          dt: float = 0.1, setpoint: float = 0.0, skip: float = 60.0, client=None) -> pd.DataFrame:
    """Every (law, sea, speed, seed) of the grid, one run each, on ``client``
    (a ``dask.distributed.Client``; None: here): ``laws`` maps a name to the
    law and its options (``{"pid": {"law": "pid", "kp": 1.5, "ki": 0.002,
    "kd": 30}}``), ``seas`` a name to a seaway (a dict or the CLI's
    ``"rms_deg=5,omega=0.6,zeta=0.1"``; None: the ship's own), ``speeds``
    [m/s] replace the ship's (None: its own), ``seeds`` the sea's seeds.
    One row per run: law, sea, speed_mps, seed and the metrics of ``nomoto
    keep`` (its JSON's names)."""
    seas = {"ship": ship.sea} if seas is None else dict(seas)
    speed_list = [None] if speeds is None else list(speeds)
    tasks = []
    for (ln, law), (sn, sea), u, seed in itertools.product(laws.items(), seas.items(), speed_list, list(seeds)):
        if "law" not in law:
            raise ValueError(f"law '{ln}': give its 'law' (hysteresis, deadband, pid) and options")
        s = ship.with_(sea=_sea_with_seed(sea, int(seed)))
        if u is not None:
            s = s.with_(params={**dict(s.params), "speed_mps": float(u)})
        built = s.build()  # (a bad sea or speed fails here, before any task is sent)
        tasks.append({"ship": _ship_dict(s), "law": dict(law), "duration": float(duration), "dt": float(dt),
                      "setpoint": float(setpoint), "skip": float(skip),
                      "row": {"law": ln, "sea": sn, "speed_mps": u if u is not None else built.speed_mps,
                              "seed": int(seed)}})
    columns = ["law", "sea", "speed_mps", "seed"] + _METRICS
    try:
        rows = _map(tasks, client)
    except _Cut as cut:  # (Ctrl-C: what finished is kept, and said so)
        import sys
        df = pd.DataFrame(cut.rows, columns=columns)
        df.attrs["partial"] = True
        print(f"nomoto.study: interrupted (Ctrl-C) after {len(cut.rows)} of {len(tasks)} runs: "
              "the exception's .partial holds the finished runs", file=sys.stderr)
        raise StudyInterrupted(df, len(cut.rows), len(tasks)) from None
    return pd.DataFrame(rows, columns=columns)


def _diagnose_task(task: dict) -> dict:
    """One campaign's diagnosis, in whichever process runs it. With ``task["full"]`` the row also holds
    the whole diagnosis.json (``diagnosis``) and the seconds it took (``seconds``); with
    ``task["refusals"] == "row"`` a campaign the library refuses (ValueError, RuntimeError) is a row
    with its message (``refused``) instead of an error that ends the study."""
    import time
    t0 = time.perf_counter()
    try:
        h = _nomoto.diagnose(task["frames"], task["names"], task["base"], task["effects"], task["branches"], False)
    except (ValueError, RuntimeError) as e:
        if task.get("refusals", "raise") != "row":
            raise
        row = {"campaign": task["campaign"], "missing_effects": None, "final": None,
               "validation_rms_heading_deg": None, "rms_heading_deg": None, "noise_deg": None, "unexplained": None,
               "fits": None, "refused": f"{type(e).__name__}: {e}"}
        if task.get("full"):
            row.update(diagnosis=None, seconds=time.perf_counter() - t0)
        return row
    d = json.loads(h.json())
    final = d["final"]
    row = {"campaign": task["campaign"], "missing_effects": ",".join(d["missing_effects"]),
           "final": final["label"], "validation_rms_heading_deg": final.get("validation_rms_heading_deg"),
           "rms_heading_deg": final.get("rms_heading_deg"), "noise_deg": d.get("noise_deg"),
           "unexplained": len(d["unexplained"]), "fits": d.get("fits")}
    if task.get("refusals", "raise") == "row":
        row["refused"] = None
    if task.get("full"):
        row.update(diagnosis=d, seconds=time.perf_counter() - t0)
    return row


def study_diagnoses(campaigns: Mapping[str, Sequence[Any]], base: str = "nomoto1",
                    effects: Sequence[str] | None = None, branches: int = 2, client=None, full: bool = False,
                    refusals: str = "raise") -> pd.DataFrame:
    """One diagnosis per campaign (a fleet's trial logs), each a task on
    ``client`` (None: here): ``campaigns`` maps a name to its recordings
    (paths, read here, or DataFrames). One row per campaign: the effects
    named (``missing_effects``, comma-separated), the final model, its
    held-out and in-sample errors [deg], the heading noise [deg], how many
    findings it leaves unexplained and the fits it took. ``full=True`` adds
    each campaign's whole diagnosis.json as a dict (``diagnosis``) and the
    seconds its diagnosis took on its worker (``seconds``).
    ``refusals="row"`` keeps a campaign the library refuses (its data
    raise ValueError or RuntimeError) as a row with the message
    (``refused``; None for the others) instead of failing the study
    (``"raise"``, the default)."""
    from . import _columns_of, read
    if refusals not in ("raise", "row"):
        raise ValueError(f"refusals '{refusals}': expected 'raise' or 'row'")
    tasks = []
    for name, recs in campaigns.items():
        frames = [read(r) if isinstance(r, (str, bytes)) or hasattr(r, "__fspath__") else r for r in recs]
        names = [str(r) if not isinstance(r, pd.DataFrame) else f"{name}[{i}]" for i, r in enumerate(recs)]
        tasks.append({"campaign": name, "frames": [_columns_of(f) for f in frames], "names": names, "base": base,
                      "effects": list(effects or []), "branches": int(branches), "full": bool(full),
                      "refusals": refusals})
    if client is None:
        rows = [_diagnose_task(t) for t in tasks]
    else:
        rows = client.gather(client.map(_diagnose_task, tasks, pure=False))
    return pd.DataFrame(rows)


def _keep_rows(ship, laws, seeds: int, duration: float, dt: float, setpoint: float, skip: float, client) -> pd.DataFrame:
    """nomoto keep's runs: the ship's sea, its seed and the seeds - 1 after it."""
    first = _first_seed(ship)
    df = study(ship, laws, seas={"ship": ship.sea}, seeds=range(first, first + seeds), duration=duration, dt=dt,
               setpoint=setpoint, skip=skip, client=client)
    return df.drop(columns=["sea", "speed_mps"])


def _first_seed(ship) -> int:
    return int(ship.build().sea_seed)
