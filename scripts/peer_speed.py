"""Time the MuJoCo peer (../shared/peers/myo_sim_neck/myohead.xml, 72 muscles) on this machine, to
set beside `cargo bench` (nbdl_15g_frontal_200ms) run the same day: wall time per `mj_step`
and per 200 ms of simulated time, at the peer's own 5 ms step and at neckgym's 0.1 ms step,
every muscle excited at 0.5 (one core).

    python -m venv /tmp/mjv && /tmp/mjv/bin/pip install "mujoco>=3,<4"
    /tmp/mjv/bin/python scripts/peer_speed.py [--seconds 3]

mujoco is not a neckgym dependency; 4.x wheels on the registry come without the native library.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import mujoco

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


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=PEER)
    p.add_argument("--seconds", type=float, default=3.0, help="wall time to step at each timestep")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead: s per 200 ms at the 5 ms step, mean and median of 200 ms chunks")
    args = p.parse_args()
    model = mujoco.MjModel.from_xml_path(str(args.model))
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
