"""nomoto: ship steering simulation, steering-quality identification and
diagnosis (Nomoto 1957, Fujino & Motora 1970), from Python.

Every function runs nomoto's C++ library (the extension ``nomoto._nomoto``);
nothing is reimplemented here. Series are pandas DataFrames whose columns are
the CSV format's: ``t_s`` [s], ``rudder_cmd_deg``, ``rudder_deg``,
``heading_deg`` [deg], ``yaw_rate_degps`` [deg/s], ``speed_mps`` [m/s] and, in
a seaway, ``disturbance_deg``, ``disturbance_wave_deg``,
``disturbance_wind_deg`` [deg of equivalent rudder]. Results are the CLI's
``--json``, keyed the same (``fit.params["nomoto2"]["K"]``). A bad input
raises ValueError with the CLI's message.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from . import _nomoto

__all__ = ["Ship", "load_ship", "run", "read", "convert", "fit", "FitResult", "compare", "zigzag", "diagnose", "Diagnosis",
           "keep", "stability", "study", "StudyInterrupted", "study_diagnoses"]
__version__ = "0.1.0"

_COLUMNS = ["t_s", "rudder_cmd_deg", "rudder_deg", "heading_deg", "yaw_rate_degps", "speed_mps",
            "disturbance_deg", "disturbance_wave_deg", "disturbance_wind_deg"]


def _frame(columns: Mapping[str, np.ndarray]) -> pd.DataFrame:
    """The columns in the CSV's order."""
    return pd.DataFrame({k: np.asarray(columns[k]) for k in _COLUMNS if k in columns})


def _spec(group: str, value: Any) -> list[str]:
    """--sea/--wind/--sensor-noise as GROUP.KEY=V overrides: a dict, or the CLI's "k=v,k=v"."""
    if value is None:
        return []
    if isinstance(value, str):
        items = [i for i in value.split(",") if i]
        for i in items:
            if "=" not in i:
                raise ValueError(f"--{group.replace('_', '-')} '{i}': expected KEY=VALUE")
        return [f"{group}.{i}" for i in items]
    return [f"{group}.{k}={v!r}" for k, v in value.items()]


@dataclass(frozen=True)
class Ship:
    """A ship: a ship file (``path``) or a model spec, with ``--param``
    overrides (``params``: ``{"gear.lag_s": 2}``) and a seaway. Immutable:
    ``with_(...)`` gives a changed copy."""

    path: str = ""
    model: str = ""
    params: Mapping[str, float] = field(default_factory=dict)
    sea: Any = None
    wind: Any = None
    sensor_noise: Any = None

    def overrides(self) -> list[str]:
        o = _spec("sea", self.sea) + _spec("wind", self.wind) + _spec("sensor_noise", self.sensor_noise)
        return o + [f"{k}={v!r}" for k, v in self.params.items()]

    def build(self) -> "_nomoto.Ship":
        """The library's ship (checked: a bad file or value raises ValueError)."""
        return _nomoto.load_ship(self.path, self.model, self.overrides())

    def with_(self, **changes: Any) -> "Ship":
        d = dict(path=self.path, model=self.model, params=dict(self.params), sea=self.sea, wind=self.wind,
                 sensor_noise=self.sensor_noise)
        d.update(changes)
        return Ship(**d)

    def describe(self) -> str:
        """The ship in words, as the CLI prints it."""
        return self.build().describe()


def _find_ship(path: str) -> str:
    """A ship file by path, or by name: in $NOMOTO_SHIPS_DIR, the installed
    package's ships/, or (the build tree's package) the clone's ships/."""
    if not path or os.path.exists(path):
        return path
    here = os.path.dirname(os.path.abspath(__file__))
    try:  # (the build tree's package: the clone's ships/)
        from ._build_paths import SHIPS_DIR as clone_ships
    except ImportError:
        clone_ships = ""
    for d in (os.environ.get("NOMOTO_SHIPS_DIR", ""), os.path.join(here, "ships"), clone_ships):
        p = os.path.join(d, path) if d else ""
        if p and os.path.exists(p):
            return os.path.abspath(p)
    return path  # (the library says it is not there)


def load_ship(path: str = "", model: str = "", sea: Any = None, wind: Any = None, sensor_noise: Any = None,
              **params: float) -> Ship:
    """A ship file (``path``, or a name in ships/) and/or a model spec
    (``model="nomoto2+cubic_yaw"``), with parameters as keyword arguments
    (``K=0.09``; dotted names as a dict: ``**{"gear.lag_s": 2}``) and a seaway
    (``sea={"rms_deg": 5, "omega": 0.6, "zeta": 0.1}`` or the CLI's
    ``"rms_deg=5,omega=0.6,zeta=0.1"``; ``wind``, ``sensor_noise`` alike).
    Checked at once: a bad file, key or value raises ValueError."""
    s = Ship(_find_ship(path), model, dict(params), sea, wind, sensor_noise)
    s.build()
    return s


