"""neckgym.training.evaluate: a learned policy and the fixed recipes rated on the same nominal episodes;
the JSON structure, report and plots, recipe results identical to a direct rollout, policy
determinism, the recipes-only CLI and clear errors."""

import json
import shutil
import subprocess
import sys

import pytest

import neckgym
from neckgym import recipes

from neckgym.training import evaluate as ev
from neckgym.training.eval_report import CHANNELS, rating_front

SCENARIO = "nbdl-15g-frontal-1637"
RECIPES = ["passive", "reflex-step"]
RESULT_KEYS = {"overall", "channels", "injury", "peaks", "failure"}


@pytest.fixture(scope="module")
def run_dir(copy_tiny_run, tmp_path_factory):
    """A tiny training run (conftest's: PPO for 256 steps on the batched env under VecNormalize,
    saved as neckgym.training.train does), in this module's own directory."""
    return copy_tiny_run(tmp_path_factory.mktemp("run"))


@pytest.fixture(scope="module")
def evaluation(run_dir):
    out = run_dir / "eval"
    return ev.evaluate(run_dir / "best_model.zip", [SCENARIO], RECIPES, out, progress=False), out


def direct_recipe_result(spec):
    """The recipe rolled out through NeckEnv by hand, as the env's own summary."""
    env = neckgym.NeckEnv(scenarios=[SCENARIO], task="track")
    env.reset(seed=0, options={"scenario": SCENARIO, "nominal": True})
    recipe = recipes.Recipe(spec)
    while True:
        *_, terminated, truncated, info = env.step(recipe.act(env))
        if terminated or truncated:
            break
    summary = info["episode_summary"]
    return {"overall": summary["iso_rating"], "channels": summary["iso_channels"], "injury": summary["injury"],
            "peaks": summary["peaks"], "failure": info.get("failure")}


def test_json_has_the_documented_structure_and_ratings_in_range(evaluation):
    result, out = evaluation
    assert json.loads((out / "evaluation.json").read_text()) == result
    assert result["policy"].endswith("best_model.zip")
    assert set(result["scenarios"]) == {SCENARIO}
    by_controller = result["scenarios"][SCENARIO]
    assert set(by_controller) == {*RECIPES, "policy"}
    for name, r in by_controller.items():
        assert RESULT_KEYS <= set(r), name
        assert 0.0 < r["overall"] <= 1.0, name
        assert set(r["channels"]) == set(CHANNELS)
        assert r["failure"] is None
        assert {"hic15", "nij", "ligament_worst"} <= set(r["injury"]) and "head_rel_t1_y_rot_deg" in r["peaks"]
    best = result["best_fixed"][SCENARIO]
    assert best["controller"] in RECIPES and best["overall"] == max(by_controller[s]["overall"] for s in RECIPES)
    assert result["policy_beats_best_fixed"][SCENARIO] == (by_controller["policy"]["overall"] > best["overall"])


def test_recipes_match_a_direct_rollout_exactly(evaluation):
    # (that activation rates better than passive is tests/integration/calibration.rs's)
    by_controller = evaluation[0]["scenarios"][SCENARIO]
    for spec in RECIPES:
        got = {k: by_controller[spec][k] for k in RESULT_KEYS}
        assert got == direct_recipe_result(spec), spec


def test_report_and_plots_are_written_and_linked(evaluation):
    _, out = evaluation
    report = (out / "report.md").read_text()
    pngs = [out / f"{SCENARIO}_channels.png", out / f"{SCENARIO}_muscles.png", out / "rating_effort.png"]
    for png in pngs:
        assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({png.name})" in report
    assert "## Summary" in report and f"## {SCENARIO}" in report
    assert "beat the best fixed recipe" in report or "beats the best fixed recipe" in report
    # rows: the policy and both recipes, each with a grade
    rows = [line for line in report.splitlines() if line.startswith("| **policy**") or line.startswith("| `")]
    assert len(rows) == 3
    assert any(g in report for g in ("excellent", "good", "fair", "marginal", "unacceptable"))


