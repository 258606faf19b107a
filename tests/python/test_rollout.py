"""neckgym.rollout, the open-loop batched entry point: every rollout run to its end inside one
task is the env stepped with the same actions, bit for bit, on any number of threads."""

import gymnasium as gym
import numpy as np
import pytest

import neckgym

ENV_ID = "neckgym/AnyDirection-v1"
SCENARIOS = ["kang-side@135deg", "rear-4.5g", "frontal-15g@30deg"]


def stepped(scenario: str, actions: np.ndarray, seed: int = 0, nominal: bool = True) -> tuple[float, int, dict, dict]:
    """The env reset with `seed` (nominally by default) and stepped with `actions` to its end."""
    env = gym.make(ENV_ID)
    env.reset(seed=seed, options={"scenario": scenario, "nominal": nominal})
    total, steps = 0.0, 0
    for action in actions:
        _, reward, terminated, truncated, info = env.step(action)
        total, steps = total + reward, steps + 1
        if terminated or truncated:
            break
    columns, table = env.unwrapped.core.responses(0)
    return total, steps, info["episode_summary"], {c: table[:, j] for j, c in enumerate(columns)}


def test_a_rollout_is_the_env_stepped_with_the_same_actions_bit_for_bit():
    rng = np.random.default_rng(3)
    actions = rng.uniform(0, 1, size=(len(SCENARIOS), 400, 72)).astype(np.float32)
    for threads in (1, 2):
        results = neckgym.rollout(ENV_ID, SCENARIOS, actions, responses=True, num_threads=threads)
        for scenario, row, r in zip(SCENARIOS, actions, results):
            total, steps, summary, responses = stepped(scenario, row)
            assert r["done"] and r["failure"] is None and r["steps"] == steps < 400, scenario
            assert r["return"] == total and r["episode_summary"] == summary, scenario
            assert responses.keys() == r["responses"].keys()
            assert all(np.array_equal(responses[c], r["responses"][c]) for c in responses), scenario


def test_each_rollout_takes_its_own_seed():
    # one scenario three times under the env's random onset shift, amplitude and sensor noise:
    # seeds 5, 6 and 5 again, the same excitations; each rollout is the env reset with its seed,
    # and 5 ≠ 6
    seeds = [5, 6, 5]
    actions = np.random.default_rng(4).uniform(0, 1, size=(1, 300, 72)).astype(np.float32).repeat(3, axis=0)
    results = neckgym.rollout(ENV_ID, ["rear-4.5g"] * 3, actions, seed=seeds, nominal=False)
    for seed, row, r in zip(seeds, actions, results):
        total, steps, summary, _ = stepped("rear-4.5g", row, seed=seed, nominal=False)
        assert r["return"] == total and r["steps"] == steps and r["episode_summary"] == summary, seed
    assert results[0]["return"] == results[2]["return"] != results[1]["return"]
    # one int seeds every rollout alike, as before
    alike = neckgym.rollout(ENV_ID, ["rear-4.5g"] * 2, actions[:2], seed=5, nominal=False)
    assert alike[0]["return"] == alike[1]["return"] == results[0]["return"]
    for bad, match in [([5, 6], "one integer per rollout"), ([5, None, 6], "one integer per rollout"),
                       ([5, -1, 6], r"\[0, 2\^64\)"), (2.5, "sequence of them"), ("abc", "sequence of them"),
                       ([True, 1, 2], "must be an integer")]:
        with pytest.raises(ValueError, match=match):
            neckgym.rollout(ENV_ID, ["rear-4.5g"] * 3, actions, seed=bad)


def test_a_short_rollout_stops_at_its_last_action_and_bad_input_is_refused():
    r, = neckgym.rollout(ENV_ID, ["rear-4.5g"], np.zeros((1, 50, 72), np.float32))
    assert not r["done"] and r["steps"] == 50 and r["episode_summary"] is None
    # residual groups: the action format is the config's (10 symmetric groups in [-1, 1])
    r, = neckgym.rollout(ENV_ID, ["rear-4.5g"], np.zeros((1, 300, 10), np.float32), action_scale="symmetric",
                         action_groups="symmetric-groups", baseline_recipe="onset-and-hold")
    assert r["done"] and r["episode_summary"]["effort"]["mean_u2"] > 0.1
    with pytest.raises(ValueError, match=r"actions must have shape \(2, steps, 72\)"):
        neckgym.rollout(ENV_ID, ["rear-4.5g", "kang-side"], np.zeros((1, 10, 72), np.float32))
    with pytest.raises(ValueError, match="rollout 0, step 3"):
        bad = np.zeros((1, 10, 72), np.float32)
        bad[0, 3, 5] = np.nan
        neckgym.rollout(ENV_ID, ["rear-4.5g"], bad)
    with pytest.raises(ValueError, match="unknown scenario"):
        neckgym.rollout(ENV_ID, ["moon-landing"], np.zeros((1, 10, 72), np.float32))
    with pytest.raises(ValueError, match="actions must have shape"):
        neckgym.rollout(ENV_ID, ["rear-4.5g"], np.zeros((10, 72), np.float32))
