"""Train a neck-muscle controller with stable-baselines3 (PPO, SAC) or sb3-contrib (ARS) on a neckgym env.

    python -m neckgym.training.train --config python/neckgym/training/configs/ppo_short.yaml
    python -m neckgym.training.train --config python/neckgym/training/configs/ppo_short.yaml --holdout 1637 --seed 1
    python -m neckgym.training.train --resume runs/<run>/checkpoints/rl_model_50000_steps.zip

The run directory (default runs/<config>-<env>-s<seed>) records the exact config
(config.yaml), run.json (algorithm, env id and kwargs, seed, package versions, git revision),
TensorBoard logs (tb/), checkpoints with their VecNormalize statistics (checkpoints/), the
best model by ISO/TS 18571 rating on the training scenarios (best_model.zip,
vecnormalize_best.pkl) and the final one (final_model.zip, vecnormalize.pkl).
"""

from __future__ import annotations

import argparse
import copy
import json
import platform
import re
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Any, Optional

import numpy as np
import yaml

import neckgym
from neckgym.registration import VOLUNTEERS, nbdl_severity, resolve_kwargs, volunteer_scenario

from . import CONFIGS, RUNS
from . import baselines as tuning
from .algos import ALGOS, algo_class
from .policy import NOMINAL_ENV

CONFIG_KEYS = {"algo", "env_id", "env_kwargs", "n_envs", "n_timesteps", "normalize", "policy",
               "hyperparams", "policy_kwargs", "eval", "checkpoint_freq", "critic_warmup_steps", "baseline"}
# `baseline:` a recipe tuned on the run's training scenarios (neckgym.training.baselines) that the
# policy corrects (the env's baseline_recipe)
BASELINE_NAMES = {"severity-scheduled": "severity-scheduled recipe", "tuned-single": "tuned single recipe",
                  "direction-scheduled": "direction-scheduled recipe"}
BASELINES = tuple(BASELINE_NAMES)


def read_config(path: Path, allowed: set[str], required: set[str]) -> dict[str, Any]:
    """A YAML mapping with only `allowed` keys and every `required` one."""
    config = yaml.safe_load(path.read_text())
    if not isinstance(config, dict):
        raise ValueError(f"{path}: a config is a YAML mapping")
    unknown = sorted(set(config) - allowed)
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")
    missing = sorted(required - set(config))
    if missing:
        raise ValueError(f"{path}: missing key(s) {missing}")
    return config


def load_config(path: Path) -> dict[str, Any]:
    config = read_config(path, CONFIG_KEYS, {"algo", "env_id", "n_timesteps"})
    if config["algo"] not in ALGOS:
        raise ValueError(f"{path}: algo must be one of {ALGOS}, got {config['algo']!r}")
    warmup = config.get("critic_warmup_steps", 0)
    if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
        raise ValueError(f"{path}: critic_warmup_steps must be a whole number of env steps >= 0, got {warmup!r}")
    if warmup and config["algo"] != "ppo":
        raise ValueError(f"{path}: critic_warmup_steps is for ppo (SAC has learning_starts)")
    if config.get("baseline") not in (None, *BASELINES):
        raise ValueError(f"{path}: baseline must be one of {BASELINES}, got {config['baseline']!r}")
    n_envs = config.get("n_envs", 8)
    if n_envs != "scenarios" and (isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1):
        raise ValueError(f"{path}: n_envs must be a whole number >= 1 or 'scenarios' (one env per training scenario), got {n_envs!r}")
    return config


def versions(packages=("neckgym", "stable_baselines3", "gymnasium", "torch", "numpy")) -> dict[str, str]:
    v = {"python": platform.python_version(), "platform": platform.platform()}
    for package in packages:
        try:
            v[package] = metadata.version(package.replace("_", "-"))
        except metadata.PackageNotFoundError:
            v[package] = "unknown"
    return v


# the package's own directory: in a source checkout, git finds the revision from it
SOURCE = Path(__file__).resolve().parent


def git_revision() -> str:
    """The source checkout's revision (-dirty if it has changes); "unknown" for an installed
    package, even one in a venv inside some other repository (this file is not tracked there)."""
    try:
        subprocess.run(["git", "ls-files", "--error-unmatch", Path(__file__).name], cwd=SOURCE, capture_output=True,
                       check=True)
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=SOURCE, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=SOURCE,
                               capture_output=True, text=True, check=True).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def make_algo(config: dict[str, Any], venv, seed: int, tensorboard: Optional[str]):
    policy_kwargs = dict(config.get("policy_kwargs") or {})
    hyperparams = dict(config.get("hyperparams") or {})
    if config["algo"] == "ars":
        # every candidate is rated on one episode per env: with one env per training scenario
        # (in turn), on every training scenario
        hyperparams.setdefault("n_eval_episodes", venv.num_envs)
    default_policy = "LinearPolicy" if config["algo"] == "ars" else "MlpPolicy"
    return algo_class(config["algo"])(config.get("policy", default_policy), venv, seed=seed, device="cpu", verbose=0,
                                      tensorboard_log=tensorboard, policy_kwargs=policy_kwargs, **hyperparams)


