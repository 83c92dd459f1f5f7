#!/usr/bin/env python3
"""Draw the benchmark's campaigns: each one a ship, one hidden effect and a set
of standard trials, simulated by sim.py, written as nomoto CSVs with a
truth.json beside them.

Campaign i is drawn from numpy's Generator seeded with (MASTER_SEED, i) alone,
so it is the same whatever --n is; the hidden effect's kind comes from a
seeded permutation of the kinds in blocks of len(KINDS), so every block of
len(KINDS) consecutive campaigns holds each kind once (uniform over kinds).

    draw.py --n 500 --out DIR            (DIR/c0000 ... DIR/c0499)
    draw.py --n 500 --out DIR --subset 60   (only the first 60 of the same draw)
    draw.py --show 17                     (print campaign 17's spec, write nothing)

A campaign folder that already has its truth.json is kept as it is.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from dataclasses import asdict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sim import DEG, Effects, Gear, Manoeuvre, Noise, Ship, simulate, spectrum_band, wave_line_for, \
    wave_spectrum_for, write_csv  # noqa: E402

MASTER_SEED = 20260917
SCHEMA = "nomoto.diagnosis_matrix.truth/1"

CATALOG = ["rudder_bias", "cubic_yaw", "second_order", "rudder_rate_limit", "sensor_delay", "speed_dependence",
           "propeller_race", "nonlinear_rudder"]
OUTSIDE = ["gear_lag", "gear_backlash", "heading_drift", "yaw_rate_bias", "heading_bias", "speed_loss_no_column",
           "waves"]
KINDS = CATALOG + OUTSIDE + ["nothing"]

# in-catalog kinds: catalog names any one of which, named, finds the effect
ACCEPTABLE = {"rudder_bias": ["rudder_bias"], "cubic_yaw": ["cubic_yaw"], "second_order": ["second_order"],
              "rudder_rate_limit": ["rudder_rate_limit"], "sensor_delay": ["sensor_delay"],
              "speed_dependence": ["speed_dependence", "propeller_race"], "propeller_race": ["propeller_race"],
              "nonlinear_rudder": ["nonlinear_rudder"]}
# look-alikes: effects these data may not tell from the truth (for an outside-the-catalog
# effect, the catalog's stand-ins for it, which are honest answers)
LOOK_ALIKES = {"rudder_bias": [], "cubic_yaw": ["nonlinear_rudder"], "second_order": ["sensor_delay"],
               "rudder_rate_limit": ["second_order", "sensor_delay"], "sensor_delay": ["second_order"],
               "speed_dependence": [], "propeller_race": ["speed_dependence"], "nonlinear_rudder": ["cubic_yaw"],
               "gear_lag": ["second_order", "sensor_delay"], "gear_backlash": ["sensor_delay", "second_order"],
               "heading_drift": ["rudder_bias"], "yaw_rate_bias": [], "heading_bias": [],
               "speed_loss_no_column": ["cubic_yaw", "nonlinear_rudder"], "waves": [], "nothing": []}

NOISE_RUDDER, NOISE_SPEED = 0.05, 0.02


def kind_of(i: int) -> str:
    block = np.random.default_rng([MASTER_SEED, 1_000_000 + i // len(KINDS)]).permutation(len(KINDS))
    return KINDS[int(block[i % len(KINDS)])]


# --- the ship ---------------------------------------------------------------------------------------

def draw_ship(rng, kind: str) -> dict:
    """K', T' over Nomoto's Table I (K' 0.72-1.20, T' 0.49-2.01) for a stable ship; an unstable one as
    Fujino & Motora's tankers (1/T' -0.2 to -0.05, K'/T' 0.5-1.5, spiral loop r' 0.15-0.4)."""
    L = float(rng.uniform(50, 320))
    U = float(rng.uniform(5, 12))
    p_unstable = 0.4 if kind == "cubic_yaw" else 0.25
    unstable = bool(rng.random() < p_unstable)
    second = True if kind == "second_order" else bool(rng.random() < 0.4)
    if unstable:
        inv = rng.uniform(-0.2, -0.05)
        Tn = 1.0 / inv
        Kn = rng.uniform(0.5, 1.5) * Tn
        r_loop = rng.uniform(0.15, 0.4)
        pn = -1.0 / r_loop ** 2
    else:
        Kn = rng.uniform(0.72, 1.20)
        Tn = rng.uniform(0.49, 2.01)
        pn = float(rng.uniform(3.0, 15.0)) if kind == "cubic_yaw" else 0.0
        r_loop = None
    T2n = T3n = 0.0
    if second:
        # T2' as the papers' ships have it (Fig. 2 freighter 0.36, Fujino's tankers 0.42-0.49), at most a
        # third of |T'|: a ship's second pole is fast beside its first, stable or not
        T2n = rng.uniform(0.25, 0.6) if kind == "second_order" else rng.uniform(0.15, 0.5)
        if kind == "second_order":
            g = rng.uniform(0.2, 0.6) if rng.random() < 0.5 else rng.uniform(1.6, 2.5)
        else:
            g = rng.uniform(0.3, 2.5)
        T2n = min(T2n, abs(Tn) / 3)
        T3n = g * T2n
    T1n = Tn - T2n + T3n
    ship = Ship(L=L, U=U, K=Kn * U / L, T1=T1n * L / U, T2=T2n * L / U, T3=T3n * L / U, p=pn * (L / U) ** 2)
    return {"ship": ship, "unstable": unstable, "nd": {"K": float(Kn), "T": float(Tn), "T1": float(T1n),
                                                       "T2": float(T2n), "T3": float(T3n), "p": float(pn),
                                                       "r_loop": None if r_loop is None else float(r_loop)}}


