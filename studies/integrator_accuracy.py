"""Rate every NBDL scenario with every literature recipe and the validation's severity recipe
(data/validation/) under the implicit integrator at each
given step and under the converged reference (the explicit integrator at 0.02 ms), and print the
Markdown table of docs/integrator.md: overall R, peak head rotation relative to T1, and their
differences; and the explicit step's ΔR at 0.05 ms (what `neckgym model --integrator explicit`
gives) beside them, for scale. A second table gives each injury criterion's largest relative
difference to the reference over all runs (`injury` of `neckgym rate --json`).

    python -m studies.integrator_accuracy [--steps-ms 0.5 1] > table.md
    python -m studies.integrator_accuracy --filter-ms 1 2 4 8    # the step against the filter

With `--modes` it prints the one-body picture of that mode: a body of mass m on a spring k, pulled
by a muscle whose force follows its lengthening rate through the filter (τ) with the slope c
(N·s/m), F = c·v_f, τ·v_f' = v − v_f; its frequency and decay rate exactly and as the shipped step
integrates it (midpoint bodies, the filter exact for a ramped rate, the trapezoid of the force).

With `--filter-ms` it prints only how each step misses the bars on the same 144 runs with the
muscles' velocity filter set to each time constant, each against its own converged reference:
the filter and the force-velocity slope make a stiff, lightly damped mode of each body on its
muscles (docs/integrator.md, "Why the step stays at 0.5 ms"), and this shows how the misses follow
its frequency.

The model files are the embedded model (src/model/default_model.json) with only `integrator` and
`timestep_s` changed, rated in process (`neckgym.rate`) on every core.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import neckgym

from . import REPO
from .nbdl_cases import SEVERITY_RECIPE

# the literature's recipes, and the validation's severity recipe (shown as "severity recipe")
RECIPES = ["passive", "reflex-step", "fixed-onset", "trigger-reflex-curve", "onset-and-hold", SEVERITY_RECIPE]
BAR_R = 0.005
BAR_PEAK_DEG = 1.0
# a criterion's difference is relative to its reference value, but to no less than this share of
# its kind's largest reference value in the same run (a ligament that is all but slack, or a disc
# level that carries little, would otherwise give relative differences of noise)
FLOOR_SHARE = 0.1
# the injury criteria compared, by kind: (label, key in `injury`, sub-key or None)
INJURY_KINDS = [
    ("HIC15", "hic15", None),
    ("HIC36", "hic36", None),
    ("Nij", "nij", None),
    ("NIC (m²/s²)", "nic_m2_s2", None),
    ("upper-neck tension peak (N)", "upper_neck_tension_peak_n", None),
    ("upper-neck flexion moment peak (N·m)", "upper_neck_flexion_peak_nm", None),
    ("head angular acceleration peak (rad/s²)", "head_angular_accel_peak_rad_s2", None),
    ("ligament force, % of dynamic failure (each)", "ligament_percent_of_dynamic_failure", None),
    ("disc compression peak (N, each level)", "disc_peaks", "compression_n"),
    ("disc shear peak (N, each level)", "disc_peaks", "shear_n"),
    ("disc moment peak (N·m, each level)", "disc_peaks", "moment_nm"),
    ("facet contact force peak (N, each)", "facet_peak_n", None),
]


def rate(model: Path, jobs: list[tuple[str, str]]) -> list[tuple[float, float, dict]]:
    """Per (scenario, recipe) job under the model file `model`, in parallel: overall R, |peak head
    rotation relative to T1| (deg) and the injury criteria."""
    out = []
    for (scenario, recipe), d in zip(jobs, neckgym.rate(jobs, model_path=model)):
        if "error" in d:
            raise RuntimeError(f"{scenario} with {recipe} under {model.name}: {d['error']}")
        out.append((d["overall"], abs(d["peaks"]["head_rel_t1_y_rot_deg"]), d["injury"]))
    return out


def criterion_values(injury: dict, key: str, sub: str | None) -> dict[str, float]:
    """One kind of criterion of a run, by element (one entry for a whole-run criterion)."""
    v = injury[key]
    if not isinstance(v, dict):
        return {key: v}
    return {name: (x[sub] if sub else x) for name, x in v.items()}


def worst_injury_difference(reference: dict, run: dict, key: str, sub: str | None) -> tuple[float, str]:
    """The largest relative difference of one kind of criterion in a run, and the element's name
    (the criterion's own for a whole-run criterion)."""
    ref, new = criterion_values(reference, key, sub), criterion_values(run, key, sub)
    floor = FLOOR_SHARE * max(abs(x) for x in ref.values())
    worst = (0.0, key)
    for name, x in ref.items():
        scale = max(abs(x), floor)
        if scale > 0 and abs(new[name] - x) / scale > worst[0]:
            worst = (abs(new[name] - x) / scale, name)
    return worst


# one-body cases of the filter's mode: (body, mass kg, spring N/m, muscle slopes c N·s/m). The
# lengthening slope of the force-velocity curve at rest is 10·Fmax/vmax at full activation (MADYMO
# set: (1.5 − 1)/0.05); summed over the 40 muscles on the head of the embedded model it is about
# 1.7e5 N·s/m, and over the slips on C4 about 2e4 N·s/m, of which a pulse in one direction loads a share, at the
# activation and velocity of the moment.
MODE_CASES = [("head", 4.0, 2e3, (5e3, 2e4, 8e4)), ("vertebra", 0.2, 2e5, (1e3, 5e3, 2e4))]
MADYMO_FILTER_S = 2e-3  # the velocity filter where a model file leaves it (HillParameters::MADYMO)


def filter_mode(mass_kg: float, damping_n_s_per_m: float, tau_s: float, spring_n_per_m: float,
                step_s: float | None = None) -> tuple[float, float]:
    """The oscillating mode of a body on a spring and a filtered muscle damper: (frequency Hz,
    decay rate 1/s), exactly (`step_s` None) or as the shipped implicit step integrates it."""
    m, c, tau, k = mass_kg, damping_n_s_per_m, tau_s, spring_n_per_m
    if step_s is None:
        z = np.linalg.eigvals(np.array([[0, 1, 0], [-k / m, 0, -c / m], [0, 1 / tau, -1 / tau]]))
    else:
        h = step_s
        gain = 1 - np.exp(-h / tau)
        w_end = 1 - tau / h * gain  # the filter's weight on the rate's end value over a ramp
        w_start = gain - w_end
        step = np.zeros((3, 3))
        for j, (x0, v0, f0) in enumerate(np.eye(3)):
            xm = x0 + h / 2 * v0  # drift to the midpoint, the kick with the trapezoid of the force
            dv = (h * (-k * xm - c * f0) - h / 2 * c * gain * (v0 - f0)) / (m + h / 2 * c * w_end + h * h / 4 * k)
            v1 = v0 + dv
            step[:, j] = [xm + h / 2 * v1, v1, f0 + w_start * v0 + w_end * v1 - gain * f0]
        z = np.log(np.linalg.eigvals(step).astype(complex)) / h
    mode = max(z, key=lambda e: abs(e.imag))
    return abs(mode.imag) / (2 * np.pi), -mode.real


def modes_table(tau_s: float, steps_ms: list[float]) -> None:
    print("| body | c (N·s/m) | exact | " + " | ".join(f"step {s:g} ms" for s in steps_ms) + " |")
    print("|---|---|---|" + "---|" * len(steps_ms))
    cell = lambda fd: f"{fd[0]:.0f} Hz, {fd[1]:.0f}/s"  # noqa: E731
    for name, m, k, slopes in MODE_CASES:
        for c in slopes:
            rows = [cell(filter_mode(m, c, tau_s, k, s * 1e-3)) for s in steps_ms]
            print(f"| {name}, {m:g} kg | {c:.0f} | {cell(filter_mode(m, c, tau_s, k))} | " + " | ".join(rows) + " |")


def misses(reference: list, run: list) -> tuple[int, float, float]:
    """How many runs miss |ΔR| ≤ BAR_R or |Δ peak| ≤ BAR_PEAK_DEG, the largest |ΔR| and |Δ peak| (deg)."""
    d = [(abs(r[0] - r0[0]), abs(r[1] - r0[1])) for r0, r in zip(reference, run)]
    return (sum(dr > BAR_R or dp > BAR_PEAK_DEG for dr, dp in d), max(dr for dr, _ in d), max(dp for _, dp in d))


def filter_study(base: dict, scenarios: list[str], steps_ms: list[float], filters_ms: list[float]) -> None:
    """The implicit steps' misses with the velocity filter at each time constant, each against the
    explicit 0.02 ms reference of the same model."""
    jobs = [(s, r) for s in scenarios for r in RECIPES]
    print(f"| velocity filter (ms) | step (ms) | runs missing (of {len(jobs)}) | largest abs(ΔR) | largest abs(Δ peak) (°) |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for tau_ms in filters_ms:
            muscles = {**base["muscle_parameters"], "velocity_filter_time_constant_s": tau_ms * 1e-3}

            def rated(integrator: str, step_s: float) -> list:
                path = Path(tmp) / f"{integrator}_{step_s:g}_{tau_ms:g}.json"
                path.write_text(json.dumps({**base, "integrator": integrator, "timestep_s": step_s,
                                            "muscle_parameters": muscles}))
                return rate(path, jobs)

            reference = rated("explicit", 2e-5)
            for step_ms in steps_ms:
                n, dr, dp = misses(reference, rated("implicit", step_ms * 1e-3))
                print(f"| {tau_ms:g} | {step_ms:g} | {n} | {dr:.4f} | {dp:.2f} |", flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps-ms", type=float, nargs="+", default=[0.5, 1.0], help="the implicit steps (ms)")
    p.add_argument("--filter-ms", type=float, nargs="+",
                   help="velocity filter time constants (ms, 0.1-50): only the misses at each, against its own reference")
    p.add_argument("--modes", action="store_true", help="only the one-body filter mode, exact and as each step takes it")
    args = p.parse_args()
    if any(not 0.01 <= s <= 1.0 for s in args.steps_ms):
        p.error(f"--steps-ms must be 0.01-1 ms, got {args.steps_ms}")
    if args.filter_ms and any(not 0.1 <= t <= 50 for t in args.filter_ms):
        p.error(f"--filter-ms must be 0.1-50 ms, got {args.filter_ms}")
    base = json.loads((REPO / "src/model/default_model.json").read_text())
    scenarios = [name for name in neckgym.scenarios() if name.startswith("nbdl-") and "@" not in name]
    if args.modes:
        filter_s = base["muscle_parameters"].get("velocity_filter_time_constant_s", MADYMO_FILTER_S)
        modes_table(filter_s, [0.25, 0.5, 1.0, 2.0])
        return
    if args.filter_ms:
        filter_study(base, scenarios, args.steps_ms, args.filter_ms)
        return
    implicit = [f"implicit {s:g} ms" for s in args.steps_ms]
    configs = [("reference", "explicit", 2e-5), ("explicit 0.05 ms", "explicit", 5e-5)] + [
        (name, "implicit", s * 1e-3) for name, s in zip(implicit, args.steps_ms)]
    jobs = [(s, r) for s in scenarios for r in RECIPES]
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, integrator, step_s in configs:
            path = Path(tmp) / f"{name.replace(' ', '_')}.json"
            path.write_text(json.dumps({**base, "integrator": integrator, "timestep_s": step_s}))
            results.update({(name, job): r for job, r in zip(jobs, rate(path, jobs))})
            print(f"{name}: {len(jobs)} runs", file=sys.stderr)

    def delta(name: str, job) -> tuple[float, float]:
        (r0, p0, _), (r, pk, _) = results[("reference", job)], results[(name, job)]
        return r - r0, pk - p0

    for name in implicit + ["explicit 0.05 ms"]:
        d = [delta(name, job) for job in jobs]
        misses = sum(abs(dr) > BAR_R or abs(dp) > BAR_PEAK_DEG for dr, dp in d)
        print(f"- **{name}**: largest |ΔR| {max(abs(dr) for dr, _ in d):.4f}, largest |Δ peak head rotation| "
              f"{max(abs(dp) for _, dp in d):.2f}°; {misses} of {len(jobs)} runs miss |ΔR| ≤ {BAR_R} or "
              f"|Δ peak| ≤ {BAR_PEAK_DEG:g}°.")
    header = " | ".join(f"ΔR {n}" for n in implicit)
    peaks = " | ".join(f"Δ peak {n} (°)" for n in implicit)
    print(f"\n| scenario | recipe | R reference | {header} | ΔR explicit 0.05 ms | peak rotation reference (°) | {peaks} |")
    print("|---|---|---|" + "---|" * (2 * len(implicit) + 2))
    for job in jobs:
        r0, p0, _ = results[("reference", job)]
        dr = " | ".join(f"{delta(n, job)[0]:+.4f}" for n in implicit)
        dp = " | ".join(f"{delta(n, job)[1]:+.2f}" for n in implicit)
        recipe = "severity recipe" if job[1] == SEVERITY_RECIPE else job[1]
        print(f"| {job[0]} | {recipe} | {r0:.4f} | {dr} | {delta('explicit 0.05 ms', job)[0]:+.4f} | {p0:.2f} | {dp} |")

    steps = implicit + ["explicit 0.05 ms"]
    print(f"\nLargest relative difference of each injury criterion to the reference over the {len(jobs)} runs "
          f"(relative to the reference value, or to {FLOOR_SHARE:g} of its kind's largest in the run if more), "
          "with where it is:\n")
    print("| criterion | " + " | ".join(steps) + " |")
    print("|---|" + "---|" * len(steps))
    for label, key, sub in INJURY_KINDS:
        cells = []
        for name in steps:
            worst = max(
                (worst_injury_difference(results[("reference", job)][2], results[(name, job)][2], key, sub) + (job,)
                 for job in jobs),
                key=lambda w: w[0],
            )
            difference, element, (scenario, recipe) = worst
            recipe = "severity recipe" if recipe == SEVERITY_RECIPE else recipe
            where = f"{scenario} {recipe}" + (f", {element}" if element != key else "")
            cells.append(f"{100 * difference:.1f} % ({where})")
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