def run(ship: Ship, law: str | None = None, duration: float = 600.0, dt: float = 0.1, heading0: float = 0.0,
        setpoint: float | None = None, sea: Any = None, wind: Any = None, sensor_noise: Any = None,
        heading_noise: float = 0.0, yaw_rate_noise: float = 0.0, compass: bool = False, seed: int = 1,
        **options: float) -> pd.DataFrame:
    """The in-process closed loop, as ``nomoto run``: ``law`` (``"hysteresis"``,
    ``"deadband"``, ``"pid"``; default the ship file's ``[pilot]``) with its
    options named as the CLI's (``delta=10, psi=10``; ``kp=1.5, ki=0.002,
    kd=30``), ``duration`` and ``dt`` [s], ``heading0`` and ``setpoint``
    [deg]; a seaway replacing the ship's (as ``--sea`` does). ``heading_noise``
    [deg], ``yaw_rate_noise`` [deg/s], ``compass`` (headings wrapped to
    0-360 as a compass reads them) and ``seed`` add the CLI's instrument noise
    to the series written. Releases the GIL. The
    DataFrame's ``attrs`` say the integrator and its steps."""
    s = ship
    if sea is not None or wind is not None or sensor_noise is not None:
        s = ship.with_(**{k: v for k, v in dict(sea=sea, wind=wind, sensor_noise=sensor_noise).items() if v is not None})
    built = s.build()
    if law is None:
        raise ValueError("give law=L (hysteresis, deadband, pid)")
    sp = heading0 if setpoint is None else setpoint
    columns, integrator, steps, reinits = _nomoto.run(built, law, {k: float(v) for k, v in options.items()}, float(dt), float(duration),
                      float(heading0), float(sp), float(heading_noise), float(yaw_rate_noise), bool(compass), int(seed))
    df = _frame(columns)
    df.attrs.update(integrator=integrator, steps=steps, reinits=reinits)
    return df


def read(path: str) -> pd.DataFrame:
    """A CSV, an LCM log (the ship's ticks and their answers) or an NMEA 0183
    trial log, read as the analysis verbs read it."""
    return _frame(_nomoto.read(os.fspath(path)))


def _columns_of(frame: pd.DataFrame) -> dict[str, list[float]]:
    return {k: frame[k].to_numpy(dtype=float).tolist() for k in _COLUMNS if k in frame.columns}


@dataclass
class FitResult:
    """A fit, as ``nomoto fit --json`` writes it: ``params`` by block
    (``params["nomoto2"]["K"]``), ``stderr`` alike, ``covariance`` (names and
    matrix), ``rms_heading_deg``, the per-file results (``files``) and the
    whole JSON (``json``)."""

    json: dict

    @property
    def params(self) -> dict:
        return self.json["params"]

    @property
    def stderr(self) -> dict:
        return self.json.get("stderr", {})

    @property
    def covariance(self) -> Any:
        return self.json.get("covariance")

    @property
    def rms_heading_deg(self) -> float:
        return self.json.get("rms_heading_deg")

    @property
    def files(self) -> list:
        return self.json.get("per_file", [])


def _frames(frames: pd.DataFrame | Sequence[pd.DataFrame]) -> list[pd.DataFrame]:
    return [frames] if isinstance(frames, pd.DataFrame) else list(frames)


def fit(frames: pd.DataFrame | Sequence[pd.DataFrame], model: str = "nomoto1", fixed: Sequence[str] = (),
        shooting: str = "auto", segment: float = 30.0, names: Sequence[str] | None = None) -> FitResult:
    """An output-error fit of ``model`` to one or more runs (``nomoto fit``):
    ``fixed`` parameters held at their start, ``shooting`` ``"auto"``,
    ``"single"`` or ``"multiple"`` (segments of ``segment`` s). Releases the GIL."""
    fs = _frames(frames)
    nm = list(names) if names is not None else [f"frame{i}" for i in range(len(fs))]
    j = _nomoto.fit([_columns_of(f) for f in fs], nm, model, list(fixed), shooting, float(segment))
    return FitResult(json.loads(j))


def compare(model: str, frames: pd.DataFrame | Sequence[pd.DataFrame], names: Sequence[str] | None = None) -> dict:
    """A fitted model (a fit's or a diagnosis's JSON, or a ship file) against
    other recordings, its parameters fixed and each file's initial state
    estimated (``nomoto compare``): whole-run and per-segment heading errors
    [deg] and fit %, as the CLI's JSON. Releases the GIL."""
    fs = _frames(frames)
    nm = list(names) if names is not None else [f"frame{i}" for i in range(len(fs))]
    return json.loads(_nomoto.compare(os.fspath(model), [_columns_of(f) for f in fs], nm))


def zigzag(frame: pd.DataFrame, name: str = "frame", length: float = math.nan, speed: float = math.nan) -> dict:
    """The zigzag analysis of one run (``nomoto zigzag``: Nomoto's eqs. 10-15),
    as the CLI's JSON; with ``length`` [m] and ``speed`` [m/s] also K' and T'."""
    return json.loads(_nomoto.zigzag(_columns_of(frame), name, float(length), float(speed)))


def convert(log: str) -> list[pd.DataFrame]:
    """A recording as its runs, one DataFrame each (``nomoto convert``): an
    LCM log holds one run per ship process (a restarted ship begins a new
    one); a CSV or an NMEA 0183 log is one run."""
    return [_frame(c) for c in _nomoto.convert(os.fspath(log))]


