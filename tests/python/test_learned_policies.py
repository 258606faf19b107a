"""The learned controllers' held-out claims, pinned on the policies the make targets trained
(data/policies/, seed 0; see its README), each beside a control arm: the same policy's zero
action. Every kept policy is a residual on a recipe (`baseline_recipe`, action_scale
"symmetric"): the action 0 adds nothing to the recipe's excitations (src/env/action.rs), so the
zero action is the recipe itself, the policy that learned nothing. Each test re-rates a shipped
policy on the pulses or runs it never trained on, through the env (every pulse in one batched
NeckVecEnv, as the fronts rate policies: test_fronts.py shows this is the evaluation's
one-episode-at-a-time result), against its zero action and the fixed recipes rated in Rust under
the same config: if the model, the env or the rating moves, these fail.

A learning claim asserts that the policy beats its zero action by a margin taken from the seed
spread documented in docs/training.md. A claim the zero action meets as well says so in its name
("does not degrade its recipe"): it pins a floor, not learning. `pytest --zero-action-policies
--runxfail` puts each policy's zero action in its place (the same loading, normalisation and
evaluation otherwise): every learning claim then fails, the known-failing ones included.

- Any direction (`make direction-folds`: PPO, and ARS with `DIRECTION_CONFIG=ars_any_direction`;
  the recipe is the tuned single one: every muscle on as early as the reaction latency allows,
  for 225 ms).
  Learning: the mean injury index over the held-out directions is below the zero action's, and
  so below every fixed recipe's and passive's, by half the seed SD; below the zero action's in
  each held-out direction; and at or below the direction-scheduled recipe overall and in all
  four directions (which the zero action is not), with every ligament intact as often as with
  the best fixed recipe.
- NBDL frontal (`make ppo-severity-folds`, PPO; the recipe is the severity-scheduled one).
  Learning: the balanced mean ISO R over every fold's held-out runs is above the zero action's
  by half the seed SD; per fold the same (fold 2: a known-failing target).
  Floor: per fold, above the tuned single recipe and no more than the seed SD below its recipe.
- Injury and effort (`make effort-fronts`, ARS): the λ-priced policy below its zero action on
  the index and the effort; each budgeted policy (its recipe the open-loop one best within the
  budget, its effort held within the recipe's) below its zero action and below the closed-loop
  PID within the same budget, on no more effort.

The zero action is rated in Rust (`neckgym.rate` of the recipe); one test shows that this equals
the batched env's zero action bit for bit on a held-out pulse of every direction or severity of
every kept policy.
"""

import functools
import json
import statistics
from pathlib import Path

import numpy as np

import pytest

import neckgym
from neckgym.recipes import LITERATURE
from neckgym.registration import (HELD_OUT_DIRECTIONS_DEG, NBDL_RUNS, direction_scenarios, nbdl_severity, resolve_kwargs,
                                  scenario_direction)
from neckgym.training import baselines, evaluate, policy
from neckgym.training.episodes import episode_result
from neckgym.training.policy import LearnedPolicy

REPO = Path(__file__).resolve().parents[2]  # the source checkout

POLICIES = REPO / "data" / "policies"
DIRECTION_ALGOS = ("ppo", "ars")
NBDL_FOLDS = (0, 1, 2)

# How far a learned policy must beat its zero action: half the SD over seeds 0 and 1 of the
# held-out result, measured by make direction-folds and make ppo-severity-folds (docs/training.md).
# Any direction, the mean index: PPO 0.700 ± 0.006, ARS 0.705 ± 0.002; the larger spread bounds both.
DIRECTION_MARGIN = 0.006 / 2
# per held-out direction (deg), the larger of PPO's and ARS's SD there
DIRECTION_MARGIN_BY_DEG = {"30": 0.031 / 2, "135": 0.011 / 2, "225": 0.020 / 2, "315": 0.004 / 2}
# NBDL, the balanced mean R over the three folds' held-out runs: 0.670 ± 0.001 (no per-fold spread is measured)
NBDL_SEED_SD = 0.001
NBDL_MARGIN = NBDL_SEED_SD / 2


