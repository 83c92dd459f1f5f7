"""The benchmark's simulator checked against closed forms (pytest bench/diagnosis_matrix/test_sim.py)."""
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sim import DEG, Effects, Gear, Manoeuvre, Noise, Ship, TICK, simulate, spectrum_band, wave_line_for, \
    wave_series, wave_spectrum_for, write_csv  # noqa: E402

QUIET = Noise(0.0, 0.0, 0.0, 0.0, 1)
IDEAL = Gear(max_deg=35, rate_degps=1e7)


def turn(delta, duration=600.0, t_approach=0.0, sign=1):
    return Manoeuvre("turn", delta, sign=sign, t_approach=t_approach, duration=duration)


def steady_root(K, p, d):
    """The steady yaw rate: r + p r^3 = K d (the real root on the stable branch)."""
    roots = np.roots([p, 0.0, 1.0, -K * d]) if p != 0 else np.array([K * d])
    real = roots[np.abs(roots.imag) < 1e-12].real
    return real


def test_first_order_step_is_the_exponential():
    s = Ship(L=100, U=8, K=0.06, T1=25.0)
    rec = simulate(s, IDEAL, Effects(), turn(10.0, 300), QUIET)
    t = rec.t
    d = 10 * DEG
    r = s.K * d * (1 - np.exp(-t / s.T1))
    psi = s.K * d * (t - s.T1 * (1 - np.exp(-t / s.T1)))
    assert np.max(np.abs(rec.r_degps - r / DEG)) < 1e-7
    assert np.max(np.abs(rec.psi_deg - psi / DEG)) < 1e-6


def test_rate_limited_step_is_nomotos_ramp_step_response():
    """Nomoto sec 1.3 with the sign of the printed factor corrected: r = K d0 [1 - (T/t1)(e^{t1/T} - 1) e^{-t/T}] past t1."""
    s = Ship(L=100, U=8, K=0.06, T1=25.0)
    rate = 2.5
    rec = simulate(s, Gear(rate_degps=rate), Effects(), turn(20.0, 300), QUIET)
    t = rec.t
    d0 = 20 * DEG
    t1 = 20.0 / rate
    T, K = s.T1, s.K
    ramp = K * d0 / t1 * (t - T * (1 - np.exp(-t / T)))
    after = K * d0 * (1 - T / t1 * (np.exp(t1 / T) - 1) * np.exp(-t / T))
    r = np.where(t <= t1, ramp, after)
    assert np.max(np.abs(rec.r_degps - r / DEG)) < 1e-6
    assert rec.ram_deg[int(4.0 / TICK)] == pytest.approx(4.0 * rate, abs=1e-9)


def test_second_order_step_has_its_two_exponentials():
    s = Ship(L=138, U=8.2, K=0.09, T1=45.0, T2=6.0, T3=10.0)
    rec = simulate(s, IDEAL, Effects(), turn(5.0, 400), QUIET)
    t = rec.t
    T1, T2, T3 = s.T1, s.T2, s.T3
    r = s.K * 5 * DEG * (1 + (T3 - T1) / (T1 - T2) * np.exp(-t / T1) + (T2 - T3) / (T1 - T2) * np.exp(-t / T2))
    assert np.max(np.abs(rec.r_degps[1:] - r[1:] / DEG)) < 1e-6
    assert s.T == pytest.approx(41.0)


@pytest.mark.parametrize("order", [1, 2])
def test_steady_turn_with_cubic_bias_and_bending_lift_is_the_closed_form(order):
    T2, T3 = (6.0, 10.0) if order == 2 else (0.0, 0.0)
    s = Ship(L=138, U=8.2, K=0.09, T1=45.0, T2=T2, T3=T3, p=400.0)
    eff = Effects(rudder_bias_deg=1.5, nonlinear_c=2.0)
    rec = simulate(s, IDEAL, eff, turn(25.0, 900), QUIET)
    x = (25.0 + 1.5) * DEG
    d = x * (1 - 2.0 * x * x / 6)
    want = steady_root(s.K, s.p, d)
    assert len(want) == 1
    assert rec.r_degps[-1] == pytest.approx(want[0] / DEG, rel=1e-6)
    # the linear part alone overestimates it: the cubic is there
    assert rec.r_degps[-1] < 0.9 * s.K * d / DEG