class Diagnosis:
    """A diagnosis (``nomoto diagnose``): ``missing_effects`` (accepted, in
    order), the ``ladder`` of candidates as a DataFrame (model, the model it
    extends, its validation error [deg], accepted, verdict), the ``final``
    model (the JSON's: params, stderr, errors), ``unexplained`` (what the
    final model leaves: periodic lines, windows, a residual above the
    noise), the whole ``json`` (diagnosis.json) and ``write_report(dir)``."""

    def __init__(self, handle: "_nomoto.Diagnosis"):
        self._h = handle
        self.json = json.loads(handle.json())

    @property
    def missing_effects(self) -> list[str]:
        return list(self.json["missing_effects"])

    @property
    def final(self) -> dict:
        return self.json["final"]

    @property
    def unexplained(self) -> list[dict]:
        return list(self.json["unexplained"])

    @property
    def ladder(self) -> pd.DataFrame:
        rows = [{"model": c["label"], "from": c.get("from"), "backward": c.get("backward", False),
                 "validation_rms_heading_deg": c.get("validation_rms_heading_deg"),
                 "rms_heading_deg": c.get("rms_heading_deg"), "accepted": c.get("accepted", False),
                 "verdict": c.get("verdict", "")} for c in self.json["ladder"]]
        return pd.DataFrame(rows, columns=["model", "from", "backward", "validation_rms_heading_deg",
                                           "rms_heading_deg", "accepted", "verdict"])

    def summary(self, length: float = math.nan, speed: float = math.nan) -> str:
        """The CLI's text summary; with the ship's length [m] and speed [m/s] the nondimensional indices too."""
        return self._h.summary(float(length), float(speed))

    def write_report(self, dir: str, length: float = math.nan, speed: float = math.nan) -> str:
        """DIR/diagnosis.json, DIR/report.html and its plots (gnuplot), as ``nomoto diagnose --out DIR``; the page's path.
        DIR is made if absent, never a folder above it: its parent must exist (ValueError naming it)."""
        d = os.path.abspath(os.fspath(dir))
        if not os.path.isdir(d):
            parent = os.path.dirname(d)
            if not os.path.isdir(parent):
                raise ValueError(f"{dir}: folder {parent} does not exist (nothing above the path given is created: "
                                 "make it first)")
            os.mkdir(d)
        with open(os.path.join(dir, "diagnosis.json"), "w") as f:
            json.dump(self.json, f, indent=2)
        return self._h.write_report(os.fspath(dir), float(length), float(speed))


def diagnose(frames: pd.DataFrame | Sequence[pd.DataFrame], base: str = "nomoto1",
             effects: Sequence[str] | None = None, branches: int = 2, in_sample: bool = False,
             names: Sequence[str] | None = None) -> Diagnosis:
    """The model ladder and the residual analysis over a campaign
    (``nomoto diagnose``): from ``base``, each effect of ``effects`` (None:
    every known one) tried, accepted on held-out validation; ``branches``
    look-alike ties explored; ``in_sample`` for one recording. Releases the GIL."""
    fs = _frames(frames)
    nm = list(names) if names is not None else [f"frame{i}" for i in range(len(fs))]
    if not 0 <= int(branches) <= 8:
        raise ValueError(f"--branches {branches}: must be in [0, 8]")
    h = _nomoto.diagnose([_columns_of(f) for f in fs], nm, base, list(effects or []), int(branches), bool(in_sample))
    return Diagnosis(h)


def stability(ship: Ship, law: str, dt: float = 0.1, offset: float = math.nan, duration: float = math.nan,
              **options: float) -> dict:
    """The loop's self-excited oscillations in calm water (``nomoto
    stability``): the cycles the describing function predicts (heading
    amplitude [deg], omega [rad/s], period [s], stable or a threshold), the
    simulation beside them (from ``offset`` deg off the course for
    ``duration`` s; NaN: the plan's) and whether they agree, as the CLI's
    JSON. ``law`` and its options as in run(). Releases the GIL."""
    return json.loads(_nomoto.stability(ship.build(), law, {k: float(v) for k, v in options.items()}, float(dt),
                                        float(offset), float(duration)))


def keep(ship: Ship, laws: Mapping[str, Mapping[str, Any]], seeds: int = 10, duration: float = 3600.0,
         dt: float = 0.1, setpoint: float = 0.0, skip: float = 60.0) -> pd.DataFrame:
    """Course keeping of each law on the same seeded seas (``nomoto keep``):
    ``laws`` maps a row's name to its law and options
    (``{"pid": {"law": "pid", "kp": 1.5, "ki": 0.002, "kd": 30}}``); seeds are
    the ship's sea seed and the ``seeds - 1`` after it. One row per (law,
    seed), the CLI's JSON "runs"."""
    from ._study import _keep_rows
    return _keep_rows(ship, laws, seeds, duration, dt, setpoint, skip, client=None)


from ._study import StudyInterrupted, study, study_diagnoses  # noqa: E402  (grids of runs, and campaigns, on Dask)
