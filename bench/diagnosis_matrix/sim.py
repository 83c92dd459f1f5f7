"""An independent simulator of steering trials for the diagnosis benchmark.

Written from the papers (Nomoto et al. 1957, Fujino & Motora 1970) and the
README's conventions only; it shares no code, formula or test with the
library it benchmarks.

The ship (Nomoto's second-order model with the cubic term):

    T1 T2 r'' + (T1 + T2) r' + r + p r^3 = K d + K T3 d'

first order when T2 = T3 = 0 (T r' + r + p r^3 = K d). Units: r rad/s,
d rad, K 1/s, T s, p s^2. Positive rudder turns the heading positive. A
course-unstable ship has K, T (T1) and p negative (Norrbin's
|T| r' - r + n3 r^3 = |K| d with n3 = -p > 0). The second order is
integrated in the state (psi, r, w) with

    w = T1 T2 r' + (T1 + T2) r - K T3 d,   w' = K d - r - p r^3,

so the rudder's derivative is never needed (the rudder is only continuous).
With speed-dependent indices the same two equations are used with the
indices of the instantaneous speed.

d is the effective rudder: the blade angle after the steering gear, plus a
residual helm, through a lift that may bend (d (1 - c d^2/6)), plus waves as
an equivalent rudder angle.

The steering gear: the command (held from one 10 Hz tick to the next) is
saturated at max_deg; the ram g follows it as g' = clip((c - g)/lag, -rate,
rate) (a pure rate limit when lag = 0), solved in closed form within a
tick; the blade follows the ram through a play (backlash) of total width b:
blade = clamp(blade, g - b/2, g + b/2). The rudder-angle sensor reads the
ram.

Integration: classical fixed-step RK4, at least 4 steps per 0.1 s tick and
at least 10 per shortest time constant. The rudder is evaluated in closed
form at every stage, and a step in which the gear's motion has a kink
(reaching its command, leaving its rate limit, taking up its play) is
integrated in two smooth pieces, so the fourth order holds across them
(test_sim.py checks the step responses against their closed forms to
1e-7 deg/s). scipy is not needed.

Measurements, sampled at every tick: the heading and yaw rate (delayed by a
sensor delay, offset by a heading bias, a bias step, a drift, a gyro bias),
the ram angle and the speed, each with white noise from a seeded numpy
Generator. The relay of a zigzag switches on the measured heading.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, asdict
from typing import Sequence

import numpy as np

DEG = math.pi / 180.0
TICK = 0.1  # s: 10 Hz


@dataclass
class Ship:
    """Indices at the speed U [m/s] of a ship of length L [m]; T1 is T for a first-order ship."""
    L: float
    U: float
    K: float
    T1: float
    T2: float = 0.0
    T3: float = 0.0
    p: float = 0.0

    @property
    def order(self) -> int:
        return 2 if self.T2 != 0.0 else 1

    @property
    def T(self) -> float:
        """The first-order equivalent T1 + T2 - T3."""
        return self.T1 + self.T2 - self.T3

    def at_speed(self, U: float) -> "Ship":
        """The same hull at another steady speed (K' T' p' fixed)."""
        s = U / self.U
        return Ship(self.L, U, self.K * s, self.T1 / s, self.T2 / s, self.T3 / s, self.p / s ** 2)

    def gain(self, omega: float) -> complex:
        """Heading over effective rudder at frequency omega [rad/s] (linear part): K (1 + j w T3) / (j w (1 + j w T1)(1 + j w T2))."""
        jw = 1j * omega
        return self.K * (1 + jw * self.T3) / (jw * (1 + jw * self.T1) * (1 + jw * self.T2))


@dataclass
class Gear:
    max_deg: float = 35.0
    rate_degps: float = 2.32
    lag_s: float = 0.0
    backlash_deg: float = 0.0


@dataclass
class Effects:
    """Everything beyond the linear ship and the gear. Waves: (amplitude_deg, period_s, phase_rad) of an equivalent rudder."""
    rudder_bias_deg: float = 0.0
    nonlinear_c: float = 0.0
    sensor_delay_s: float = 0.0
    speed_mode: str = "constant"   # constant | dependence | race
    race_a: float = 0.0
    speed_loss_c: float = 0.0      # steady speed loss fraction c r'^2 (r' = r L / U), capped
    speed_loss_max: float = 0.6
    speed_tau_LU: float = 3.0      # speed time constant in L / U
    heading_drift_degps: float = 0.0
    yaw_rate_bias_degps: float = 0.0
    heading_bias_deg: float = 0.0
    heading_step_deg: float = 0.0
    heading_step_t: float = math.inf
    waves: list = field(default_factory=list)


@dataclass
class Manoeuvre:
    """kind: zigzag (Kempf's, and Fujino's modified: psi < delta), turn, pullout, sine."""
    kind: str
    delta_deg: float
    psi_deg: float = 0.0
    sign: int = 1
    t_approach: float = 10.0
    duration: float = 400.0
    t_turn: float = 0.0          # pullout: time with the rudder over
    period_s: float = 0.0        # sine

    def label(self) -> str:
        if self.kind == "zigzag":
            return f"zigzag_{self.delta_deg:g}_{self.psi_deg:g}"
        if self.kind == "sine":
            return f"sine_{self.delta_deg:g}_{self.period_s:g}s"
        return f"{self.kind}_{self.delta_deg:g}"


@dataclass
class Noise:
    heading_deg: float = 0.05
    yaw_rate_degps: float = 0.02
    rudder_deg: float = 0.05
    speed_mps: float = 0.02
    seed: int = 1


def _gear_path(g0: float, c: float, rate: float, lag: float):
    """The ram's angle s seconds into a tick with the command c held (g' = clip((c - g)/lag, +-rate)),
    and the time its motion has a kink (reaching the command, or leaving the rate limit; inf: none)."""
    e0 = c - g0
    sg = 1.0 if e0 >= 0 else -1.0
    a = abs(e0)
    if lag <= 0.0:
        t_reach = a / rate

        def g(s):
            return c if s >= t_reach else g0 + sg * rate * s
        return g, (t_reach if a > 0 else math.inf)
    e_lin = rate * lag
    if a > e_lin:
        t_lin = (a - e_lin) / rate

        def g(s):
            if s <= t_lin:
                return g0 + sg * rate * s
            return c - sg * e_lin * math.exp(-(s - t_lin) / lag)
        return g, t_lin

    def g(s):
        return c - e0 * math.exp(-s / lag)
    return g, math.inf


def _play_engages(gp, b0: float, half_b: float, span: float) -> float:
    """When the ram, moving one way within a tick, takes up the play and starts moving the blade (inf: not within span)."""
    def gap(s):
        gs = gp(s)
        return max(gs - half_b - b0, b0 - gs - half_b)
    if half_b <= 0.0 or gap(0.0) >= 0.0 or gap(span) <= 0.0:
        return math.inf
    lo, hi = 0.0, span
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if gap(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def wave_series(waves: Sequence, t: np.ndarray) -> np.ndarray:
    """The waves' equivalent rudder angle [rad] at times t."""
    out = np.zeros_like(t, dtype=float)
    for amp_deg, period, phase in waves:
        out += amp_deg * DEG * np.cos(2 * math.pi / period * t + phase)
    return out


@dataclass
class Record:
    t: np.ndarray
    cmd_deg: np.ndarray
    ram_deg: np.ndarray
    blade_deg: np.ndarray
    psi_deg: np.ndarray          # true heading
    r_degps: np.ndarray          # true yaw rate
    speed_mps: np.ndarray
    heading_meas_clean: np.ndarray   # what the compass reads before white noise
    yaw_meas_clean: np.ndarray
    heading_meas: np.ndarray
    yaw_meas: np.ndarray
    rudder_meas: np.ndarray
    speed_meas: np.ndarray
    reversals: int
    valid: bool
    why: str = ""


def simulate(ship: Ship, gear: Gear, eff: Effects, man: Manoeuvre, noise: Noise, U_approach: float | None = None,
             commands: np.ndarray | None = None, substeps: int | None = None) -> Record:
    """One trial. ``ship`` holds the indices at its own speed; the run is made at ``U_approach``
    (default the ship's). ``commands`` [deg per tick] replays a recorded command instead of the
    manoeuvre's law (open loop); ``substeps`` overrides the RK4 steps per tick (tests)."""
    Ua = ship.U if U_approach is None else U_approach
    sh = ship.at_speed(Ua)
    K0, T10, T20, T30, p0 = sh.K, sh.T1, sh.T2, sh.T3, sh.p
    second = sh.order == 2
    L = ship.L
    mode = eff.speed_mode
    a_race = eff.race_a
    closs, lmax = eff.speed_loss_c, eff.speed_loss_max
    tau_u = eff.speed_tau_LU * L / Ua
    bias = eff.rudder_bias_deg * DEG
    cnl = eff.nonlinear_c
    rate = gear.rate_degps * DEG
    lag = gear.lag_s
    half_b = 0.5 * gear.backlash_deg * DEG
    dmax = gear.max_deg * DEG

    n = int(round(man.duration / TICK)) + 1
    tcs = [abs(T10)] + ([abs(T20)] if second else []) + ([lag] if lag > 0 else []) + [abs(tau_u)]
    sub = substeps or max(4, int(math.ceil(TICK / (min(tcs) / 10.0))))
    h = TICK / sub
    # the waves on the stages' grid (every half step)
    tw = np.arange(n * sub * 2 + 2) * (h / 2)
    wgrid = wave_series(eff.waves, tw).tolist() if eff.waves else None

    rng = np.random.default_rng(noise.seed)
    nz_h = rng.standard_normal(n) * noise.heading_deg
    nz_r = rng.standard_normal(n) * noise.yaw_rate_degps
    nz_d = rng.standard_normal(n) * noise.rudder_deg
    nz_u = rng.standard_normal(n) * noise.speed_mps

    def indices(U):
        if mode == "constant":
            return K0, T10, T20, T30, p0
        s = U / Ua
        if mode == "race":
            k = K0 * ((1.0 - a_race) * s + a_race / s)
        else:
            k = K0 * s
        return k, T10 / s, T20 / s, T30 / s, p0 / (s * s)

    def rhs(x, de):
        psi, r, w, U = x
        k, t1, t2, t3, pp = indices(U)
        if second:
            rdot = (w - (t1 + t2) * r + k * t3 * de) / (t1 * t2)
            wdot = k * de - r - pp * r * r * r
        else:
            rdot = (k * de - r - pp * r * r * r) / t1
            wdot = 0.0
        if mode == "constant":
            udot = 0.0
        else:
            rn = r * L / U
            loss = min(lmax, closs * rn * rn)
            udot = (Ua * (1.0 - loss) - U) / tau_u
        return (r, rdot, wdot, udot)

    def eff_rudder(blade, stage_index):
        x = blade + bias
        if cnl != 0.0:
            x = x * (1.0 - cnl * x * x / 6.0)
        if wgrid is not None:
            x += wgrid[stage_index]
        return x

    def eff_at(blade, t):
        """The same off the stages' grid (a step split at a kink)."""
        x = blade + bias
        if cnl != 0.0:
            x = x * (1.0 - cnl * x * x / 6.0)
        for amp_deg, period, phase in eff.waves:
            x += amp_deg * DEG * math.cos(2 * math.pi / period * t + phase)
        return x

    # state: heading, yaw rate, w, speed; gear ram, blade
    x = (0.0, 0.0, (-K0 * T30 * eff_rudder(0.0, 0)) if second else 0.0, Ua)
    g = 0.0
    blade = 0.0
    delay = eff.sensor_delay_s
    hist_psi = [0.0]
    hist_r = [0.0]

    def measured_true(i_sub_now: int):
        """True heading and yaw rate delay seconds ago (linear between steps: h <= 25 ms)."""
        if delay <= 0.0:
            return hist_psi[i_sub_now], hist_r[i_sub_now]
        q = i_sub_now - delay / h
        if q <= 0.0:
            return 0.0, 0.0
        j = int(q)
        f = q - j
        if j + 1 >= len(hist_psi):
            return hist_psi[-1], hist_r[-1]
        return (hist_psi[j] * (1 - f) + hist_psi[j + 1] * f, hist_r[j] * (1 - f) + hist_r[j + 1] * f)

    out = {k: np.zeros(n) for k in ("t", "cmd", "ram", "blade", "psi", "r", "U", "hmc", "ymc", "hm", "ym", "dm", "um")}
    state = 0
    reversals = 0
    ref = None
    valid, why = True, ""
    for k in range(n):
        t = k * TICK
        pt, rt = measured_true(k * sub)
        hm_clean = pt / DEG + eff.heading_bias_deg + eff.heading_drift_degps * t + (
            eff.heading_step_deg if t >= eff.heading_step_t else 0.0)
        ym_clean = rt / DEG + eff.yaw_rate_bias_degps
        hm = hm_clean + nz_h[k]
        ym = ym_clean + nz_r[k]
        if ref is None:
            ref = hm_clean  # the course ordered: what the compass read on the approach
        # the law, on the measured heading
        if commands is not None:
            c_deg = float(commands[k])
        elif t < man.t_approach:
            c_deg = 0.0
        elif man.kind == "zigzag":
            e = hm - ref
            if state == 0:
                state = man.sign
            elif state > 0 and e >= man.psi_deg:
                state = -1
                reversals += 1
            elif state < 0 and e <= -man.psi_deg:
                state = 1
                reversals += 1
            c_deg = state * man.delta_deg
        elif man.kind == "turn":
            c_deg = man.sign * man.delta_deg
        elif man.kind == "pullout":
            c_deg = man.sign * man.delta_deg if t < man.t_approach + man.t_turn else 0.0
        elif man.kind == "sine":
            c_deg = man.sign * man.delta_deg * math.sin(2 * math.pi * (t - man.t_approach) / man.period_s)
        else:
            raise ValueError(f"unknown manoeuvre {man.kind}")
        c_deg = max(-gear.max_deg, min(gear.max_deg, c_deg))
        out["t"][k] = t
        out["cmd"][k] = c_deg
        out["ram"][k] = g / DEG
        out["blade"][k] = blade / DEG
        out["psi"][k] = x[0] / DEG
        out["r"][k] = x[1] / DEG
        out["U"][k] = x[3]
        out["hmc"][k] = hm_clean
        out["ymc"][k] = ym_clean
        out["hm"][k] = hm
        out["ym"][k] = ym
        out["dm"][k] = g / DEG + nz_d[k]
        out["um"][k] = x[3] + nz_u[k]
        if man.kind == "zigzag" and commands is None and abs(out["psi"][k] - ref) > 150.0:
            valid, why = False, "heading ran away"
        if k == n - 1:
            break
        # integrate to the next tick with the command held
        c = max(-dmax, min(dmax, c_deg * DEG))
        gp, kink = _gear_path(g, c, rate, lag)
        b0 = blade
        engage = _play_engages(gp, b0, half_b, TICK)
        breaks = sorted(b for b in (kink, engage) if 0.0 < b < TICK)

        def blade_at(s):
            gs = gp(s)
            return min(max(b0, gs - half_b), gs + half_b)

        base = k * sub
        for i in range(sub):
            s0 = i * h
            inside = [b for b in breaks if s0 < b < s0 + h]
            if not inside:
                gi = 2 * (base + i)
                x = _rk4(rhs, x, h, eff_rudder(blade_at(s0), gi), eff_rudder(blade_at(s0 + 0.5 * h), gi + 1),
                         eff_rudder(blade_at(s0 + h), gi + 2))
            else:  # a kink of the rudder inside the step: one smooth piece after another
                t_abs = k * TICK
                pts = [s0] + inside + [s0 + h]
                for a, b in zip(pts[:-1], pts[1:]):
                    hh = b - a
                    x = _rk4(rhs, x, hh, eff_at(blade_at(a), t_abs + a), eff_at(blade_at(a + 0.5 * hh), t_abs + a + 0.5 * hh),
                             eff_at(blade_at(b), t_abs + b))
            hist_psi.append(x[0])
            hist_r.append(x[1])
            if not all(math.isfinite(v) for v in x) or x[3] <= 0:
                return _failed(out, k, "diverged")
        g = gp(TICK)
        blade = min(max(b0, g - half_b), g + half_b)
    if man.kind == "zigzag" and commands is None and reversals < 3:
        valid, why = False, f"only {reversals} reversals"
    return Record(out["t"], out["cmd"], out["ram"], out["blade"], out["psi"], out["r"], out["U"], out["hmc"], out["ymc"],
                  out["hm"], out["ym"], out["dm"], out["um"], reversals, valid, why)


def _rk4(rhs, x, h, d1, d2, d3):
    """One classical Runge-Kutta step with the rudder at the step's start, middle and end."""
    k1 = rhs(x, d1)
    x2 = tuple(x[j] + 0.5 * h * k1[j] for j in range(4))
    k2 = rhs(x2, d2)
    x3 = tuple(x[j] + 0.5 * h * k2[j] for j in range(4))
    k3 = rhs(x3, d2)
    x4 = tuple(x[j] + h * k3[j] for j in range(4))
    k4 = rhs(x4, d3)
    return tuple(x[j] + h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]) for j in range(4))


