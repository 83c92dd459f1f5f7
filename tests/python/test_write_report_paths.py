"""Diagnosis.write_report as `nomoto diagnose --out` (issue 39, finding 2):
the folder is made, never one above it; a missing parent is a ValueError
naming it, and nothing is made."""
import os

import pytest

import nomoto

FREIGHTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "ships", "nomoto_freighter.toml")


def test_write_report_makes_its_folder_and_none_above(tmp_path):
    ship = nomoto.load_ship(FREIGHTER)
    runs = [nomoto.run(ship, law="hysteresis", delta=d, psi=d, duration=300) for d in (10, 20)]
    d = nomoto.diagnose(runs, effects=["rudder_bias"], branches=0)
    with pytest.raises(ValueError, match="does not exist"):
        d.write_report(tmp_path / "no" / "such" / "diag")
    assert not (tmp_path / "no").exists()
    page = d.write_report(tmp_path / "diag")
    assert os.path.isfile(page) and (tmp_path / "diag" / "diagnosis.json").is_file()