def make_env(env_id: str, env_kwargs: dict[str, Any], n: int, seed: int, normalize: dict[str, Any], training: bool):
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    venv = VecMonitor(neckgym.NeckVecEnv(env_id, num_envs=n, seed=seed, **env_kwargs))
    if not normalize:
        return venv
    return VecNormalize(venv, training=training, norm_reward=normalize.get("norm_reward", True) and training,
                        norm_obs=normalize.get("norm_obs", True), clip_obs=normalize.get("clip_obs", 10.0),
                        gamma=(normalize.get("gamma") or 0.99))


def episode_measure(summary: dict[str, Any], env_kwargs: dict[str, Any]) -> Optional[float]:
    """What an evaluation episode is ranked by, higher better: its ISO/TS 18571 rating where it
    has a reference (track), else minus its protect objective, the neck injury index plus λ ×
    its effort above the budget (`effort_lambda` of `env_kwargs`; the excess as the env's summary
    reports it, under `effort_budget` or `baseline_effort_budget`)."""
    if summary.get("iso_rating") is not None:
        return float(summary["iso_rating"])
    index = (summary.get("injury") or {}).get("injury_index", {}).get("index")
    if index is None:
        return None
    over = (summary.get("effort") or {}).get("over_budget", 0.0)
    return -(float(index) + env_kwargs.get("effort_lambda", 0.0) * over)


