"""Ray: the fixed-recipe sweep on Ray Tune and RLlib PPO on the batched vector env, both on an
embedded local Ray, run as a user runs them (python -m, in a subprocess)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

import neckgym
from neckgym.sweeps import recipe_trial, severity_scenarios
from neckgym.training import sweep

REPO = Path(__file__).resolve().parents[2]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=900)


def test_a_trial_rates_the_mean_record_and_each_volunteer_at_its_severity():
    assert severity_scenarios(15.0, ["1635"]) == ["nbdl-15g-frontal", "nbdl-15g-frontal-1635"]
    assert severity_scenarios(6.0, ["1635"]) == ["nbdl-15g-frontal@6g", "nbdl-15g-frontal-1635@6g"]
    with pytest.raises(ValueError, match="unknown volunteers"):
        severity_scenarios(6.0, ["9999"])
    with pytest.raises(ValueError, match="severity_g"):
        severity_scenarios(0.0)
    m = recipe_trial({"level": 0.5, "delay_ms": 25, "threshold_g": 0.5, "severity_g": 6, "volunteers": ["1636"]})
    direct = neckgym.rate([("nbdl-15g-frontal@6g", m["controller"]), ("nbdl-15g-frontal-1636@6g", m["controller"])])
    assert m["overall_mean_record"] == direct[0]["overall"] and m["r_1636"] == direct[1]["overall"]
    assert m["overall"] == pytest.approx((direct[0]["overall"] + direct[1]["overall"]) / 2, abs=1e-15)
    assert m["failed"] == 0 and m["nij"] == direct[0]["injury"]["nij"]


def test_rate_names_a_bad_job_and_reports_a_run_that_fails():
    with pytest.raises(ValueError, match="job 1: .*unknown scenario"):
        neckgym.rate([("nbdl-15g-frontal", "passive"), ("nbdl-15g-frontal@99g", "passive")])
    with pytest.raises(ValueError, match="job 0"):
        neckgym.rate([("frontal-8g", "reflex-step:level=2")])


def test_trend_check_reads_the_best_setting_per_severity():
    rows = [{"severity_g": g, "level": lv, "delay_ms": 25.0, "overall": r}
            for g, lv, r in ((3, 0.25, 0.5), (3, 1.0, 0.3), (15, 0.25, 0.5), (15, 1.0, 0.7))]
    check = sweep.trend(sweep.best_by_severity(rows), rows)
    assert check["holds"] and check["lower_level_at_lowest"] and not check["longer_delay_at_lowest"]
    assert check["best_delay_at_full_level"] == {3: 25.0, 15: 25.0}
    rows[0]["overall"] = 0.2  # now full activation is best at 3 g too
    assert not sweep.trend(sweep.best_by_severity(rows), rows)["holds"]


@pytest.mark.xdist_group("ray")  # one embedded Ray at a time
def test_a_local_sweep_on_ray_tune_reproduces_the_severity_trend(tmp_path):
    out = tmp_path / "sweep"
    r = run("-m", "neckgym.training.sweep", "--levels", "0.25", "1", "--delays", "0", "50", "--severities", "3", "15",
            "--volunteers", "1635", "1637", "--out", str(out), "--num-cpus", "2")
    assert r.returncode == 0, r.stderr[-3000:]
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8
    # each trial's numbers are what the trial gives when run directly: nothing lost in Ray
    row = next(x for x in rows if float(x["severity_g"]) == 3 and float(x["level"]) == 0.25 and float(x["delay_ms"]) == 0)
    direct = recipe_trial({"level": 0.25, "delay_ms": 0, "threshold_g": 0.5, "severity_g": 3, "volunteers": ["1635", "1637"]})
    assert float(row["overall"]) == pytest.approx(direct["overall"], rel=1e-12)
    summary = (out / "summary.md").read_text()
    assert "**Published trend** (lower activation or a longer delay fits lower severities better): reproduced" in summary
    for name in ("rating_vs_level.png", "rating_vs_delay.png"):
        assert (out / name).stat().st_size > 10_000, name


@pytest.mark.xdist_group("ray")  # one embedded Ray at a time
def test_rllib_ppo_on_the_batched_vector_env_learns(tmp_path):
    # a strong effort cost gives a signal a few thousand steps can learn: the return must rise
    out = tmp_path / "rllib"
    r = run("-m", "neckgym.training.rllib_train", "--iterations", "10", "--env-runners", "1", "--envs-per-runner", "16",
            "--env-kwargs", '{"effort_weight": 0.03}', "--out", str(out), "--no-progress", "--num-cpus", "2")
    assert r.returncode == 0, r.stderr[-3000:]
    progress = json.loads((out / "progress.json").read_text())
    # 960 env steps an iteration; RLlib's env-runner metrics may reach the driver one iteration
    # late on a loaded machine (seen once in CI: 0, 960, ...), never early or lost for good
    steps = [p["env_steps"] for p in progress]
    assert steps == sorted(steps) and all(960 * i <= s <= 960 * (i + 1) for i, s in enumerate(steps)), steps
    assert steps[-1] >= 960 * 9 and all(s % 960 == 0 for s in steps), steps
    returns = [p["episode_return_mean"] for p in progress]
    first, last = sum(returns[:2]) / 2, sum(returns[-3:]) / 3
    assert last > first + 0.1 * abs(first), returns
    # the env's end-of-episode rating reaches RLlib's metrics through the callback
    assert all(0 < p["iso_rating"] <= 1 for p in progress), progress
    info = json.loads((out / "run.json").read_text())
    assert info["config"]["env_runners"]["num_env_runners"] == 1 and info["versions"]["ray"] != "unknown"
    assert (out / "checkpoint").is_dir() and (out / "learning_curve.png").is_file()