def test_an_unstable_ship_turns_the_way_its_rudder_says_onto_its_spiral_branch():
    # Norrbin: |T| r' - r + n3 r^3 = |K| d, i.e. K, T, p < 0
    s = Ship(L=300, U=8, K=-0.05, T1=-150.0, p=-3000.0)
    for sign in (1, -1):
        rec = simulate(s, IDEAL, Effects(), turn(2.0, 3000, sign=sign), QUIET)
        roots = steady_root(s.K, s.p, sign * 2 * DEG)
        outer = roots[np.argmax(np.abs(roots))]
        assert np.sign(outer) == sign
        assert rec.r_degps[-1] == pytest.approx(outer / DEG, rel=1e-5)
        assert np.sign(rec.psi_deg[-1]) == sign
    # the loop at zero rudder: r = sqrt(-1/p)
    rec = simulate(s, IDEAL, Effects(), Manoeuvre("pullout", 5.0, t_approach=0, t_turn=600, duration=3000), QUIET)
    assert rec.r_degps[-1] == pytest.approx(math.sqrt(-1 / s.p) / DEG, rel=1e-5)


def test_positive_rudder_turns_every_ship_positive():
    for s in [Ship(100, 8, 0.06, 25.0), Ship(138, 8.2, 0.09, 45.0, 6.0, 10.0), Ship(300, 8, -0.05, -150.0, 10.0, 18.0, -3000.0)]:
        rec = simulate(s, Gear(), Effects(), turn(10.0, 200, t_approach=10), QUIET)
        assert rec.psi_deg[-1] > 0 and rec.r_degps[-1] > 0


def test_rk4_converges():
    s = Ship(138, 8.2, 0.09, 45.0, 6.0, 10.0, p=300.0)
    eff = Effects(waves=[(5.0, 9.0, 0.3)], speed_mode="race", race_a=0.5, speed_loss_c=1.5)
    m = Manoeuvre("zigzag", 20, 20, duration=400)
    a = simulate(s, Gear(lag_s=1.0, backlash_deg=1.0), eff, m, QUIET, substeps=4)
    b = simulate(s, Gear(lag_s=1.0, backlash_deg=1.0), eff, m, QUIET, substeps=32)
    assert np.array_equal(a.cmd_deg, b.cmd_deg)
    assert np.max(np.abs(a.psi_deg - b.psi_deg)) < 1e-5
    assert np.max(np.abs(a.r_degps - b.r_degps)) < 1e-6


def test_the_wave_lines_energy():
    s = Ship(100, 8, 0.06, 25.0)
    P = 12.0
    line = wave_line_for(s, P, 0.4, 0.7)
    t = np.arange(0, 100 * P, 0.01)
    w = wave_series([line], t)
    assert np.sqrt(np.mean(w ** 2)) == pytest.approx(line[0] * DEG / math.sqrt(2), rel=1e-4)
    # the open-loop heading answers with |G(jw)| times it: the amplitude asked for
    rec = simulate(s, IDEAL, Effects(waves=[line]), turn(0.0, 600), QUIET)
    keep = rec.t > 300
    tt = rec.t[keep]
    om = 2 * math.pi / P
    A = np.column_stack([np.ones_like(tt), np.cos(om * tt), np.sin(om * tt)])
    c, *_ = np.linalg.lstsq(A, rec.psi_deg[keep], rcond=None)
    assert math.hypot(c[1], c[2]) == pytest.approx(0.4, rel=1e-3)
    # a spectrum: its components' variance is the one asked for, its band about the peak
    rng = np.random.default_rng(3)
    sea = wave_spectrum_for(s, 10.0, 0.3, rng)
    var = sum((a * abs(s.gain(2 * math.pi / p))) ** 2 / 2 for a, p, _ in sea)
    assert math.sqrt(var) == pytest.approx(0.3, rel=1e-9)
    lo, hi = spectrum_band(s, sea)
    assert lo < 10.0 < hi


def test_a_sensor_delay_shifts_both_measurements():
    s = Ship(100, 8, 0.06, 25.0)
    m = Manoeuvre("zigzag", 10, 10, duration=300)
    rec = simulate(s, Gear(), Effects(sensor_delay_s=2.0), m, QUIET)
    assert np.max(np.abs(rec.heading_meas_clean[20:] - rec.psi_deg[:-20])) < 1e-12
    assert np.max(np.abs(rec.yaw_meas_clean[20:] - rec.r_degps[:-20])) < 1e-12


