"""Time the MuJoCo peer (../shared/peers/myo_sim_neck/myohead.xml, 72 muscles) on this machine, to
set beside `cargo bench` (nbdl_15g_frontal_200ms) run the same day: wall time per `mj_step`
and per 200 ms of simulated time, at the peer's own 5 ms step and at neckgym's 0.1 ms step,
every muscle excited at 0.5 (one core). With `--rollouts N`: N batched rollouts of 200 ms at
the 5 ms step with uniform random excitations through `mujoco.rollout` on a persistent pool of
`--threads` threads, in simulated seconds per wall second.

    python -m venv /tmp/mjv && /tmp/mjv/bin/pip install "mujoco>=4"
    /tmp/mjv/bin/python scripts/peer_speed.py [--seconds 3] [--json] [--rollouts 64 --threads 2]

mujoco is not a neckgym dependency.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import mujoco
import numpy as np

PEER = Path(__file__).resolve().parents[2] / "shared/peers/myo_sim_neck/myohead.xml"
IMPACT_S = 0.2


def time_steps(model: mujoco.MjModel, timestep_s: float, seconds: float, chunk: int = 100) -> tuple[float, float]:
    """Wall time of one mj_step (s) over about `seconds` of stepping from the initial pose, in
    chunks of `chunk` steps: the mean, and the median chunk's."""
    model.opt.timestep = timestep_s
    data = mujoco.MjData(model)
    data.ctrl[:] = 0.5
    for _ in range(100):  # warm caches
        mujoco.mj_step(model, data)
    chunks, start = [], time.perf_counter()
    while time.perf_counter() - start < seconds:
        chunk_start = time.perf_counter()
        for _ in range(chunk):
            mujoco.mj_step(model, data)
        chunks.append((time.perf_counter() - chunk_start) / chunk)
    return (time.perf_counter() - start) / (chunk * len(chunks)), statistics.median(chunks)


def time_rollouts(model: mujoco.MjModel, n: int, threads: int, seconds: float) -> dict[str, float]:
    """Simulated seconds per wall second of `n` open-loop rollouts of 200 ms at the 5 ms step
    from the initial pose, each muscle's excitation uniform in [0, 1] at every step: the median
    and the best of the batches timed over about `seconds`."""
    from mujoco import rollout

    model.opt.timestep = 0.005
    nstep = round(IMPACT_S / model.opt.timestep)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    data = [mujoco.MjData(model) for _ in range(threads)]
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data[0], state, spec)
    initial = np.tile(state, (n, 1))
    control = np.random.default_rng(0).uniform(0.0, 1.0, (n, nstep, model.nu))
    rates = []
    with rollout.Rollout(nthread=threads) as pool:
        pool.rollout(model, data, initial, control)  # warm the pool and the caches
        start = time.perf_counter()
        while not rates or time.perf_counter() - start < seconds:
            batch_start = time.perf_counter()
            pool.rollout(model, data, initial, control)
            rates.append(n * IMPACT_S / (time.perf_counter() - batch_start))
    return {"median": statistics.median(rates), "best": max(rates)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=PEER)
    p.add_argument("--seconds", type=float, default=3.0, help="wall time to step at each timestep")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead: s per 200 ms at the 5 ms step, mean and median of 200 ms chunks")
    p.add_argument("--rollouts", type=int, help="time this many batched rollouts instead (1-4096)")
    p.add_argument("--threads", type=int, default=2, help="mujoco.rollout's threads (1-64, default 2)")
    args = p.parse_args()
    if args.rollouts is not None and not (1 <= args.rollouts <= 4096 and 1 <= args.threads <= 64):
        p.error("--rollouts must be 1-4096 and --threads 1-64")
    model = mujoco.MjModel.from_xml_path(str(args.model))
    if args.rollouts is not None:
        rates = time_rollouts(model, args.rollouts, args.threads, args.seconds)
        print(json.dumps({"mujoco": mujoco.__version__, "rollouts": args.rollouts, "threads": args.threads,
                          "sim_s_per_s": rates}))
        return
    if args.json:
        steps = round(IMPACT_S / 0.005)
        mean, median = time_steps(model, 0.005, args.seconds, chunk=steps)
        impact_s = {"mean": mean * steps, "median": median * steps}
        print(json.dumps({"mujoco": mujoco.__version__, "actuators": model.nu, "impact_s_at_5ms": impact_s}))
        return
    print(f"{args.model.name}: {model.nu} actuators, {model.nv} DOF, mujoco {mujoco.__version__}")
    print("| step | wall time per step | 200 ms impact | real-time factor |")
    print("|---|---|---|---|")
    for dt in (0.005, 0.0001):
        per_step, _ = time_steps(model, dt, args.seconds)
        impact = per_step * round(IMPACT_S / dt)
        print(f"| {dt * 1e3:g} ms | {per_step * 1e6:.1f} µs | {impact * 1e3:.1f} ms | {IMPACT_S / impact:.1f}× |")


if __name__ == "__main__":
    main()