# --- the trials -------------------------------------------------------------------------------------

ZIGZAGS = [(10, 10), (20, 20), (15, 15), (15, 5), (5, 5), (10, 5), (25, 5), (30, 30)]
MODIFIED = [(5, 1), (10, 1), (10, 2), (20, 2), (15, 1.5), (20, 4)]


def draw_manoeuvre(rng, unstable: bool, kind: str | None = None, big: bool = False) -> Manoeuvre:
    """One standard trial; ``big``: 30-35 deg of rudder; ``kind`` forces zigzag / turn (turn or pull-out)."""
    if kind is None:
        kinds, w = (["zigzag", "modified", "turn", "pullout"], [0.3, 0.45, 0.15, 0.1]) if unstable else \
            (["zigzag", "modified", "turn", "pullout", "sine"], [0.45, 0.15, 0.15, 0.1, 0.15])
        kind = str(rng.choice(kinds, p=w))
    sign = int(rng.choice([-1, 1]))
    t_app = float(rng.uniform(5, 20))
    if kind in ("zigzag", "modified"):
        if big:
            d, p = [(30, 30), (35, 35), (35, 5)][int(rng.integers(3))]
        else:
            d, p = (ZIGZAGS if kind == "zigzag" else MODIFIED)[int(rng.integers(len(ZIGZAGS if kind == "zigzag" else MODIFIED)))]
        return Manoeuvre("zigzag", float(d), float(p), sign, t_app, float(rng.uniform(200, 600)))
    if kind == "turn":
        d = float(rng.choice([30, 35])) if big else float(rng.choice([15, 20, 25, 30, 35]))
        return Manoeuvre("turn", d, 0.0, sign, t_app, float(rng.uniform(150, 400)))
    if kind == "pullout":
        d = float(rng.choice([30, 35])) if big else float(rng.choice([15, 20, 25, 30, 35]))
        t_turn = float(rng.uniform(60, 150))
        return Manoeuvre("pullout", d, 0.0, sign, t_app, t_turn + float(rng.uniform(120, 300)), t_turn=t_turn)
    d = float(rng.choice([5, 10, 15, 20]))
    return Manoeuvre("sine", d, 0.0, sign, t_app, 0.0, period_s=0.0)  # period set from the ship


