"""The learned controllers' held-out must-shows, pinned on the policies the make targets trained
(data/policies/, seed 0; see its README). Each test re-rates a shipped policy on the pulses or
runs it never trained on, through the env, against the fixed recipes rated in Rust under the
same config: if the model, the env or the rating moves, these fail.

- Any direction (`make direction-folds`: PPO, and ARS with `DIRECTION_CONFIG=ars_any_direction`):
  the mean injury index over the held-out directions is below every fixed recipe's and
  passive's, at or below the direction-scheduled recipe's overall and in at least 3 of 4
  directions, with the ligaments intact as often.
- NBDL frontal (`make ppo-severity-folds`, PPO): on each fold's held-out runs the policy beats the
  tuned single recipe and comes within 0.005 of the severity-scheduled recipe.
"""

import json
import statistics

import pytest

import neckgym
from neckgym.recipes import LITERATURE
from neckgym.registration import HELD_OUT_DIRECTIONS_DEG, NBDL_RUNS, direction_scenarios, nbdl_severity
from neckgym.training import REPO, direction_baselines, evaluate
from neckgym.training.eval_report import POLICY

POLICIES = REPO / "data" / "policies"


def policy_results(policy_dir, scenarios, tmp_path) -> dict:
    """The policy's evaluated episode on every scenario (the evaluation's own code path)."""
    evaluation = evaluate.evaluate(policy_dir / "best_model.zip", scenarios, (), out_dir=tmp_path / policy_dir.name,
                                   progress=False, baselines={})
    return {s: evaluation["scenarios"][s][POLICY] for s in scenarios}


@pytest.mark.parametrize("algo", ["ppo", "ars"])
def test_the_any_direction_policy_beats_every_fixed_recipe_and_the_direction_oracle_held_out(algo, tmp_path):
    policy_dir = POLICIES / f"any_direction_{algo}_s0"
    run = json.loads((policy_dir / "run.json").read_text())
    assert run["algo"] == algo
    held_out = direction_scenarios(HELD_OUT_DIRECTIONS_DEG)
    assert not set(held_out) & set(run["env_kwargs"]["scenarios"]), "never trained on"
    results = policy_results(policy_dir, held_out, tmp_path)
    policy = {s: r["injury"]["injury_index"]["index"] for s, r in results.items()}
    oracle_spec = run["baselines"]["direction-scheduled recipe"]
    fixed_specs = [*LITERATURE, run["baselines"]["tuned single recipe"]]
    indices = direction_baselines.rate_indices([*fixed_specs, oracle_spec], held_out)
    mean = lambda v: statistics.fmean(v.values())  # noqa: E731  every direction has 8 pulses
    best_fixed = min(fixed_specs, key=lambda s: mean(indices[s]))
    assert mean(policy) < mean(indices[best_fixed]), (mean(policy), best_fixed, mean(indices[best_fixed]))
    assert mean(policy) < mean(indices["passive"])
    oracle = direction_baselines.mean_by_direction(indices[oracle_spec])
    per_direction = direction_baselines.mean_by_direction(policy)
    assert mean(policy) <= mean(indices[oracle_spec])
    assert sum(per_direction[d] <= oracle[d] for d in oracle) >= 3, (per_direction, oracle)
    # physiology holds: every ligament below failure as often as with the best fixed recipe
    intact = lambda results_: sum(r < 1 for r in results_)  # noqa: E731
    policy_ligaments = [r["injury"]["injury_index"]["ligament"] for r in results.values()]
    fixed_ligaments = [r["injury"]["injury_index"]["ligament"]
                       for r in neckgym.rate([(s, best_fixed) for s in held_out],
                                             reaction_latency_ms=direction_baselines.REACTION_LATENCY_MS)]
    assert intact(policy_ligaments) >= intact(fixed_ligaments)


def balanced(values: dict[str, float]) -> float:
    """The mean over NBDL severities of each severity's mean."""
    groups: dict[int, list[float]] = {}
    for s, v in values.items():
        groups.setdefault(nbdl_severity(s), []).append(v)
    return statistics.fmean(statistics.fmean(v) for v in groups.values())


@pytest.mark.parametrize("fold", [0, 1, 2])
def test_ppo_on_the_nbdl_runs_beats_the_tuned_single_recipe_and_holds_the_scheduled_one_held_out(fold, tmp_path):
    policy_dir = POLICIES / f"nbdl_ppo_residual_s0_fold{fold}"
    run = json.loads((policy_dir / "run.json").read_text())
    assert run["algo"] == "ppo"
    training = set(run["env_kwargs"]["scenarios"])
    held_out = [s for runs in NBDL_RUNS.values() for s in runs if s not in training]
    assert {nbdl_severity(s) for s in held_out} == {8, 12, 15}
    policy = {s: r["overall"] for s, r in policy_results(policy_dir, held_out, tmp_path).items()}
    rated = {name: {s: r["overall"] for s, r in zip(held_out, neckgym.rate([(s, spec) for s in held_out]))}
             for name, spec in run["baselines"].items()}
    single, scheduled = balanced(rated["tuned single recipe"]), balanced(rated["severity-scheduled recipe"])
    assert balanced(policy) > single, (balanced(policy), single)
    assert balanced(policy) >= scheduled - 0.005, (balanced(policy), scheduled)
