"""A saved policy of a training run: its run.json (algorithm, env config, tuned baselines), its
VecNormalize statistics, and the policy acting on an env's observations as in training."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

import neckgym
from neckgym.registration import resolve_kwargs

from .algos import ALGOS, algo_class

# nominal episodes: no onset or amplitude jitter, no sensor noise, each env its own scenario
NOMINAL_ENV = {"onset_jitter_ms": 0.0, "amplitude_jitter": 0.0, "sensor_noise": 0.0, "scenario_order": "cycle"}


@dataclass
class RunInfo:
    """What a training run directory says about its policy."""

    algo: str  # "ppo", "sac" or "ars"
    env_kwargs: dict[str, Any]  # the registered config of env_id with the run's overrides
    run_dir: Path  # the directory holding run.json
    baselines: dict[str, str]  # the recipes tuned on its training scenarios (neckgym.training.baselines)


def check_policy_file(policy_path: Optional[str | Path]) -> Optional[Path]:
    """The policy file as a Path (None for none); a missing file raises FileNotFoundError."""
    if policy_path is None:
        return None
    path = Path(policy_path)
    if not path.is_file():
        raise FileNotFoundError(f"policy file not found: {path}")
    return path


def find_run_json(policy_path: Path) -> Path:
    """run.json in the policy's directory or its parent (checkpoints/)."""
    candidates = [policy_path.parent / "run.json", policy_path.parent.parent / "run.json"]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f"no run.json next to the policy: looked for {', '.join(map(str, candidates))}")


def load_run(policy_path: Path) -> RunInfo:
    """The run's algorithm and env config, from its run.json."""
    path = find_run_json(policy_path)
    run = json.loads(path.read_text())
    algo = str(run.get("algo", "")).lower()
    if algo not in ALGOS:
        raise ValueError(f"{path}: algo must be one of {ALGOS}, got {run.get('algo')!r}")
    env_kwargs = resolve_kwargs(run.get("env_id"), dict(run.get("env_kwargs") or {}))
    return RunInfo(algo=algo, env_kwargs=env_kwargs, run_dir=path.parent, baselines=dict(run.get("baselines") or {}))


def vecnormalize_name(policy_name: str) -> str:
    """The VecNormalize stats file name neckgym.training.train saves next to a policy file."""
    if policy_name == "best_model.zip":
        return "vecnormalize_best.pkl"
    if policy_name == "final_model.zip":
        return "vecnormalize.pkl"
    match = re.fullmatch(r"rl_model_(\d+)_steps\.zip", policy_name)
    if match:
        return f"rl_model_vecnormalize_{match.group(1)}_steps.pkl"
    return Path(policy_name).stem + "_vecnormalize.pkl"


def find_vecnormalize(policy_path: Path) -> Path:
    """The VecNormalize stats of a policy: its matching file in the policy's directory or its parent."""
    name = vecnormalize_name(policy_path.name)
    candidates = [policy_path.parent / name, policy_path.parent.parent / name]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(
        f"no VecNormalize stats for {policy_path}: looked for {', '.join(map(str, candidates))}; "
        "pass --vecnormalize PATH (or --no-vecnormalize for a policy trained without it)"
    )


def check_spaces(what: str, expected: Any, actual: Any, hint: str) -> None:
    """Raise a ValueError naming the mismatch between a saved space and the env's."""
    if expected != actual:
        raise ValueError(f"{what} does not match the env: saved {expected}, env {actual} ({hint})")


class LearnedPolicy:
    """A saved SB3 policy acting deterministically on observations normalised as in training."""

    def __init__(self, policy_path: Path, run: RunInfo, vecnormalize_path: Optional[Path], env_kwargs: dict[str, Any]) -> None:
        env = neckgym.NeckEnv(**env_kwargs)
        try:
            self.model = algo_class(run.algo).load(str(policy_path), device="cpu")
        except Exception as e:  # a truncated or foreign zip
            raise ValueError(f"cannot load {policy_path} as a {run.algo.upper()} model: {e}") from None
        hint = "run.json env_kwargs (action_groups, action_scale, observation options) must be those of training"
        check_spaces(f"{policy_path.name}'s observation space", self.model.observation_space, env.observation_space, hint)
        check_spaces(f"{policy_path.name}'s action space", self.model.action_space, env.action_space, hint)
        self.vecnormalize = None if vecnormalize_path is None else load_vecnormalize(vecnormalize_path, env_kwargs)

    def __call__(self, env: neckgym.NeckEnv, obs: np.ndarray) -> np.ndarray:
        return self.act(obs[None, :])[0]

    def act(self, observations: np.ndarray) -> np.ndarray:
        """The actions for a batch of observations (one row per env)."""
        if self.vecnormalize is not None:
            observations = self.vecnormalize.normalize_obs(observations)
        action, _ = self.model.predict(observations, deterministic=True)
        return action


def rate_batched(policy_path: Path, scenarios: Sequence[str]) -> list[dict[str, Any]]:
    """One nominal episode of each scenario under the saved policy, all in one NeckVecEnv (env
    i runs scenario i) and the policy acting on the whole batch: each episode's summary (the
    final step's info["episode_summary"]) with its `failure` (None if it ran to its end)."""
    run = load_run(policy_path)
    kwargs = {**run.env_kwargs, **NOMINAL_ENV, "scenarios": list(scenarios)}
    kwargs.pop("scenario_weights", None)
    stats = find_vecnormalize(policy_path)
    policy = LearnedPolicy(policy_path, run, stats if stats.is_file() else None, {**kwargs, "scenarios": list(scenarios)[:1]})
    venv = neckgym.NeckVecEnv(None, num_envs=len(scenarios), seed=0, **kwargs)
    obs = venv.reset()
    results: list[Optional[dict[str, Any]]] = [None] * len(scenarios)
    while any(r is None for r in results):
        obs, _, dones, infos = venv.step(policy.act(obs))
        for i in np.flatnonzero(dones):
            if results[i] is None:
                results[i] = {**infos[i].get("episode_summary", {}), "failure": infos[i].get("failure")}
    return results


def load_vecnormalize(path: Path, env_kwargs: dict[str, Any]) -> Any:
    """Saved VecNormalize statistics over a one-env NeckVecEnv of `env_kwargs`, frozen (no updates, no reward scaling)."""
    from stable_baselines3.common.vec_env import VecNormalize

    venv = neckgym.NeckVecEnv(None, num_envs=1, **env_kwargs)
    try:
        vecnormalize = VecNormalize.load(str(path), venv)
    except (AssertionError, ValueError) as e:
        raise ValueError(f"VecNormalize stats {path} do not match the env's observation space: {e}") from None
    vecnormalize.training = False
    vecnormalize.norm_reward = False
    return vecnormalize
