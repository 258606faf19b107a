"""Issue 18's speed bars, measured back to back in one session, in interleaved rounds (the VM's
speed drifts by up to 4x between days and by up to 40 % within one):

- `cargo bench` physics of a 200 ms NBDL 15 g impact at the default 0.5 ms step: passive
  (`physics_only`) and reflex-step with its 1 ms responses (`with_responses_1ms_reflex-step`),
  against 2 ms (100x real time);
- the MuJoCo 72-muscle neck at its own 5 ms step (scripts/peer_speed.py, in a Python with
  mujoco), against the same physics;
- the whole `neckgym simulate` process for that reflex-step run, against 2x its physics;
- `python -m neckgym.bench`'s NeckVecEnv at N = 1 and 64, against 5x SyncVectorEnv at N = 64
  and 5x the explicit integrator the issue started from (`neckgym model --integrator
  explicit`: 0.05 ms, the step this model needs explicitly; the issue's 15.2k steps/s at
  N = 64 were of 0.1 ms on the earlier, heavier model, another day).

    make speed-bars                     # sets up a venv with mujoco for the peer
    .venv/bin/python -m neckgym.studies.speed_bars --rounds 2 --mujoco-python /tmp/mjv/bin/python

Benches and the CLI run pinned to one core (taskset) where there is one to pin; the env's
batch uses every core, as in training. Writes a Markdown table (and JSON beside it).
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
BENCHES = ("physics_only", "with_responses_1ms_reflex-step", "implicit_1ms_physics_only")
CLI_ARGS = ("simulate", "--scenario", "nbdl-15g-frontal", "--controller", "reflex-step", "--duration-ms", "200")
PHYSICS_BAR_S = 2e-3  # per 200 ms: 100x real time
CLI_BAR = 2.0  # the whole process against its physics
ENV_BAR = 5.0  # NeckVecEnv against SyncVectorEnv at N = 64, and against the explicit step


def pinned(cmd: list[str]) -> list[str]:
    """`cmd` on the last core, if taskset is there and there is more than one core."""
    cores = os.cpu_count() or 1
    return ["taskset", "-c", str(cores - 1), *cmd] if shutil.which("taskset") and cores > 1 else cmd


def cargo_bench(seconds: float) -> dict[str, float]:
    """Wall time (s) of each of BENCHES: criterion's median."""
    pattern = f"^{BENCH_GROUP}/({'|'.join(BENCHES)})$"
    done = subprocess.run(
        pinned(["cargo", "bench", "--bench", "simulate", "--", pattern, "--noplot",
                "--warm-up-time", "1", "--measurement-time", str(seconds)]),
        cwd=REPO, capture_output=True, text=True,
    )
    if done.returncode != 0:
        sys.exit(f"cargo bench failed:\n{done.stderr}")
    out = {}
    for name in BENCHES:
        estimates = REPO / "target/criterion" / BENCH_GROUP / name / "new/estimates.json"
        out[name] = json.loads(estimates.read_text())["median"]["point_estimate"] * 1e-9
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


def mujoco_peer(python: str | None, seconds: float) -> float | None:
    """The peer's wall time (s) per 200 ms at its 5 ms step (the median of 200 ms chunks), or
    None without mujoco."""
    if python is None:
        return None
    out = subprocess.run(
        pinned([python, str(REPO / "scripts/peer_speed.py"), "--json", "--seconds", str(seconds)]),
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])["impact_s_at_5ms"]["median"]


