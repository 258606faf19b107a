"""Time the MuJoCo peer (../shared/peers/myo_sim_neck/myohead.xml, 72 muscles) on this machine, to
set beside `cargo bench` (nbdl_15g_frontal_200ms) run the same day: wall time per `mj_step`
and per 200 ms of simulated time, at the peer's own 5 ms step and at neckgym's 0.1 ms step,
every muscle excited at 0.5 (one core). With `--rollouts N`: N batched rollouts of 200 ms at
the 5 ms step with uniform random excitations through `mujoco.rollout` on a persistent pool of
`--threads` threads, in simulated seconds per wall second.

Two workloads. By default the peer's own: from rest, nothing recorded. With `--pulse CSV` (a
neckgym scenario file with `t1_x_accel_g` and `t1_z_accel_g`, SAE axes: x forward, z down)
neckgym's: the T1 pulse as an applied acceleration (each body's d'Alembert force -m a at its
centre of mass, `xfrc_applied`, set every step; T1's rotation is left out), and the head's and
each vertebra's position, orientation and linear and angular acceleration and every muscle's
force recorded as sensors at every step, at `--timestep-ms` (1 ms: neckgym's response rate).

    python -m venv /tmp/mjv && /tmp/mjv/bin/pip install "mujoco>=4"
    /tmp/mjv/bin/python scripts/peer_speed.py [--seconds 3] [--json] [--rollouts 64 --threads 2]
        [--pulse data/scenarios/nbdl_15g_frontal_mean.csv --timestep-ms 1]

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
G_M_S2 = 9.80665
RECORDED_BODIES = ("skull", "cerv1", "cerv2", "cerv3", "cerv4", "cerv5", "cerv6", "cerv7")


def with_sensors(path: Path) -> mujoco.MjModel:
    """The peer with neckgym's kind of recorded channels as sensors: position, orientation, linear
    and angular acceleration of the head and each vertebra, and each muscle's force."""
    spec = mujoco.MjSpec.from_file(str(path))
    kinds = (mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtSensor.mjSENS_FRAMEQUAT,
             mujoco.mjtSensor.mjSENS_FRAMELINACC, mujoco.mjtSensor.mjSENS_FRAMEANGACC)
    for body in RECORDED_BODIES:
        for kind in kinds:
            spec.add_sensor(type=kind, objtype=mujoco.mjtObj.mjOBJ_XBODY, objname=body)
    for actuator in spec.actuators:
        spec.add_sensor(type=mujoco.mjtSensor.mjSENS_ACTUATORFRC, objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
                        objname=actuator.name)
    return spec.compile()


def pulse_forces(model: mujoco.MjModel, csv: Path, timestep_s: float) -> np.ndarray:
    """Each body's d'Alembert force (N, world axes, at its centre of mass) at every step of
    IMPACT_S: [steps, nbody, 6], from the scenario's T1 x and z accelerations (g, SAE: x
    forward, z down), with the peer's forward its spine's x axis and its up world z."""
    lines = [line for line in csv.read_text(encoding="utf-8-sig").splitlines() if line and not line.startswith("#")]
    header = lines[0].split(",")
    values = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    table = {name: values[:, k] for k, name in enumerate(header)}
    steps = round(IMPACT_S / timestep_s)
    t_ms = np.arange(steps) * timestep_s * 1e3
    ax_g = np.interp(t_ms, table["time_ms"], table["t1_x_accel_g"])
    az_g = np.interp(t_ms, table["time_ms"], table["t1_z_accel_g"])
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    forward = data.xmat[model.body("spine").id].reshape(3, 3)[:, 0]
    down = np.array([0.0, 0.0, -1.0])
    accel = G_M_S2 * (ax_g[:, None] * forward + az_g[:, None] * down)  # [steps, 3]
    forces = np.zeros((steps, model.nbody, 6))
    forces[:, :, :3] = -model.body_mass[None, :, None] * accel[:, None, :]
    return forces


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


