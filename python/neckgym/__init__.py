"""neckgym: gymnasium environments for neck muscle control during impacts.

    import gymnasium as gym
    import neckgym

    env = gym.make("neckgym/Frontal15g-v0")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Batched: ``gym.make_vec("neckgym/Frontal15g-v0", num_envs=8, vectorization_mode="vector_entry_point")``
(:class:`NeckVectorEnv`) or, for stable-baselines3, ``neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=8)``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from . import _core, recipes
from .env import NeckEnv
from .registration import ENV_CONFIGS, register_all
from .vector import NeckVectorEnv

__version__ = _core.__version__
__all__ = [
    "NeckEnv",
    "NeckVectorEnv",
    "NeckVecEnv",
    "recipes",
    "default_config",
    "scenarios",
    "rate",
    "rollout",
    "write_model",
    "ENV_CONFIGS",
]

register_all()


def default_config() -> dict[str, Any]:
    """Every env config key with its default (units and meaning: docs/env-api.md, Config)."""
    return _core.default_config()


def write_model(path: str | os.PathLike, *, integrator: str = "implicit", timestep_s: Optional[float] = None) -> str:
    """Write the embedded model file (JSON) with a chosen time integrator, for ``model_path``.

    ``integrator="implicit"`` (the embedded model's) takes 0.5 ms steps: two physics steps per env
    control step; ``timestep_s=1e-3`` makes it one, about 1.6 times faster, at the accuracy cost
    docs/integrator.md gives (up to 0.012 of R and 1.5° of peak head rotation against the converged
    reference). ``"explicit"`` takes 0.05 ms steps (``timestep_s`` defaults to the integrator's,
    ``_core.DEFAULT_TIMESTEP_S``), the converged reference at small steps, 3 to 4 times slower.
    ``timestep_s`` must divide 1 ms.
    Returns ``str(path)``.
    """
    if integrator not in _core.DEFAULT_TIMESTEP_S:
        raise ValueError(f"integrator: expected 'explicit' or 'implicit', got {integrator!r}")
    model = json.loads(_core.DEFAULT_MODEL_JSON)
    model["integrator"] = integrator
    model["timestep_s"] = _core.DEFAULT_TIMESTEP_S[integrator] if timestep_s is None else timestep_s
    text = json.dumps(model, indent=1)
    _core.Core(1, None, text)  # validates: a bad step raises ValueError naming the field
    Path(path).write_text(text)
    return str(path)


def scenarios() -> dict[str, str]:
    """Named scenarios with their descriptions (a sled-test CSV path works too)."""
    return dict(_core.scenario_catalogue())


def rate(
    jobs: Sequence[tuple[str, str]],
    *,
    model_path: Optional[str | os.PathLike] = None,
    gravity: bool = False,
    num_threads: Optional[int] = None,
    duration_ms: Optional[float] = None,
    reaction_latency_ms: Optional[float] = None,
    whole_record: bool = False,
) -> list[dict[str, Any]]:
    """Simulate and rate each ``(scenario, controller)`` job, in parallel on the Rust side.

    Each result is the ``neckgym rate --json`` report: ``overall`` (ISO/TS 18571 R, ``None``
    without a reference), ``channels``, ``peaks`` and ``injury``; a run that went non-finite
    gives ``{"scenario", "controller", "error"}`` instead. A bad spec raises ``ValueError``.
    Fixed recipes only (no policy): for a sweep over their parameters and scenarios.
    ``model_path``: a model JSON file, as ``neckgym rate --model`` (default: the embedded model);
    an invalid one raises ``ValueError`` naming the field. ``duration_ms``: simulate and rate
    only the first this many ms of every job (default: each scenario's whole record); longer
    than a job's scenario raises ``ValueError``. ``reaction_latency_ms``: an occupant unaware of
    the impact, every excitation held at 0 until this long after T1 first exceeds 0.5 g (the env
    config of the same name); in [0, 200] ms, default none. ``whole_record``: rate every channel
    over the whole record instead of the scenario's window (the Kang cases' is the SAFER
    catalogue's, each channel to 1.2 × its reference peak time), as ``neckgym rate --whole-record``.

        neckgym.rate([("nbdl-15g-frontal@6g", "reflex-step:level=0.5"), ("frontal-8g", "passive")])
    """
    from ._common import read_model

    pairs = [(str(s), str(c)) for s, c in jobs]
    return _core.rate(pairs, read_model(model_path), gravity, num_threads, duration_ms, reaction_latency_ms, bool(whole_record))


def rollout(
    env_id: Optional[str],
    scenarios: Sequence[str],
    actions: Any,
    *,
    seed: int | Sequence[int] = 0,
    nominal: bool = True,
    responses: bool = False,
    num_threads: Optional[int] = None,
    model_path: Optional[str | os.PathLike] = None,
    **config: Any,
) -> list[dict[str, Any]]:
    """Open-loop rollouts, as ``mujoco.rollout`` runs them: each rollout in one task, in parallel
    in Rust, with no return to Python between steps.

    For scenario i, a fresh env of ``env_id``'s config (``config`` keys over it; ``env_id=None``:
    the defaults) is reset with ``seed`` (an int: every rollout's; a sequence: ``seed[i]``, e.g.
    one scenario many times under ``nominal=False``'s random onset shift, amplitude and sensor
    noise) and stepped with ``actions[i, k]`` for k = 0, 1, … to the episode's end or the last
    row. ``nominal``: no onset shift, amplitude 1, no noise.
    ``actions`` has shape (len(scenarios), steps, action size), in the env's action format; rows
    past an episode's end are ignored. Bit-identical to ``env.reset(seed=seed[i],
    options={"scenario": s, "nominal": nominal})`` followed by ``env.step`` of each row.

    Returns, per rollout: ``return`` (the sum of the rewards), ``steps`` (control steps run),
    ``done``, ``failure`` (why it terminated early, or None), ``episode_summary`` (the final
    step's ``info["episode_summary"]``; None if the episode did not end), and with
    ``responses=True`` every 1 ms response sample as ``{column: array}``. Bad shapes, values or
    options raise ``ValueError`` before anything runs.

        u = np.full((2, 300, 72), 0.5, np.float32)   # every muscle at half excitation, 300 ms
        r = neckgym.rollout("neckgym/AnyDirection-v1", ["kang-side", "rear-4.5g"], u)
    """
    from ._common import SUMMARY_KEY, check_seed, make_core, summary_info
    from .registration import resolve_kwargs

    scenarios = [str(s) for s in scenarios]
    seeds = [seed] * len(scenarios) if isinstance(seed, (int, np.integer)) else seed
    if isinstance(seeds, str) or not isinstance(seeds, (Sequence, np.ndarray)):
        raise ValueError(f"seed must be an integer in [0, 2^64) or a sequence of them, one per rollout, "
                         f"got {type(seed).__name__} {seed!r:.40}")
    seeds = [check_seed(s) for s in seeds]  # a bool, a float or out of range raises here
    if None in seeds or len(seeds) != len(scenarios):
        raise ValueError(f"seed: one integer per rollout ({len(scenarios)}) or one for all, got {list(seeds)!r:.60}")
    actions = np.ascontiguousarray(actions, dtype=np.float32)
    if actions.ndim != 3:
        raise ValueError(f"actions must have shape (rollouts, steps, action size), got {actions.shape}")
    core = make_core(1, resolve_kwargs(env_id, config), model_path)
    options = {"nominal": bool(nominal)}
    results = []
    for total, steps, done, failure, summary, table in core.rollout(scenarios, actions, seeds, options,
                                                                     bool(responses), num_threads):
        result = {"return": total, "steps": steps, "done": done, "failure": failure,
                  "episode_summary": None if summary is None else summary_info(summary)[SUMMARY_KEY]}
        if table is not None:
            columns, values = table
            result["responses"] = {c: values[:, j] for j, c in enumerate(columns)}
        results.append(result)
    return results


def __getattr__(name: str):
    # stable-baselines3 is optional: import NeckVecEnv only when asked for
    if name == "NeckVecEnv":
        from .sb3 import NeckVecEnv

        return NeckVecEnv
    raise AttributeError(f"module 'neckgym' has no attribute {name!r}")
