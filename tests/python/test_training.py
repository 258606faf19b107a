"""A smoke training run of a few thousand steps with neckgym.training.train, resumed from its
checkpoint, then evaluated with neckgym.training.evaluate writing its report. The smoke run
calls each command's main() in this process (torch is imported once); the other tests run the
commands as a user does, in a subprocess."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from neckgym.training import CONFIGS, evaluate, train
from neckgym.training import folds as held_out_folds
from neckgym.training.eval_report import POLICY

REPO = Path(__file__).resolve().parents[2]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=600)


def call(main, *args: str) -> int:
    """A command's exit status, its main() called in this process."""
    return main(list(args))


def test_train_resume_and_evaluate_write_a_complete_run(tmp_path):
    config = yaml.safe_load((CONFIGS / "ppo_short.yaml").read_text())
    config["checkpoint_freq"] = 960
    config["eval"]["freq"] = 960
    config_path = tmp_path / "smoke.yaml"
    config_path.write_text(yaml.safe_dump(config))
    fold_dir = tmp_path / "folds"
    run_dir = fold_dir / "fold2"  # laid out as fold 2 (volunteer 1637) of neckgym.training.folds
    assert call(train.main, "--config", str(config_path), "--n-timesteps", "1920", "--seed", "3",
                "--run-dir", str(run_dir), "--no-progress") == 0
    for name in ("config.yaml", "run.json", "best_model.zip", "vecnormalize_best.pkl", "final_model.zip",
                 "vecnormalize.pkl", "eval_history.json"):
        assert (run_dir / name).is_file(), name
    info = json.loads((run_dir / "run.json").read_text())
    assert info["algo"] == "ppo" and info["seed"] == 3 and info["timesteps"] == 1920
    assert info["git_revision"] and info["versions"]["stable_baselines3"] != "unknown"
    history = json.loads((run_dir / "eval_history.json").read_text())
    assert [h["timesteps"] for h in history] == [960, 1920]
    assert all(0 < h["iso_rating"] <= 1 for h in history)
    assert list((run_dir / "tb").iterdir()), "TensorBoard logs"

    checkpoint = run_dir / "checkpoints" / "rl_model_960_steps.zip"
    assert checkpoint.is_file() and (run_dir / "checkpoints" / "rl_model_vecnormalize_960_steps.pkl").is_file()
    assert call(train.main, "--resume", str(checkpoint), "--n-timesteps", "2880", "--no-progress") == 0
    assert json.loads((run_dir / "run.json").read_text())["timesteps"] == 2880

    report_json = tmp_path / "out.json"
    assert call(evaluate.main, "--policy", str(run_dir / "best_model.zip"), "--scenario", "nbdl-15g-frontal-1637",
                "--recipes", "passive", "reflex-step", "--json", str(report_json), "--no-progress") == 0
    result = json.loads(report_json.read_text())["scenarios"]["nbdl-15g-frontal-1637"]
    assert set(result) == {"policy", "passive", "reflex-step"}
    assert 0 < result["policy"]["overall"] <= 1
    report = (run_dir / "eval" / "report.md").read_text()
    assert "nbdl-15g-frontal-1637" in report and ".png" in report

    # folds --rerate rates a trained fold again against every recipe, keeping its training record
    training = [f"nbdl-15g-frontal-{v}" for v in ("1635", "1636", "1638", "1639")]
    earlier = {"fold": 2, "training": training, "held_out": ["nbdl-15g-frontal-1637"], "train_seconds": 12.5,
               "baselines": {"tuned single recipe": "onset-and-hold"}, "measures": {}, "report": ""}
    (fold_dir / "summary.json").write_text(json.dumps({"split": "volunteers", "config": str(config_path), "seed": 3,
                                                       "n_folds": 5, "folds": [earlier]}))
    assert call(held_out_folds.main, "--rerate", str(fold_dir), "--no-progress") == 0
    summary = json.loads((fold_dir / "summary.json").read_text())
    [fold] = summary["folds"]
    assert fold["train_seconds"] == 12.5 and fold["report"] == "fold2/eval/report.md"
    # the policy's held-out R is the evaluation's, beside the baseline and every literature recipe
    assert fold["measures"]["nbdl-15g-frontal-1637"][POLICY]["R"] == result["policy"]["overall"]
    assert summary["overall"][POLICY]["R"] == result["policy"]["overall"]
    assert {"tuned single recipe", "passive", "reflex-step"} <= set(summary["overall"])
    assert summary["verdict"]["best_fixed"] != POLICY and "| 1637 |" in (fold_dir / "summary.md").read_text()


