"""The speed bars, measured back to back in one session against MuJoCo 4.x on the same
machine, in interleaved rounds (the VM's speed drifts by up to 4x between days and by up to
40 % within one):

- `cargo bench` physics of a 200 ms NBDL 15 g impact at the default 0.5 ms step: passive
  (`physics_only`), reflex-step with its 1 ms responses (`with_responses_1ms_reflex-step`),
  and passive at 1 ms;
- the MuJoCo 72-muscle neck at its own 5 ms step, every muscle excited (scripts/peer_speed.py,
  in a Python with mujoco); bar: the reflex-step physics and responses take at most twice as
  long (goal: no longer);
- the like-for-like peer: the MuJoCo neck under the same 15 g T1 pulse (an applied
  acceleration) at a 1 ms step, its head's and vertebrae's kinematics and its muscles' forces
  recorded as sensors every 1 ms, as neckgym records its responses; no bar, set beside;
- the whole `neckgym simulate` process for that reflex-step run, against 2x its physics;
- the env path like for like: the Rust env's 200 control steps of 1 ms, every muscle at half
  excitation (`env_200_control_steps/batch_of_1`), against the same physics and responses
  through `simulate` (`with_responses_1ms_all_muscles`); bar: within 10 %;
- batched rollouts on every core, in simulated seconds per wall second: 64 rollouts of 200 ms
  with uniform random excitations through `NeckVecEnv` (1 ms control) and through
  `mujoco.rollout` (2 threads, a persistent pool), with `neckgym.rate` (64 reflex-step runs of
  200 ms, all in Rust) and `neckgym.rollout` (the same random excitations, each rollout run to
  its end in one task) beside, and `mujoco.rollout` under the pulse with its sensors; bars on
  the peer's own workload: `neckgym.rollout` ≥ 1x `mujoco.rollout` (goal: 2x), `NeckVecEnv`
  ≥ 0.5x.

    make speed-bars                     # sets up a venv with mujoco>=4 for the peer
    .venv/bin/python -m studies.speed_bars --rounds 2 --mujoco-python /tmp/mjv/bin/python

Benches, the CLI and MuJoCo's single run are pinned to one core (taskset) where there is one to
pin; the batches use every core. Writes a Markdown table (and JSON beside it).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import REPO

BENCH_GROUP = "nbdl_15g_frontal_200ms"
BENCHES = ("physics_only", "with_responses_1ms_reflex-step", "implicit_1ms_physics_only",
           "with_responses_1ms_all_muscles")
ENV_GROUP, ENV_BENCH = "env_200_control_steps", "batch_of_1"
ENV_BAR = 1.1  # the env's step against the same physics and responses
CLI_ARGS = ("simulate", "--scenario", "nbdl-15g-frontal", "--controller", "reflex-step", "--duration-ms", "200")
CLI_BAR = 2.0  # the whole process against its physics
BATCH = 64  # rollouts of IMPACT_MS each, as many as mujoco.rollout's
IMPACT_MS = 200
ROLLOUT_THREADS = 2
PULSE = REPO / "data/scenarios/nbdl_15g_frontal_mean.csv"  # the like-for-like peer's T1 pulse
PULSE_STEP_MS = 1.0
PHYSICS_BAR = 2.0  # the reflex-step physics and responses over the peer's at its 5 ms step
VEC_ENV_BAR, ROLLOUT_BAR = 0.5, 1.0  # NeckVecEnv's and neckgym.rollout's rates over mujoco.rollout's


def pinned(cmd: list[str]) -> list[str]:
    """`cmd` on the last core, if taskset is there and there is more than one core."""
    cores = os.cpu_count() or 1
    return ["taskset", "-c", str(cores - 1), *cmd] if shutil.which("taskset") and cores > 1 else cmd


def cargo_bench(seconds: float) -> dict[str, float]:
    """Wall time (s) of each of BENCHES and of the env's bench (ENV_BENCH): criterion's median."""
    pattern = f"^({BENCH_GROUP}/({'|'.join(BENCHES)})|{ENV_GROUP}/{ENV_BENCH})$"
    done = subprocess.run(
        pinned(["cargo", "bench", "--bench", "simulate", "--", pattern, "--noplot",
                "--warm-up-time", "1", "--measurement-time", str(seconds)]),
        cwd=REPO, capture_output=True, text=True,
    )
    if done.returncode != 0:
        sys.exit(f"cargo bench failed:\n{done.stderr}")
    out = {}
    for group, name, key in [(BENCH_GROUP, b, b) for b in BENCHES] + [(ENV_GROUP, ENV_BENCH, "env")]:
        estimates = REPO / "target/criterion" / group / name / "new/estimates.json"
        out[key] = json.loads(estimates.read_text())["median"]["point_estimate"] * 1e-9
    return out


def cli(runs: int) -> float:
    """Median wall time (s) of `runs` whole CLI processes."""
    binary = REPO / "target/release/neckgym"
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        cmd = pinned([str(binary), *CLI_ARGS, "--out", str(Path(tmp) / "run.csv")])
        for _ in range(runs):
            start = time.perf_counter()
            done = subprocess.run(cmd, capture_output=True, text=True)
            times.append(time.perf_counter() - start)
            if done.returncode != 0:
                sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    return statistics.median(times)


def peer_json(python: str, args: list[str], pin: bool) -> dict:
    """The last JSON line scripts/peer_speed.py prints with `args`."""
    cmd = [python, str(REPO / "scripts/peer_speed.py"), *args]
    out = subprocess.run(pinned(cmd) if pin else cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def mujoco_peer(python: str | None, seconds: float) -> dict[str, float] | None:
    """The peer's wall time (s) per 200 ms at its 5 ms step on one core (the median of 200 ms
    chunks), and its batched rollouts' simulated s per wall s (the best batch); the same under
    the T1 pulse with its sensors at PULSE_STEP_MS; or None without mujoco."""
    if python is None:
        return None
    batch = ["--rollouts", str(BATCH), "--threads", str(ROLLOUT_THREADS)]
    pulse = ["--pulse", str(PULSE), "--timestep-ms", str(PULSE_STEP_MS)]
    single = peer_json(python, ["--json", "--seconds", str(seconds)], pin=True)
    batched = peer_json(python, [*batch, "--seconds", str(seconds)], pin=False)
    pulse_single = peer_json(python, [*pulse, "--seconds", str(seconds)], pin=True)
    pulse_batched = peer_json(python, [*pulse, *batch, "--seconds", str(seconds)], pin=False)
    return {"impact_5ms_s": single["impact_s_at_5ms"]["median"], "rollout_sim_s_per_s": batched["sim_s_per_s"]["best"],
            "pulse_impact_s": pulse_single["impact_s"]["median"],
            "pulse_rollout_sim_s_per_s": pulse_batched["sim_s_per_s"]["best"],
            "pulse_sensor_channels": pulse_single["sensor_channels"]}


def batched(seconds: float) -> dict[str, float]:
    """Simulated s per wall s of BATCH rollouts of IMPACT_MS: NeckVecEnv with random excitations
    every 1 ms, and neckgym.rate's reflex-step runs; the best of the batches timed over about
    `seconds`."""
    import numpy as np

    import neckgym
    from neckgym.bench import ENV_ID, measure
    from neckgym.registration import ENV_CONFIGS

    jobs = [("nbdl-15g-frontal", "reflex-step")] * BATCH
    volunteers = ENV_CONFIGS[ENV_ID]["scenarios"]
    pulses = [volunteers[i % len(volunteers)] for i in range(BATCH)]
    excitations = np.random.default_rng(0).uniform(0, 1, (BATCH, IMPACT_MS, 72)).astype(np.float32)
    env, rate, rolled, start = [], [], [], time.perf_counter()
    per_s = lambda t: BATCH * IMPACT_MS * 1e-3 / (time.perf_counter() - t)  # noqa: E731
    while not env or time.perf_counter() - start < seconds:
        env.append(measure("NeckVecEnv", BATCH, IMPACT_MS) * 1e-3)  # one env step is 1 ms
        t = time.perf_counter()
        neckgym.rate(jobs, duration_ms=IMPACT_MS)
        rate.append(per_s(t))
        t = time.perf_counter()
        neckgym.rollout(ENV_ID, pulses, excitations, duration_ms=IMPACT_MS)
        rolled.append(per_s(t))
    return {"NeckVecEnv": max(env), "rate": max(rate), "rollout": max(rolled)}


def find_mujoco_python(given: str | None) -> str | None:
    if given:
        return given
    try:
        import mujoco  # noqa: F401

        return sys.executable
    except ImportError:
        return None


def cpu_name() -> str:
    """The CPU's model name (Linux), else what the platform says."""
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def report(rounds: list[dict], machine: str) -> str:
    """The bars on the best of the rounds (the VM's load only adds time), each round beside."""
    ms = lambda s: f"{s * 1e3:.2f} ms"  # noqa: E731
    sims = lambda v: f"{v:.1f} s/s"  # noqa: E731
    each = lambda f, get: " / ".join(f(get(r)) for r in rounds)  # noqa: E731
    verdict = lambda met: "met" if met else "**not met**"  # noqa: E731
    rows = []

    def row(what: str, value: str, rounds_text: str, bar: str = "", met: bool | None = None) -> None:
        rows.append(f"| {what} | {value} | {rounds_text} | {bar} | {'' if met is None else verdict(met)} |")

    physics = {k: min(r[k] for r in rounds) for k in BENCHES}
    reflex = physics["with_responses_1ms_reflex-step"]
    row("physics, passive, 0.5 ms (`physics_only`)", ms(physics["physics_only"]), each(ms, lambda r: r["physics_only"]))
    row("physics and 1 ms responses, reflex-step, 0.5 ms", ms(reflex),
        each(ms, lambda r: r["with_responses_1ms_reflex-step"]))
    row("physics, passive, 1 ms", ms(physics["implicit_1ms_physics_only"]),
        each(ms, lambda r: r["implicit_1ms_physics_only"]))
    peers = [r["mujoco"] for r in rounds]
    if all(p is not None for p in peers):
        peer = min(p["impact_5ms_s"] for p in peers)
        row("MuJoCo neck at its 5 ms step, every muscle excited", ms(peer), each(ms, lambda r: r["mujoco"]["impact_5ms_s"]))
        row("reflex-step physics and responses over MuJoCo", f"{reflex / peer:.2f}x", "",
            f"≤ {PHYSICS_BAR:g}x (goal 1x)", reflex <= PHYSICS_BAR * peer)
        pulse = min(p["pulse_impact_s"] for p in peers)
        channels = peers[0]["pulse_sensor_channels"]
        row(f"MuJoCo neck under the 15 g T1 pulse, {PULSE_STEP_MS:g} ms step, {channels} sensor channels every step",
            ms(pulse), each(ms, lambda r: r["mujoco"]["pulse_impact_s"]))
        row("reflex-step physics and responses over MuJoCo under the pulse", f"{reflex / pulse:.2f}x", "")
    else:
        row("MuJoCo neck at its 5 ms step", "not measured: no Python with mujoco (`--mujoco-python`)", "")
    all_muscles, env_s = physics["with_responses_1ms_all_muscles"], min(r["env"] for r in rounds)
    row("physics and 1 ms responses, every muscle at half excitation, 0.5 ms", ms(all_muscles),
        each(ms, lambda r: r["with_responses_1ms_all_muscles"]))
    row("the env's 200 control steps of 1 ms, the same excitations", ms(env_s), each(ms, lambda r: r["env"]))
    row("env over the same physics and responses", f"{env_s / all_muscles:.2f}x", "", f"≤ {ENV_BAR:g}x",
        env_s <= ENV_BAR * all_muscles)
    cli_s = min(r["cli"] for r in rounds)
    row("whole CLI process, 200 ms of reflex-step", ms(cli_s), each(ms, lambda r: r["cli"]))
    row("CLI over its physics and responses", f"{cli_s / reflex:.2f}x", "", f"≤ {CLI_BAR:g}x", cli_s <= CLI_BAR * reflex)
    batch = {k: max(r["batched"][k] for r in rounds) for k in rounds[0]["batched"]}
    what = f"{BATCH} rollouts of {IMPACT_MS} ms, every core"
    row(f"`NeckVecEnv`, 1 ms control, random excitations: {what}", sims(batch["NeckVecEnv"]),
        each(sims, lambda r: r["batched"]["NeckVecEnv"]))
    row(f"`neckgym.rate`, reflex-step: {what}", sims(batch["rate"]), each(sims, lambda r: r["batched"]["rate"]))
    row(f"`neckgym.rollout`, random excitations every 1 ms: {what}", sims(batch["rollout"]),
        each(sims, lambda r: r["batched"]["rollout"]))
    if all(p is not None for p in peers):
        mj = max(p["rollout_sim_s_per_s"] for p in peers)
        row(f"`mujoco.rollout`, {ROLLOUT_THREADS} threads, random excitations: {what}", sims(mj),
            each(sims, lambda r: r["mujoco"]["rollout_sim_s_per_s"]))
        row("`NeckVecEnv` over `mujoco.rollout`", f"{batch['NeckVecEnv'] / mj:.2f}x", "", f"≥ {VEC_ENV_BAR:g}x",
            batch["NeckVecEnv"] >= VEC_ENV_BAR * mj)
        row("`neckgym.rate` over `mujoco.rollout`", f"{batch['rate'] / mj:.2f}x", "")
        row("`neckgym.rollout` over `mujoco.rollout`", f"{batch['rollout'] / mj:.2f}x", "",
            f"≥ {ROLLOUT_BAR:g}x (goal 2x)", batch["rollout"] >= ROLLOUT_BAR * mj)
        mj_pulse = max(p["pulse_rollout_sim_s_per_s"] for p in peers)
        row(f"`mujoco.rollout` under the pulse, {PULSE_STEP_MS:g} ms step, sensors every step: {what}", sims(mj_pulse),
            each(sims, lambda r: r["mujoco"]["pulse_rollout_sim_s_per_s"]))
        row("`NeckVecEnv` over `mujoco.rollout` under the pulse", f"{batch['NeckVecEnv'] / mj_pulse:.2f}x", "")
        row("`neckgym.rollout` over `mujoco.rollout` under the pulse", f"{batch['rollout'] / mj_pulse:.2f}x", "")
    head = [
        f"# Speed bars ({machine}; {time.strftime('%Y-%m-%d')}; {len(rounds)} interleaved rounds)",
        "",
        "| measured | best round | each round | bar | |",
        "|---|---|---|---|---|",
    ]
    foot = [
        "",
        "Times are medians (criterion's; of the CLI's processes; of MuJoCo's 200 ms chunks), rates the best",
        "batch, and the best round counts: on a shared VM, load only adds time. Benches, the CLI and MuJoCo's",
        "single run are pinned to one core; the batches run on every core, as in training.",
    ]
    return "\n".join(head + rows + foot) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=2, help="interleaved rounds of every measurement (1-10, default 2)")
    p.add_argument("--bench-seconds", type=float, default=3.0, help="criterion's measurement time per bench (s)")
    p.add_argument("--cli-runs", type=int, default=20, help="CLI processes timed per round")
    p.add_argument("--batch-seconds", type=float, default=3.0, help="wall time of batches per measurement (s)")
    p.add_argument("--mujoco-python", help="a Python with mujoco for the peer (default: this one, if it has it)")
    p.add_argument("--out", type=Path, default=REPO / "runs/speed_bars.md", help="the Markdown report (JSON beside it)")
    args = p.parse_args(argv)
    if not 1 <= args.rounds <= 10:
        p.error(f"--rounds must be 1-10, got {args.rounds}")
    if args.bench_seconds <= 0 or args.cli_runs < 1 or args.batch_seconds <= 0:
        p.error("--bench-seconds, --cli-runs and --batch-seconds must be positive")
    mujoco_python = find_mujoco_python(args.mujoco_python)
    # built on every core before the pinned rounds
    subprocess.run(["cargo", "build", "--release", "--bin", "neckgym"], cwd=REPO, check=True)
    subprocess.run(["cargo", "bench", "--bench", "simulate", "--no-run"], cwd=REPO, check=True)

    machine = f"{cpu_name()}, {os.cpu_count()} cores"
    rounds = []
    for k in range(args.rounds):
        print(f"round {k + 1}/{args.rounds}: cargo bench, MuJoCo, CLI, batches", file=sys.stderr, flush=True)
        r = cargo_bench(args.bench_seconds)
        r["mujoco"] = mujoco_peer(mujoco_python, args.bench_seconds)
        r["cli"] = cli(args.cli_runs)
        r["batched"] = batched(args.batch_seconds)
        rounds.append(r)
    text = report(rounds, machine)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    args.out.with_suffix(".json").write_text(json.dumps({"machine": machine, "rounds": rounds}, indent=2))
    print(f"written: {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
