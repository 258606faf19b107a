"""The multi-severity task: the neckgym/NBDLFrontal-v0 id, the baselines tuned on training
runs (neckgym.training.baselines), the stratified folds and a smoke run of the ARS config."""

import json
from collections import Counter

import gymnasium as gym
import pytest

import neckgym
from neckgym.registration import NBDL_RUNS, nbdl_severity
from neckgym.training import CONFIGS, baselines, evaluate, folds, train

# one run per severity, for the short tests
RUNS = ["nbdl-8g-frontal-1587", "nbdl-12g-frontal-1607", "nbdl-15g-frontal-1635"]


def test_the_nbdl_id_holds_every_shared_run_and_draws_each_severity_alike():
    env = gym.make("neckgym/NBDLFrontal-v0").unwrapped
    assert sorted(env.config["scenarios"]) == sorted(s for runs in NBDL_RUNS.values() for s in runs)
    assert {g: len(r) for g, r in NBDL_RUNS.items()} == {8: 8, 12: 8, 15: 5}
    counts = Counter()
    env.reset(seed=0)
    for _ in range(900):
        _, info = env.reset()
        counts[nbdl_severity(info["episode_spec"]["scenario"])] += 1
    # 300 expected each (binomial SD 14): the five 15 g runs are drawn as often as the eight 8 g ones
    assert all(240 <= counts[g] <= 360 for g in (8, 12, 15)), counts


def synthetic_ratings() -> dict:
    """Four settings whose ratings make each severity's best and the single best plain. All
    switch on after ~85 ms, when the severity-scheduled recipe has decided on every NBDL run
    (T1 passes 0.5 g at 46-52 ms, and the window is 30 ms)."""
    late = {"low": "onset-and-hold:level=0.5,onset_ms=100,hold_ms=50",
            "mid": "onset-and-hold:level=0.75,onset_ms=90,hold_ms=50",
            "high": "onset-and-hold:level=1,onset_ms=85,hold_ms=100",
            "all-round": "onset-and-hold:level=0.75,onset_ms=85,hold_ms=100"}
    score = {"low": (0.9, 0.1, 0.1), "mid": (0.1, 0.9, 0.1), "high": (0.1, 0.1, 0.9), "all-round": (0.6, 0.6, 0.6)}
    return {late[k]: {s: v for s, v in zip(RUNS, score[k])} for k in late}, late


def test_the_baselines_tune_per_severity_and_switch_between_the_early_peaks():
    ratings, late = synthetic_ratings()
    tuned = baselines.tune(ratings, RUNS)
    assert tuned.single == late["all-round"]  # the best balanced mean, 0.6 against 0.37
    assert tuned.per_group == {"8": late["low"], "12": late["mid"], "15": late["high"]}
    peaks = [tuned.sensing["early_peaks_g"][s] for s in RUNS]
    bounds = tuned.sensing["bounds_g"]
    assert peaks[0] < bounds[0] < peaks[1] < bounds[1] < peaks[2]
    # geometric midpoints of the severities' early peaks (one run each here)
    assert bounds[0] == pytest.approx((peaks[0] * peaks[1]) ** 0.5, abs=0.01)
    # the schedule, simulated, applies each severity's setting on its own runs exactly (they all
    # start after the choice is made), sensing the severity from the real pulse
    jobs = [(s, spec) for s in RUNS for spec in (tuned.scheduled, tuned.per_group[str(nbdl_severity(s))])]
    rated = [r["overall"] for r in neckgym.rate(jobs)]
    for i, s in enumerate(RUNS):
        assert rated[2 * i] == rated[2 * i + 1], s
    helper = neckgym.recipes.severity_scheduled(list(tuned.per_group.values()), bounds)
    assert helper.spec == neckgym.recipes.Recipe(tuned.scheduled).spec
    with pytest.raises(ValueError, match="one bound fewer"):
        neckgym.recipes.severity_scheduled(["passive", "onset-and-hold"], [5.0, 9.0])
    with pytest.raises(ValueError, match="two severities"):
        baselines.tune(ratings, RUNS[:1])
    with pytest.raises(ValueError, match="not an NBDL frontal run"):
        baselines.SEVERITY.groups(["frontal-8g"])


def test_baselines_are_rated_through_the_evaluation_code_path_of_the_policy(tmp_path):
    _, late = synthetic_ratings()
    tuned = baselines.tune(synthetic_ratings()[0], RUNS)
    result = evaluate.evaluate(None, RUNS[:2], ["passive"], out_dir=tmp_path, progress=False, baselines=tuned.named())
    direct = neckgym.rate([(s, tuned.scheduled) for s in RUNS[:2]])
    for s, d in zip(RUNS[:2], direct):
        assert result["scenarios"][s]["severity-scheduled recipe"]["overall"] == pytest.approx(d["overall"], abs=1e-12)
    rows = result["by_severity"]["severities"]
    assert set(rows) == {"8g", "12g"} and rows["8g"]["runs"] == [RUNS[0]]
    assert result["by_severity"]["overall"]["tuned single recipe"] == pytest.approx(
        (result["scenarios"][RUNS[0]]["tuned single recipe"]["overall"]
         + result["scenarios"][RUNS[1]]["tuned single recipe"]["overall"]) / 2)
    assert "## Per severity" in (tmp_path / "report.md").read_text()
    with pytest.raises(ValueError, match="baseline names must differ"):
        evaluate.evaluate(None, RUNS[:1], ["passive"], out_dir=tmp_path, progress=False, baselines={"passive": "passive"})


def test_stratified_folds_hold_out_every_run_once_and_every_severity_in_each_fold():
    dealt = folds.stratified_folds(3)
    held = [s for f in dealt for s in f]
    assert sorted(held) == sorted(s for runs in NBDL_RUNS.values() for s in runs)
    for f in dealt:
        assert {nbdl_severity(s) for s in f} == {8, 12, 15}, f
    with pytest.raises(ValueError, match="n-folds"):
        folds.stratified_folds(6)  # more folds than 15 g runs


def test_the_ars_config_tunes_its_baseline_trains_and_is_evaluated_per_severity(tmp_path):
    run_dir = tmp_path / "run"
    train.train(CONFIGS / "ars_nbdl.yaml", seed=0, run_dir=run_dir, scenarios=RUNS,
                n_timesteps=600, progress=False)
    info = json.loads((run_dir / "run.json").read_text())
    assert info["algo"] == "ars" and info["env_kwargs"]["scenarios"] == RUNS
    assert info["env_kwargs"]["baseline_recipe"] == info["baselines"]["severity-scheduled recipe"]
    assert info["env_kwargs"]["baseline_recipe"].startswith("severity-scheduled")
    assert (run_dir / "baselines" / "summary.md").is_file()
    result = evaluate.evaluate(run_dir / "best_model.zip", RUNS[:2], ["passive"], out_dir=tmp_path / "eval", progress=False)
    assert set(result["baselines"]) == {"tuned single recipe", "severity-scheduled recipe"}
    overall = result["by_severity"]["overall"]
    assert 0 < overall["policy"] <= 1 and 0 < overall[evaluate.CEILING] <= 1
    assert set(result["modulation"]) == {"8 g (nbdl-8g-frontal-1587)", "12 g (nbdl-12g-frontal-1607)"}
    assert (tmp_path / "eval" / "modulation.png").is_file()
