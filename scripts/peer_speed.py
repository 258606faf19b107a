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
import time
from pathlib import Path

import mujoco

PEER = Path(__file__).resolve().parents[2] / "shared/peers/myo_sim_neck/myohead.xml"
IMPACT_S = 0.2


def time_steps(model: mujoco.MjModel, timestep_s: float, seconds: float) -> float:
    """Mean wall time of one mj_step (s), over about `seconds` of stepping from the initial pose."""
    model.opt.timestep = timestep_s
    data = mujoco.MjData(model)
    data.ctrl[:] = 0.5
    for _ in range(100):  # warm caches
        mujoco.mj_step(model, data)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(100):
            mujoco.mj_step(model, data)
        steps += 100
    return (time.perf_counter() - start) / steps


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=PEER)
    p.add_argument("--seconds", type=float, default=3.0, help="wall time to step at each timestep")
    args = p.parse_args()
    model = mujoco.MjModel.from_xml_path(str(args.model))
    print(f"{args.model.name}: {model.nu} actuators, {model.nv} DOF, mujoco {mujoco.__version__}")
    print("| step | wall time per step | 200 ms impact | real-time factor |")
    print("|---|---|---|---|")
    for dt in (0.005, 0.0001):
        per_step = time_steps(model, dt, args.seconds)
        impact = per_step * round(IMPACT_S / dt)
        print(f"| {dt * 1e3:g} ms | {per_step * 1e6:.1f} µs | {impact * 1e3:.1f} ms | {IMPACT_S / impact:.1f}× |")


if __name__ == "__main__":
    main()
