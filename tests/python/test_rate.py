"""neckgym.rate with a model file: the embedded model written out rates exactly as the embedded
model itself, and a bad model file is refused naming its field (the studies rate candidate
models in process this way, as `neckgym rate --model` does)."""

import json

import pytest

import neckgym
from neckgym import _core

JOBS = [("nbdl-15g-frontal-1637", "reflex-step"), ("stemper-rear-1.8", "passive")]


def test_a_model_file_rates_as_the_model_it_holds(tmp_path):
    path = tmp_path / "embedded.json"
    path.write_text(_core.DEFAULT_MODEL_JSON)
    assert neckgym.rate(JOBS, model_path=path) == neckgym.rate(JOBS)
    coarse = neckgym.write_model(tmp_path / "coarse.json", timestep_s=1e-3)
    assert neckgym.rate(JOBS, model_path=coarse) != neckgym.rate(JOBS)


def test_a_bad_model_file_is_refused_naming_its_field(tmp_path):
    model = json.loads(_core.DEFAULT_MODEL_JSON)
    model["bodies"][3]["mass_kg"] = -1.0
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(model))
    with pytest.raises(ValueError, match=r"bodies\[3\]\.mass_kg"):
        neckgym.rate(JOBS, model_path=path)


def test_a_duration_rates_the_first_part_of_every_job_and_a_bad_one_is_refused():
    # the volunteer's head peaks after 100 ms: the first 100 ms rate otherwise than the record
    whole, short = neckgym.rate([JOBS[0]])[0], neckgym.rate([JOBS[0]], duration_ms=100)[0]
    assert short["overall"] is not None and short["overall"] != whole["overall"]
    assert neckgym.rate([JOBS[0]], duration_ms=100) == [short]  # deterministic
    for bad in (0.0, -5.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="duration_ms"):
            neckgym.rate([JOBS[0]], duration_ms=bad)
    with pytest.raises(ValueError, match=r"job 0: duration_ms 1000 is longer than scenario nbdl-15g-frontal-1637's 299.0 ms"):
        neckgym.rate(JOBS, duration_ms=1000)
