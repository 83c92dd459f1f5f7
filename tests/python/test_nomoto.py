"""The Python package (python/nomoto) against the CLI on the same inputs:
a run's CSV to the last printed digit, a fit's parameters to 1e-9 relative,
the zigzag analysis and keep's metrics equal, errors raised as ValueError
with the CLI's message; a study on a real Dask LocalCluster (a scheduler
and two worker processes) equals `nomoto keep` to the last digit, and a
worker killed mid-study costs a rerun, not a row.

Run by ctest (label python) with the build's package on PYTHONPATH and the
CLI in NOMOTO_CLI.
"""
import json
import math
import os
import signal
import subprocess
import time

import numpy as np
import pandas as pd
import pytest

import nomoto

CLI = os.environ["NOMOTO_CLI"]
SHIPS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "ships")
FREIGHTER = os.path.join(SHIPS, "nomoto_freighter.toml")


def cli(*args, check=True):
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"nomoto {' '.join(args)}: {p.stderr}")
    return p


def as_csv(df: pd.DataFrame) -> str:
    """The frame as nomoto writes a CSV: the header, then %.6f cells (NaN: empty)."""
    lines = [",".join(df.columns)]
    for row in df.itertuples(index=False):
        lines.append(",".join("" if math.isnan(v) else f"{v:.6f}" for v in row))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("extra", [
    {"law": "pid", "setpoint": 30, "kp": 1.5, "ki": 0.002, "kd": 30},
    {"law": "hysteresis", "delta": 10, "psi": 10},
    {"law": "pid", "setpoint": 10, "kp": 1.5, "ki": 0.002, "kd": 30, "sea": "rms_deg=5,omega=0.6,zeta=0.1",
     "wind": {"steady_deg": 1, "gust_rms_deg": 0.5}, "heading_noise": 0.05, "seed": 3},
])
def test_a_run_is_the_clis_csv_to_the_last_digit(tmp_path, extra):
    kw = dict(extra)
    args = ["run", "--ship", FREIGHTER, "--duration", "600", "--csv", str(tmp_path / "cli.csv")]
    for k, v in kw.items():
        if k in ("sea", "wind"):
            v = v if isinstance(v, str) else ",".join(f"{a}={b}" for a, b in v.items())
        args += [f"--{k.replace('_', '-')}", str(v)]
    cli(*args)
    df = nomoto.run(nomoto.load_ship(FREIGHTER), duration=600, **kw)
    assert as_csv(df) == (tmp_path / "cli.csv").read_text()
    assert df.attrs["integrator"]


def test_read_gives_the_csv_and_an_nmea_log_as_convert_does(tmp_path):
    cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", "10", "--psi", "10", "--duration", "300",
        "--csv", str(tmp_path / "z.csv"))
    df = nomoto.read(tmp_path / "z.csv")
    assert as_csv(df) == (tmp_path / "z.csv").read_text()
    cli("convert", str(tmp_path / "z.csv"), "--nmea", str(tmp_path / "z.nmea"))
    cli("convert", str(tmp_path / "z.nmea"), "--csv", str(tmp_path / "back.csv"))
    assert as_csv(nomoto.read(tmp_path / "z.nmea")) == (tmp_path / "back.csv").read_text()


def test_a_fit_is_the_clis_to_1e9(tmp_path):
    cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", "10", "--psi", "10", "--duration", "600",
        "--heading-noise", "0.05", "--seed", "2", "--csv", str(tmp_path / "z.csv"))
    cli("fit", str(tmp_path / "z.csv"), "--model", "nomoto2", "--json", str(tmp_path / "fit.json"))
    want = json.loads((tmp_path / "fit.json").read_text())
    got = nomoto.fit(nomoto.read(tmp_path / "z.csv"), model="nomoto2")
    for block, ps in want["params"].items():
        for name, v in ps.items():
            assert got.params[block][name] == pytest.approx(v, rel=1e-9), f"{block}.{name}"
            assert got.stderr[block][name] == pytest.approx(want["stderr"][block][name], rel=1e-9)
    assert got.rms_heading_deg == pytest.approx(want["rms_heading_deg"], rel=1e-9)
    assert got.covariance["names"] == want["covariance"]["names"]
    assert np.allclose(got.covariance["matrix"], want["covariance"]["matrix"], rtol=1e-9, atol=0)


