"""One controller's nominal episode on one scenario, as the evaluation rates and plots it.

A nominal episode has no onset shift, no amplitude jitter and no sensor noise (seed 0). The
controller is a learned policy or a fixed recipe; recipes act as the literature defines them:
every muscle, every millisecond, uncorrected.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

import neckgym
from neckgym import recipes

# the env config the fixed recipes run in without a policy's
DEFAULT_ENV_ID = "neckgym/Frontal15g-v0"
NOMINAL_SEED = 0
# recipes act as the literature defines them: every muscle, every millisecond, uncorrected and
# not held to a policy's effort budget
RECIPE_ACTION_FORMAT = {"action_groups": "muscles", "action_scale": "unit", "control_interval_ms": 1.0, "baseline_recipe": None,
                        "baseline_effort_budget": None, "effort_cap": False}


@dataclass
class Episode:
    """One controller's nominal episode on one scenario."""

    result: dict[str, Any]  # overall, channels, scores, injury, peaks, failure (the JSON entry)
    responses: dict[str, np.ndarray]  # response table columns, one value per 1 ms sample
    reference: list[tuple[str, np.ndarray, np.ndarray]]  # (channel, values, corridor SD) per 1 ms sample
    muscle_names: list[str]


Controller = Callable[[neckgym.NeckEnv, np.ndarray], np.ndarray]  # (env, observation) -> action


def has_reference(env_kwargs: dict[str, Any], scenario: str) -> bool:
    """Whether `scenario` has a reference response (raises the env's ValueError if it is unknown)."""
    env = neckgym.NeckEnv(**scenario_kwargs(env_kwargs, scenario, reference=False))
    env.reset(seed=NOMINAL_SEED, options={"scenario": scenario, "nominal": True})
    return bool(env.core.reference(0))


def scenario_kwargs(env_kwargs: dict[str, Any], scenario: str, reference: bool) -> dict[str, Any]:
    """The env config for one scenario: only it, tracked if it has a reference."""
    kwargs = {k: v for k, v in env_kwargs.items() if k != "scenario_weights"}
    return {**kwargs, "scenarios": [scenario], "task": "track" if reference else "protect"}


def episode_result(info: dict[str, Any]) -> dict[str, Any]:
    """The JSON entry of one episode from its final step's info."""
    summary = info.get("episode_summary", {})
    return {
        "overall": summary.get("iso_rating"),
        "channels": summary.get("iso_channels", {}),
        "scores": summary.get("iso_scores", {}),
        "injury": summary.get("injury", {}),
        "peaks": summary.get("peaks", {}),
        "failure": info.get("failure"),
    }


def excursion_and_effort(responses: dict[str, np.ndarray]) -> dict[str, float]:
    """The peak head excursion (mm: the head CG's largest distance from where it started,
    relative to T1) and the effort (mean u² over the muscles and the 1 ms samples)."""
    cg = np.stack([responses[f"head_cg_{a}_t1_mm"] for a in "xyz"], axis=1)
    u = np.stack([v for c, v in responses.items() if c.endswith("_excitation")], axis=1)
    return {"head_excursion_mm": float(np.linalg.norm(cg - cg[0], axis=1).max()),
            "effort": float(np.mean(u**2))}


def run_episode(env: neckgym.NeckEnv, scenario: str, controller: Controller) -> Episode:
    """Run `controller` for one nominal episode of `scenario` (seed 0)."""
    obs, info = env.reset(seed=NOMINAL_SEED, options={"scenario": scenario, "nominal": True})
    while True:
        action = np.asarray(controller(env, obs), dtype=np.float32)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    core = env.core
    columns, table = core.responses(0)
    responses = {c: table[:, j] for j, c in enumerate(columns)}
    return Episode(
        result={**episode_result(info), **excursion_and_effort(responses)},
        responses=responses,
        reference=core.reference(0),
        muscle_names=list(core.muscle_names),
    )


def recipe_controller(spec: str) -> Controller:
    """A fixed recipe as a controller (raises ValueError for a bad spec)."""
    recipe = recipes.Recipe(spec)
    return lambda env, obs: recipe.act(env)