def plan_trials(rng, kind: str, unstable: bool, n_files: int) -> list:
    """The campaign's trials: drawn from the standard ones, the first few forced by what the effect needs."""
    need = []
    if kind in ("rudder_rate_limit", "gear_lag", "gear_backlash", "sensor_delay", "second_order"):
        need = [("zigzag", False), ("zigzag", False)]
    elif kind == "nonlinear_rudder":
        need = [("turn", True), (str(rng.choice(["zigzag", "turn"])), True)]
    elif kind in ("propeller_race", "speed_loss_no_column"):
        need = [("turn", False), ("turn", False)]
    elif kind in ("cubic_yaw", "speed_dependence"):
        need = [("turn", False)]
    elif kind == "waves":
        need = [("zigzag", False)]
    plan = []
    for k, (mk, big) in enumerate(need[:n_files]):
        if mk == "turn":
            mk = "turn" if rng.random() < 0.65 else "pullout"
            m = draw_manoeuvre(rng, unstable, mk, big)
            if kind in ("propeller_race", "speed_loss_no_column") and m.delta_deg < 25:
                m.delta_deg = float(rng.choice([25, 30, 35]))
        else:
            m = draw_manoeuvre(rng, unstable, "zigzag" if (not unstable or big or rng.random() < 0.5) else "modified", big)
        plan.append(m)
    while len(plan) < n_files:
        plan.append(draw_manoeuvre(rng, unstable))
    return plan


# --- the hidden effect ------------------------------------------------------------------------------

def draw_effect(rng, kind: str, ship: Ship, n_files: int) -> tuple:
    """(Effects for each file, gear, effect parameters for truth.json, columns forced: rudder, speed)."""
    gear = Gear(max_deg=35.0, rate_degps=float(rng.uniform(2.3, 5.0)))
    base = {}
    per_file = [dict() for _ in range(n_files)]
    rudder_col = speed_col = None
    params: dict = {}
    if kind == "rudder_bias":
        mean = float(rng.uniform(0.5, 3.0) * rng.choice([-1, 1]))
        if rng.random() < 0.3:
            vals = [float(mean + rng.uniform(-1.0, 1.0)) for _ in range(n_files)]
            params = {"bias_deg": mean, "per_file": vals}
            for j in range(n_files):
                per_file[j]["rudder_bias_deg"] = vals[j]
        else:
            params = {"bias_deg": mean}
            base["rudder_bias_deg"] = mean
    elif kind == "cubic_yaw":
        params = {"p_s2": ship.p}
    elif kind == "second_order":
        params = {"T1_s": ship.T1, "T2_s": ship.T2, "T3_s": ship.T3}
    elif kind == "rudder_rate_limit":
        gear.rate_degps = float(rng.uniform(2.3, 3.0))
        rudder_col = False
        params = {"rate_degps": gear.rate_degps}
    elif kind == "sensor_delay":
        tau = float(math.exp(rng.uniform(math.log(0.5), math.log(4.0))))
        base["sensor_delay_s"] = tau
        params = {"delay_s": tau}
    elif kind == "speed_dependence":
        base.update(speed_mode="dependence", speed_loss_c=float(rng.uniform(1.0, 2.5)),
                    speed_tau_LU=float(rng.uniform(2.0, 4.0)))
        speed_col = True
        params = {"speed_loss_c": base["speed_loss_c"], "speed_tau_LU": base["speed_tau_LU"]}
    elif kind == "propeller_race":
        base.update(speed_mode="race", race_a=float(rng.uniform(0.3, 0.8)), speed_loss_c=float(rng.uniform(1.2, 2.5)),
                    speed_tau_LU=float(rng.uniform(2.0, 4.0)))
        speed_col = True
        params = {"a": base["race_a"], "speed_loss_c": base["speed_loss_c"], "speed_tau_LU": base["speed_tau_LU"]}
    elif kind == "nonlinear_rudder":
        c = float(rng.uniform(1.2, 3.0)) if rng.random() < 0.7 else float(rng.uniform(-3.0, -1.2))
        base["nonlinear_c"] = c
        params = {"c_per_rad2": c}
    elif kind == "gear_lag":
        gear.lag_s = float(rng.uniform(2.0, 6.0))
        rudder_col = False
        params = {"lag_s": gear.lag_s}
    elif kind == "gear_backlash":
        gear.backlash_deg = float(rng.uniform(1.0, 4.0))
        params = {"backlash_deg": gear.backlash_deg, "rudder_sensor": "on the ram, before the play"}
    elif kind == "heading_drift":
        base["heading_drift_degps"] = float(rng.uniform(0.002, 0.02) * rng.choice([-1, 1]))
        params = {"drift_degps": base["heading_drift_degps"]}
    elif kind == "yaw_rate_bias":
        base["yaw_rate_bias_degps"] = float(rng.uniform(0.02, 0.2) * rng.choice([-1, 1]))
        params = {"bias_degps": base["yaw_rate_bias_degps"]}
    elif kind == "heading_bias":
        if rng.random() < 0.5:
            base["heading_bias_deg"] = float(rng.uniform(1.0, 5.0) * rng.choice([-1, 1]))
            params = {"variant": "constant", "bias_deg": base["heading_bias_deg"]}
        else:
            j = int(rng.integers(n_files))
            params = {"variant": "step", "file_index": j, "step_deg": float(rng.uniform(1.0, 4.0) * rng.choice([-1, 1])),
                      "at_fraction": float(rng.uniform(0.3, 0.8))}
    elif kind == "speed_loss_no_column":
        base.update(speed_mode="dependence", speed_loss_c=float(rng.uniform(1.2, 2.5)),
                    speed_tau_LU=float(rng.uniform(2.0, 4.0)))
        speed_col = False
        params = {"speed_loss_c": base["speed_loss_c"], "speed_tau_LU": base["speed_tau_LU"]}
    elif kind == "waves":
        variant = str(rng.choice(["spectrum", "line", "harmonic"]))
        params = {"variant": variant}
        if variant == "spectrum":
            params.update(peak_period_s=float(rng.uniform(6.0, 20.0)), heading_rms_deg=float(rng.uniform(0.15, 0.6)))
        elif variant == "line":
            params.update(period_s=float(rng.uniform(5.0, 25.0)), heading_amp_deg=float(rng.uniform(0.15, 1.0)))
        else:
            params.update(harmonic=int(rng.choice([2, 3, 4, 5])), heading_amp_deg=float(rng.uniform(0.15, 0.8)))
    elif kind != "nothing":
        raise ValueError(kind)
    return base, per_file, gear, params, rudder_col, speed_col