def test_the_zigzag_analysis_is_the_clis(tmp_path):
    cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", "10", "--psi", "10", "--duration", "600",
        "--csv", str(tmp_path / "z.csv"))
    cli("zigzag", str(tmp_path / "z.csv"), "--json", str(tmp_path / "z.json"))
    want = json.loads((tmp_path / "z.json").read_text())
    want = want[0] if isinstance(want, list) else want
    got = nomoto.zigzag(nomoto.read(tmp_path / "z.csv"), name=want.get("file", "frame"))
    assert got["K"] == pytest.approx(want["K"], rel=1e-12)
    assert got["T"] == pytest.approx(want["T"], rel=1e-12)
    assert got["reversals_s"] == want["reversals_s"]


def test_errors_are_value_errors_with_the_clis_message(tmp_path):
    p = cli("run", "--ship", FREIGHTER, "--law", "pid", "--kp", "-1", "--duration", "10", check=False)
    assert p.returncode != 0
    with pytest.raises(ValueError) as e:
        nomoto.run(nomoto.load_ship(FREIGHTER), law="pid", kp=-1, duration=10)
    assert str(e.value) in p.stderr, (str(e.value), p.stderr)
    with pytest.raises(ValueError, match="sea rms_deg = 200: must be in"):
        nomoto.load_ship(FREIGHTER, sea={"rms_deg": 200})
    with pytest.raises(ValueError, match="cannot open ship file"):
        nomoto.load_ship(str(tmp_path / "no.toml"))
    (tmp_path / "bad.csv").write_text("t_s,heading_deg\n0,0\n0,1\n")
    with pytest.raises(ValueError, match="bad.csv"):
        nomoto.read(tmp_path / "bad.csv")


LAWS = {"plain": {"law": "deadband", "band": 1, "gain": 1},
        "lowpass": {"law": "deadband", "band": 1, "gain": 1, "lowpass": 10},
        "pid": {"law": "pid", "kp": 1.5, "ki": 0.002, "kd": 30}}
SEAS = {"moderate": "rms_deg=5,omega=0.6,zeta=0.1", "short": "rms_deg=3,omega=0.9,zeta=0.15"}


def keep_json(tmp_path, sea: str, seeds: int, duration: float, first: int = 1) -> list:
    out = tmp_path / f"keep_{abs(hash(sea))}.json"
    args = ["keep", "--ship", FREIGHTER, "--sea", f"{sea},seed={first}", "--seeds", str(seeds), "--duration",
            str(duration), "--json", str(out)]
    for name, law in LAWS.items():
        opts = " ".join(f"--{k} {v}" for k, v in law.items())
        args += ["--compare", f"{name}: {opts}"]
    cli(*args)
    return json.loads(out.read_text())["runs"]


METRICS = ["rms_heading_deg", "max_heading_deg", "rms_rudder_deg", "reversals_per_min", "rudder_travel_deg_per_h",
           "rate_limited_frac"]


def assert_rows_equal_keep(df: pd.DataFrame, runs: list, sea_name: str):
    for r in runs:
        row = df[(df.law == r["law"]) & (df.sea == sea_name) & (df.seed == r["seed"])]
        assert len(row) == 1, (r["law"], sea_name, r["seed"])
        for m in METRICS:
            assert row.iloc[0][m] == r[m], (r["law"], r["seed"], m)  # to the last digit


def test_keep_is_the_clis(tmp_path):
    runs = keep_json(tmp_path, SEAS["moderate"], 2, 600)
    df = nomoto.keep(nomoto.load_ship(FREIGHTER, sea=SEAS["moderate"] + ",seed=1"), LAWS, seeds=2, duration=600)
    df["sea"] = "moderate"
    assert_rows_equal_keep(df, runs, "moderate")


def test_a_study_on_a_local_cluster_equals_keep_and_survives_a_killed_worker(tmp_path):
    from dask.distributed import Client, LocalCluster, as_completed
    ship = nomoto.load_ship(FREIGHTER)
    want = {name: keep_json(tmp_path, sea, 8, 1800) for name, sea in SEAS.items()}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        assert len(pids) == 2
        # the study's tasks submitted; once the first is done, a worker process is killed
        import nomoto._study as st
        _map = st._map
        killed = {}

        def map_and_kill(tasks, c):
            futures = c.map(st._run_task, tasks, pure=False)
            for _ in as_completed(futures):
                if not killed:
                    addr, pid = next(iter(pids.items()))
                    os.kill(pid, signal.SIGKILL)
                    killed[addr] = pid
                    break
            return c.gather(futures)

        st._map = map_and_kill
        try:
            t0 = time.perf_counter()
            df = nomoto.study(ship, LAWS, seas=SEAS, seeds=range(1, 9), duration=1800, client=client)
            wall = time.perf_counter() - t0
        finally:
            st._map = _map
    assert killed, "no worker was killed"
    assert len(df) == 3 * 2 * 8
    assert not df.duplicated(["law", "sea", "seed"]).any()
    for name in SEAS:
        assert_rows_equal_keep(df, want[name], name)
    print(f"study of {len(df)} runs of 1800 s on 2 workers, one killed: {wall:.1f} s")