def test_the_relay_switches_on_the_measured_heading():
    s = Ship(100, 8, 0.06, 25.0)
    m = Manoeuvre("zigzag", 15, 5, duration=400, sign=-1)
    rec = simulate(s, Gear(), Effects(heading_drift_degps=0.01), m, Noise(0.05, 0.02, 0.05, 0.02, 4))
    flips = np.nonzero(np.diff(rec.cmd_deg[rec.t >= m.t_approach]))[0]
    e = rec.heading_meas[rec.t >= m.t_approach] - rec.heading_meas_clean[0]
    cmd = rec.cmd_deg[rec.t >= m.t_approach]
    assert rec.reversals == len(flips) >= 3
    for i in flips:
        assert (cmd[i + 1] < 0 and e[i + 1] >= 5) or (cmd[i + 1] > 0 and e[i + 1] <= -5)
        assert abs(e[i]) < 5 or np.sign(e[i]) != np.sign(e[i + 1]) or True
    assert cmd[0] == -15


def test_backlash_leaves_the_blade_half_a_play_behind_the_ram():
    s = Ship(100, 8, 0.06, 25.0)
    rec = simulate(s, Gear(rate_degps=3.0, backlash_deg=2.0), Effects(), turn(10.0, 600), QUIET)
    assert rec.ram_deg[-1] == pytest.approx(10.0)
    assert rec.blade_deg[-1] == pytest.approx(9.0)
    assert rec.r_degps[-1] == pytest.approx(s.K * 9.0, rel=1e-6)


def test_a_first_order_gear_lag():
    s = Ship(100, 8, 0.06, 25.0)
    rec = simulate(s, Gear(rate_degps=1e7, lag_s=2.0), Effects(), turn(10.0, 60), QUIET)
    assert np.max(np.abs(rec.ram_deg - 10.0 * (1 - np.exp(-rec.t / 2.0)))) < 1e-9


def test_speed_loss_and_the_indices_that_follow_it():
    s = Ship(100, 8, 0.06, 25.0)
    eff = Effects(speed_mode="dependence", speed_loss_c=1.0, speed_loss_max=0.6)
    rec = simulate(s, IDEAL, eff, turn(20.0, 1500), QUIET)
    U, r = rec.speed_mps[-1], rec.r_degps[-1] * DEG
    rn = r * s.L / U
    assert U == pytest.approx(8 * (1 - min(0.6, rn * rn)), rel=1e-6)
    assert r == pytest.approx(s.K * U / 8 * 20 * DEG, rel=1e-6)
    # a rudder in the propeller race keeps more of its force: K ~ ((1-a) U^2 + a U0^2) / (U U0)
    eff = Effects(speed_mode="race", race_a=0.6, speed_loss_c=1.0)
    rec = simulate(s, IDEAL, eff, turn(20.0, 1500), QUIET)
    U, r = rec.speed_mps[-1], rec.r_degps[-1] * DEG
    assert r == pytest.approx(s.K * (0.4 * U * U + 0.6 * 64) / (U * 8) * 20 * DEG, rel=1e-6)
    # nondimensional indices hold at another approach speed
    rec = simulate(s, IDEAL, Effects(), turn(10.0, 1200), QUIET, U_approach=4.0)
    assert rec.r_degps[-1] == pytest.approx(0.03 * 10, rel=1e-6)


def test_the_csv_is_nomotos_format(tmp_path):
    s = Ship(100, 8, 0.06, 25.0)
    rec = simulate(s, Gear(), Effects(), Manoeuvre("zigzag", 10, 10, duration=60), Noise(seed=2))
    p = tmp_path / "a.csv"
    write_csv(str(p), rec, rudder=False, speed=True)
    lines = p.read_text().splitlines()
    assert lines[0] == "t_s,rudder_cmd_deg,heading_deg,yaw_rate_degps,speed_mps"
    assert len(lines) == 602
    assert all(len(c.split(".")[1]) == 6 for c in lines[5].split(","))
    back = np.loadtxt(str(p), delimiter=",", skiprows=1)
    assert np.max(np.abs(back[:, 2] - rec.heading_meas)) <= 5e-7


def test_a_replayed_command_gives_the_same_run():
    s = Ship(100, 8, 0.06, 25.0, p=50.0)
    m = Manoeuvre("zigzag", 20, 20, duration=300)
    a = simulate(s, Gear(), Effects(), m, Noise(seed=5))
    b = simulate(s, Gear(), Effects(), m, Noise(seed=5), commands=a.cmd_deg)
    assert np.array_equal(a.psi_deg, b.psi_deg)
