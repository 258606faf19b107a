"""Calibrate neckgym's uncertain passive parameters against the NBDL runs and the PMHS cases.

Objective (`--objective matrix`, the default): half the NBDL objective below, half the mean ISO/TS
18571 overall R of the PMHS cases run passive (Stemper rear 2.6 m/s, Kang side, oblique and
frontal), over the parameters `--free` names; the ligaments of every case, and of the 7 g
lateral pulse with the reflex step, must stay below failure as below. Each level's range is
reported, not constrained (docs/validation.md). `--objective nbdl-severities` is the NBDL part
alone (the first stage of `make validation`). NBDL part: the ISO/TS 18571 overall rating R (mean
over the six NBDL head channels) of the recipe
chosen for each severity (data/validation/nbdl_severity_recipe.txt: one severity-scheduled spec,
three settings of level and timing), averaged over the severities; each severity counts its
mean corridor (the mean pulse against the runs' mean ± 1 SD) and the mean over its runs (each
run's own pulse against its own response) half each, maximised. One model for every scenario:
nothing is per scenario or per run. No case of the held-out family (data/validation/held_out.json:
two NBDL runs per severity and Stemper rear 1.8 m/s) is rated, in the objective or the
constraints. `--objective worst-volunteer` instead asks how high the lowest 15 g volunteer can go inside the same bounds and constraints (a ceiling study; its
result is written to data/validation/calibration_worst_volunteer.json and never adopted).

Parameters: the passive properties the literature leaves uncertain, and the maximum isometric
muscle stress (0.5-1.0 MPa in the published models), each kept inside bounds with a source
(PARAMETERS below).
Constraints: every candidate must also pass the static in-vitro checks of
tests/integration/passive_stiffness.rs (Moroney 1988 single levels, Panjabi 2001 whole spine, computed by
examples/passive_rom), keep the strength at T1 inside the range of tests/integration/muscles.rs
(`neckgym strength`), still run with every damper x 1.5 (a stability margin), and keep every
ligament below its dynamic failure force in every NBDL run and mean with 10 % in reserve (the volunteers were
not injured; the physiological constraint, whose range-of-motion half no candidate can
keep: docs/physiology.md). One that breaks a constraint is never chosen; one whose ligaments pass
the limit scores below every one that keeps it, lower the farther it passes, so the search can
start outside.

Search: deterministic coordinate search with step halving, in each parameter's bounds
normalised to [0, 1] (log scale for damping and time constants): from the prior, try ± step on
one parameter at a time, keep any improvement, halve the step when a sweep improves nothing,
stop below MIN_STEP. Candidate models come from studies.derive_model's build_model, are
written to a temporary JSON and rated in process by `neckgym.rate(..., model_path=...)` (the
`neckgym rate --json --model` report). The same inputs give the
same result (the simulator and the search are deterministic).

Writes data/validation/calibration_result.json (chosen values, bounds, constraints, objective
before and after, the per-run check and the whole trace); studies.derive_model reads
"chosen" from it.

Usage: cargo build --release --bin neckgym --example passive_rom && python -m studies.calibrate
[--objective matrix|nbdl-severities|worst-volunteer] [--start prior|chosen] [--neckgym PATH] [--out JSON]
then python -m studies.derive_model and cargo test --release (or all of it: make validation).
"""
import argparse
import json
import math
import subprocess
import tempfile
from pathlib import Path

import neckgym

from . import REPO, derive_model, fit_invitro
from .nbdl_cases import HELD_OUT, NBDL_RUNS, SEVERITY_RECIPE, cases
from .nbdl_cases import PMHS_CASES as MATRIX_PMHS_CASES