# --- a campaign -------------------------------------------------------------------------------------

def draw(i: int) -> dict:
    """Campaign i's whole specification (no simulation yet)."""
    rng = np.random.default_rng([MASTER_SEED, i])
    kind = kind_of(i)
    sd = draw_ship(rng, kind)
    ship, unstable = sd["ship"], sd["unstable"]
    n_files = int(3 + rng.binomial(10, 0.3))
    plan = plan_trials(rng, kind, unstable, n_files)
    base, per_file, gear, params, rudder_col, speed_col = draw_effect(rng, kind, ship, n_files)
    if rudder_col is None:
        rudder_col = bool(rng.random() < 0.5)
    if speed_col is None:
        speed_col = bool(rng.random() < 0.5)
    noise = {"heading_deg": float(rng.uniform(0.02, 0.1)), "yaw_rate_degps": float(rng.uniform(0.01, 0.05)),
             "rudder_deg": NOISE_RUDDER, "speed_mps": NOISE_SPEED}
    # approach speeds: one for all files (constant revolutions) unless the indices' speed dependence is the
    # hidden effect, where files are run at 50-100 % of the service speed
    speeds = [ship.U] * n_files
    if kind == "speed_dependence":
        levels = [ship.U, ship.U * float(rng.uniform(0.5, 0.8))]
        speeds = [levels[j % 2] if j < 2 else float(rng.choice(levels)) for j in range(n_files)]
    return {"index": i, "kind": kind, "ship": ship, "unstable": unstable,
            "nd": sd["nd"], "plan": plan, "base": base, "per_file": per_file, "gear": gear, "params": params,
            "rudder_col": rudder_col, "speed_col": speed_col, "noise": noise, "speeds": speeds}


def _effects_for(spec: dict, j: int, plan_j: Manoeuvre, extra: dict | None = None) -> Effects:
    kw = dict(spec["base"])
    kw.update(spec["per_file"][j])
    if extra:
        kw.update(extra)
    return Effects(**kw)


