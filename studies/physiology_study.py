"""Can the lower neck stay within its physiological range in the NBDL runs?

The physiological constraint: in every NBDL run (8, 12 and 15 g), with the recipe chosen for
its severity (data/validation/nbdl_severity_recipe.txt), no ligament passes its dynamic failure
force and no level passes 150 % of its White & Panjabi flexion-extension range. This study
applies each candidate model change to the shipped model, rates all 21 runs and the three mean
corridors with that recipe, and reports the worst ligament and level, the ratings, the strength at T1 and the C7-T1 rotation history on the 15 g mean.

Each candidate is a change to the derived model (studies.derive_model) written to a
temporary model file, rated in process (`neckgym.rate(..., model_path=...)`) and run by the CLI
(`neckgym simulate/strength --model`); the shipped model is never modified. Writes
docs/physiology.md and docs/figures/physiology/*.png.

Usage: cargo build --release && python -m studies.physiology_study [--neckgym PATH]
(or `make physiology-study`, about a minute on 2 cores). Needs numpy and matplotlib.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import neckgym  # noqa: E402

from . import REPO, derive_model, iv_nic_table  # noqa: E402
from .nbdl_cases import NBDL_RUNS as RUNS, ROM_FE_DEG, SEVERITY_RECIPE as RECIPE, cases  # noqa: E402
from .validation_matrix import parse_table, worst  # noqa: E402

DOC = REPO / "docs" / "physiology.md"
FIGS = REPO / "docs" / "figures" / "physiology"
ROM_LIMIT_PERCENT = 150.0
LIGAMENT_LIMIT_PERCENT = 100.0
# tests/integration/muscles.rs: the strength range every calibrated model keeps (N·m)
EXTENSION_RANGE_NM = (40.0, 110.0)
# the deep lower-neck extensors of the Mortensen set: thorax to C3-C5
DEEP_LOWER = {"semi_cerv_c3thx", "splen_cerv_c3thx", "longissi_cerv_c4thx", "iliocost_cerv_c5rib"}

# The model before the strength-scale and neck-mass changes (commit 16db189): calibrated on the
# 15 g mean with reflex-step. Its candidate (the first row) is named for what it was.
BEFORE_PHYSIOLOGY_FIT = {"disc_translational_damping_n_s_per_m": 1213.401727, "disc_rotational_damping_nm_s_per_rad": 0.762199,
                         "disc_rotational_stiffness_scale": 0.8, "ligament_force_scale": 0.694, "ligament_slack_scale": 1.84375,
                         "ligament_relaxation_s": 0.00274, "neck_slice_scale": 1.09, "muscle_stress_scale": 0.90625}
BEFORE_NAME = "T1 strength scale on every muscle, Mortensen masses"


def base_name(name):
    return name[:-2] if name.endswith("_L") else name


def crosses_c7_t1(mu):
    return any(p["body"] == "T1" for p in mu["path"])


def inserts_on_head(mu):
    return any(p["body"] == "head" for p in mu["path"])


def role(mu):
    """A muscle's sagittal role as src/model/mod.rs classifies it (for one that crosses C7/T1,
    derive_model.role_at_t1; otherwise about the joint above its lowest body)."""
    order = ["T1", "C7", "C6", "C5", "C4", "C3", "C2", "C1", "head"]
    lowest = min((p["body"] for p in mu["path"]), key=order.index)
    path = [(p["body"], p["point_m"]) for p in mu["path"]]
    if lowest == "T1":
        return derive_model.role_at_t1(path)
    joint = CENTRES[lowest]
    shifted = [("T1" if b == lowest else b, [x - c for x, c in zip(pt, joint)]) for b, pt in path]
    return derive_model.role_at_t1(shifted)


CENTRES = {}  # the joint centre above each body (m), filled from the model by role_scale_everywhere


def scale_extensors(model, factor, select):
    for mu in model["muscles"]:
        if role(mu) == "extensors" and select(mu):
            mu["max_isometric_force_n"] *= factor
    return model


def role_scale_everywhere(model):
    """As before (commit 16db189): the T1 strength scale on every muscle by its role, not only on
    those that cross C7/T1 (the skull extensors then had 2.7 times the data's force)."""
    CENTRES.update({b["lower"]: b["centre_m"] for b in model["bushings"]})
    for mu in model["muscles"]:
        if not crosses_c7_t1(mu):
            mu["max_isometric_force_n"] *= derive_model.MUSCLE_FORCE_SCALE[role(mu)]
    return model


def mortensen_masses(model):
    """As before (commit 16db189): the Mortensen C1-C7 masses (3.42 kg), on the explicit 0.1 ms step."""
    src = derive_model.read_rows(derive_model.DEFAULT_IN / "mortensen2018_bodies.csv")
    f = 1.0 / derive_model.neck_mass_scale(src)
    for b in model["bodies"]:
        if b["name"] not in ("T1", "head"):
            b["mass_kg"] *= f
            b["inertia_kg_m2"] = [x * f for x in b["inertia_kg_m2"]]
    model["integrator"], model["timestep_s"] = "explicit", 1e-4
    return model


def capacity_moved_down(model):
    """Per-level extensor capacity: the thorax-to-cervical extensors x 1.5, the thorax-to-skull
    ones x 0.3, at about the same extension strength at T1."""
    CENTRES.update({b["lower"]: b["centre_m"] for b in model["bushings"]})
    scale_extensors(model, 1.5, lambda mu: crosses_c7_t1(mu) and not inserts_on_head(mu))
    return scale_extensors(model, 0.3, lambda mu: crosses_c7_t1(mu) and inserts_on_head(mu))


def deep_lower_neck(factor):
    def change(model):
        CENTRES.update({b["lower"]: b["centre_m"] for b in model["bushings"]})
        return scale_extensors(model, factor, lambda mu: base_name(mu["name"]) in DEEP_LOWER)
    return change


def upper_extension_stop(model):
    """The anterior atlanto-occipital and atlanto-axial membranes taut from neutral: C0-C1 and
    C1-C2 extension stiffens from the first degree, a stand-in for bony contact."""
    for lig in model["ligaments"]:
        if lig["kind"] in ("AAOM", "AAAM"):
            lig["slack_length_m"] = round(float(np.linalg.norm(np.subtract(lig["point_a_m"], lig["point_b_m"]))), 7)
    return model


def stiffer_lower_discs(factor, levels=("C7_T1", "C6_C7", "C5_C6", "C4_C5")):
    def change(model):
        for b in model["bushings"]:
            if b["name"] in levels:
                b["rotational_stiffness_nm_per_rad"] = [k * factor for k in b["rotational_stiffness_nm_per_rad"]]
        return model
    return change


# Multifidus cervicis, per side (cm² PCSA, origin -> insertion): van der Horst 2002 (thesis, the
# curved-muscle MADYMO model's set), as tabulated in the AnyBody Managed Model Repository's neck
# (github.com/AnyBody/ammr); the slips' lines agree with that model's muscle table (its Table A.1).
# Fmax = PCSA x sigma_max (1.0 MPa, the MADYMO set). Geometry (ESTIMATE): from the lower vertebra's articular
# process (21 mm lateral, 16 mm behind its joint centre, as the capsules attach) to the upper
# one's spinous process (40 mm behind, as the interspinous ligament), via points on every
# vertebra between; T2-T4 move with T1, 22 mm apart below C7/T1.
MULTIFIDUS_CM2 = [("C5", "C2", 0.15), ("C6", "C2", 0.15), ("C6", "C3", 0.15), ("C7", "C3", 0.15), ("C7", "C4", 0.15),
                  ("T1", "C4", 0.15), ("T1", "C5", 0.20), ("T2", "C5", 0.20), ("T2", "C6", 0.40), ("T3", "C6", 0.40),
                  ("T3", "C7", 1.10), ("T4", "C7", 1.30)]
SIGMA_MAX_N_PER_CM2 = 100.0
MULTIFIDUS_TENDON_FRACTION = 0.2  # of the neutral path length (ESTIMATE: a fleshy muscle)
SPINE = ["T4", "T3", "T2", "T1", "C7", "C6", "C5", "C4", "C3", "C2"]


def with_multifidus(model):
    """The 24 multifidus slips (MULTIFIDUS_CM2, both sides) added to `model`."""
    below = {b["upper"]: b["centre_m"] for b in model["bushings"]}

    def articular(v, side):
        if v.startswith("T"):
            n = int(v[1:])
            return [-0.016 - 0.005 * (n - 1), 0.021 * side, -0.010 - 0.022 * (n - 1)]
        c = below[v]
        return [c[0] - 0.016, 0.021 * side, c[2] + 0.004]

    def spinous(v):
        c = below[v]
        return [c[0] - 0.040, 0.0, c[2] + 0.006]

    for lower, upper, pcsa in MULTIFIDUS_CM2:
        for side, suffix in ((-1, ""), (1, "_L")):
            a, b = articular(lower, side), spinous(upper)
            path = [{"body": "T1" if lower.startswith("T") else lower, "point_m": a}]
            for v in SPINE[SPINE.index(lower) + 1:SPINE.index(upper)]:
                if not v.startswith("T"):
                    t = (below[v][2] + 0.006 - a[2]) / (b[2] - a[2])
                    path.append({"body": v, "point_m": [a[k] + t * (b[k] - a[k]) for k in range(3)]})
            path.append({"body": upper, "point_m": b})
            length = sum(float(np.linalg.norm(np.subtract(p["point_m"], q["point_m"]))) for p, q in zip(path, path[1:]))
            model["muscles"].append({
                "name": f"multifidus_{lower}_{upper}{suffix}", "side": "right" if side < 0 else "left",
                "max_isometric_force_n": pcsa * SIGMA_MAX_N_PER_CM2,
                "optimal_fiber_length_m": (1 - MULTIFIDUS_TENDON_FRACTION) * length,
                "tendon_slack_length_m": MULTIFIDUS_TENDON_FRACTION * length, "path": path})
    return model


STIFF_PASSIVE = {"disc_rotational_stiffness_scale": 1.25, "ligament_force_scale": 1.306, "ligament_slack_scale": 0.5}


@dataclass
class Candidate:
    name: str
    change: str  # what it changes, and why it is a candidate
    bounds: str  # inside the cited bounds, or how far outside
    params: dict = field(default_factory=dict)  # calibrated passive parameters overridden
    edits: tuple[Callable, ...] = ()
    controller: str | None = None  # None: the severity recipe

    base: dict | None = None  # the passive parameters edited (None: the calibrated ones)

    def model(self):
        params = dict(self.base or derive_model.calibrated(), **self.params)
        # the role scales folded into the forces, so an edit can change one muscle's force
        model = derive_model.build_model(params=params)
        stress = model["muscle_force_scale"]["extensors"]
        for mu in model["muscles"]:
            mu["max_isometric_force_n"] *= stress
        model["muscle_force_scale"] = {"flexors": 1.0, "extensors": 1.0}
        for edit in self.edits:
            model = edit(model)
        return model


BEFORE = dict(base=BEFORE_PHYSIOLOGY_FIT)
CANDIDATES = [
    Candidate(BEFORE_NAME, "the model of commit 16db189: T1 strength scale on every muscle, Mortensen neck masses, "
              "calibrated on the 15 g mean with reflex-step, explicit 0.1 ms step", "inside",
              edits=(role_scale_everywhere, mortensen_masses), **BEFORE),
    Candidate("+ T1 strength scale only where it is measured", "the role scale that brings extension at T1 to 100 N·m "
              "only on the muscles that cross C7-T1; the upper-neck extensors keep the data's force (clue (a): the skull "
              "extensors held the upper levels in extension)", "inside (T1 strength unchanged)",
              edits=(mortensen_masses,), **BEFORE),
    Candidate("+ lighter neck (de Leva 1996)", "C1-C7 masses and inertias x 0.41: head and neck 6.94 % of a 78 kg male "
              "(implicit step: the explicit 0.1 ms step diverges with vertebrae this light)", "inside", **BEFORE),
    Candidate("shipped model", "+ the calibration over the 8, 12 and 15 g runs with every ligament below failure "
              "(studies.calibrate)", "inside"),
    Candidate("shipped, stiffest passive tissues", "lower discs x 1.25 in rotation, ligament forces x 1.306, slack x 0.5: "
              "every passive parameter at its stiff bound", "inside (at the bounds)", params=STIFF_PASSIVE),
    Candidate("shipped, extensor capacity moved down the neck", "the thorax-to-cervical extensors x 1.5, the "
              "thorax-to-skull ones x 0.3 (per-level distribution of extensor capacity)", "inside (T1 strength within range)",
              edits=(capacity_moved_down,)),
    Candidate("shipped, deep lower-neck extensors x 2", "semispinalis, splenius, longissimus and iliocostalis cervicis "
              "(the Mortensen set's deep thorax-to-C3..C5 muscles) at twice their force", "outside: T1 extension above 110 N·m",
              edits=(deep_lower_neck(2.0),)),
    Candidate("shipped, upper-cervical extension stop", "anterior atlanto-occipital and atlanto-axial membranes taut from "
              "neutral, a stand-in for bony contact limiting C0-C1 and C1-C2 extension", "estimate (no cited stop angle)",
              edits=(upper_extension_stop,)),
    Candidate("shipped, muscle tone 20 %, no reflex", "every muscle at 20 % from t = 0 (fixed-onset:level=0.2,onset_ms=0): "
              "a baseline tone, alone", "inside", controller="fixed-onset:level=0.2,onset_ms=0"),
    Candidate("shipped, + multifidus", "the 24 multifidus cervicis slips of van der Horst 2002 (0.15-1.3 cm² PCSA each, "
              "C5->C2 down to T4->C7, 4.5 cm² a side, sigma_max 1.0 MPa), recruited with the other extensors by the recipe: "
              "the segmental muscles the mechanism below points to", "outside: T1 extension above 110 N·m (the Fmax scales "
              "are not refitted)", edits=(with_multifidus,)),
    Candidate("shipped, C4-T1 discs x 10 in rotation", "what it would take: 10 times the in-vitro rotational stiffness "
              "of the four lowest discs", "far outside: Moroney 1988 ±1 SD is ±33 %", edits=(stiffer_lower_discs(10.0),)),
    Candidate("shipped, C4-T1 discs x 40 in rotation", "as above, 40 times", "far outside", edits=(stiffer_lower_discs(40.0),)),
]


class Cli:
    """Ratings in process (neckgym.rate: the `neckgym rate --json` report, in parallel); strength
    and response tables from the CLI, which alone gives them."""

    def __init__(self, exe):
        self.exe = exe

    def run(self, *args):
        out = subprocess.run([self.exe, *args], capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"neckgym {' '.join(args)}: {out.stderr.strip()}")
        return out.stdout

    def rate_all(self, model, scenarios, controller):
        """Each scenario's rating with `controller` under the model file `model`."""
        results = neckgym.rate([(s, controller) for s in scenarios], model_path=model)
        failed = [r for r in results if "error" in r]
        if failed:
            raise RuntimeError(f"{failed[0]['scenario']} with {controller}: {failed[0]['error']}")
        return results

    def simulate(self, model, scenario, controller):
        text = self.run("simulate", "--scenario", scenario, "--controller", controller, "--out", "-", "--model", model)
        return parse_table(text.splitlines())


def evaluate(cli, candidate, workdir):
    path = str(Path(workdir) / "model.json")
    Path(path).write_text(json.dumps(candidate.model()))
    controller = candidate.controller or RECIPE
    jobs = list(cases())
    ratings = cli.rate_all(path, [name for _, name, _ in jobs], controller)
    strength = json.loads(cli.run("strength", "--json", "--model", path))
    table = cli.simulate(path, "nbdl-15g-frontal", controller)
    result = {"strength": strength, "runs": {}, "c7_t1": table["level_C7_T1_y_rot_deg"], "time_ms": table["time_ms"],
              "levels": {lv: (table[f"level_{lv}_y_rot_deg"].max(), table[f"level_{lv}_y_rot_deg"].min()) for lv in ROM_FE_DEG}}
    for (g, name, is_mean), r in zip(jobs, ratings):
        lig, rom = worst(r)
        result["runs"][name] = {"g": g, "mean": is_mean, "R": r["overall"], "lig": lig, "rom": rom}
    return result


def summarise(res):
    rows = res["runs"].values()
    out = {}
    for g in RUNS:
        own = [r for r in rows if r["g"] == g]
        out[g] = {"mean_R": next(r["R"] for r in own if r["mean"]),
                  "runs_ok": sum(r["R"] >= 0.60 for r in own if not r["mean"]), "n": sum(not r["mean"] for r in own),
                  "lig": max((r["lig"] for r in own), key=lambda kv: kv[1]),
                  "rom": max((r["rom"] for r in own), key=lambda kv: kv[1])}
    out["held"] = sum(r["lig"][1] <= LIGAMENT_LIMIT_PERCENT and r["rom"][1] <= ROM_LIMIT_PERCENT for r in rows if not r["mean"])
    return out


def figures(results):
    FIGS.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for k, (name, res) in enumerate(results.items()):
        if name in (BEFORE_NAME, "+ T1 strength scale only where it is measured", "+ lighter neck (de Leva 1996)",
                    "shipped model", "shipped, stiffest passive tissues", "shipped, muscle tone 20 %, no reflex",
                    "shipped, C4-T1 discs x 40 in rotation"):
            ax.plot(res["time_ms"], res["c7_t1"], lw=1.6 if name == "shipped model" else 1.0,
                    color="k" if name == "shipped model" else None, label=name)
    ax.axhline(ROM_LIMIT_PERCENT / 100 * ROM_FE_DEG["C7_T1"], color="C3", ls="--", lw=1, label=f"150 % of the {ROM_FE_DEG['C7_T1']:g}° range")
    ax.axvline(100, color="0.5", ls=":", lw=1)
    ax.set_xlabel("time (ms)", fontsize=8)
    ax.set_ylabel("C7–T1 flexion (deg)", fontsize=8)
    ax.set_title("NBDL 15 g mean pulse, recipe of its severity: C7–T1 rotation", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(FIGS / "c7_t1_rotation.png", dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.6))
    names = [BEFORE_NAME, "shipped model", "shipped, C4-T1 discs x 10 in rotation", "shipped, C4-T1 discs x 40 in rotation"]
    x = np.arange(len(ROM_FE_DEG))
    for k, name in enumerate(names):
        lv = results[name]["levels"]
        pct = [100 * (lv[level][0] - lv[level][1]) / ROM_FE_DEG[level] for level in ROM_FE_DEG]
        ax.bar(x + (k - 1.5) * 0.2, pct, 0.19, label=name)
    ax.axhline(ROM_LIMIT_PERCENT, color="C3", ls="--", lw=1, label="150 %")
    ax.set_xticks(x, [level.replace("_", "–") for level in ROM_FE_DEG], fontsize=8)
    ax.set_ylabel("% of flexion-extension range", fontsize=8)
    ax.set_title("NBDL 15 g mean pulse: each level's rotation span against its range", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(FIGS / "level_rom.png", dpi=100)
    plt.close(fig)


def write_doc(results):
    s = {name: summarise(res) for name, res in results.items()}
    base = results["shipped model"]
    L = []
    add = L.append
    add("# The lower neck against its physiological range\n")
    add("*Generated by `python -m studies.physiology_study`; regenerate with `make physiology-study` (about a minute). "
        "Do not edit by hand.*\n")
    add("**The constraint.** In every NBDL run (8 at 8 g, 8 at 12 g, 5 at 15 g), with the recipe chosen for its "
        "severity (`data/validation/nbdl_severity_recipe.txt`), no ligament passes its dynamic failure force "
        "(2.7 × static) and no level passes 150 % of its White & Panjabi flexion-extension range "
        "(`(max flexion − max extension) / range`).\n")
    before, shipped = s[BEFORE_NAME], s["shipped model"]

    def worst_of(v, key):
        return max(v[g][key][1] for g in RUNS)

    def lig_held(name):
        return sum(r["lig"][1] <= LIGAMENT_LIMIT_PERCENT for r in results[name]["runs"].values() if not r["mean"])

    add(f"**The answer.** Two model changes and one calibration (the first four rows below) keep every ligament below "
        f"its failure force in {lig_held('shipped model')} of 21 runs (before: {lig_held(BEFORE_NAME)}; worst "
        f"{worst_of(before, 'lig'):.0f} % → {worst_of(shipped, 'lig'):.0f} %) and lower the worst level from "
        f"{worst_of(before, 'rom'):.0f} % to {worst_of(shipped, 'rom'):.0f} % of its range; the mean corridors rate "
        + " / ".join(f"{shipped[g]['mean_R']:.3f}" for g in RUNS) + " at 8 / 12 / 15 g against "
        + " / ".join(f"{before[g]['mean_R']:.3f}" for g in RUNS) + " before, and "
        f"{sum(shipped[g]['runs_ok'] for g in RUNS)} of 21 runs reach 0.60 (before: {sum(before[g]['runs_ok'] for g in RUNS)}). "
        "**The range half of the constraint is not met by any change found, inside the cited bounds or well "
        f"outside them**: the shipped model keeps both halves in {shipped['held']} of 21 runs, the best candidate "
        f"in {max(v['held'] for v in s.values())}. The worst level is C7–T1 ({ROM_FE_DEG['C7_T1']:g}° range) or, once C7–T1 is stiffened, "
        "the next soft level up. Every row is rated on all 21 runs and the three mean corridors with the same recipe.\n")
    add("## Candidates\n")
    add("Worst ligament and worst level over each severity's runs and mean (% of failure, % of range); R on the mean "
        "corridor; runs at R ≥ 0.60; runs that keep the constraint; extension strength at T1.\n")
    add("| candidate | bounds | 8 g R / runs ≥ 0.60 | 12 g | 15 g | worst ligament 8 / 12 / 15 g | worst level 8 / 12 / 15 g "
        "| runs within | T1 ext. (N·m) | C7–T1 at 100 ms / peak, 15 g mean (deg) |")
    add("|---|---|---|---|---|---|---|---|---|---|")
    for c in CANDIDATES:
        v, res = s[c.name], results[c.name]
        rs = " | ".join(f"{v[g]['mean_R']:.3f} / {v[g]['runs_ok']}/{v[g]['n']}" for g in RUNS)
        lig = " / ".join(f"{v[g]['lig'][1]:.0f} %" for g in RUNS)
        rom = " / ".join(f"{v[g]['rom'][1]:.0f} % {v[g]['rom'][0].replace('_', '–')}" for g in RUNS)
        c7 = res["c7_t1"]
        add(f"| {c.name} | {c.bounds} | {rs} | {lig} | {rom} | {v['held']}/21 | {res['strength']['extension_nm']:.0f} "
            f"| {c7[100]:.1f} / {c7.max():.1f} |")
    add("\nWhat each candidate changes:\n")
    for c in CANDIDATES:
        add(f"- **{c.name}**: {c.change}.")
    add("\n![C7-T1 rotation](figures/physiology/c7_t1_rotation.png)\n")
    add("![level rotation spans](figures/physiology/level_rom.png)\n")
    c7 = base["c7_t1"]
    add("## Why\n")
    add(f"- **The head-lag phase already takes C7–T1 past its range.** While T1 decelerates the head stays level "
        f"and moves forward relative to T1; the lower neck flexes to carry that translation and the upper neck "
        f"extends (the S-shape). On the 15 g mean C7–T1 is at {c7[100]:.1f}° at 100 ms "
        f"({100 * c7[100] / ROM_FE_DEG['C7_T1']:.0f} % of its range) while the head has turned "
        "only a degree or two relative to T1, with the muscles off, stepped on after the reflex delay, or held at "
        "20 % tone from the start (`tests/integration/validation_matrix.rs` pins it). Stiffer disc shear makes it worse: the "
        "translation then has to come from rotation.")
    add("- **Then the base carries the whole inertial moment.** The flexion moment at C7–T1 is the head-neck's "
        "inertia times its lever (~120–160 N·m at 15 g); every muscle that crosses C7–T1 also crosses the levels above, "
        "so more extensor force decelerates the head harder and raises that moment with it (the deep lower-neck "
        "extensors x 2 pull the head back into extension and still leave C7–T1 flexing). The remainder goes to the "
        "passive tissues of the lowest levels, which are as stiff as the dynamic in-vitro tests say (~40 N·m at "
        "~36°, Voo et al. 1998 measured 14–32 N·m at 23–34°).")
    add("- **Stiffening one level moves the excess to the next.** C4–T1 discs at 10 × and 40 × their in-vitro "
        "stiffness bring C7–T1 down, and C2–C3 (10° range) and C3–C4 take the rotation instead: the head still has "
        "to turn ~70° relative to T1 to match the volunteers, and the stiffened neck bends where it can.")
    add("- **What the adopted changes do.** The T1 strength target (Happee & Thunnissen, 100 N·m extension at T1) "
        "only constrains the muscles that load T1; scaling the upper-neck extensors by the same 2.7 held C0–C1 and "
        "C1–C2 in extension, so the lower levels had to make up the head's rotation and the calibration softened "
        "them. The Mortensen vertebra masses carry twice the neck's share of the head-neck mass (de Leva 1996), "
        "which the lowest levels had to decelerate. With both corrected, the calibration over every severity chooses "
        "stiffer passive tissues than before and still rates as well (table).")
    add("\n## What was not tried, or not shipped, and why\n")
    mf = s["shipped, + multifidus"]
    add("- **Segmental lower-neck muscles in the shipped model.** The multifidus row above adds them as a study "
        f"(the worst level {worst_of(shipped, 'rom'):.0f} % → {worst_of(mf, 'rom'):.0f} %, "
        f"{sum(mf[g]['runs_ok'] for g in RUNS)} of 21 runs at 0.60, the 8 g mean corridor {mf[8]['mean_R']:.3f}); "
        "shipping them changes the env's action space (new env id versions, every recipe and policy), needs the "
        "strength scales refitted and a recalibration, and the rotatores, interspinales and deep semispinalis slips "
        "with them.")
    add("- **A different range of motion.** The constraint uses White & Panjabi's representative ranges as the "
        "injury report does; no per-level in-vivo range for dynamic loading was found to replace them.")
    add("\n## The shipped model, per run\n")
    add("The same table with the passive ratings is in docs/validation.md.\n")
    add("Worst ligament (% of dynamic failure) and worst level (% of flexion-extension range) in each NBDL case, "
        "with the recipe of its severity:\n")
    add("| case | R | worst ligament | worst level |")
    add("|---|---|---|---|")
    for name, r in base["runs"].items():
        add(f"| `{name}` | {r['R']:.3f} | {r['lig'][0]} {r['lig'][1]:.0f} % | {r['rom'][0].replace('_', '–')} {r['rom'][1]:.0f} % |")
    kept = iv_nic_table.kept_section(DOC.read_text()) if DOC.exists() else ""
    DOC.write_text("\n".join(L) + "\n" + (f"\n{kept}\n" if kept else ""))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--neckgym", default=str(REPO / "target" / "release" / "neckgym"))
    args = parser.parse_args()
    cli = Cli(args.neckgym)
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k, c in enumerate(CANDIDATES, 1):
            print(f"[{k}/{len(CANDIDATES)}] {c.name}", flush=True)
            results[c.name] = evaluate(cli, c, tmp)
    figures(results)
    write_doc(results)
    print(f"wrote {DOC} and {FIGS}")


if __name__ == "__main__":
    main()