SCENARIO = "nbdl-15g-frontal"  # the damping margin's pulse
# Every case below leaves out the validation's held-out family (nbdl_cases.HELD_OUT), which only
# tests/integration/held_out.rs rates.
# --objective matrix: the PMHS cases (passive, as the specimens), and the 7 g lateral pulse with
# the literature's reflex step, whose ligaments must stay below failure too
PMHS_CASES = [s for s in MATRIX_PMHS_CASES if s not in HELD_OUT]
LATERAL_CHECK = ("lateral-7g", "reflex-step")
CONTROLLER = SEVERITY_RECIPE
NBDL_CASES = [name for _, name, _ in cases(held_out=False)]
# the calibration's own runs per severity (g): {8: ("1590", ...), ...}
CALIBRATION_RUNS = {g: tuple(r for r in runs if f"nbdl-{g}g-frontal-{r}" in NBDL_CASES) for g, runs in NBDL_RUNS.items()}
VOLUNTEERS = [f"nbdl-15g-frontal-{pid}" for pid in CALIBRATION_RUNS[15]]
# of the dynamic failure force; a candidate must keep TEST_MARGIN of it in reserve (90 %), as the
# in-vitro checks do, so that runs beyond the shared ones are not on the edge
LIGAMENT_LIMIT_PERCENT = 100.0
INITIAL_STEP = 0.25  # of the normalised range
# --objective worst-volunteer: the targets are R >= 0.65 on the mean corridor and >= 0.60 on every volunteer
TARGET_GAP = 0.65 - 0.60
MIN_STEP = 1.0 / 32

# Mattucci & Cronin 2015: failure force SD / mean of each lower cervical ligament (n = 14-25
# specimens); the smallest (PLL, 0.306) bounds one force scale common to every ligament, so
# each ligament stays within one SD of its mean.
_MEAN = json.loads(derive_model.CURVES.read_text())["ligaments"]
LIGAMENT_CV = min(v["failure_force_n_sd"] / v["failure_force_n_mean"] for v in _MEAN.values())