class ZeroAction(LearnedPolicy):
    """A kept policy loaded, checked and normalised as the evaluation does, acting with the zero
    correction of its recipe."""

    def act(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros((len(observations), *self.model.action_space.shape), dtype=np.float32)


def policy_results(policy_dir, scenarios, zero_action: bool) -> dict:
    """The policy's (or its zero action's) nominal episode on every scenario, all in one batch,
    as the evaluation's JSON entry has it (`effort`: the mean u²)."""
    with pytest.MonkeyPatch.context() as patch:
        if zero_action:
            patch.setattr(policy, "LearnedPolicy", ZeroAction)
        summaries = policy.rate_batched(policy_dir / "best_model.zip", scenarios)
    return {s: {**episode_result({"episode_summary": r, "failure": r["failure"]}), "effort": r["effort"]["mean_u2"]}
            for s, r in zip(scenarios, summaries)}


@pytest.fixture(scope="module")
def evaluated(request):
    """evaluated(policy, scenarios, zero_action=False): policy_results, once per module (several
    claims read one evaluation). Under --zero-action-policies every policy is its zero action."""
    substitute = request.config.getoption("zero_action_policies", default=False)
    cache: dict = {}

    def results(name: str, scenarios, zero_action: bool = False) -> dict:
        key = (name, tuple(scenarios), zero_action or substitute)
        if key not in cache:
            cache[key] = policy_results(POLICIES / name, scenarios, key[2])
        return cache[key]

    return results


def load_run(name: str) -> dict:
    run = json.loads((POLICIES / name / "run.json").read_text())
    # a residual: action 0 is the zero correction, so the zero action is the recipe
    assert run["env_kwargs"]["action_scale"] == "symmetric" and run["env_kwargs"]["baseline_recipe"]
    return run


def rate_in_policy_config(run: dict, jobs: list[tuple[str, str]]) -> list[dict]:
    """neckgym.rate of (scenario, spec) jobs under the policy env's gravity, duration and reaction latency."""
    env = resolve_kwargs(run["env_id"], run["env_kwargs"])
    return neckgym.rate(jobs, gravity=env.get("gravity", False), duration_ms=env.get("duration_ms"),
                        reaction_latency_ms=env.get("reaction_latency_ms"))


def index(result: dict) -> float:
    return result["injury"]["injury_index"]["index"]


def mean(values: dict[str, float]) -> float:
    return statistics.fmean(values.values())  # every held-out direction has 8 pulses


def direction_policy(algo: str) -> str:
    return f"any_direction_{algo}_s0"


def nbdl_policy(fold: int) -> str:
    return f"nbdl_ppo_residual_s0_fold{fold}"


def marks(group: str, xfail: str | None) -> list:
    """The claims reading one evaluation run on one pytest-xdist worker (make test: --dist
    loadgroup); a known-failing claim fails by its assertion, not by a crash."""
    known = [pytest.mark.target, pytest.mark.xfail(strict=True, raises=AssertionError, reason=xfail)] if xfail else []
    return [pytest.mark.xdist_group(group), *known]


NBDL_GROUP = "nbdl_ppo_residual_s0"


def direction_params(xfail: dict[str, str] = {}) -> list:  # noqa: B006  read only
    return [pytest.param(a, marks=marks(direction_policy(a), xfail.get(a))) for a in DIRECTION_ALGOS]


def fold_params(xfail: dict[int, str] = {}) -> list:  # noqa: B006  read only
    return [pytest.param(f, marks=marks(NBDL_GROUP, xfail.get(f))) for f in NBDL_FOLDS]


# ---------------------------------------------------------------- any direction


class Direction:
    """One any-direction policy held out: its indices, its zero action's, the fixed recipes'."""

    def __init__(self, algo: str, evaluated):
        name = direction_policy(algo)
        self.run = load_run(name)
        assert self.run["algo"] == algo
        self.held_out = direction_scenarios(HELD_OUT_DIRECTIONS_DEG)
        assert not set(self.held_out) & set(self.run["env_kwargs"]["scenarios"]), "never trained on"
        self.results = evaluated(name, self.held_out)
        self.policy = {s: index(r) for s, r in self.results.items()}
        self.zero_spec = self.run["env_kwargs"]["baseline_recipe"]
        self.oracle_spec = self.run["baselines"]["direction-scheduled recipe"]
        self.fixed_specs = [*LITERATURE, self.run["baselines"]["tuned single recipe"]]
        specs = list(dict.fromkeys([*self.fixed_specs, self.oracle_spec, self.zero_spec]))
        rated = rate_in_policy_config(self.run, [(s, spec) for spec in specs for s in self.held_out])
        self.rated = {spec: {} for spec in specs}
        for (s, spec), r in zip([(s, spec) for spec in specs for s in self.held_out], rated):
            self.rated[spec][s] = baselines.injury_index(r)  # a run gone non-finite at its cap
        self.zero = self.rated[self.zero_spec]
        self.best_fixed = min(self.fixed_specs, key=lambda spec: mean(self.rated[spec]))


@pytest.fixture(scope="module")
def direction(evaluated):
    """direction(algo): its Direction, once per module."""
    return functools.cache(lambda algo: Direction(algo, evaluated))


@pytest.mark.parametrize("algo", direction_params())
def test_the_any_direction_policy_beats_its_zero_action_and_every_fixed_recipe_held_out(algo, direction):
    d = direction(algo)
    assert mean(d.policy) < mean(d.zero) - DIRECTION_MARGIN, (mean(d.policy), mean(d.zero))
    best = min(mean(d.rated[d.best_fixed]), mean(d.rated["passive"]))
    assert mean(d.policy) < best - DIRECTION_MARGIN, (mean(d.policy), d.best_fixed, best)


@pytest.mark.parametrize("algo", direction_params())
def test_the_any_direction_policy_beats_its_zero_action_in_every_held_out_direction(algo, direction):
    d = direction(algo)
    policy = baselines.DIRECTION.group_means(d.policy)
    zero = baselines.DIRECTION.group_means(d.zero)
    assert set(policy) == set(DIRECTION_MARGIN_BY_DEG)
    short = {deg: (policy[deg], zero[deg]) for deg in policy if not policy[deg] < zero[deg] - DIRECTION_MARGIN_BY_DEG[deg]}
    assert not short, short


@pytest.mark.parametrize("algo", direction_params())
def test_the_any_direction_policy_is_at_or_below_the_direction_oracle_with_every_ligament_intact(
        algo, direction):
    """A learning claim: the zero action (the tuned single recipe) is above the direction oracle
    held out (docs/training.md: 0.724 against 0.722), and at 135, 225 and 315 deg; the policy is
    at or below it overall and in every direction, with every ligament intact as often as with
    the best fixed recipe."""
    d = direction(algo)
    assert mean(d.policy) <= mean(d.rated[d.oracle_spec]), (mean(d.policy), mean(d.rated[d.oracle_spec]))
    policy = baselines.DIRECTION.group_means(d.policy)
    oracle = baselines.DIRECTION.group_means(d.rated[d.oracle_spec])
    assert all(policy[deg] <= oracle[deg] for deg in oracle), (policy, oracle)
    # physiology holds: every ligament below failure as often as with the best fixed recipe
    intact = lambda results: sum(r["injury"]["injury_index"]["ligament"] < 1 for r in results)  # noqa: E731
    fixed = rate_in_policy_config(d.run, [(s, d.best_fixed) for s in d.held_out])
    assert intact(d.results.values()) >= intact(fixed)


# ---------------------------------------------------------------- NBDL frontal


def balanced(values: dict[str, float]) -> float:
    """The mean over NBDL severities of each severity's mean."""
    groups: dict[int, list[float]] = {}
    for s, v in values.items():
        groups.setdefault(nbdl_severity(s), []).append(v)
    return statistics.fmean(statistics.fmean(v) for v in groups.values())


class Fold:
    """One NBDL fold's policy held out: its overall R per run, its zero action's, the baselines'."""

    def __init__(self, fold: int, evaluated):
        name = nbdl_policy(fold)
        self.run = load_run(name)
        assert self.run["algo"] == "ppo"
        training = set(self.run["env_kwargs"]["scenarios"])
        self.held_out = [s for runs in NBDL_RUNS.values() for s in runs if s not in training]
        assert {nbdl_severity(s) for s in self.held_out} == {8, 12, 15}
        # its recipe is the severity-scheduled one its run tuned
        assert self.run["env_kwargs"]["baseline_recipe"] == self.run["baselines"]["severity-scheduled recipe"]
        self.policy = {s: r["overall"] for s, r in evaluated(name, self.held_out).items()}
        specs = {"zero action": self.run["env_kwargs"]["baseline_recipe"], **self.run["baselines"]}
        self.rated = {name: {s: r["overall"] for s, r in zip(self.held_out, rate_in_policy_config(
            self.run, [(s, spec) for s in self.held_out]))} for name, spec in specs.items()}
        self.zero = self.rated["zero action"]


@pytest.fixture(scope="module")
def nbdl_fold(evaluated):
    """nbdl_fold(fold): its Fold, once per module."""
    return functools.cache(lambda fold: Fold(fold, evaluated))


@pytest.mark.parametrize("fold", fold_params(xfail={
    2: "fold 2 seed 0, balanced mean R over its 5 held-out runs: policy 0.6554, zero action 0.6557 (-0.0003)"}))
def test_ppo_on_the_nbdl_runs_beats_its_zero_action_held_out(fold, nbdl_fold):
    f = nbdl_fold(fold)
    assert balanced(f.policy) > balanced(f.zero) + NBDL_MARGIN, (balanced(f.policy), balanced(f.zero))


@pytest.mark.xdist_group(NBDL_GROUP)
def test_ppo_on_the_nbdl_runs_beats_its_zero_action_over_every_folds_held_out_runs(nbdl_fold):
    """The claim of docs/training.md (0.670 against the scheduled recipe's 0.669): each run rated by
    the policy of the fold that held it out, the severities' means averaged."""
    folds = [nbdl_fold(fold) for fold in NBDL_FOLDS]
    policy = {s: v for f in folds for s, v in f.policy.items()}
    zero = {s: v for f in folds for s, v in f.zero.items()}
    assert len(policy) == sum(map(len, NBDL_RUNS.values())), "every run held out once"
    assert balanced(policy) > balanced(zero) + NBDL_MARGIN, (balanced(policy), balanced(zero))


@pytest.mark.parametrize("fold", fold_params())
def test_ppo_on_the_nbdl_runs_does_not_degrade_its_severity_scheduled_recipe_held_out(fold, nbdl_fold):
    """Not a learning claim: the zero action (the severity-scheduled recipe) beats the tuned single
    recipe too (docs/training.md: 0.669 against 0.633). It pins that the correction costs the
    recipe no more than the seed SD."""
    f = nbdl_fold(fold)
    single = balanced(f.rated["tuned single recipe"])
    assert balanced(f.policy) > single, (balanced(f.policy), single)
    assert balanced(f.policy) >= balanced(f.zero) - NBDL_SEED_SD, (balanced(f.policy), balanced(f.zero))


# ---------------------------------------------------------------- the control arm


def one_per_group(scenarios: list[str], group) -> list[str]:
    """A scenario of each group (the i-th group's i-th, so the pulse shapes differ too)."""
    groups: dict = {}
    for s in scenarios:
        groups.setdefault(group(s), []).append(s)
    return [g[i % len(g)] for i, g in enumerate(groups.values())]


@pytest.mark.parametrize("name", [
    *(pytest.param(direction_policy(a), marks=marks(direction_policy(a), None)) for a in DIRECTION_ALGOS),
    *(pytest.param(nbdl_policy(f), marks=marks(NBDL_GROUP, None)) for f in NBDL_FOLDS)])
def test_the_zero_action_rated_in_rust_is_the_envs_zero_action_bit_for_bit(name, evaluated):
    """The control arm above: neckgym.rate of the policy's recipe in its env's config is the env
    stepped with the zero action, through the evaluation, in every rated number."""
    run = load_run(name)
    if run["env_id"] == "neckgym/AnyDirection-v1":
        scenarios = one_per_group(direction_scenarios(HELD_OUT_DIRECTIONS_DEG), scenario_direction)
    else:
        training = set(run["env_kwargs"]["scenarios"])
        scenarios = one_per_group([s for runs in NBDL_RUNS.values() for s in runs if s not in training], nbdl_severity)
    env = evaluated(name, scenarios, zero_action=True)
    rust = rate_in_policy_config(run, [(s, run["env_kwargs"]["baseline_recipe"]) for s in scenarios])
    for s, r in zip(scenarios, rust):
        rated = evaluate.finite_or_none(r)
        assert env[s]["overall"] == rated["overall"], s
        assert env[s]["channels"] == {c: v["R"] for c, v in rated["channels"].items()}, s
        assert env[s]["peaks"] == rated["peaks"], s
        assert env[s]["injury"] == rated["injury"], s


# ---------------------------------------------------------------- injury and effort

def policy_index_and_effort(results: dict) -> tuple[float, float]:
    """A policy's mean injury index and effort (mean u²) over its evaluated episodes."""
    return (statistics.fmean(index(r) for r in results.values()),
            statistics.fmean(r["effort"] for r in results.values()))


def recipe_index_and_effort(run: dict, spec: str, scenarios: list[str]) -> tuple[float, float]:
    """A fixed controller's mean injury index and effort over `scenarios`, rated in Rust under the
    policy's config."""
    rated = rate_in_policy_config(run, [(s, spec) for s in scenarios])
    return (statistics.fmean(baselines.injury_index(r) for r in rated),
            statistics.fmean(r["effort"]["mean_u2"] for r in rated))


EFFORT_POLICY = "any_direction_ars_effort0.3_s0"
# the open-loop recipe the training pulses choose within an effort budget of 0.4 mean u², the
# policy's (make effort-fronts: the best of the protective grid there), held out 0.722 at 0.331
BUDGET_RECIPE = "onset-and-hold:level=1,onset_ms=25,hold_ms=100"


@pytest.mark.xdist_group(EFFORT_POLICY)
def test_the_effort_priced_policy_protects_better_for_less_effort_held_out(evaluated):
    """A learning claim on both axes. Trained with λ = 0.3 (return −10 × (index + 0.3 × effort)),
    the policy held out has a lower injury index than its zero action and than the open-loop recipe
    chosen within its effort, and spends less effort than its zero action. Measured: 0.706 at a mean
    u² of 0.389, against 0.724 at 0.499 (the zero action) and 0.722 at 0.331 (the budget's recipe)."""
    run = load_run(EFFORT_POLICY)
    assert run["env_kwargs"]["effort_lambda"] == 0.3
    held_out = direction_scenarios(HELD_OUT_DIRECTIONS_DEG)
    assert not set(held_out) & set(run["env_kwargs"]["scenarios"]), "never trained on"
    policy_index, policy_effort = policy_index_and_effort(evaluated(EFFORT_POLICY, held_out))
    (zero_index, zero_effort), (budget_index, _) = (recipe_index_and_effort(run, spec, held_out)
                                                     for spec in (run["env_kwargs"]["baseline_recipe"], BUDGET_RECIPE))
    assert policy_index < min(zero_index, budget_index) - DIRECTION_MARGIN, (policy_index, zero_index, budget_index)
    assert policy_effort < zero_effort - 0.05, (policy_effort, zero_effort)


# ---------------------------------------------------------------- low effort budgets

# the policies trained for an effort budget (make effort-fronts), each with the closed-loop PID
# setting the training pulses choose within the same budget (runs/effort-fronts/fronts.md)
BUDGET_POLICIES = {
    "any_direction_ars_budget0.1_s0": (0.1, "head-pid:kp=0,ki=0,kd=10,delay_ms=20,space=1,level=0.5"),
    "any_direction_ars_budget0.2_s0": (0.2, "head-pid:kp=0,ki=0,kd=10,delay_ms=20,space=1,level=0.5"),
}
# half the held-out index's SD over seeds 0, 1 and 2 of the budgeted runs (make effort-fronts,
# docs/training.md): 0.722 ± 0.0045 at 0.1 and 0.707 ± 0.0042 at 0.2, the larger bounds both
BUDGET_MARGIN = 0.0045 / 2


@pytest.mark.parametrize("name", list(BUDGET_POLICIES))
def test_a_budgeted_policy_protects_better_than_every_baseline_within_its_budget_held_out(name, evaluated):
    """A learning claim at a low effort budget. The policy corrects the open-loop recipe best
    within the budget on the training pulses, and is held within that recipe's effort on every
    pulse (`effort_cap` on `baseline_effort_budget` 1): it can only move the recipe's effort
    between muscles and in time. Held out, it spends no more than its zero action (the recipe),
    and its injury index is below the recipe's and below the closed-loop PID's within the same
    budget. Measured (seed 0): 0.722 at 0.083 against 0.797 (the recipe) and 0.867 (the PID) at
    budget 0.1; 0.712 at 0.185 against 0.756 and 0.867 at 0.2."""
    budget, pid = BUDGET_POLICIES[name]
    run = load_run(name)
    kwargs = run["env_kwargs"]
    assert kwargs["effort_cap"] and kwargs["baseline_effort_budget"] == 1.0
    held_out = direction_scenarios(HELD_OUT_DIRECTIONS_DEG)
    assert not set(held_out) & set(kwargs["scenarios"]), "never trained on"
    policy_index, policy_effort = policy_index_and_effort(evaluated(name, held_out))
    (zero_index, zero_effort), (pid_index, pid_effort) = (recipe_index_and_effort(run, spec, held_out)
                                                           for spec in (kwargs["baseline_recipe"], pid))
    assert zero_effort <= budget and policy_effort <= zero_effort + 1e-9, (policy_effort, zero_effort, budget)
    assert policy_index < zero_index - BUDGET_MARGIN, (policy_index, zero_index)
    assert policy_index < pid_index - BUDGET_MARGIN, (policy_index, pid_index, pid_effort)