def env_steps(steps: int, explicit_model: str) -> dict[str, float]:
    """Env steps/s of NeckVecEnv at N = 1 and 64, of SyncVectorEnv at N = 64, and of NeckVecEnv
    with the explicit model."""
    from neckgym.bench import measure

    return {
        "NeckVecEnv_1": measure("NeckVecEnv", 1, steps),
        "NeckVecEnv_64": measure("NeckVecEnv", 64, steps),
        "SyncVectorEnv_64": measure("SyncVectorEnv", 64, steps),
        "explicit_NeckVecEnv_1": measure("NeckVecEnv", 1, steps, model_path=explicit_model),
        "explicit_NeckVecEnv_64": measure("NeckVecEnv", 64, steps, model_path=explicit_model),
    }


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
    env = {k: max(r["env"][k] for r in rounds) for k in rounds[0]["env"]}
    ms = lambda s: f"{s * 1e3:.2f} ms"  # noqa: E731
    per_s = lambda v: f"{v:,.0f}/s"  # noqa: E731
    each = lambda f, get: " / ".join(f(get(r)) for r in rounds)  # noqa: E731
    verdict = lambda met: "met" if met else "**not met**"  # noqa: E731
    rows = []

    def row(what: str, value: str, rounds_text: str, bar: str = "", met: bool | None = None) -> None:
        rows.append(f"| {what} | {value} | {rounds_text} | {bar} | {'' if met is None else verdict(met)} |")

    physics = {k: min(r[k] for r in rounds) for k in BENCHES}
    row("physics, passive, 0.5 ms (`physics_only`)", ms(physics["physics_only"]),
        each(ms, lambda r: r["physics_only"]), "≤ 2 ms", physics["physics_only"] <= PHYSICS_BAR_S)
    row("physics and 1 ms responses, reflex-step, 0.5 ms", ms(physics["with_responses_1ms_reflex-step"]),
        each(ms, lambda r: r["with_responses_1ms_reflex-step"]), "≤ 2 ms",
        physics["with_responses_1ms_reflex-step"] <= PHYSICS_BAR_S)
    row("physics, passive, 1 ms (misses the accuracy bars)", ms(physics["implicit_1ms_physics_only"]),
        each(ms, lambda r: r["implicit_1ms_physics_only"]))
    if all(r["mujoco_5ms"] is not None for r in rounds):
        peer = min(r["mujoco_5ms"] for r in rounds)
        row("MuJoCo neck at its 5 ms step, every muscle at 0.5", ms(peer), each(ms, lambda r: r["mujoco_5ms"]))
        row("`physics_only` over MuJoCo", f"{physics['physics_only'] / peer:.2f}x", "", "< 1x",
            physics["physics_only"] < peer)
        row("reflex-step physics and responses over MuJoCo",
            f"{physics['with_responses_1ms_reflex-step'] / peer:.2f}x", "", "< 1x",
            physics["with_responses_1ms_reflex-step"] < peer)
    else:
        row("MuJoCo neck at its 5 ms step", "not measured: no Python with mujoco (`--mujoco-python`)", "")
    cli_s = min(r["cli"] for r in rounds)
    row("whole CLI process, 200 ms of reflex-step", ms(cli_s), each(ms, lambda r: r["cli"]))
    row("CLI over its physics and responses", f"{cli_s / physics['with_responses_1ms_reflex-step']:.2f}x", "",
        f"≤ {CLI_BAR:g}x", cli_s <= CLI_BAR * physics["with_responses_1ms_reflex-step"])
    for key, what in (("NeckVecEnv_1", "NeckVecEnv, N = 1"), ("NeckVecEnv_64", "NeckVecEnv, N = 64"),
                      ("SyncVectorEnv_64", "SyncVectorEnv, N = 64"),
                      ("explicit_NeckVecEnv_1", "NeckVecEnv, N = 1, explicit 0.05 ms"),
                      ("explicit_NeckVecEnv_64", "NeckVecEnv, N = 64, explicit 0.05 ms")):
        row(what, per_s(env[key]), each(per_s, lambda r: r["env"][key]))
    for key, over, what in (("NeckVecEnv_1", "explicit_NeckVecEnv_1", "NeckVecEnv over the explicit step, N = 1"),
                            ("NeckVecEnv_64", "explicit_NeckVecEnv_64", "NeckVecEnv over the explicit step, N = 64"),
                            ("NeckVecEnv_64", "SyncVectorEnv_64", "NeckVecEnv over SyncVectorEnv, N = 64")):
        ratio = env[key] / env[over]
        row(what, f"{ratio:.1f}x", "", f"≥ {ENV_BAR:g}x", ratio >= ENV_BAR)
    head = [
        f"# Issue 18's speed bars ({machine}; {time.strftime('%Y-%m-%d')}; {len(rounds)} interleaved rounds)",
        "",
        "| measured | best round | each round | bar | |",
        "|---|---|---|---|---|",
    ]
    foot = [
        "",
        "Times are medians (criterion's; of the CLI's processes; of MuJoCo's 200 ms chunks), and the best",
        "round counts: on a shared VM, load only adds time.",
        "Benches, the CLI and MuJoCo are pinned to one core; the env's batch runs on every core, as in training.",
    ]
    return "\n".join(head + rows + foot) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=2, help="interleaved rounds of every measurement (1-10, default 2)")
    p.add_argument("--bench-seconds", type=float, default=3.0, help="criterion's measurement time per bench (s)")
    p.add_argument("--cli-runs", type=int, default=20, help="CLI processes timed per round")
    p.add_argument("--env-steps", type=int, default=100, help="vector steps timed per env measurement")
    p.add_argument("--mujoco-python", help="a Python with mujoco for the peer (default: this one, if it has it)")
    p.add_argument("--out", type=Path, default=REPO / "runs/speed_bars.md", help="the Markdown report (JSON beside it)")
    args = p.parse_args(argv)
    if not 1 <= args.rounds <= 10:
        p.error(f"--rounds must be 1-10, got {args.rounds}")
    if args.bench_seconds <= 0 or args.cli_runs < 1 or args.env_steps < 1:
        p.error("--bench-seconds, --cli-runs and --env-steps must be positive")
    mujoco_python = find_mujoco_python(args.mujoco_python)
    # built on every core before the pinned rounds
    subprocess.run(["cargo", "build", "--release", "--bin", "neckgym"], cwd=REPO, check=True)
    subprocess.run(["cargo", "bench", "--bench", "simulate", "--no-run"], cwd=REPO, check=True)

    machine = f"{cpu_name()}, {os.cpu_count()} cores"
    explicit_model = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
    subprocess.run([str(REPO / "target/release/neckgym"), "model", "--integrator", "explicit"],
                   stdout=explicit_model, check=True)
    explicit_model.close()
    rounds = []
    for k in range(args.rounds):
        print(f"round {k + 1}/{args.rounds}: cargo bench, MuJoCo, CLI, env", file=sys.stderr, flush=True)
        r = cargo_bench(args.bench_seconds)
        r["mujoco_5ms"] = mujoco_peer(mujoco_python, args.bench_seconds)
        r["cli"] = cli(args.cli_runs)
        r["env"] = env_steps(args.env_steps, explicit_model.name)
        rounds.append(r)
    os.unlink(explicit_model.name)
    text = report(rounds, machine)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    args.out.with_suffix(".json").write_text(json.dumps({"machine": machine, "rounds": rounds}, indent=2))
    print(f"written: {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
