"""neckgym.rate with a model file: the embedded model written out rates exactly as the embedded
model itself, and a bad model file is refused naming its field (the studies rate candidate
models in process this way, as `neckgym rate --model` does)."""

import json
from pathlib import Path

import pytest

import neckgym
from neckgym import _core

REPO = Path(__file__).resolve().parents[2]  # the source checkout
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


def _kang_3d_csv(case):
    """A shipped Kang case written in the 3D sled-test layout, as a user would write it."""
    scenarios = REPO / "data" / "scenarios"

    def table(name):
        lines = [line for line in (scenarios / name).read_text().splitlines() if line and not line.startswith("#")]
        header, rows = lines[0].split(","), [line.split(",") for line in lines[1:]]
        return {h: [r[i] for r in rows] for i, h in enumerate(header)}

    t1, ref = table(f"pmhs_kang_{case}_t1.csv"), table(f"pmhs_kang_{case}_reference.csv")
    zeros = ["0"] * len(t1["time_ms"])
    columns = {"time_ms": t1["time_ms"], "t1_x_accel_g": t1["t1_x_accel_g"], "t1_y_accel_g": t1["t1_y_accel_g"],
               "t1_z_accel_g": zeros, "t1_x_rot_deg": zeros, "t1_y_rot_deg": zeros, "t1_z_rot_deg": zeros}
    columns.update({k.removesuffix("_mean"): v for k, v in ref.items() if k != "time_ms"})
    rows = zip(*columns.values())
    return "# rating_window: 1.2 x peak time\n" + ",".join(columns) + "\n" + "\n".join(",".join(r) for r in rows) + "\n"


@pytest.mark.parametrize("case", ["side", "oblique"])
def test_a_users_3d_sled_file_rates_as_the_named_kang_case(tmp_path, case):
    path = tmp_path / f"kang_{case}.csv"
    path.write_text(_kang_3d_csv(case))
    [named], [user] = neckgym.rate([(f"kang-{case}", "passive")]), neckgym.rate([(str(path), "passive")])
    assert user["channels"].keys() == named["channels"].keys() and len(named["channels"]) in (6, 12)
    for channel, score in named["channels"].items():
        assert user["channels"][channel]["R"] == pytest.approx(score["R"], abs=1e-9), channel
    assert user["overall"] == pytest.approx(named["overall"], abs=1e-9)