def test_the_rating_effort_front_keeps_the_fixed_controllers_nothing_beats_on_both(evaluation):
    result, _ = evaluation
    points = result["effort_front"]["points"]
    assert set(points) == {*RECIPES, "policy"}
    assert points["passive"][0] == 0.0 and points["reflex-step"][0] > 0.0
    # passive spends nothing, so it is on the front; reflex-step is there only if it rates higher
    want = ["passive", "reflex-step"] if points["reflex-step"][1] > points["passive"][1] else ["passive"]
    assert result["effort_front"]["front"] == want
    assert rating_front({"a": (0.1, 0.5), "b": (0.2, 0.4), "c": (0.3, 0.6), "policy": (0.0, 0.9)}) == ["a", "c"]


def test_policy_evaluation_is_deterministic(evaluation, run_dir, tmp_path):
    again = ev.evaluate(run_dir / "best_model.zip", [SCENARIO], ["passive"], tmp_path, progress=False)
    assert again["scenarios"][SCENARIO]["policy"] == evaluation[0]["scenarios"][SCENARIO]["policy"]


def test_cli_no_policy_evaluates_only_the_recipes(tmp_path):
    out_json = tmp_path / "out.json"
    cmd = [sys.executable, "-m", "neckgym.training.evaluate", "--no-policy", "--scenario", SCENARIO,
           "--recipes", *RECIPES, "--json", str(out_json), "--out-dir", str(tmp_path / "eval"), "--no-progress"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out_json.read_text())
    assert result["policy"] is None and set(result["scenarios"][SCENARIO]) == set(RECIPES)
    assert result["policy_beats_best_fixed"][SCENARIO] is None
    assert (tmp_path / "eval/report.md").stat().st_size > 0
    assert (tmp_path / f"eval/{SCENARIO}_channels.png").stat().st_size > 0


def test_missing_policy_file_is_a_clear_error(tmp_path):
    missing = tmp_path / "nope" / "best_model.zip"
    with pytest.raises(FileNotFoundError, match="policy file not found"):
        ev.evaluate(missing, [SCENARIO], RECIPES, tmp_path, progress=False)
    proc = subprocess.run([sys.executable, "-m", "neckgym.training.evaluate", "--policy", str(missing)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "policy file not found" in proc.stderr and str(missing) in proc.stderr


def test_unknown_scenario_and_mismatched_spaces_are_clear_errors(run_dir, tmp_path):
    with pytest.raises(ValueError, match='unknown scenario "moon"'):
        ev.evaluate(None, ["moon"], RECIPES, tmp_path, progress=False)
    # the same policy with a run.json claiming a different action format
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(run_dir / "best_model.zip", other)
    shutil.copy(run_dir / "vecnormalize_best.pkl", other)
    meta = json.loads((run_dir / "run.json").read_text())
    meta["env_kwargs"] = {"action_scale": "symmetric", "action_groups": "muscles"}
    (other / "run.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="action space does not match the env"):
        ev.evaluate(other / "best_model.zip", [SCENARIO], RECIPES, tmp_path, progress=False)


def test_figures_go_to_scenarios_spread_over_the_list():
    from neckgym.training.eval_report import figure_scenarios

    scenarios = [f"s{i}" for i in range(10)]
    assert figure_scenarios(scenarios, None) == scenarios and figure_scenarios(scenarios, 12) == scenarios
    assert figure_scenarios(scenarios, 3) == ["s0", "s4", "s9"]  # the first, the middle, the last
    assert figure_scenarios(scenarios, 1) == ["s0"] and figure_scenarios(scenarios, 0) == []


def test_a_negative_figure_count_is_refused(capsys):
    with pytest.raises(SystemExit):
        ev.parse_args(["--no-policy", "--figures", "-1"])
    assert "--figures must be 0 or more" in capsys.readouterr().err
