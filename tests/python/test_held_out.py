"""The validation's held-out case family (data/validation/held_out.json) is never rated by the
calibration: every objective's ratings go through ``neckgym.rate``, recorded here."""

import pytest

from neckgym.registration import NBDL_RUNS
from studies import calibrate
from studies.nbdl_cases import HELD_OUT, PMHS_CASES


@pytest.mark.parametrize("objective", ["matrix", "nbdl-severities", "worst-volunteer"])
def test_no_objective_of_the_calibration_rates_a_held_out_case(objective, monkeypatch, tmp_path):
    rated = []

    def fake_rate(jobs, model_path=None):
        rated.extend(s for s, _ in jobs)
        return [{"scenario": s, "overall": 0.7, "injury": {"ligament_worst": ["ALL_C2_C3", 10.0]}} for s, _ in jobs]

    monkeypatch.setattr(calibrate.neckgym, "rate", fake_rate)
    value, violations = calibrate.Rater("cli", "passive_rom", tmp_path, objective).value(tmp_path / "model.json")
    assert violations == [] and value > 0
    every_run = {s for runs in NBDL_RUNS.values() for s in runs}
    assert set(rated) & set(HELD_OUT) == set()
    # the rest of the family's kind is rated: 6 of the 21 NBDL runs and one PMHS case held out
    runs = every_run if objective != "worst-volunteer" else set(NBDL_RUNS[15])
    assert set(rated) >= runs - set(HELD_OUT)
    if objective == "matrix":
        assert set(rated) >= set(PMHS_CASES) - set(HELD_OUT)
    assert len(HELD_OUT) == 7