def test_a_diagnosis_is_the_clis(tmp_path):
    # the README's campaign: a residual helm of 0.8 deg on the Fig. 2 freighter, three zigzags
    files = []
    for d, psi, seed, name in [(10, 10, 1, "h10.csv"), (20, 20, 2, "h20.csv"), (15, 5, 3, "h15.csv")]:
        cli("run", "--ship", FREIGHTER, "--model", "nomoto2+rudder_bias", "--param", "rudder_bias.bias_deg=0.8",
            "--law", "hysteresis", "--delta", str(d), "--psi", str(psi), "--duration", "500", "--heading-noise",
            "0.05", "--yaw-rate-noise", "0.02", "--seed", str(seed), "--csv", str(tmp_path / name))
        files.append(str(tmp_path / name))
    cli("diagnose", *files, "--out", str(tmp_path / "diag"))
    want = json.loads((tmp_path / "diag" / "diagnosis.json").read_text())
    d = nomoto.diagnose([nomoto.read(f) for f in files], names=files)
    assert d.missing_effects == want["missing_effects"] == ["rudder_bias", "second_order"]
    assert d.final["label"] == want["final"]["label"]
    for block, ps in want["final"]["params"].items():
        for name, v in ps.items():
            assert d.final["params"][block][name] == pytest.approx(v, rel=1e-9), f"{block}.{name}"
    assert d.final["validation_rms_heading_deg"] == pytest.approx(want["final"]["validation_rms_heading_deg"], rel=1e-9)
    assert len(d.ladder) == len(want["ladder"])
    for row, c in zip(d.ladder.itertuples(), want["ladder"]):
        assert row.model == c["label"] and row.verdict == c.get("verdict", "")
    assert d.unexplained == want["unexplained"]
    page = d.write_report(tmp_path / "py")
    assert os.path.exists(page) and "rudder_bias" in open(page).read()
    assert "missing effects: rudder_bias, second_order" in d.summary()
    with pytest.raises(ValueError, match="one recording"):
        nomoto.diagnose(nomoto.read(files[0]))


def test_the_example_notebook_runs(tmp_path):
    # examples/python/diagnose_a_hidden_effect.ipynb, executed by nbclient in
    # a real Jupyter kernel (ipykernel), so that it never rots
    import nbformat
    from nbclient import NotebookClient
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "..", "..", "examples", "python", "diagnose_a_hidden_effect.ipynb")
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "missing effects: ['rudder_bias', 'second_order']" in outputs
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert len(images) == 2  # the campaign's headings and the error falling along the ladder


