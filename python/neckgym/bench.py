"""Env steps per second: the natively batched envs against gymnasium's SyncVectorEnv of
single NeckEnvs, same machine, same run.

    python -m neckgym.bench                 # N = 1, 8, 64
    python -m neckgym.bench --n 64 --steps 200 --json bench.json
    neckgym model --integrator explicit > explicit.json
    python -m neckgym.bench --model explicit.json       # the explicit 0.05 ms step

One env step is one control interval (1 ms of simulated time with all 72 muscles: two physics
steps of the embedded implicit 0.5 ms model, 20 of an explicit 0.05 ms one). Actions are
uniform random excitations, drawn before timing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

ENV_ID = "neckgym/Frontal15g-v0"


def _time_steps(step, reset, actions: np.ndarray) -> float:
    reset()
    step(actions[0])  # warm-up
    start = time.perf_counter()
    for a in actions:
        step(a)
    return time.perf_counter() - start


def measure(kind: str, n: int, steps: int, seed: int = 0, model_path: str | None = None) -> float:
    """Env steps per second of one vector env kind with `n` envs (of the model file, if given)."""
    import neckgym

    actions = np.random.default_rng(seed).uniform(0, 1, (steps, n, 72)).astype(np.float32)
    if kind == "NeckVecEnv":
        env = neckgym.NeckVecEnv(ENV_ID, num_envs=n, seed=seed, model_path=model_path)
        elapsed = _time_steps(env.step, env.reset, actions)
    elif kind == "NeckVectorEnv":
        env = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", model_path=model_path)
        elapsed = _time_steps(env.step, lambda: env.reset(seed=seed), actions)
    elif kind == "SyncVectorEnv":
        env = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID, model_path=model_path) for _ in range(n)])
        elapsed = _time_steps(env.step, lambda: env.reset(seed=seed), actions)
    else:
        raise ValueError(f"unknown kind {kind!r}")
    return n * steps / elapsed


def measure_threads(threads: int, n: int, steps: int, model_path: str | None = None) -> float:
    """NeckVecEnv steps/s with rayon limited to `threads` (a fresh process: the pool is global)."""
    code = f"from neckgym.bench import measure; print(measure('NeckVecEnv', {n}, {steps}, model_path={model_path!r}))"
    out = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "RAYON_NUM_THREADS": str(threads)},
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, nargs="+", default=[1, 8, 64], help="numbers of envs (default 1 8 64)")
    p.add_argument("--steps", type=int, default=150, help="vector steps timed per measurement (default 150)")
    p.add_argument("--json", help="also write the results to this JSON file")
    p.add_argument("--model", help="a model JSON file (default: the embedded model, implicit 0.5 ms)")
    args = p.parse_args(argv)
    if args.model is not None and not os.path.isfile(args.model):
        p.error(f"--model: no such file: {args.model}")

    cores = os.cpu_count() or 1
    machine = f"{platform.processor() or platform.machine()}, {cores} cores, Python {platform.python_version()}"
    print(f"# neckgym env steps/s ({machine}; model: {args.model or 'embedded'})\n")
    print("| N | NeckVecEnv (SB3) | NeckVectorEnv (gymnasium) | SyncVectorEnv of NeckEnv | batched / Sync |")
    print("|---|---|---|---|---|")
    rows = []
    for n in args.n:
        r = {kind: measure(kind, n, args.steps, model_path=args.model) for kind in ("NeckVecEnv", "NeckVectorEnv", "SyncVectorEnv")}
        r["n"] = n
        rows.append(r)
        print(f"| {n} | {r['NeckVecEnv']:,.0f} | {r['NeckVectorEnv']:,.0f} | {r['SyncVectorEnv']:,.0f} | "
              f"{r['NeckVecEnv'] / r['SyncVectorEnv']:.1f}x |", flush=True)
    n_max = max(args.n)
    scaling = {t: measure_threads(t, n_max, args.steps, args.model) for t in sorted({1, cores})}
    print(f"\nNeckVecEnv, N = {n_max}, by rayon threads: "
          + ", ".join(f"{t}: {v:,.0f}/s" for t, v in scaling.items())
          + (f" ({scaling[cores] / scaling[1]:.2f}x on {cores} cores)" if cores > 1 else ""))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": machine, "model": args.model, "rows": rows, "threads": scaling}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
