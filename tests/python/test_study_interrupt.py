"""Ctrl-C in a study (issue 39, finding 6): the study still stops (a
KeyboardInterrupt), and keeps the runs that had finished: the exception's
``partial`` is their DataFrame, marked partial, each row the one the whole
study gives. The Ctrl-C is made to land in the fourth run (the run itself
raising KeyboardInterrupt, as Python does at a signal), so nothing is timed.
"""
import os

import pandas as pd
import pytest

import nomoto
import nomoto._study as study_module

FREIGHTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "ships", "nomoto_freighter.toml")
LAWS = {"pid": {"law": "pid", "kp": 1.5, "ki": 0.002, "kd": 30}}
SEAS = {"moderate": "rms_deg=5,omega=0.6,zeta=0.1"}


def test_a_study_interrupted_keeps_its_finished_runs(monkeypatch, capsys):
    ship = nomoto.load_ship(FREIGHTER)
    whole = nomoto.study(ship, LAWS, seas=SEAS, seeds=range(1, 7), duration=300)
    real, calls = study_module._run_task, []

    def ctrl_c_in_the_fourth(task):
        calls.append(task)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(study_module, "_run_task", ctrl_c_in_the_fourth)
    with pytest.raises(KeyboardInterrupt) as e:
        nomoto.study(ship, LAWS, seas=SEAS, seeds=range(1, 7), duration=300)
    assert isinstance(e.value, nomoto.StudyInterrupted)
    assert (e.value.done, e.value.planned) == (3, 6)
    part = e.value.partial
    assert part.attrs.get("partial") is True
    pd.testing.assert_frame_equal(part.reset_index(drop=True), whole.iloc[:3].reset_index(drop=True))
    assert "interrupted (Ctrl-C) after 3 of 6 runs" in capsys.readouterr().err