def test_convert_gives_the_runs_of_an_lcm_log_as_the_cli_does(tmp_path):
    # a lockstep run of the real processes over LCM (in a private network
    # namespace, scripts/netns-run), recorded by nomoto-record
    netns = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "netns-run")
    log = tmp_path / "run.lcmlog"
    p = subprocess.run([netns, CLI, "run", "--processes", "--clock", "lockstep", "--ship", FREIGHTER, "--law", "pid",
                        "--setpoint", "10", "--kp", "1.5", "--ki", "0.002", "--kd", "30", "--duration", "60",
                        "--record", str(log)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    cli("convert", str(log), "--csv", str(tmp_path / "run.csv"))
    runs = nomoto.convert(log)
    assert len(runs) == 1 and len(runs[0]) == 601
    assert as_csv(runs[0]) == (tmp_path / "run.csv").read_text()
    assert as_csv(nomoto.read(log)) == (tmp_path / "run.csv").read_text()


def test_a_fleets_campaigns_are_diagnosed_on_dask(tmp_path):
    from dask.distributed import Client, LocalCluster
    campaigns = {}
    for name, model, param in [("helm", "nomoto2+rudder_bias", "rudder_bias.bias_deg=0.8"),
                               ("clean", "nomoto2", "nomoto2.K=0.09")]:
        files = []
        for d, psi, seed in [(10, 10, 1), (20, 20, 2), (15, 5, 3)]:
            f = tmp_path / f"{name}{d}.csv"
            cli("run", "--ship", FREIGHTER, "--model", model, "--param", param, "--law", "hysteresis", "--delta",
                str(d), "--psi", str(psi), "--duration", "500", "--heading-noise", "0.05", "--yaw-rate-noise", "0.02",
                "--seed", str(seed), "--csv", str(f))
            files.append(str(f))
        campaigns[name] = files
    here = nomoto.study_diagnoses(campaigns)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        there = nomoto.study_diagnoses(campaigns, client=client)
    pd.testing.assert_frame_equal(here, there)
    row = here.set_index("campaign")
    assert row.loc["helm", "missing_effects"] == "rudder_bias,second_order"
    assert row.loc["clean", "missing_effects"] == "second_order"
    for name, files in campaigns.items():
        cli("diagnose", *files, "--out", str(tmp_path / name))
        want = json.loads((tmp_path / name / "diagnosis.json").read_text())
        assert row.loc[name, "final"] == want["final"]["label"]
        assert row.loc[name, "validation_rms_heading_deg"] == pytest.approx(
            want["final"]["validation_rms_heading_deg"], rel=1e-9)


def test_a_study_keeps_the_whole_diagnosis_and_a_refused_campaign_as_rows(tmp_path):
    files = []
    for d, psi, seed in [(10, 10, 1), (20, 20, 2)]:
        f = tmp_path / f"zz{d}.csv"
        cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", str(d), "--psi", str(psi), "--duration", "300",
            "--heading-noise", "0.05", "--seed", str(seed), "--csv", str(f))
        files.append(str(f))
    campaigns = {"two": files, "one": files[:1]}
    with pytest.raises(ValueError):
        nomoto.study_diagnoses(campaigns)
    with pytest.raises(ValueError, match="refusals"):
        nomoto.study_diagnoses(campaigns, refusals="skip")
    rows = nomoto.study_diagnoses(campaigns, full=True, refusals="row").set_index("campaign")
    one, two = rows.loc["one"], rows.loc["two"]
    assert "no manoeuvre can be held out" in one["refused"] and one["diagnosis"] is None
    assert pd.isna(one["missing_effects"]) and pd.isna(two["refused"]) and two["seconds"] > 0
    want = nomoto.diagnose([nomoto.read(f) for f in files], names=files).json
    assert two["diagnosis"]["missing_effects"] == want["missing_effects"]
    assert two["missing_effects"] == ",".join(want["missing_effects"])
    assert two["diagnosis"]["final"]["label"] == want["final"]["label"] == two["final"]
    assert two["diagnosis"]["final"]["validation_rms_heading_deg"] == pytest.approx(
        want["final"]["validation_rms_heading_deg"], rel=1e-9)


def test_compare_is_the_clis(tmp_path):
    cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", "10", "--psi", "10", "--duration", "600",
        "--heading-noise", "0.05", "--seed", "4", "--csv", str(tmp_path / "a.csv"))
    cli("run", "--ship", FREIGHTER, "--law", "hysteresis", "--delta", "20", "--psi", "20", "--duration", "600",
        "--heading-noise", "0.05", "--seed", "5", "--csv", str(tmp_path / "b.csv"))
    cli("fit", str(tmp_path / "a.csv"), "--model", "nomoto2", "--json", str(tmp_path / "fit.json"))
    cli("compare", str(tmp_path / "fit.json"), str(tmp_path / "b.csv"), "--json", str(tmp_path / "cmp.json"))
    want = json.loads((tmp_path / "cmp.json").read_text())
    got = nomoto.compare(tmp_path / "fit.json", nomoto.read(tmp_path / "b.csv"), names=[str(tmp_path / "b.csv")])
    assert got["rms_heading_deg"] == pytest.approx(want["rms_heading_deg"], rel=1e-9)
    assert [f["file"] for f in got["per_file"]] == [f["file"] for f in want["per_file"]]
    assert got["per_file"][0]["fit_percent"] == pytest.approx(want["per_file"][0]["fit_percent"], rel=1e-9)
    with pytest.raises(ValueError):
        nomoto.compare(tmp_path / "none.json", nomoto.read(tmp_path / "b.csv"))


@pytest.mark.parametrize("ship,law", [
    ("nomoto_freighter.toml", {"law": "deadband", "band": 1, "gain": 3, "lowpass": 20}),
    ("fujino_table2_unstable.toml", {"law": "hysteresis", "delta": 5, "psi": 1}),
])
def test_stability_is_the_clis(tmp_path, ship, law):
    path = os.path.join(SHIPS, ship)
    args = ["stability", "--ship", path, "--json", str(tmp_path / "st.json")]
    for k, v in law.items():
        args += [f"--{k}", str(v)]
    cli(*args)
    want = json.loads((tmp_path / "st.json").read_text())
    opts = dict(law)
    got = nomoto.stability(nomoto.load_ship(path), opts.pop("law"), **opts)
    assert got == want
