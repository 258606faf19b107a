"""The injury–effort fronts (neckgym.training.fronts): a family's front keeps only the settings no
other beats on both effort and index; a budget is met by the setting best on the training pulses
within it, rated held out (never chosen there); the area integrates that held-out index over
budgets; and a real sweep puts the closed-loop PID and the open-loop recipes on the same axes."""

import json
import tempfile

from pathlib import Path

import pytest

from neckgym.training import evaluate, fronts
from neckgym.training.eval_report import POLICY
from neckgym.training.policy import rate_batched

REPO = Path(__file__).resolve().parents[2]  # the source checkout

# (effort, index) on training and held-out pulses: "b" is best in training but worse held out
# "e" is beaten by "c" on both axes held out
TRAIN = {"passive": (0.0, 1.0), "a": (0.1, 0.8), "b": (0.3, 0.6), "c": (0.3, 0.7), "d": (0.8, 0.65), "e": (0.9, 0.9)}
HELD = {"passive": (0.0, 1.1), "a": (0.12, 0.85), "b": (0.28, 0.75), "c": (0.3, 0.7), "d": (0.7, 0.66), "e": (0.5, 0.8)}


def test_the_front_keeps_what_nothing_beats_on_both_axes():
    assert fronts.front(HELD) == ["passive", "a", "b", "c", "d"]


def test_a_budget_is_met_on_the_training_pulses_alone():
    assert fronts.within_budget(TRAIN, 0.05) == "passive"
    assert fronts.within_budget(TRAIN, 0.3) == "b", "chosen in training, though c is better held out"
    assert fronts.within_budget(TRAIN, 1.0) == "b"
    assert fronts.within_budget({"a": (0.2, 0.5)}, 0.1) is None


def test_the_area_integrates_the_held_out_index_of_each_budgets_choice():
    # budgets below 0.1: passive (1.1); 0.1 to 0.3: a (0.85); from 0.3: b (0.75)
    want = 0.1 * 1.1 + 0.2 * 0.85 + 0.7 * 0.75
    assert fronts.area_under_front(TRAIN, HELD, steps=10_000) == pytest.approx(want, abs=1e-3)


def test_the_pid_spends_effort_to_protect_and_passive_spends_none():
    scenarios = ["frontal-15g@0deg", "kang-side@90deg"]
    points = fronts.rate_points(["passive", "head-pid", "head-pid:level=0.25"], scenarios)
    assert points["passive"][0] == 0.0
    assert points["head-pid"][1] < points["passive"][1] - 0.1, points
    assert 0.0 < points["head-pid:level=0.25"][0] < points["head-pid"][0], points


def test_the_learned_family_is_judged_per_seed_and_its_margin_is_in_seed_sds():
    # two seeds: each meets a budget with its own training choice; the recipes' 0.3 point is 0.8
    seeds = {"0": fronts.family_summary(TRAIN, HELD),
             "1": fronts.family_summary({**TRAIN, "b": (0.3, 0.9)}, HELD)}  # seed 1 chooses c at 0.3
    recipes = fronts.family_summary({"passive": (0.0, 1.0), "r": (0.25, 0.8)}, {"passive": (0.0, 1.1), "r": (0.26, 0.8)})
    stats = fronts.learned_stats(seeds, [recipes])["budgets"]["0.4"]
    assert stats["n"] == 2
    assert stats["mean"] == pytest.approx((0.75 + 0.7) / 2)
    assert stats["sd"] == pytest.approx(0.05 / 2 ** 0.5)
    assert stats["best_baseline"] == 0.8
    assert stats["margin_sd"] == pytest.approx((0.8 - 0.725) / stats["sd"])


def test_every_held_out_pulse_is_at_a_direction_never_trained_on():
    training = set(fronts.direction_scenarios(fronts.TRAIN_DIRECTIONS_DEG))
    for name, pulses in fronts.held_out_sets().items():
        assert pulses and not set(pulses) & training, name
        assert all(p.rsplit("@", 1)[1] in {f"{d}deg" for d in fronts.HELD_OUT_DIRECTIONS_DEG} for p in pulses), name
    assert not set(fronts.UNSEEN_SHAPES) & set(fronts.DIRECTION_SHAPES)


def test_a_stronger_pulse_injures_the_passive_neck_more():
    """The amplitude set scales T1's input: passive, the index rises with it (0.7, 1, 1.3 x; at
    8 g frontal turned to 30°, 1.40, 1.56 and 1.70 measured)."""
    points = [fronts.rate_points(["passive"], [f"frontal-8g{k}@30deg"])["passive"][1] for k in ("@0.7x", "", "@1.3x")]
    assert points[0] < points[1] - 0.1 and points[1] < points[2] - 0.1, points


def test_a_policy_rated_batched_is_the_policy_rated_one_episode_at_a_time():
    """fronts.rate_policy steps every pulse in one NeckVecEnv, the policy acting on the batch; the
    evaluation runs each pulse alone. Both are the same nominal episodes: the same index and
    effort (the evaluation's effort is from the f32 response table)."""
    policy = REPO / "data" / "policies" / "any_direction_ars_s0" / "best_model.zip"
    pulses = ["kang-side@135deg", "rear-8.5g@315deg", "frontal-15g@30deg"]
    batched = rate_batched(policy, pulses)
    with tempfile.TemporaryDirectory() as tmp:
        one_by_one = evaluate.evaluate(policy, pulses, (), out_dir=tmp, progress=False, baselines={})["scenarios"]
    for pulse, result in zip(pulses, batched):
        alone = one_by_one[pulse][POLICY]
        assert result["failure"] is None and alone["failure"] is None
        assert result["injury"] == alone["injury"], pulse
        assert result["effort"]["mean_u2"] == pytest.approx(alone["effort"], rel=1e-6), pulse


def test_the_direction_folds_report_carries_its_seeds_front(tmp_path):
    """make direction-folds writes its seeds' front beside summary.md; the combined report gives
    each family's held-out index at every budget from it, and nothing when it is missing."""
    from neckgym.training import folds
    assert folds.front_section(tmp_path / "fronts") == []
    seeds = {"0": fronts.family_summary(TRAIN, HELD), "1": fronts.family_summary({**TRAIN, "b": (0.3, 0.9)}, HELD)}
    recipes = fronts.family_summary(TRAIN, HELD)
    table = {"directions": {"families": {fronts.RECIPES: recipes},
                            "learned": {"seeds": seeds, "stats": fronts.learned_stats(seeds, [recipes])}}}
    (tmp_path / "fronts").mkdir()
    (tmp_path / "fronts" / "fronts.json").write_text(json.dumps(table))
    lines = folds.front_section(tmp_path / "fronts")
    row = next(line for line in lines if line.startswith(f"| {fronts.RECIPES} |"))
    # budgets 0.05, 0.1, 0.2: passive (1.1); 0.4 and unlimited: b, held out 0.75 at 0.28
    assert row.split(" | ")[1:6] == ["1.100 (0.00)", "0.850 (0.12)", "0.850 (0.12)", "0.750 (0.28)", "0.750 (0.28)"], row
    learned = next(line for line in lines if line.startswith("| learned (2 seeds) |"))
    assert "0.725 ± 0.035 (0.29)" in learned, learned
    assert lines[-1] == "![injury against effort](fronts/fronts_directions.png)"
