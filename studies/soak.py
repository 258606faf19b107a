"""Soak test of the batched env: 10⁶ env steps through `NeckVecEnv` with random actions,
random resets and refused bad actions mixed in, once on one rayon thread and once on two.

It checks that resident memory stays flat (the end within 5 % of the level after warm-up)
and that both runs are bit-identical (a SHA-256 over every observation, reward and done).
Writes <out>/soak.json and <out>/soak_memory.png (resident memory against env steps).

    python -m studies.soak --out runs/soak                   # make soak: 10⁶ steps, ~10 min
    python -m studies.soak --steps 20000 --out /tmp/soak     # a quick one
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from . import REPO

ENV_ID = "neckgym/Frontal15g-v0"
# memory is compared from this fraction of the run on: each env's first episode allocates its
# response table (~1 MiB an env), which later episodes reuse
WARM_UP = 0.1
TOLERANCE = 0.05


def rss_mib() -> float:
    """This process's resident memory (MiB), from /proc."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def soak(steps: int, num_envs: int, seed: int) -> dict:
    """One run in this process: the rollout's digest and the memory curve."""
    import neckgym

    env = neckgym.NeckVecEnv(ENV_ID, num_envs=num_envs, seed=seed)
    rng = np.random.default_rng(seed)
    digest = hashlib.sha256()
    env.reset()
    refused = resets = 0
    curve: list[tuple[int, float]] = []
    calls = max(1, steps // num_envs)
    sample_every = max(1, calls // 200)
    for k in range(calls):
        r = rng.random()
        if r < 0.002:  # a bad action: refused, and nothing moves
            bad = rng.uniform(0, 1, (num_envs, 72)).astype(np.float32)
            bad[rng.integers(num_envs), rng.integers(72)] = [np.nan, np.inf][rng.integers(2)]
            try:
                env.step(bad)
            except ValueError:
                refused += 1
            else:
                raise AssertionError("a non-finite action was accepted")
        elif r < 0.004:  # a reset mid-episode with drawn options
            env.seed(int(rng.integers(2**31)))
            env.set_options({"onset_shift_ms": float(rng.uniform(0, 10)), "amplitude_scale": float(rng.uniform(0.8, 1.2))})
            digest.update(env.reset().tobytes())
            resets += 1
        actions = rng.uniform(-0.2, 1.2, (num_envs, 72)).astype(np.float32)  # some clipped
        obs, rewards, dones, _ = env.step(actions)
        digest.update(obs.tobytes())
        digest.update(rewards.tobytes())
        digest.update(dones.tobytes())
        if k % sample_every == 0 or k == calls - 1:
            curve.append(((k + 1) * num_envs, rss_mib()))
    return {"steps": calls * num_envs, "digest": digest.hexdigest(), "curve": curve, "refused": refused, "resets": resets}


def run_child(threads: int, steps: int, num_envs: int, seed: int) -> dict:
    """A fresh process per thread count: rayon's pool size is fixed when it starts."""
    code = f"import json; from studies.soak import soak; print(json.dumps(soak({steps}, {num_envs}, {seed})))"
    start = time.perf_counter()
    # from the checkout, where `studies` imports (the package is not installed)
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env={**os.environ, "RAYON_NUM_THREADS": str(threads)},
                         capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["seconds"] = time.perf_counter() - start
    return result


def memory_growth(curve: list[tuple[int, float]]) -> tuple[float, float, float]:
    """(MiB after warm-up, MiB at the end, relative growth)."""
    settled = curve[int(WARM_UP * (len(curve) - 1))][1]
    end = curve[-1][1]
    return settled, end, end / settled - 1.0


def plot(path: Path, runs: dict[int, dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for threads, r in runs.items():
        x, y = zip(*r["curve"])
        ax.plot(np.array(x) / 1e6, y, label=f"RAYON_NUM_THREADS={threads}")
    ax.set_xlabel("env steps (millions)")
    ax.set_ylabel("resident memory (MiB)")
    ax.set_title("NeckVecEnv soak: random actions, resets and refused bad actions")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=1_000_000, help="env steps per run (default 10⁶)")
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/soak"))
    args = parser.parse_args(argv)
    if args.steps < args.num_envs or args.num_envs < 1:
        parser.error("--num-envs must be ≥ 1 and --steps ≥ --num-envs")
    args.out.mkdir(parents=True, exist_ok=True)
    runs = {}
    for threads in (1, 2):
        print(f"soak: {args.steps:,} env steps, {args.num_envs} envs, RAYON_NUM_THREADS={threads} ...", flush=True)
        runs[threads] = run_child(threads, args.steps, args.num_envs, args.seed)
    ok = True
    summary = {"env_id": ENV_ID, "num_envs": args.num_envs, "seed": args.seed, "runs": {}}
    for threads, r in runs.items():
        settled, end, growth = memory_growth(r["curve"])
        flat = abs(growth) <= TOLERANCE
        ok &= flat
        summary["runs"][threads] = {**r, "rss_settled_mib": settled, "rss_end_mib": end, "growth": growth}
        print(f"  threads {threads}: {r['steps']:,} steps in {r['seconds']:.0f} s, {r['resets']} resets, {r['refused']} bad actions refused; "
              f"memory {r['curve'][0][1]:.0f} MiB at start, {settled:.0f} after warm-up, {end:.0f} at the end "
              f"({growth:+.1%}, {'flat' if flat else 'GROWS'})")
    identical = runs[1]["digest"] == runs[2]["digest"]
    ok &= identical
    summary["bit_identical"] = identical
    print(f"  rollouts on 1 and 2 threads {'bit-identical' if identical else 'DIFFER'} (sha256 {runs[1]['digest'][:16]}…)")
    (args.out / "soak.json").write_text(json.dumps(summary, indent=1))
    plot(args.out / "soak_memory.png", runs)
    print(f"  {args.out / 'soak.json'}, {args.out / 'soak_memory.png'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