def _zigzag_period(rec) -> float | None:
    """Twice the median half-cycle between the rudder's reversals."""
    c = rec.cmd_deg
    flips = np.nonzero(np.diff(np.sign(c)) != 0)[0]
    flips = flips[c[flips] != 0]
    if len(flips) < 3:
        return None
    return float(2 * np.median(np.diff(rec.t[flips])))


def simulate_campaign(spec: dict, out_dir: str | None) -> dict:
    """Simulate campaign spec's trials (redrawing one that cannot be steered), write its CSVs and truth.json."""
    i, kind, ship = spec["index"], spec["kind"], spec["ship"]
    rng = np.random.default_rng([MASTER_SEED, i, 7])
    plan, gear = spec["plan"], spec["gear"]
    waves = []
    if kind == "waves":
        p = spec["params"]
        if p["variant"] == "spectrum":
            waves = wave_spectrum_for(ship, p["peak_period_s"], p["heading_rms_deg"], rng)
        elif p["variant"] == "line":
            waves = [wave_line_for(ship, p["period_s"], p["heading_amp_deg"], float(rng.uniform(0, 2 * math.pi)))]
    recs, files, notes = [], [], []
    j = 0
    redraws = 0
    while j < len(plan):
        m = plan[j]
        if m.kind == "sine":
            m.period_s = float(np.clip(rng.uniform(2.0, 8.0) * abs(ship.T), 20.0, 200.0))
            m.duration = float(min(600.0, max(200.0, m.t_approach + 3 * m.period_s)))
        extra = {}
        if kind == "heading_bias" and spec["params"]["variant"] == "step" and j == spec["params"]["file_index"]:
            extra = {"heading_step_deg": spec["params"]["step_deg"],
                     "heading_step_t": round(spec["params"]["at_fraction"] * m.duration, 1)}
        if kind == "waves" and spec["params"]["variant"] == "harmonic" and not waves:
            # the line sits on a harmonic of the first zigzag's own period (found from a run without it)
            quiet = simulate(ship, gear, _effects_for(spec, j, m), m, Noise(0, 0, 0, 0, 1), U_approach=spec["speeds"][j])
            P = _zigzag_period(quiet)
            if P is not None:
                n = spec["params"]["harmonic"]
                while P / n < 4.0 and n > 2:
                    n -= 1
                spec["params"]["harmonic"] = n
                spec["params"]["zigzag_period_s"] = P
                spec["params"]["zigzag_file_index"] = j
                spec["params"]["period_s"] = P / n
                waves = [wave_line_for(ship, P / n, spec["params"]["heading_amp_deg"], float(rng.uniform(0, 2 * math.pi)))]
        if waves:
            extra["waves"] = waves
        eff = _effects_for(spec, j, m, extra)
        nz = spec["noise"]
        noise = Noise(nz["heading_deg"], nz["yaw_rate_degps"], nz["rudder_deg"], nz["speed_mps"],
                      int(np.random.default_rng([MASTER_SEED, i, 100 + j]).integers(2 ** 31)))
        rec = simulate(ship, gear, eff, m, noise, U_approach=spec["speeds"][j])
        if not rec.valid and redraws < 20:
            if rec.why.startswith("only") and m.duration < 600:
                m.duration = 600.0
            else:
                notes.append(f"file {j}: {m.label()} redrawn ({rec.why})")
                forced = "zigzag" if m.kind == "zigzag" else ("turn" if m.kind in ("turn", "pullout") else None)
                plan[j] = draw_manoeuvre(rng, spec["unstable"], "modified" if forced == "zigzag" else forced,
                                         big=m.delta_deg >= 30 and kind == "nonlinear_rudder")
            redraws += 1
            continue
        if kind == "waves" and spec["params"]["variant"] == "harmonic" and not waves:
            pass  # no zigzag found yet: the line goes on the next one
        recs.append((m, eff, rec))
        j += 1
    if kind == "waves" and not waves:
        # (no zigzag in the campaign could be steered: a line at 10 s instead)
        spec["params"]["variant"] = "line"
        spec["params"]["period_s"] = 10.0
    truth = make_truth(spec, recs, waves)
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
        for j, (m, eff, rec) in enumerate(recs):
            name = f"{j + 1:02d}_{m.label()}.csv"
            write_csv(os.path.join(out_dir, name), rec, rudder=spec["rudder_col"], speed=spec["speed_col"])
            files.append(name)
        truth["files"] = [dict(truth["files"][j], name=files[j]) for j in range(len(files))]
        truth["notes"] = notes
        tmp = os.path.join(out_dir, "truth.json.tmp")
        with open(tmp, "w") as f:
            json.dump(truth, f, indent=1)
        os.replace(tmp, os.path.join(out_dir, "truth.json"))
    return truth