def _failed(out, k, why):
    cut = {key: v[:k + 1] for key, v in out.items()}
    return Record(cut["t"], cut["cmd"], cut["ram"], cut["blade"], cut["psi"], cut["r"], cut["U"], cut["hmc"], cut["ymc"],
                  cut["hm"], cut["ym"], cut["dm"], cut["um"], 0, False, why)


def write_csv(path: str, rec: Record, rudder: bool = True, speed: bool = True) -> None:
    """nomoto's CSV: t_s, rudder_cmd_deg[, rudder_deg], heading_deg, yaw_rate_degps[, speed_mps], 6 decimals."""
    cols = [("t_s", rec.t), ("rudder_cmd_deg", rec.cmd_deg)]
    if rudder:
        cols.append(("rudder_deg", rec.rudder_meas))
    cols += [("heading_deg", rec.heading_meas), ("yaw_rate_degps", rec.yaw_meas)]
    if speed:
        cols.append(("speed_mps", rec.speed_meas))
    names = ",".join(c for c, _ in cols)
    arr = np.column_stack([v for _, v in cols])
    with open(path, "w") as f:
        f.write(names + "\n")
        for row in arr:
            f.write(",".join(f"{v:.6f}" for v in row) + "\n")


def wave_line_for(ship: Ship, period: float, heading_amp_deg: float, phase: float) -> tuple:
    """A single wave line whose heading response (open loop, linear ship) has the given amplitude."""
    G = abs(ship.gain(2 * math.pi / period))
    return (heading_amp_deg / G, period, phase)