# name, lower, upper, log-scaled search, source of the bounds
PARAMETERS = [
    ("disc_translational_damping_n_s_per_m", 32.0, 2094.0, True,
     "Izambert et al. 2003 (Eur Spine J 12:562, doi:10.1007/s00586-003-0569-0): measured damping of human "
     "(lumbar) intervertebral discs in axial oscillation, 5-30 Hz, 32-2094 N·s/m; the larger lumbar disc makes "
     "the upper end a generous bound for a cervical disc, and its use on the shear axes is an extrapolation. "
     "(The earlier 1000 N·s/m upper bound, quoted for the de Jager 1996 / van der Horst 2002 MADYMO models, "
     "could not be verified in the sources searched and is no longer used.)"),
    ("disc_rotational_damping_nm_s_per_rad", 0.1, 1.5, True,
     "UNVERIFIED: no measured cervical motion-segment rotational damping was found in the sources searched; "
     "lower: the prior estimate; upper: 1.5 N·m·s/rad, the value quoted from memory for the de Jager 1996 / "
     "van der Horst 2002 MADYMO models, not confirmed against the originals"),
    ("disc_rotational_stiffness_scale", 0.8, 1.25, False,
     "the lower-disc stiffness is set to the Moroney 1988 mean; ±20-25 % stays inside Moroney's ±1 SD "
     "(5.55 ± 1.84 deg at 1.8 N·m, ±33 %), checked by tests/integration/passive_stiffness.rs"),
    ("ligament_force_scale", round(1.0 - LIGAMENT_CV, 3), round(1.0 + LIGAMENT_CV, 3), False,
     "Mattucci & Cronin 2015 specimen spread: ±1 SD of failure force of the least variable ligament "
     f"(PLL, SD/mean {LIGAMENT_CV:.3f})"),
    ("ligament_slack_scale", 0.5, 2.0, False,
     "no published range for the slack itself (0.5-2 mm, ESTIMATE: laxity through the neutral zone) was found. "
     "Upper 2x stays below the 3-fold (LF) and 5-fold (ALL) toe-region lengthening that Leahy et al. 2012 "
     "(PMC3517910) measured in whiplash-damaged ligaments and showed to give supra-physiologic ranges of motion; "
     "and the whole-spine flexion-extension ranges must stay within Panjabi et al. 2001 ±2 SD and single levels "
     "within Moroney 1988 (tests/integration/passive_stiffness.rs)"),
    ("ligament_relaxation_s", 0.5e-3, 3e-3, True,
     "ligament damping / linear stiffness: upper 3 ms keeps the viscous rise at impact rates (~0.3 m/s over "
     "~3 mm) near 30 %, well under the 2.7x dynamic/static failure ratio, and the explicit step "
     "stable (10 ms gave a limit cycle); lower 0.5 ms"),
    ("neck_slice_scale", 0.91, 1.09, False,
     "vertebra inertias (elliptic neck slices): 5th-95th percentile male neck circumference, "
     "ANSUR (Gordon et al. 1989) 379 ± 21 mm, i.e. 0.91-1.09 of the 50th percentile"),
    ("stop_stiffness_nm_per_rad", 300.0, 1000.0, True,
     "ESTIMATE, the end-of-range stop past each level's lateral and axial range (derive_model): two facet contacts "
     "of cartilage on bone, E·A/t = 10 MPa x 55 mm² / 0.7 mm, 21 mm off the midline, give ~700 N·m/rad; lower: a "
     "factor ~2 below for the cartilage's modulus and thickness; upper: the 0.5 ms implicit step holds its accuracy "
     "bars up to it (tests/integration/implicit.rs; at 3000 N·m/rad a 29.6 g random-excitation run diverged at C1, "
     "and Kang side missed |ΔR| ≤ 0.005)"),
    ("pe_rest_length_factor", 1.0, 1.2, False,
     "the muscles' passive (PE) rest length over their neutral CE length: 1.2 in the MADYMO set (the PE at rest up to "
     "the CE optimum); 1.0 in the FE study's passive law (strain from the initial length) and in "
     "the OpenSim necks the geometry comes from, whose fibres sit near their optimal length in the neutral posture "
     "(Vasavada et al. 1998): muscle tissue with no tone loads from the neutral posture on"),
    ("muscle_stress_scale", 0.5, 1.0, False,
     "maximum isometric muscle stress sigma_max 0.5-1.0 MPa (1.0 MPa in the MADYMO parameter set, "
     "0.5 MPa in one FE study), relative to the 1.0 MPa at which the Fmax scales meet the Happee & Thunnissen "
     "target; the strength at T1 must also stay inside the range of tests/integration/muscles.rs"),
]


# In-vitro constraints, the criteria of tests/integration/passive_stiffness.rs, checked on every candidate with
# examples/passive_rom (ligamentous spine, pure head moments); TEST_MARGIN of each tolerance is
# kept in reserve so the tests do not sit on their edge. A candidate outside is never chosen.
_MORONEY, _PANJABI = fit_invitro.INVITRO["moroney_1988"], fit_invitro.INVITRO["panjabi_2001"]
MORONEY_1988 = {"flexion": tuple(_MORONEY["flexion_deg"]), "extension": tuple(_MORONEY["extension_deg"])}  # deg at 1.8 N·m
MORONEY_LEVELS = derive_model.MORONEY_LEVELS
PANJABI_2001 = {level: tuple(v) for level, v in _PANJABI["flexion_extension_deg"].items()}  # flexion+extension at ±1.5 N·m
PANJABI_TOTAL = tuple(_PANJABI["flexion_extension_total_deg"])
TEST_MARGIN = 0.9


