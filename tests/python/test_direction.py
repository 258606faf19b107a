"""Impacts from any direction: the neckgym/AnyDirection-v1 id, its protect reward (the neck
injury index), the reaction latency, the direction baselines and a smoke run of the held-out
direction folds."""

import json
from pathlib import Path

import gymnasium as gym
import numpy as np

import pytest

import neckgym
from neckgym.registration import (DIRECTION_SHAPES, HELD_OUT_DIRECTIONS_DEG, TRAIN_DIRECTIONS_DEG,
                                  direction_scenarios, scenario_direction)
from neckgym.training import CONFIGS, baselines, folds
from neckgym.training.eval_report import POLICY

SCHEDULED = baselines.DIRECTION.scheduled_name

REPO = Path(__file__).resolve().parents[2]  # the source checkout


def test_the_id_trains_on_every_shape_at_the_training_directions_and_holds_out_the_others():
    env = gym.make("neckgym/AnyDirection-v1").unwrapped
    scenarios = env.config["scenarios"]
    assert len(scenarios) == len(DIRECTION_SHAPES) * len(TRAIN_DIRECTIONS_DEG) == 40
    assert {scenario_direction(s) for s in scenarios} == set(TRAIN_DIRECTIONS_DEG)
    assert not set(scenarios) & set(direction_scenarios(HELD_OUT_DIRECTIONS_DEG))
    assert env.config["task"] == "protect" and env.config["reaction_latency_ms"] == 25.0
    # the protect terms are the index's five, then effort and termination
    assert list(env.core.term_names) == [*baselines.INDEX_TERMS, "effort", "termination"]
    _, info = env.reset(seed=3, options={"scenario": "kang-side@135deg", "nominal": True})
    total = np.zeros(len(env.core.term_names))
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(env.action_space.sample() * 0 + 0.3)
        total += [info["reward_terms"][t] for t in env.core.term_names]
        done = terminated or truncated
    index = info["episode_summary"]["injury"]["injury_index"]
    # the episode's injury terms sum to −w × the index its summary reports
    w = env.config["injury_weight"]
    assert total[:5].sum() == pytest.approx(-w * index["index"], abs=1e-9)
    assert 0.05 < index["index"] < 5
    # IV-NIC for every level and direction; the index's term is the largest over its threshold
    injury = info["episode_summary"]["injury"]
    iv = injury["iv_nic"]
    directions = {"flexion", "extension", "lateral_right", "lateral_left", "axial_left", "axial_right"}
    assert len(iv) == 8 and all(set(by) == directions for by in iv.values())
    thresholds = neckgym._core.IV_NIC_THRESHOLDS
    largest = max(v / thresholds[d][lv][0] for lv, by in iv.items() for d, v in by.items())
    assert index["iv_nic"] == pytest.approx(min(largest, 5.0), abs=1e-12)
    flagged = {(p["level"], p["direction"]) for p in injury["iv_nic_past_threshold"]}
    assert flagged == {(lv, d) for lv, by in iv.items() for d, v in by.items() if v > thresholds[d][lv][0]}


def test_a_turned_scenario_is_refused_clearly_out_of_range():
    with pytest.raises(ValueError, match=r"must lie in \[0, 360\] deg"):
        neckgym.rate([("rear-4.5g@400deg", "passive")])
    with pytest.raises(ValueError, match="principal direction of force"):
        neckgym.rate([("rear-4.5g@leftdeg", "passive")])
    with pytest.raises(ValueError, match=r"reaction_latency_ms: must lie in \[0, 200\] ms"):
        neckgym.rate([("rear-4.5g", "passive")], reaction_latency_ms=500)
    with pytest.raises(ValueError, match="reaction_latency_ms"):
        neckgym.NeckEnv(scenarios=["rear-4.5g"], task="protect", reaction_latency_ms=-1)


def test_the_reaction_latency_holds_a_braced_recipe_until_the_pulse_is_sensed():
    spec = "fixed-onset:level=1,onset_ms=0"
    braced, unaware = (neckgym.rate([("lateral-7g@30deg", spec)], reaction_latency_ms=latency)[0] for latency in (None, 25))
    # bracing from the start protects better than the same recipe held until 25 ms after 0.5 g
    assert braced["injury"]["injury_index"]["index"] < unaware["injury"]["injury_index"]["index"]


