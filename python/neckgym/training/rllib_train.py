"""RLlib PPO on a neckgym id, its rollout workers stepping the natively batched gymnasium
vector env (``vector_entry_point``: one ``NeckVectorEnv`` per worker, NEXT_STEP autoreset).

    python -m neckgym.training.rllib_train                          # configs/rllib_ppo.yaml
    python -m neckgym.training.rllib_train --iterations 20 --env-runners 2 --envs-per-runner 16
    python -m neckgym.training.rllib_train --address auto           # on a running Ray cluster

Writes <out>/run.json (config, versions, git revision), <out>/progress.json (per iteration: env
steps, mean training episode return and ISO/TS 18571 rating, wall time), <out>/learning_curve.png and the final
checkpoint <out>/checkpoint (``Algorithm.from_checkpoint``). ``--env-runners 0`` samples in the
driver; each remote runner takes one CPU.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from neckgym.registration import resolve_kwargs

from . import CONFIGS, RUNS, ray_setup, train

CONFIG_KEYS = {"env_id", "env_kwargs", "env_runners", "training", "model", "normalize_obs", "iterations"}
DEFAULT_CONFIG = CONFIGS / "rllib_ppo.yaml"


def iso_rating_callback():
    """Logs each finished episode's ISO/TS 18571 rating (the env's end-of-episode info) as
    ``env_runners/iso_rating``, so training is followed in the units of the evaluation."""
    from ray.rllib.callbacks.callbacks import RLlibCallback

    class IsoRating(RLlibCallback):
        def on_episode_end(self, *, episode, metrics_logger=None, **kwargs) -> None:
            info = episode.get_infos(-1)
            iso = info.get("episode_summary", {}).get("iso_rating") if isinstance(info, dict) else None
            if iso is not None and metrics_logger is not None:
                metrics_logger.log_value("iso_rating", float(iso), reduce="mean", window=100)

    return IsoRating


def build_algo(config: dict[str, Any], seed: int):
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.connectors.env_to_module.mean_std_filter import MeanStdFilter

    env_kwargs = resolve_kwargs(config["env_id"], config.get("env_kwargs") or {})
    runners = dict(config.get("env_runners") or {})
    if config.get("normalize_obs", True):
        runners["env_to_module_connector"] = lambda env, spaces, device: MeanStdFilter()
    ppo = (
        PPOConfig()
        # "module:id" makes each worker import neckgym, which registers the ids
        .environment(env=f"neckgym:{config['env_id']}", env_config=env_kwargs)
        .env_runners(gym_env_vectorize_mode="vector_entry_point", **runners)
        .training(**(config.get("training") or {}))
        .rl_module(model_config=config.get("model") or {})
        .callbacks(iso_rating_callback())
        .debugging(seed=seed)
    )
    return ppo.build_algo()


def iteration_record(i: int, result: dict[str, Any], seconds: float) -> dict[str, Any]:
    runners = result.get("env_runners", {})
    ret, iso = runners.get("episode_return_mean"), runners.get("iso_rating")
    return {
        "iteration": i + 1,
        "env_steps": int(runners.get("num_env_steps_sampled_lifetime", 0)),
        "episodes": int(runners.get("num_episodes_lifetime", 0)),
        "episode_return_mean": finite_or_none(ret),
        "iso_rating": finite_or_none(iso),
        "seconds": round(seconds, 2),
    }


def finite_or_none(x: Any) -> Optional[float]:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def plot_learning_curve(path: Path, progress: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for ax, key, label in ((axes[0], "episode_return_mean", "mean training episode return"),
                           (axes[1], "iso_rating", "ISO/TS 18571 R of training episodes")):
        pts = [(p["env_steps"], p[key]) for p in progress if p[key] is not None]
        ax.plot([x for x, _ in pts], [y for _, y in pts], "o-", ms=3)
        ax.set_xlabel("env steps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle("RLlib PPO on neckgym", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def train_rllib(config: dict[str, Any], seed: int, out: Path, progress_bar: bool = True) -> list[dict[str, Any]]:
    from tqdm import tqdm

    out.mkdir(parents=True, exist_ok=True)
    (out / "run.json").write_text(json.dumps({
        "seed": seed, "config": config, "git_revision": train.git_revision(),
        "versions": train.versions(("neckgym", "ray", "gymnasium", "torch", "numpy")),
    }, indent=2))
    algo = build_algo(config, seed)
    progress: list[dict[str, Any]] = []
    start = time.time()
    try:
        with tqdm(range(int(config["iterations"])), desc="RLlib PPO", unit="iter", disable=not progress_bar) as bar:
            for i in bar:
                progress.append(iteration_record(i, algo.train(), time.time() - start))
                (out / "progress.json").write_text(json.dumps(progress, indent=1))
                if progress[-1]["episode_return_mean"] is not None:
                    bar.set_postfix(ret=f"{progress[-1]['episode_return_mean']:.2f}", iso=progress[-1]["iso_rating"])
        algo.save(str((out / "checkpoint").resolve()))
    finally:
        algo.stop()
    plot_learning_curve(out / "learning_curve.png", progress)
    return progress


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    p.add_argument("--iterations", type=int, help="training iterations (overrides the config)")
    p.add_argument("--env-runners", type=int, help="remote rollout workers (0: sample in the driver)")
    p.add_argument("--envs-per-runner", type=int, help="envs in each worker's NeckVectorEnv")
    p.add_argument("--env-kwargs", type=json.loads, default={}, help='JSON env kwargs over the config\'s, e.g. \'{"effort_weight": 1}\'')
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, help="run directory (default runs/rllib-<config>-s<seed>)")
    p.add_argument("--no-progress", action="store_true")
    ray_setup.add_arguments(p)
    return p.parse_args(argv)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    config = train.read_config(args.config, CONFIG_KEYS, {"env_id", "iterations"})
    config["env_kwargs"] = {**(config.get("env_kwargs") or {}), **args.env_kwargs}
    runners = config.setdefault("env_runners", {})
    if args.env_runners is not None:
        runners["num_env_runners"] = args.env_runners
    if args.envs_per_runner is not None:
        runners["num_envs_per_env_runner"] = args.envs_per_runner
    if args.iterations is not None:
        config["iterations"] = args.iterations
    out = args.out or RUNS / f"rllib-{args.config.stem}-s{args.seed}"
    import ray

    ray_setup.init(args)
    try:
        progress = train_rllib(config, args.seed, out, progress_bar=not args.no_progress)
    finally:
        ray.shutdown()
    returns = [p["episode_return_mean"] for p in progress if p["episode_return_mean"] is not None]
    if returns:
        print(f"mean training episode return: first iteration {returns[0]:.2f}, last {returns[-1]:.2f}")
    print(f"run: {out} (progress.json, learning_curve.png, checkpoint/)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