def _effect_size(spec, recs) -> float:
    """Open-loop replay: each file's commands through the ship without the hidden effect; the RMS difference
    of the (noise-free) measured heading, each file's mean difference removed [deg]."""
    kind = spec["kind"]
    sq, n = 0.0, 0
    for j, (m, eff, rec) in enumerate(recs):
        gear = spec["gear"]
        plain_gear = Gear(gear.max_deg, gear.rate_degps if kind != "rudder_rate_limit" else 1e4,
                          0.0, 0.0)
        ship = spec["ship"]
        if kind == "second_order":
            ship = Ship(ship.L, ship.U, ship.K, ship.T, 0.0, 0.0, ship.p)
        if kind == "cubic_yaw" and not spec["unstable"]:
            ship = Ship(ship.L, ship.U, ship.K, ship.T1, ship.T2, ship.T3, 0.0)
        plain = Effects()  # (constant speed, no sensor effect, calm water)
        ref = simulate(ship, plain_gear, plain, m, Noise(0, 0, 0, 0, 1), U_approach=spec["speeds"][j],
                       commands=rec.cmd_deg)
        if kind == "propeller_race":
            ref = simulate(ship, plain_gear, Effects(speed_mode="dependence", speed_loss_c=eff.speed_loss_c,
                                                     speed_tau_LU=eff.speed_tau_LU), m, Noise(0, 0, 0, 0, 1),
                           U_approach=spec["speeds"][j], commands=rec.cmd_deg)
        d = rec.heading_meas_clean - ref.heading_meas_clean
        d = d - d.mean()
        sq += float(np.sum(d * d))
        n += len(d)
    return math.sqrt(sq / n)


def make_truth(spec: dict, recs: list, waves: list) -> dict:
    kind, ship = spec["kind"], spec["ship"]
    command_only = not spec["rudder_col"]
    structure = []
    if ship.order == 2 and kind != "second_order":
        structure.append("second_order")
    if ship.p != 0.0 and kind != "cubic_yaw":
        structure.append("cubic_yaw")
    if command_only and kind != "rudder_rate_limit":
        structure.append("rudder_rate_limit")
    if kind in CATALOG:
        cls = "catalog"
    elif kind == "nothing" or kind == "yaw_rate_bias" or (kind == "heading_bias" and spec["params"]["variant"] == "constant"):
        cls = "none"
    else:
        cls = "outside"
    files = []
    for j, (m, eff, rec) in enumerate(recs):
        U0 = spec["speeds"][j]
        loss = float(1 - rec.speed_mps.min() / U0)
        files.append({"manoeuvre": asdict(m), "label": m.label(), "approach_speed_mps": U0,
                      "duration_s": float(rec.t[-1]), "reversals": rec.reversals,
                      "max_rudder_deg": float(np.max(np.abs(rec.cmd_deg))),
                      "max_yaw_rate_degps": float(np.max(np.abs(rec.r_degps))),
                      "speed_loss": loss,
                      "heading_step_t": eff.heading_step_t if math.isfinite(eff.heading_step_t) else None,
                      "zigzag_period_s": _zigzag_period(rec) if m.kind == "zigzag" else None})
    location = locate(spec, files, waves)
    # (an unstable ship's cubic cannot be taken away: it would diverge)
    size = None if kind == "cubic_yaw" and spec["unstable"] else (_effect_size(spec, recs) if kind != "nothing" else 0.0)
    g = spec["gear"]
    return {
        "schema": SCHEMA, "index": spec["index"], "master_seed": MASTER_SEED,
        "ship": {"L_m": ship.L, "U_mps": ship.U, "order": ship.order, "K_per_s": ship.K, "T1_s": ship.T1,
                 "T2_s": ship.T2, "T3_s": ship.T3, "T_s": ship.T, "p_s2": ship.p, "unstable": spec["unstable"],
                 "nondimensional": spec["nd"]},
        "gear": asdict(g),
        "effect": {"kind": kind, "class": cls, "in_catalog": kind in CATALOG, "params": spec["params"],
                   "size_deg": size, "size_to_noise": None if size is None else size / spec["noise"]["heading_deg"]},
        "structure": structure,
        "acceptable": ACCEPTABLE.get(kind, []),
        "look_alikes": LOOK_ALIKES[kind],
        "location": location,
        "columns": {"rudder_deg": spec["rudder_col"], "speed_mps": spec["speed_col"]},
        "noise": spec["noise"],
        "files": files,
    }