def iso_eval_callback(eval_env, run_dir: Path, n_episodes: int, eval_freq: int, env_kwargs: dict[str, Any],
                      count: int = 1):
    """EvalCallback that also rates each evaluation episode by the product's measure
    (`episode_measure`: ISO/TS 18571 R, or minus the protect objective) and keeps the model with the
    best mean as best_model.zip. The algorithm's num_timesteps is `count` times the env steps
    taken (ARS)."""
    from stable_baselines3.common.callbacks import EvalCallback

    class IsoEvalCallback(EvalCallback):
        def __init__(self) -> None:
            super().__init__(eval_env, n_eval_episodes=n_episodes, eval_freq=eval_freq, deterministic=True,
                             best_model_save_path=None, log_path=str(run_dir / "eval_log"), verbose=0)
            self.ratings: list[float] = []
            self.best_iso = -np.inf
            self.history: list[dict[str, float]] = []

        def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
            measure = episode_measure(locals_["info"].get("episode_summary", {}), env_kwargs)
            if locals_["done"] and measure is not None:
                self.ratings.append(measure)

        def _on_step(self) -> bool:
            self.ratings = []
            evaluated = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
            keep_going = super()._on_step()
            if evaluated and self.ratings:
                iso = float(np.mean(self.ratings))
                self.logger.record("eval/iso_rating", iso)
                self.history.append({"timesteps": self.num_timesteps // count, "iso_rating": iso, "mean_reward": float(self.last_mean_reward)})
                (run_dir / "eval_history.json").write_text(json.dumps(self.history, indent=1))
                if iso > self.best_iso:
                    self.best_iso = iso
                    self.model.save(run_dir / "best_model.zip")
                    if self.model.get_vec_normalize_env() is not None:
                        self.model.get_vec_normalize_env().save(str(run_dir / "vecnormalize_best.pkl"))
            return keep_going

    return IsoEvalCallback()


def critic_warmup_callback(steps: int):
    """Freeze the actor (its network and log std) for the first `steps` env steps, so only the
    value function learns: PPO's first updates otherwise follow the advantages of an untrained
    critic, and a residual policy leaves its recipe before the critic can judge a correction (a
    critic burn-in, as in residual policy learning, Silver et al. 2018, arXiv:1812.06298)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class CriticWarmup(BaseCallback):
        def actor_parameters(self):
            policy = self.model.policy
            return [policy.log_std, *policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]

        def set_actor_trainable(self, trainable: bool) -> None:
            for parameter in self.actor_parameters():
                parameter.requires_grad_(trainable)

        def follow_schedule(self) -> None:
            self.set_actor_trainable(self.model.num_timesteps >= steps)

        # at the start, and after each rollout: before the update that follows it
        _on_training_start = _on_rollout_end = follow_schedule

        def _on_step(self) -> bool:
            return True

    return CriticWarmup()


def env_step_progress(total: int, done: int, count: int):
    """A progress bar in env steps for an algorithm whose num_timesteps counts `count` per step."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class EnvStepProgress(BaseCallback):
        def _on_training_start(self) -> None:
            # redraw every second on a terminal, every 30 s into a log
            self.bar = tqdm(total=total, initial=done, unit="env steps", mininterval=1.0 if sys.stderr.isatty() else 30.0)

        def _on_step(self) -> bool:
            self.bar.update(min(total, self.num_timesteps // count) - self.bar.n)
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    return EnvStepProgress()


def balanced_weights(scenarios: list[str]) -> list[float]:
    """Weights that draw every NBDL severity alike (1 / its number of runs); other scenarios count as one group each."""
    groups = [nbdl_severity(s) or s for s in scenarios]
    return [1.0 / groups.count(g) for g in groups]


def default_run_dir(config_path: Path, env_id: str, seed: int, holdout: Optional[str]) -> Path:
    env = re.sub(r"[^A-Za-z0-9]+", "-", env_id.split("/")[-1]).strip("-").lower()
    fold = f"-holdout{holdout}" if holdout else ""
    return RUNS / f"{config_path.stem}-{env}{fold}-s{seed}"


def train(config_path: Path, seed: int = 0, run_dir: Optional[Path] = None, env_id: Optional[str] = None,
          holdout: Optional[str] = None, n_timesteps: Optional[int] = None, resume: Optional[Path] = None,
          progress: bool = True, scenarios: Optional[list[str]] = None, baselines: Optional[dict[str, str]] = None,
          env_overrides: Optional[dict[str, Any]] = None) -> Path:
    """Train per the config; returns the run directory.

    `scenarios` replaces the training scenarios (each NBDL severity drawn alike where the env id
    weighs them); `baselines` gives the config's `baseline` recipes already tuned on them
    (neckgym.training.baselines), else they are tuned here and written to <run dir>/baselines/;
    `env_overrides` set env kwargs over the config's (e.g. the protect task's `effort_lambda`;
    a `baseline_recipe` there replaces the config's `baseline`)."""
    config = load_config(config_path)
    config = copy.deepcopy(config)
    if env_id:
        config["env_id"] = env_id
    if n_timesteps:
        config["n_timesteps"] = int(n_timesteps)
    env_kwargs = {**(config.get("env_kwargs") or {}), **(env_overrides or {})}
    if holdout:
        if holdout not in VOLUNTEERS:
            raise ValueError(f"--holdout must be one of the NBDL volunteers {VOLUNTEERS}, got {holdout!r}")
        scenarios = [volunteer_scenario(v) for v in VOLUNTEERS if v != holdout]
    if scenarios:
        env_kwargs["scenarios"] = list(scenarios)
        env_kwargs.pop("scenario_weights", None)
        if "scenario_weights" in resolve_kwargs(config["env_id"], {}):
            env_kwargs["scenario_weights"] = balanced_weights(scenarios)
    config["env_kwargs"] = env_kwargs
    run_dir = Path(run_dir) if run_dir else default_run_dir(config_path, config["env_id"], seed, holdout)
    run_dir.mkdir(parents=True, exist_ok=True)
    tuned_file = run_dir / "baselines" / "baselines.json"
    if config.get("baseline") and not baselines and resume and tuned_file.is_file():
        baselines = json.loads(tuned_file.read_text())["named"]  # a resumed run keeps its recipe
    if config.get("baseline"):
        if not baselines:
            training = resolve_kwargs(config["env_id"], env_kwargs)["scenarios"]
            tuned, ratings = tuning.tune_on(training, tuning.task_of(training))
            tuning.write(run_dir / "baselines", tuned, ratings, training)
            baselines = tuned.named()
        if "baseline_recipe" not in (env_overrides or {}):
            env_kwargs["baseline_recipe"] = baselines[BASELINE_NAMES[config["baseline"]]]
    (run_dir / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    full_kwargs = resolve_kwargs(config["env_id"], env_kwargs)
    run_info = {"algo": config["algo"], "env_id": config["env_id"], "env_kwargs": env_kwargs, "baselines": baselines,
                "env_config": neckgym.NeckEnv(**full_kwargs).config,
                "seed": seed, "holdout": holdout, "config": config, "versions": versions(),
                "git_revision": git_revision(), "command": sys.argv, "started": time.strftime("%Y-%m-%dT%H:%M:%S")}
    (run_dir / "run.json").write_text(json.dumps(run_info, indent=2))

    normalize = config.get("normalize") or {}
    n_envs = len(run_info["env_config"]["scenarios"]) if config.get("n_envs") == "scenarios" else int(config.get("n_envs", 8))
    venv = make_env(config["env_id"], env_kwargs, n_envs, seed, normalize, training=True)
    scenarios = run_info["env_config"]["scenarios"]
    eval_env = make_env(config["env_id"], {**env_kwargs, **NOMINAL_ENV}, len(scenarios), seed + 10_000, normalize, training=False)

    if resume:
        model, venv = resume_from(Path(resume), config, venv, run_dir)
        done = model.num_timesteps
    else:
        model = make_algo(config, venv, seed, str(run_dir / "tb"))
        done = 0
    # ARS rates its candidates with SB3's evaluate_policy, whose callback comes once per env and
    # counts n_envs steps each time: its num_timesteps runs n_envs times the env steps taken
    count = n_envs if config["algo"] == "ars" else 1
    calls_per_env_step = count / n_envs
    eval_freq = max(1, int(int((config.get("eval") or {}).get("freq", 20000)) * calls_per_env_step + 1e-9))
    checkpoint_freq = max(1, int(int(config.get("checkpoint_freq", 50000)) * calls_per_env_step + 1e-9))
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback

    callbacks = CallbackList([
        CheckpointCallback(checkpoint_freq, str(run_dir / "checkpoints"), save_vecnormalize=bool(normalize)),
        iso_eval_callback(eval_env, run_dir, len(scenarios), eval_freq, full_kwargs, count),
        *([critic_warmup_callback(config["critic_warmup_steps"])] if config.get("critic_warmup_steps") else []),
        *([env_step_progress(int(config["n_timesteps"]), done // count, count)] if progress and count > 1 else []),
    ])
    remaining = int(config["n_timesteps"]) * count - done
    start = time.time()
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=progress and count == 1,
                    reset_num_timesteps=not resume, tb_log_name="run")
    model.save(run_dir / "final_model.zip")
    if model.get_vec_normalize_env() is not None:
        model.get_vec_normalize_env().save(str(run_dir / "vecnormalize.pkl"))
    if not (run_dir / "best_model.zip").exists():  # no evaluation ran (a very short run)
        model.save(run_dir / "best_model.zip")
        if model.get_vec_normalize_env() is not None:
            model.get_vec_normalize_env().save(str(run_dir / "vecnormalize_best.pkl"))
    run_info.update({"finished": time.strftime("%Y-%m-%dT%H:%M:%S"), "train_seconds": round(time.time() - start, 1),
                     "timesteps": int(model.num_timesteps) // count, "train_scenarios": scenarios})
    (run_dir / "run.json").write_text(json.dumps(run_info, indent=2))
    return run_dir


def resume_from(checkpoint: Path, config: dict[str, Any], venv, run_dir: Path):
    """Load a checkpoint and its VecNormalize statistics (rl_model_vecnormalize_<N>_steps.pkl)."""
    from stable_baselines3.common.vec_env import VecNormalize

    if not checkpoint.is_file():
        raise ValueError(f"--resume: no such checkpoint {checkpoint}")
    cls = algo_class(config["algo"])
    stats = checkpoint.with_name(checkpoint.name.replace("rl_model_", "rl_model_vecnormalize_").replace(".zip", ".pkl"))
    if isinstance(venv, VecNormalize):
        if not stats.is_file():
            raise ValueError(f"--resume: the checkpoint's VecNormalize statistics {stats} are missing")
        venv = VecNormalize.load(str(stats), venv.venv)
    model = cls.load(checkpoint, env=venv, device="cpu", tensorboard_log=str(run_dir / "tb"))
    return model, venv


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, help="YAML config (default: ppo_short, or the resumed run's)")
    p.add_argument("--env", help="override the config's env id (e.g. neckgym/RearEnd-v2)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--run-dir", type=Path, help="output directory (default runs/<config>-<env>[-holdoutV]-s<seed>)")
    p.add_argument("--holdout", help="train on the other four NBDL volunteers (e.g. 1637)")
    p.add_argument("--n-timesteps", type=int, help="override the config's budget (env steps)")
    p.add_argument("--resume", type=Path, help="continue from a checkpoint zip in <run>/checkpoints/")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.resume and not args.run_dir:
        args.run_dir = args.resume.resolve().parent.parent
    if args.config is None:
        resumed = args.run_dir / "config.yaml" if args.resume else None
        args.config = resumed if resumed and resumed.is_file() else CONFIGS / "ppo_short.yaml"
    try:
        run_dir = train(args.config, args.seed, args.run_dir, args.env, args.holdout, args.n_timesteps, args.resume,
                        progress=not args.no_progress)
    except ValueError as e:
        print(f"train.py: {e}", file=sys.stderr)
        return 2
    print(f"run directory: {run_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
