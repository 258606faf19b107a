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