# tests/integration/muscles.rs: maximum isometric moments at T1 (N·m) between measured humans (52 ± 11 extension,
# 30 ± 5 flexion) and the Happee & Thunnissen model target (100, 44)
STRENGTH_RANGE_NM = {"flexion_nm": (25.0, 50.0), "extension_nm": (40.0, 110.0)}
EXTENSION_FLEXION_RATIO = (1.3, 2.5)
# a stability margin: the candidate with every damper x DAMPING_MARGIN must still run (the explicit
# step is damping-limited, c·dt/m < 2, and a user may run the model with it; the default implicit
# step is not)
DAMPING_MARGIN = 1.5
MARGIN_CONTROLLERS = ("reflex-step", "fixed-onset")


def strength_violations(s):
    """The tests/integration/muscles.rs strength criteria that `s` (neckgym strength --json) breaks."""
    bad = [f"{k} {s[k]:.1f} outside {lo}-{hi}" for k, (lo, hi) in STRENGTH_RANGE_NM.items() if not lo <= s[k] <= hi]
    ratio = s["extension_nm"] / s["flexion_nm"]
    if not EXTENSION_FLEXION_RATIO[0] <= ratio <= EXTENSION_FLEXION_RATIO[1]:
        bad.append(f"extension/flexion {ratio:.2f} outside {EXTENSION_FLEXION_RATIO}")
    return bad


def with_damping_margin(model):
    """`model` with every damper (bushings, ligaments, facets) scaled by DAMPING_MARGIN."""
    for b in model["bushings"]:
        for key in ("translational_damping_n_s_per_m", "rotational_damping_nm_s_per_rad"):
            b[key] = [c * DAMPING_MARGIN for c in b[key]]
    for element in model["ligaments"] + model["facets"]:
        element["damping_n_s_per_m"] *= DAMPING_MARGIN
    return model


def in_vitro_violations(rom):
    """The tests/integration/passive_stiffness.rs criteria that static rotations `rom` (from passive_rom) break."""
    bad = []

    def within(label, value, mean, tol):
        if abs(value - mean) > TEST_MARGIN * tol:
            bad.append(f"{label} {value:.2f} vs {mean} ± {tol:.2f}")

    flex, ext = rom["1.8"], rom["-1.8"]
    def mean_of(r, sign):
        return sum(sign * r[level] for level in MORONEY_LEVELS) / len(MORONEY_LEVELS)

    within("Moroney flexion mean", mean_of(flex, 1), *MORONEY_1988["flexion"])
    within("Moroney extension mean", mean_of(ext, -1), *MORONEY_1988["extension"])
    for level in MORONEY_LEVELS:
        within(f"Moroney {level} flexion", flex[level], MORONEY_1988["flexion"][0], 2 * MORONEY_1988["flexion"][1])
        within(f"Moroney {level} extension", -ext[level], MORONEY_1988["extension"][0], 2 * MORONEY_1988["extension"][1])
    total = 0.0
    for level, (mean, sd) in PANJABI_2001.items():
        rng = rom["1.5"][level] - rom["-1.5"][level]
        total += rng
        within(f"Panjabi {level}", rng, mean, 2 * sd)
    within("Panjabi C0-C7", total, PANJABI_TOTAL[0], 2 * PANJABI_TOTAL[1])
    for axis, label, table in (("x", "lateral bending", fit_invitro.LATERAL_DEG), ("z", "axial rotation", fit_invitro.AXIAL_DEG)):
        for level, (mean, sd) in table.items():
            within(f"Panjabi {level} {label}", rom[f"{axis} 1.5"][level] - rom[f"{axis} -1.5"][level], mean, sd)
    return bad


def to_unit(name, value):
    _, lo, hi, log, _ = next(p for p in PARAMETERS if p[0] == name)
    value = min(max(value, lo), hi)
    return (math.log(value / lo) / math.log(hi / lo)) if log else (value - lo) / (hi - lo)


def from_unit(name, u):
    _, lo, hi, log, _ = next(p for p in PARAMETERS if p[0] == name)
    u = min(max(u, 0.0), 1.0)
    return lo * (hi / lo) ** u if log else lo + u * (hi - lo)