def open_loop(model: mujoco.MjModel, n: int, timestep_s: float, forces: np.ndarray | None):
    """The initial states [n, state] and controls [n, steps, control] of `n` rollouts of
    IMPACT_S from the initial pose, each muscle's excitation uniform in [0, 1] at every step,
    with the pulse's body forces if given; and the control spec."""
    model.opt.timestep = timestep_s
    nstep = round(IMPACT_S / timestep_s)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, mujoco.MjData(model), state, spec)
    control = np.random.default_rng(0).uniform(0.0, 1.0, (n, nstep, model.nu))
    control_spec = mujoco.mjtState.mjSTATE_CTRL
    if forces is not None:  # the state's order: ctrl, then xfrc_applied
        control = np.concatenate([control, np.broadcast_to(forces.reshape(1, nstep, -1), (n, nstep, forces[0].size))],
                                 axis=2)
        control_spec |= mujoco.mjtState.mjSTATE_XFRC_APPLIED
    return np.tile(state, (n, 1)), control, int(control_spec)


def time_rollouts(model: mujoco.MjModel, n: int, threads: int, seconds: float, timestep_s: float = 0.005,
                  forces: np.ndarray | None = None) -> dict[str, float]:
    """Simulated seconds per wall second of `n` open-loop rollouts of 200 ms (`open_loop`) on a
    persistent pool of `threads`, sensors recorded at every step: the median and the best of the
    batches timed over about `seconds`."""
    from mujoco import rollout

    initial, control, control_spec = open_loop(model, n, timestep_s, forces)
    data = [mujoco.MjData(model) for _ in range(threads)]
    rates = []
    with rollout.Rollout(nthread=threads) as pool:
        pool.rollout(model, data, initial, control, control_spec=control_spec)  # warm the pool and the caches
        start = time.perf_counter()
        while not rates or time.perf_counter() - start < seconds:
            batch_start = time.perf_counter()
            pool.rollout(model, data, initial, control, control_spec=control_spec)
            rates.append(n * IMPACT_S / (time.perf_counter() - batch_start))
    return {"median": statistics.median(rates), "best": max(rates)}


def time_impact(model: mujoco.MjModel, seconds: float, timestep_s: float, forces: np.ndarray) -> dict[str, float]:
    """Wall time (s) of one 200 ms impact under the pulse on this thread (`mujoco.rollout`'s C
    loop, no Python per step), sensors recorded at every step: mean and median over about
    `seconds`."""
    from mujoco import rollout

    initial, control, control_spec = open_loop(model, 1, timestep_s, forces)
    data = mujoco.MjData(model)
    rollout.rollout(model, data, initial, control, control_spec=control_spec)  # warm caches
    times, start = [], time.perf_counter()
    while not times or time.perf_counter() - start < seconds:
        impact_start = time.perf_counter()
        rollout.rollout(model, data, initial, control, control_spec=control_spec)
        times.append(time.perf_counter() - impact_start)
    return {"mean": statistics.fmean(times), "median": statistics.median(times)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, default=PEER)
    p.add_argument("--seconds", type=float, default=3.0, help="wall time to step at each timestep")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead: s per 200 ms at the 5 ms step, mean and median of 200 ms chunks")
    p.add_argument("--rollouts", type=int, help="time this many batched rollouts instead (1-4096)")
    p.add_argument("--threads", type=int, default=2, help="mujoco.rollout's threads (1-64, default 2)")
    p.add_argument("--pulse", type=Path, help="neckgym's workload: this scenario file's T1 pulse, sensors recorded")
    p.add_argument("--timestep-ms", type=float, default=1.0, help="the step with --pulse (0.1-5 ms, default 1)")
    args = p.parse_args()
    if args.rollouts is not None and not (1 <= args.rollouts <= 4096 and 1 <= args.threads <= 64):
        p.error("--rollouts must be 1-4096 and --threads 1-64")
    if not 0.1 <= args.timestep_ms <= 5.0:
        p.error(f"--timestep-ms must be 0.1-5, got {args.timestep_ms}")
    if args.pulse is not None:
        if not args.pulse.is_file():
            p.error(f"--pulse: no file {args.pulse}")
        model = with_sensors(args.model)
        timestep_s = args.timestep_ms * 1e-3
        forces = pulse_forces(model, args.pulse, timestep_s)
        workload = {"mujoco": mujoco.__version__, "pulse": args.pulse.name, "timestep_ms": args.timestep_ms,
                    "sensor_channels": model.nsensordata}
        if args.rollouts is not None:
            rates = time_rollouts(model, args.rollouts, args.threads, args.seconds, timestep_s, forces)
            print(json.dumps({**workload, "rollouts": args.rollouts, "threads": args.threads, "sim_s_per_s": rates}))
        else:
            print(json.dumps({**workload, "impact_s": time_impact(model, args.seconds, timestep_s, forces)}))
        return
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