def locate(spec: dict, files: list, waves: list) -> dict | None:
    """Where an outside-the-catalog effect shows (score.py's location rule reads this)."""
    kind, p = spec["kind"], spec["params"]
    if kind == "waves":
        if p["variant"] == "spectrum":
            lo, hi = spectrum_band(spec["ship"], waves)
            return {"kind": "periodic", "period_min_s": lo, "period_max_s": hi}
        P = p["period_s"]
        return {"kind": "periodic", "period_min_s": 0.95 * P, "period_max_s": 1.05 * P,
                "harmonic_of_zigzag": p["variant"] == "harmonic"}
    if kind == "heading_bias" and p["variant"] == "step":
        j = p["file_index"]
        t = files[j]["heading_step_t"]
        return {"kind": "window", "files": [j], "t0_s": t - 30.0, "t1_s": t + 30.0}
    if kind == "speed_loss_no_column":
        js = [j for j, f in enumerate(files) if f["speed_loss"] >= 0.15]
        return {"kind": "window", "files": js, "t0_s": 0.0, "t1_s": None}
    if kind == "heading_drift":
        return {"kind": "residual_or_window", "files": list(range(len(files)))}
    if kind in ("gear_lag", "gear_backlash"):
        js = [j for j, f in enumerate(files) if f["manoeuvre"]["kind"] == "zigzag"]
        return {"kind": "window_or_harmonic", "files": js, "t0_s": 0.0, "t1_s": None}
    return None


def campaign_dir(out: str, i: int) -> str:
    return os.path.join(out, f"c{i:04d}")


def _one(args):
    out, i = args
    d = campaign_dir(out, i)
    if os.path.exists(os.path.join(d, "truth.json")):
        return i, False
    simulate_campaign(draw(i), d)
    return i, True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=500, help="campaigns in the draw")
    ap.add_argument("--subset", type=int, default=None, help="only the first K of the draw")
    ap.add_argument("--out", help="folder of the campaigns")
    ap.add_argument("--jobs", type=int, default=1, help="processes simulating")
    ap.add_argument("--show", type=int, default=None, help="print one campaign's spec and truth, write nothing")
    a = ap.parse_args(argv)
    if a.show is not None:
        t = simulate_campaign(draw(a.show), None)
        print(json.dumps(t, indent=1, default=str))
        return 0
    if not a.out:
        ap.error("--out DIR")
    k = a.n if a.subset is None else min(a.n, a.subset)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "draw.json"), "w") as f:
        json.dump({"schema": "nomoto.diagnosis_matrix.draw/1", "master_seed": MASTER_SEED, "n": a.n, "kinds": KINDS}, f)
    todo = [(a.out, i) for i in range(k)]
    made = 0
    if a.jobs > 1:
        from multiprocessing import Pool
        with Pool(a.jobs) as pool:
            for i, new in pool.imap_unordered(_one, todo):
                made += new
    else:
        for t in todo:
            made += _one(t)[1]
    print(f"draw: {k} campaigns in {a.out} ({made} new)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