def prior_point():
    """The prior, clipped into the bounds (None means the prior's per-axis default)."""
    prior = dict(derive_model.PRIOR)
    prior["disc_translational_damping_n_s_per_m"] = 150.0
    return {name: prior[name] for name, *_ in PARAMETERS}


class Rater:
    """Rates candidate parameter sets (in process, and the strength and in-vitro checks with the CLI
    and examples/passive_rom); remembers every evaluation."""

    def __init__(self, cli, passive_rom, workdir, objective_name="nbdl-severities"):
        self.cli, self.passive_rom, self.workdir = cli, passive_rom, Path(workdir)
        self.objective_name = objective_name
        self.trace, self.cache = [], {}

    def write(self, params, damping_margin=False):
        model = derive_model.build_model(derive_model.DEFAULT_IN, params)
        path = self.workdir / ("candidate_margin.json" if damping_margin else "candidate.json")
        path.write_text(json.dumps(with_damping_margin(model) if damping_margin else model))
        return path

    def static_violations(self, model):
        """The constraints a candidate model file breaks before any run: in-vitro stiffness, strength,
        stability margin."""
        run = subprocess.run([self.passive_rom, str(model)], capture_output=True, text=True)
        if run.returncode != 0:
            # the static relaxation diverged: never chosen
            return ["passive_rom failed: the static relaxation diverged"]
        bad = in_vitro_violations(json.loads(run.stdout))
        run = subprocess.run([self.cli, "strength", "--json", "--model", str(model)], capture_output=True, text=True, check=True)
        bad += strength_violations(json.loads(run.stdout))
        return bad

    def margin_violations(self, params):
        margin = str(self.write(params, damping_margin=True))
        return [f"diverges with every damper x {DAMPING_MARGIN} ({c})"
                for c in MARGIN_CONTROLLERS if self.rate_file(margin, SCENARIO, c) is None]

    def rate_file(self, model, scenario, controller):
        return self.rate_cases(model, [scenario], controller)[scenario]

    def rate_cases(self, model, cases, controller=CONTROLLER):
        """Each case's rating under the model file `model`, in parallel; None for a run that
        diverged, and for every case of an invalid model: never chosen."""
        try:
            results = neckgym.rate([(s, controller) for s in cases], model_path=model)
        except ValueError:
            return dict.fromkeys(cases)
        return {s: None if "error" in r else r for s, r in zip(cases, results)}

    def value(self, model):
        """(objective, ligament violations) of a candidate model file. A candidate whose ligaments pass
        the limit scores below every one that keeps it, -1 less its worst excess (in units of 100 %), so
        that the search can walk from an infeasible start towards the limit."""
        if self.objective_name == "worst-volunteer":
            mean = self.rate_file(model, SCENARIO, CONTROLLER)
            if mean is None:
                return float("-inf"), []
            worst = mean["overall"] - TARGET_GAP
            for result in self.rate_cases(model, VOLUNTEERS).values():
                worst = min(worst, result["overall"] if result else float("-inf"))
            return worst, []
        ratings = self.rate_cases(model, NBDL_CASES)
        if self.objective_name == "matrix":
            ratings.update(self.rate_cases(model, PMHS_CASES, "passive"))
            ratings.update({LATERAL_CHECK[0]: self.rate_file(model, *LATERAL_CHECK)})
        if any(r is None for r in ratings.values()):
            return float("-inf"), ["a run diverged"]
        per_severity = []
        for g, runs in CALIBRATION_RUNS.items():
            own = [ratings[f"nbdl-{g}g-frontal-{r}"]["overall"] for r in runs]
            per_severity.append(0.5 * ratings[f"nbdl-{g}g-frontal"]["overall"] + 0.5 * sum(own) / len(own))
        limit = TEST_MARGIN * LIGAMENT_LIMIT_PERCENT
        worst = {s: r["injury"]["ligament_worst"] for s, r in ratings.items()}
        bad = [f"{s}: {name} at {pct:.0f} % of failure" for s, (name, pct) in worst.items() if pct > limit]
        excess = max([pct - limit for _, pct in worst.values()] + [0.0])
        nbdl = sum(per_severity) / len(per_severity)
        if bad:
            return -1.0 - excess / 100, bad
        if self.objective_name == "matrix":
            pmhs = sum(ratings[s]["overall"] for s in PMHS_CASES) / len(PMHS_CASES)
            return 0.5 * nbdl + 0.5 * pmhs, []
        return nbdl, []

    def objective(self, params):
        key = tuple(round(params[n], 12) for n, *_ in PARAMETERS)
        if key not in self.cache:
            model = self.write(params)
            violations = self.static_violations(model)
            value = float("-inf")
            if not violations:
                value, violations = self.value(model)
                if not violations:
                    violations = self.margin_violations(params)
                    value = float("-inf") if violations else value
            self.cache[key] = value
            entry = {"params": {n: round(params[n], 6) for n, *_ in PARAMETERS}, "objective": round(value, 6)}
            if violations:
                entry["violations"] = violations
            self.trace.append(entry)
        return self.cache[key]

    def violations(self, params):
        model = self.write(params)
        return self.static_violations(model) + self.value(model)[1] + self.margin_violations(params)