def test_bad_config_is_refused_with_the_allowed_keys(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("algo: ppo\nenv_id: neckgym/Frontal15g-v0\nn_timesteps: 10\nlearning_rat: 0.1\n")
    out = run("-m", "neckgym.training.train", "--config", str(bad), "--run-dir", str(tmp_path / "r"), "--no-progress")
    assert out.returncode == 2 and "learning_rat" in out.stderr and "hyperparams" in out.stderr


def test_critic_warmup_trains_only_the_value_function_until_its_end(tmp_path):
    import torch

    config = yaml.safe_load((CONFIGS / "ppo_short_residual.yaml").read_text())
    config.update(n_envs=2, critic_warmup_steps=120)
    config["hyperparams"].update(n_steps=30, batch_size=60, n_epochs=2)
    config_path = tmp_path / "warm.yaml"
    config_path.write_text(yaml.safe_dump(config))
    config = train.load_config(config_path)
    venv = train.make_env(config["env_id"], config["env_kwargs"], 2, 0, config["normalize"], training=True)
    model = train.make_algo(config, venv, seed=0, tensorboard=None)
    actor = ("log_std", "mlp_extractor.policy_net", "action_net")

    def changed(before: dict) -> tuple[set, set]:
        moved = {n for n, p in model.policy.named_parameters() if not torch.equal(before[n], p.detach())}
        return {n for n in moved if n.startswith(actor)}, {n for n in moved if not n.startswith(actor)}

    def params() -> dict:
        return {n: p.detach().clone() for n, p in model.policy.named_parameters()}

    warmup = train.critic_warmup_callback(config["critic_warmup_steps"])
    before = params()
    model.learn(60, callback=warmup)  # one rollout of 2 x 30 steps and its update, inside the warm-up
    actor_moved, critic_moved = changed(before)
    assert not actor_moved and critic_moved  # only the value function learned
    before = params()
    model.learn(60, callback=warmup, reset_num_timesteps=False)  # the update after the rollout reaching 120 steps
    actor_moved, _ = changed(before)
    assert actor_moved == {n for n, _ in model.policy.named_parameters() if n.startswith(actor)}

    for bad, why in ((-5, "whole number"), (1.5, "whole number")):
        config_path.write_text(yaml.safe_dump({**config, "critic_warmup_steps": bad}))
        with pytest.raises(ValueError, match=why):
            train.load_config(config_path)
    config_path.write_text(yaml.safe_dump({**config, "algo": "sac"}))
    with pytest.raises(ValueError, match="for ppo"):
        train.load_config(config_path)


def test_the_best_model_is_kept_by_the_objective_it_was_trained_on():
    """A protect evaluation episode ranks by minus (index + λ × its effort above the budget), the
    return over the injury weight: a model that protects a little better by overspending is not
    kept over one within the budget. Measured on real episodes: a residual on a recipe, its budget
    the recipe's own effort in the run, corrected up (over) and down (within). A track episode
    ranks by its ISO rating."""
    import numpy as np
    import neckgym
    kwargs = dict(baseline_recipe="onset-and-hold:level=0.5,onset_ms=0,hold_ms=60", action_scale="symmetric",
                  action_groups="groups", control_interval_ms=10, effort_weight=0.0, effort_lambda=20.0,
                  baseline_effort_budget=1.0)
    actions = np.stack([np.full((40, 20), a, np.float32) for a in (0.0, 0.5, -0.5)])
    recipe, up, down = (r["episode_summary"] for r in
                        neckgym.rollout("neckgym/AnyDirection-v1", ["lateral-7g@300deg"] * 3, actions, **kwargs))
    effort = lambda s: s["effort"]["mean_u2"]  # noqa: E731
    index = lambda s: s["injury"]["injury_index"]["index"]  # noqa: E731
    assert effort(up) > effort(recipe) > effort(down)
    assert train.episode_measure(recipe, kwargs) == pytest.approx(-index(recipe), abs=1e-12)
    assert train.episode_measure(up, kwargs) == pytest.approx(-(index(up) + 20.0 * (effort(up) - effort(recipe))), abs=1e-9)
    assert train.episode_measure(down, kwargs) == pytest.approx(-index(down), abs=1e-12)
    assert train.episode_measure(up, {}) == -index(up)
    assert train.episode_measure({"iso_rating": 0.6}, kwargs) == 0.6