def test_the_baselines_tune_per_direction_and_the_schedule_applies_each_sector_s_recipe():
    scenarios = ["rear-4.5g@0deg", "rear-4.5g@90deg", "rear-4.5g@180deg"]
    specs = {"front": "reflex-step:level=1,delay_ms=30", "side": "reflex-step:level=0.5,delay_ms=30",
             "rear": "reflex-step:level=0.75,delay_ms=30,all=1", "all-round": "reflex-step:level=0.6,delay_ms=30,all=1"}
    score = {"front": (0.1, 0.9, 0.9), "side": (0.9, 0.1, 0.9), "rear": (0.9, 0.9, 0.1), "all-round": (0.4, 0.4, 0.4)}
    indices = {specs[k]: dict(zip(scenarios, score[k])) for k in specs}
    tuned = baselines.tune(indices, scenarios, baselines.DIRECTION)
    assert tuned.single == specs["all-round"]
    assert tuned.per_group == {"0": specs["front"], "90": specs["side"], "180": specs["rear"]}
    # the schedule, simulated, applies each direction's recipe on its own pulse exactly: each
    # acts 30 ms after the trigger, after the schedule has chosen (20 ms)
    jobs = [(s, spec) for s, d in zip(scenarios, ("front", "side", "rear")) for spec in (tuned.scheduled, specs[d])]
    got = [r["injury"]["injury_index"]["index"] for r in neckgym.rate(jobs, reaction_latency_ms=25)]
    for i, s in enumerate(scenarios):
        assert got[2 * i] == got[2 * i + 1], s
    with pytest.raises(ValueError, match="two directions or more"):
        baselines.tune(indices, scenarios[:1], baselines.DIRECTION)


def test_the_verdict_compares_the_policy_with_every_fixed_recipe_and_the_oracle():
    def row(index, intact=1.0):
        return {m: 0.0 for m in folds.INDEX_MEASURES} | {"index": index, "ligaments_intact": intact}
    t = {"measure": "index",
         "rows": {"30": {POLICY: row(0.5), SCHEDULED: row(0.6), "passive": row(0.9)},
                  "135": {POLICY: row(0.7), SCHEDULED: row(0.6), "passive": row(0.9)}},
         "overall": {POLICY: row(0.6), SCHEDULED: row(0.6), "passive": row(0.9, 0.5)},
         "best_literature": {"30": {"index": 0.9}, "135": {"index": 0.9}, "overall": {"recipe": None, "index": 0.9}}}
    v = folds.verdict(folds.SPLITS["directions"], t, [SCHEDULED])
    assert v["beats_every_fixed"] and v["beats_best_literature"] and v["best_fixed"] == "passive"
    # level with the direction oracle overall, below it in one of the two directions
    assert v["baselines"][SCHEDULED] == {"at_least_as_good": True, "rows_at_least_as_good": 1, "rows": 2}
    assert v["ligaments_as_often"]


def test_a_short_direction_fold_trains_rates_the_held_out_directions_and_reports(tmp_path):
    # the driver end to end on a six-setting grid (the full grid's 87 settings rate 3480 runs: the
    # tuning over them is the test above's, on its own ratings)
    out = tmp_path / "fold"
    grid = ["passive", "reflex-step", "fixed-onset", "onset-and-hold", "fixed-onset:level=1,onset_ms=0",
            "reflex-step:level=1,delay_ms=0,all=1"]
    assert folds.main(["--split", "directions", "--config", str(CONFIGS / "ppo_any_direction.yaml"), "--timesteps", "512",
                       "--grid", *grid, "--figures", "2", "--out", str(out), "--no-progress"]) == 0
    assert json.loads((out / "grid.json").read_text())["grid"] == grid
    # figures for the first and the last held-out scenario only, each named in the report
    drawn = sorted(f.name for f in (out / "eval").glob("*_channels.png"))
    assert len(drawn) == 2 and all(f"({name})" in (out / "eval" / "report.md").read_text() for name in drawn), drawn
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["rows"]) == {f"{d:g}" for d in HELD_OUT_DIRECTIONS_DEG}
    controllers = summary["overall"]
    assert {POLICY, SCHEDULED, baselines.SINGLE, "passive"} <= set(controllers)
    for c, m in controllers.items():
        assert 0 < m["index"] < 5 and 0 <= m["ligaments_intact"] <= 1, c
        assert m["head_excursion_mm"] > 10 and 0 <= m["effort"] <= 1, c
    assert controllers["passive"]["effort"] == 0
    # every controller is worse off passive: activation protects
    assert all(m["index"] < controllers["passive"]["index"] for c, m in controllers.items() if c != "passive")
    assert "index per held-out direction" in (out / "summary.md").read_text()
    other = tmp_path / "seed1"
    other.mkdir()
    (other / "summary.json").write_text(json.dumps({**summary, "seed": 1}))
    folds.combine([out, other], tmp_path / "both")
    assert "±" in (tmp_path / "both" / "summary.md").read_text()


def test_rating_a_kept_policy_refuses_what_it_trained_on_and_directions_out_of_range(tmp_path, capsys):
    policy = str(REPO / "data" / "policies" / "any_direction_ppo_s0" / "best_model.zip")
    assert folds.main(["--split", "directions", "--policy", policy, "--directions", "0", "--out", str(tmp_path)]) == 2
    assert "not held out" in capsys.readouterr().err
    assert folds.main(["--split", "directions", "--policy", policy, "--directions", "400", "--out", str(tmp_path)]) == 2
    assert "[0, 360]" in capsys.readouterr().err