def coordinate_search(rater, start, free):
    point, best = dict(start), rater.objective(start)
    step = INITIAL_STEP
    while step >= MIN_STEP:
        improved = False
        for name in free:
            for sign in (+1, -1):
                trial = dict(point)
                trial[name] = from_unit(name, to_unit(name, point[name]) + sign * step)
                if trial[name] == point[name]:
                    continue
                value = rater.objective(trial)
                if value > best + 1e-6:
                    point, best, improved = trial, value, True
                    break
        print(f"step {step:.4f}: objective {best:.4f} after {len(rater.trace)} evaluations", flush=True)
        if not improved:
            step /= 2
    return point, best


def summary(rater, params):
    """Overall R of passive and the severity recipe on every NBDL mean and run, and of passive on
    every PMHS case."""
    model, out = rater.write(params), {}
    for controller, label in (("passive", "passive"), (CONTROLLER, "severity recipe")):
        for scenario, r in rater.rate_cases(model, NBDL_CASES, controller).items():
            out.setdefault(scenario, {})[label] = round(r["overall"], 4) if r else None
    for scenario, r in rater.rate_cases(model, PMHS_CASES, "passive").items():
        out[scenario] = {"passive": round(r["overall"], 4) if r else None}
    return out


OBJECTIVES = {
    "nbdl-severities": "ISO/TS 18571 overall R of the recipe chosen for each severity (data/validation/nbdl_severity_recipe.txt) "
                       "on the NBDL 8, 12 and 15 g frontal runs: per severity half its mean corridor (mean pulse, mean ± 1 SD) "
                       "and half the mean over its runs (each run's own pulse and response), averaged over the severities, maximised",
    "matrix": "half the nbdl-severities objective and half the mean ISO/TS 18571 overall R of the PMHS cases, passive "
              f"({', '.join(PMHS_CASES)}), over the parameters `--free` names (the others held at the start)",
    "worst-volunteer": "the smaller of the lowest ISO/TS 18571 overall R of the severity recipe over the five 15 g volunteers' "
                       f"own pulses and responses and the R on {SCENARIO} minus {TARGET_GAP:.2f}, maximised (it reaches 0.60 "
                       "exactly when both targets are met: R >= 0.65 on the mean corridor, >= 0.60 on every volunteer); "
                       "a ceiling study, not adopted",
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--neckgym", default=str(REPO / "target" / "release" / "neckgym"))
    parser.add_argument("--passive-rom", default=str(REPO / "target" / "release" / "examples" / "passive_rom"))
    parser.add_argument("--objective", choices=sorted(OBJECTIVES), default="matrix",
                        help="matrix: the calibration, over NBDL and the PMHS cases; nbdl-severities: over NBDL alone "
                             "(the first stage of make validation); worst-volunteer: how high the lowest 15 g volunteer can go")
    parser.add_argument("--start", choices=("prior", "chosen"), default="prior",
                        help="start from the prior or from the chosen values of data/validation/calibration_result.json")
    parser.add_argument("--free", help="comma-separated parameters to search (default: all); the others stay at the start")
    parser.add_argument("--out", help="result JSON (default: data/validation/calibration_result.json for matrix and nbdl-severities, "
                                      "data/validation/calibration_worst_volunteer.json for worst-volunteer)")
    args = parser.parse_args()
    out = Path(args.out or (derive_model.CALIBRATION_RESULT if args.objective != "worst-volunteer"
                            else REPO / "data" / "validation" / "calibration_worst_volunteer.json"))
    with tempfile.TemporaryDirectory() as tmp:
        rater = Rater(args.neckgym, args.passive_rom, tmp, args.objective)
        prior = prior_point()
        start = prior if args.start == "prior" else {n: derive_model.calibrated()[n] for n, *_ in PARAMETERS}
        start_value = rater.objective(start)
        print(f"{args.start}: objective {start_value:.4f}", flush=True)
        free = args.free.split(",") if args.free else [n for n, *_ in PARAMETERS]
        unknown = sorted(set(free) - {n for n, *_ in PARAMETERS})
        if unknown:
            raise SystemExit(f"--free: no parameter {', '.join(unknown)}; the parameters are {', '.join(n for n, *_ in PARAMETERS)}")
        chosen, best = coordinate_search(rater, start, free)
        result = {
            "objective": OBJECTIVES[args.objective],
            "search": f"coordinate search on normalised bounds, step {INITIAL_STEP} halved to {MIN_STEP}, from the {args.start}, "
                      f"over {', '.join(free)}",
            "constraints": "Moroney 1988 and Panjabi 2001 in-vitro rotations (tests/integration/passive_stiffness.rs); strength at T1 "
                           + ", ".join(f"{k.removesuffix('_nm')} {lo:g}-{hi:g} N·m" for k, (lo, hi) in STRENGTH_RANGE_NM.items())
                           + ", extension/flexion {:g}-{:g} (tests/integration/muscles.rs); ".format(*EXTENSION_FLEXION_RATIO)
                           + f"stable with every damper x {DAMPING_MARGIN} under {' and '.join(MARGIN_CONTROLLERS)} (15 g mean pulse); "
                           + f"every ligament below {TEST_MARGIN * LIGAMENT_LIMIT_PERCENT:g} % of its dynamic failure force in every NBDL "
                           "run and mean (severity recipe)"
                           + (f", every PMHS case and {LATERAL_CHECK[0]} ({LATERAL_CHECK[1]})" if args.objective == "matrix" else ""),
            "bounds": {n: {"lower": lo, "upper": hi, "log_scale": log, "source": src} for n, lo, hi, log, src in PARAMETERS},
            "prior": prior,
            "start": start,
            "chosen": {n: round(v, 6) for n, v in chosen.items()},
            "objective_start": round(start_value, 6),
            "objective_chosen": round(best, 6),
            "timestep_s": derive_model.TIMESTEP_S,
            "violations_prior": rater.violations(prior),
            "evaluations": len(rater.trace),
            "check_overall_r": {"prior": summary(rater, prior), "chosen": summary(rater, chosen)},
            "trace": rater.trace,
        }
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"objective {start_value:.4f} -> {best:.4f} in {len(rater.trace)} evaluations; wrote {out}")
    for n, v in result["chosen"].items():
        print(f"  {n}: {start[n]} -> {v}")


if __name__ == "__main__":
    main()