def wave_spectrum_for(ship: Ship, peak_period: float, heading_rms_deg: float, rng: np.random.Generator,
                      components: int = 48) -> list:
    """A sea as a sum of sinusoids (Pierson-Moskowitz shape of the yaw moment about the peak), scaled so
    that the open-loop heading response of the linear ship has the given RMS."""
    wp = 2 * math.pi / peak_period
    edges = np.linspace(0.6 * wp, 2.0 * wp, components + 1)
    dw = edges[1] - edges[0]
    w = edges[:-1] + dw * rng.uniform(0.1, 0.9, components)
    S = w ** -5.0 * np.exp(-1.25 * (wp / w) ** 4)
    a = np.sqrt(2 * S * dw)
    G = np.array([abs(ship.gain(x)) for x in w])
    var = np.sum((a * G) ** 2) / 2
    a *= heading_rms_deg / math.sqrt(var)
    phases = rng.uniform(0, 2 * math.pi, components)
    return [(float(a[i]), float(2 * math.pi / w[i]), float(phases[i])) for i in range(components)]


def spectrum_band(ship: Ship, waves: list, share: float = 0.8) -> tuple:
    """The period band [s] holding the central ``share`` of the waves' heading-response variance."""
    w = np.array([2 * math.pi / p for _, p, _ in waves])
    v = np.array([(a * abs(ship.gain(x))) ** 2 / 2 for (a, _, _), x in zip(waves, w)])
    o = np.argsort(w)
    w, v = w[o], v[o]
    c = np.cumsum(v) / v.sum()
    lo = w[np.searchsorted(c, (1 - share) / 2)]
    hi = w[min(len(w) - 1, np.searchsorted(c, 1 - (1 - share) / 2))]
    return (2 * math.pi / hi, 2 * math.pi / lo)


def to_dict(obj) -> dict:
    return asdict(obj)
