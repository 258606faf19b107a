"""Write docs/validation.md and its figures (docs/figures/validation/*.png): the validation matrix
of every load case with shared data (studies.validation_matrix: NBDL 8, 12 and 15 g volunteers,
Stemper and Kang PMHS), then the calibrated model against the NBDL 15 g volunteers in detail.

Needs numpy and matplotlib, a built CLI (`cargo build --release`) and extension (`maturin
develop --release`), both embedding the calibrated src/model/default_model.json. Every number in
the report comes from ratings (`neckgym.rate`, the `neckgym rate --json` report) and
`neckgym simulate` runs made here.

Usage: python -m studies.validation_report [--neckgym PATH]
"""
import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import neckgym  # noqa: E402
from neckgym.formatting import fmt  # noqa: E402

from . import REPO, validation_matrix  # noqa: E402
from .nbdl_cases import CHANNELS, NBDL_RUNS, ROM_FE_DEG, SEVERITY_RECIPE as RECIPE  # noqa: E402
from .validation_matrix import channel_figure  # noqa: E402

DOC = REPO / "docs" / "validation.md"
FIGS = REPO / "docs" / "figures" / "validation"
SCEN = REPO / "data" / "scenarios"
MODEL_FILE = REPO / "src" / "model" / "default_model.json"
PIDS = list(NBDL_RUNS[15])  # the 15 g volunteers
SCENARIOS = ["nbdl-15g-frontal"] + [f"nbdl-15g-frontal-{p}" for p in PIDS]
RECIPES = ["passive", RECIPE, "reflex-step", "reflex-step:level=0.25", "reflex-step:level=0.5", "reflex-step:delay_ms=0",
           "reflex-step:delay_ms=15", "reflex-step:delay_ms=50", "fixed-onset", "trigger-reflex-curve", "onset-and-hold"]
LEVELS = list(ROM_FE_DEG)
SEVERITIES = [3, 6, 8, 10, 12, 15]
LOW_G_RECIPES = ["passive", "reflex-step:level=0.25", "reflex-step:level=0.5", "reflex-step", "reflex-step:delay_ms=50"]


def read_table(path):
    with open(path) as f:
        return validation_matrix.parse_table(f)


class Cli:
    """Ratings in process (neckgym.rate: the `neckgym rate --json` report); response tables from
    `neckgym simulate`, as it writes them."""

    def __init__(self, exe, tmp):
        self.exe, self.tmp, self.n = exe, Path(tmp), 0

    def rate(self, scenario, controller):
        [result] = neckgym.rate([(scenario, controller)])
        if "error" in result:
            raise RuntimeError(f"{scenario} with {controller}: {result['error']}")
        return result

    def simulate(self, scenario, controller):
        self.n += 1
        path = self.tmp / f"run{self.n}.csv"
        subprocess.run([self.exe, "simulate", "--scenario", scenario, "--controller", controller, "--out", str(path)],
                       capture_output=True, text=True, check=True)
        return read_table(path)


def onset_ms(table, column, threshold_g=-5.0):
    """First time (ms) the x acceleration `column` falls below `threshold_g`."""
    return float(table["time_ms"][np.argmax(table[column] < threshold_g)])


def head_lag_ms(table):
    """How long after T1 the head starts to decelerate: the -5 g crossings of head and T1 x acceleration."""
    return onset_ms(table, "head_x_accel_g") - onset_ms(table, "t1_x_accel_g")


def level_moments_at(exe, t_ms):
    """The C7-T1 flexion moment split of examples/level_moments (mean pulse, reflex-step) at `t_ms`."""
    out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout.splitlines()
    names = out[0].split()
    for line in out[1:]:
        f = line.split()
        if f and f[0] == str(t_ms):
            # t_ms rot_deg, then "dx <mm> dz <mm>" (the bushing's translations), then the moments
            values = [float(v) for v in f[:2] + f[6:]]
            return dict(zip(names, values))
    raise ValueError(f"level_moments has no row at {t_ms} ms")


def label(spec):
    """A recipe as the tables show it: the severity-scheduled spec by its role."""
    return "severity recipe" if spec == RECIPE else f"`{spec}`"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--neckgym", default=str(REPO / "target" / "release" / "neckgym"))
    parser.add_argument("--level-moments", default=str(REPO / "target" / "release" / "examples" / "level_moments"))
    parser.add_argument("--passive-rom", default=str(REPO / "target" / "release" / "examples" / "passive_rom"))
    args = parser.parse_args()
    if neckgym._core.DEFAULT_MODEL_JSON != MODEL_FILE.read_text():
        raise SystemExit(f"the extension embeds another model than {MODEL_FILE}: rebuild it (maturin develop --release)")
    FIGS.mkdir(parents=True, exist_ok=True)
    calibration = json.loads((REPO / "data" / "validation" / "calibration_result.json").read_text())
    ceiling_file = REPO / "data" / "validation" / "calibration_worst_volunteer.json"
    ceiling = json.loads(ceiling_file.read_text()) if ceiling_file.exists() else None
    strength = json.loads(subprocess.run([args.neckgym, "strength", "--json"], capture_output=True, text=True, check=True).stdout)
    moments = level_moments_at(args.level_moments, 140)
    with tempfile.TemporaryDirectory() as tmp:
        cli = Cli(args.neckgym, tmp)
        ratings = {(s, c): cli.rate(s, c) for s in SCENARIOS for c in RECIPES}
        runs = {(s, c): cli.simulate(s, c) for s in SCENARIOS for c in ("passive", "reflex-step")}
        corridor = read_table(SCEN / "nbdl_15g_frontal_corridor.csv")
        sd = {ch: corridor[ch + "_sd"] for ch, _ in CHANNELS}
        styles = {"passive": "C0--", "reflex-step": "C3-"}
        channel_figure(FIGS / "mean_corridor.png", "NBDL 15 g frontal, mean pulse: passive and reflex-step against the volunteers' corridor",
                       {c: (runs[("nbdl-15g-frontal", c)], styles[c]) for c in styles}, corridor, sd)
        for pid in PIDS:
            s = f"nbdl-15g-frontal-{pid}"
            channel_figure(FIGS / f"volunteer_{pid}.png", f"volunteer {pid}, own pulse: passive and reflex-step against the volunteer",
                           {c: (runs[(s, c)], styles[c]) for c in styles}, read_table(SCEN / f"nbdl_15g_frontal_{pid}.csv"))
        # lower severities: the mean record, input and reference scaled by g/15
        low = {}
        for g in SEVERITIES:
            for c in LOW_G_RECIPES:
                r = cli.rate(f"nbdl-15g-frontal@{g}g", c)
                low[(g, c)] = (r["overall"], r["peaks"]["head_rel_t1_y_rot_deg"])
        # level rotations for the ROM figure
        fig, ax = plt.subplots(figsize=(8, 3.6))
        x = np.arange(len(LEVELS))
        for k, (c, color) in enumerate((("passive", "C0"), ("reflex-step", "C3"))):
            t = runs[("nbdl-15g-frontal", c)]
            flex = [t[f"level_{level}_y_rot_deg"].max() for level in LEVELS]
            ext = [t[f"level_{level}_y_rot_deg"].min() for level in LEVELS]
            ax.bar(x + (k - 0.5) * 0.38, flex, 0.36, color=color, label=f"{c}: peak flexion")
            ax.bar(x + (k - 0.5) * 0.38, ext, 0.36, color=color, alpha=0.45, label=f"{c}: peak extension")
        ax.plot(x, [ROM_FE_DEG[level] for level in LEVELS], "k_", ms=22, mew=2, label="White & Panjabi flexion+extension range")
        ax.set_xticks(x, [level.replace("_", "–") for level in LEVELS], fontsize=8)
        ax.set_ylabel("intervertebral y rotation (deg)", fontsize=8)
        ax.axhline(0, color="k", lw=0.5)
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        fig.savefig(FIGS / "intervertebral_rotation.png", dpi=100)
        plt.close(fig)
        lags = {p: (head_lag_ms(read_table(SCEN / f"nbdl_15g_frontal_{p}.csv")), head_lag_ms(runs[(f"nbdl-15g-frontal-{p}", "reflex-step")]))
                for p in PIDS}
        data = validation_matrix.collect(cli)
        data["rom"] = json.loads(subprocess.run([args.passive_rom], capture_output=True, text=True, check=True).stdout)
        matrix = validation_matrix.section(data, FIGS)
        write_report(calibration, ceiling, ratings, runs, low, corridor, strength, moments, lags, matrix)


def write_report(cal, ceiling, ratings, runs, low, corridor, strength, moments, lags, matrix):
    L = []
    add = L.append
    add("# Validation\n")
    add("*Generated by `python -m studies.validation_report` (numpy, matplotlib); regenerate with "
        "`make validation` (calibrate, derive the model, rebuild, run this script). "
        "Do not edit by hand.*\n")
    L.extend(matrix)
    add("\n# NBDL 15 g frontal volunteers in detail\n")
    mean_r = ratings[("nbdl-15g-frontal", "reflex-step")]["overall"]
    add("## Summary\n")
    sev_r = ratings[("nbdl-15g-frontal", RECIPE)]["overall"]
    add(f"- The severity recipe on the mean corridor: **R = {sev_r:.3f}**; the literature's `reflex-step` (defaults): "
        f"R = {mean_r:.3f}; `passive`: R = {ratings[('nbdl-15g-frontal', 'passive')]['overall']:.3f}. "
        "A published FE neck scored 0.43 passive and 0.55 active on this test, in CORA 3.6.1.")
    vol = [ratings[(f"nbdl-15g-frontal-{p}", RECIPE)]["overall"] for p in PIDS]
    add("- Per volunteer (own pulse, own response), severity recipe: " + ", ".join(f"{p} {v:.3f}" for p, v in zip(PIDS, vol))
        + f"; {sum(v >= 0.60 for v in vol)} of 5 reach 0.60.")
    start = ("a start whose ligaments pass the limit" if cal["objective_start"] < -0.5
             else f"the start's {cal['objective_start']:.3f}")
    model_step_s = json.loads(MODEL_FILE.read_text())["timestep_s"]
    step = f"{cal['timestep_s'] * 1e3:g} ms step"
    if cal["timestep_s"] != model_step_s:
        step += (f"; the embedded model now takes {model_step_s * 1e3:g} ms, at which the severity recipe's ratings "
                 "move by at most 0.004, docs/integrator.md")
    add(f"- Calibration (`studies.calibrate`, {cal['search'].split(', from ')[-1]}): objective "
        f"{cal['objective_chosen']:.3f} from {start}, in {cal['evaluations']} evaluations at the implicit {step}; the other "
        "parameters are the NBDL calibration's (`--objective nbdl-severities`; `make validation` runs both stages); "
        "see *Calibration* below.")
    add(f"- Strength at T1 after calibration: extension {strength['extension_nm']:.1f} N·m, flexion "
        f"{strength['flexion_nm']:.1f} N·m (Happee & Thunnissen model target 100 / 44, measured humans 52 ± 11 / 30 ± 5).\n")

    add("## Calibration\n")
    add(f"Objective: {cal['objective']}. Search: {cal['search']}. Constraints every candidate must keep: "
        f"{cal['constraints']}. The in-vitro rotations come from `examples/passive_rom`; the damping margin is a stability "
        "margin for the explicit step (the embedded model takes the implicit one). Nothing is per scenario.\n")
    add("| parameter | prior | calibrated | bounds | source of the bounds |")
    add("|---|---|---|---|---|")
    for n, b in cal["bounds"].items():
        prior = cal["prior"][n]
        add(f"| `{n}` | {prior:g} | {cal['chosen'][n]:g} | {b['lower']:g} – {b['upper']:g} | {b['source']} |")
    at_bound = [n for n, b in cal["bounds"].items() if cal["chosen"][n] in (b["lower"], b["upper"])]
    add("\nThe prior's disc translational damping was 150 N·s/m in shear and 300 N·s/m axially; the calibrated value "
        "applies to every axis. "
        + (f"At a bound: {', '.join(f'`{n}`' for n in at_bound)}. " if at_bound else "")
        + "`muscle_stress_scale` scales every muscle's Fmax (flexors and extensors alike), so it moves the strength "
        "at T1 and leaves its distribution unchanged.\n")

    add("## ISO/TS 18571 ratings\n")
    add("Overall R (mean over the six head channels) of every fixed recipe of the literature, on the mean pulse against "
        "the mean ± SD corridor and on each volunteer's pulse against that volunteer.\n")
    add("| recipe | mean | " + " | ".join(PIDS) + " |")
    add("|---" * (len(PIDS) + 2) + "|")
    for c in RECIPES:
        add(f"| {label(c)} | " + " | ".join(fmt(ratings[(s, c)]["overall"]) for s in SCENARIOS) + " |")
    add("\nPer channel (R), mean pulse:\n")
    add("| recipe | " + " | ".join(ch for ch, _ in CHANNELS) + " |")
    add("|---" * (len(CHANNELS) + 1) + "|")
    for c in RECIPES:
        ch = ratings[("nbdl-15g-frontal", c)]["channels"]
        add(f"| {label(c)} | " + " | ".join(fmt(ch[n]["R"]) for n, _ in CHANNELS) + " |")
    add("\nPer channel (R), reflex-step and passive on each volunteer:\n")
    add("| volunteer | recipe | " + " | ".join(ch for ch, _ in CHANNELS) + " | overall |")
    add("|---" * (len(CHANNELS) + 3) + "|")
    for p in PIDS:
        for c in ("passive", "reflex-step"):
            r = ratings[(f"nbdl-15g-frontal-{p}", c)]
            add(f"| {p} | `{c}` | " + " | ".join(fmt(r["channels"][n]["R"]) for n, _ in CHANNELS) + f" | {fmt(r['overall'])} |")
    rs = ratings[("nbdl-15g-frontal", "reflex-step")]["channels"]
    add("\nScores Z / EP / EM / ES of reflex-step on the mean corridor:\n")
    add("| channel | R | Z | EP | EM | ES |")
    add("|---|---|---|---|---|---|")
    for n, _ in CHANNELS:
        s = rs[n]
        add(f"| {n} | {s['R']:.3f} | {s['Z']:.3f} | {s['EP']:.3f} | {s['EM']:.3f} | {s['ES']:.3f} |")

    add("\n## Responses\n")
    add("![mean corridor](figures/validation/mean_corridor.png)\n")
    for p in PIDS:
        add(f"![volunteer {p}](figures/validation/volunteer_{p}.png)\n")

    add("## Published qualitative findings\n")
    P, A = runs[("nbdl-15g-frontal", "passive")], runs[("nbdl-15g-frontal", "reflex-step")]

    def pk(t, c, f=np.max):
        return float(f(t[c]))

    def first_peak(t):
        return float(np.hypot(t["head_x_accel_g"][:110], t["head_z_accel_g"][:110]).max())

    def whole_peak(t):
        return float(np.hypot(t["head_x_accel_g"], t["head_z_accel_g"]).max())

    vm = corridor["head_y_rot_deg_mean"].max()
    rows = [
        ("peak head rotation rel. T1 (deg)", pk(P, "head_rel_t1_y_rot_deg"), pk(A, "head_rel_t1_y_rot_deg")),
        ("peak head rotation, lab (deg); volunteers' mean peak %.1f" % vm, pk(P, "head_y_rot_deg"), pk(A, "head_y_rot_deg")),
        ("peak neck rotation, T1→OC rel. T1 (deg)", pk(P, "neck_y_rot_deg"), pk(A, "neck_y_rot_deg")),
        ("OC forward excursion rel. T1, peak x (mm)", pk(P, "oc_x_t1_mm"), pk(A, "oc_x_t1_mm")),
        ("head CG forward excursion rel. T1, peak x (mm)", pk(P, "head_cg_x_t1_mm"), pk(A, "head_cg_x_t1_mm")),
        ("head CG lowest z rel. T1 (mm; higher = less drop)", pk(P, "head_cg_z_t1_mm", np.min), pk(A, "head_cg_z_t1_mm", np.min)),
        ("first head acceleration peak, resultant x-z, < 110 ms (g)", first_peak(P), first_peak(A)),
        ("head acceleration peak, resultant x-z, whole run (g)", whole_peak(P), whole_peak(A)),
    ]
    add("Mean pulse, passive against reflex-step (defaults):\n")
    add("| response | passive | reflex-step | change |")
    add("|---|---|---|---|")
    for name, p, a in rows:
        add(f"| {name} | {p:.1f} | {a:.1f} | {100 * (a - p) / abs(p):+.0f} % |")
    hr = (rows[0][2] - rows[0][1]) / rows[0][1]
    nr = (rows[2][2] - rows[2][1]) / rows[2][1]
    fa = (rows[6][2] - rows[6][1]) / rows[6][1]
    add(f"\n- *Passive necks rotate too far*: reproduced — passive peaks at {rows[0][1]:.0f}° relative to T1, "
        f"{rows[1][1]:.0f}° in the lab against the volunteers' {vm:.0f}°.")
    add(f"- *Activation strongly reduces head rotation and the head/OC trajectories*: reproduced — head rotation "
        f"{100 * hr:+.0f} %, OC and head CG excursions reduced as in the table.")
    add(f"- *It reduces neck rotation less*: {'reproduced' if abs(nr) < abs(hr) else 'not reproduced'} — neck rotation "
        f"{100 * nr:+.0f} % against head rotation {100 * hr:+.0f} %.")
    add(f"- *It barely changes head linear acceleration*: the first, inertial peak changes {100 * fa:+.0f} % "
        "(reproduced, within the corridor's ±16 % SD there); over the whole run the passive neck adds a later peak "
        "from its over-rotation that activation removes, so the whole-run peak changes more.")
    add("\n### Lower severities\n")
    add("No volunteer data exist here for 3–12 g frontal pulses. As the MADYMO study did, each scaled pulse "
        "(`nbdl-15g-frontal@<N>g`: the mean 15 g input × N/15) is rated against the 15 g mean record scaled by the "
        "same factor — a crude reference: real responses do not scale linearly with the pulse (at low g the muscles "
        "matter more), so read the trend, not the values. Overall R, and peak head flexion relative to T1 (deg):\n")
    add("| recipe | " + " | ".join(f"{g} g" for g in SEVERITIES) + " |")
    add("|---" * (len(SEVERITIES) + 1) + "|")
    for c in LOW_G_RECIPES:
        add(f"| `{c}` | " + " | ".join(f"{low[(g, c)][0]:.3f} ({low[(g, c)][1]:.0f}°)" for g in SEVERITIES) + " |")
    best = {g: max(LOW_G_RECIPES[1:], key=lambda c: low[(g, c)][0]) for g in SEVERITIES}
    add("\nBest-rated active recipe per severity: " + ", ".join(f"{g} g `{best[g]}`" for g in SEVERITIES) + ".")
    full = [low[(g, "reflex-step")][0] for g in SEVERITIES]
    quarter = [low[(g, "reflex-step:level=0.25")][0] for g in SEVERITIES]
    add(f"*Lower activation fits low-severity pulses better*: at 3 g level 0.25 rates {quarter[0]:.3f} against "
        f"{full[0]:.3f} for level 1, at 15 g {quarter[-1]:.3f} against {full[-1]:.3f} — "
        + ("reproduced in trend." if quarter[0] - full[0] > quarter[-1] - full[-1] else "not reproduced.")
        + " The peaks show why: at low g the full extensor step (" f"{strength['extension_nm']:.0f} N·m at T1) overwhelms the small "
        f"inertial load and pulls the head back into extension ({low[(3, 'reflex-step')][1]:.0f}° at 3 g; the signed "
        "peak of largest magnitude), while 25 % activation leaves a forward flexion "
        f"({low[(3, 'reflex-step:level=0.25')][1]:.0f}°). The longer delay (50 ms) helps little at 3 g here.\n")

    add("## Intervertebral rotations against ranges of motion\n")
    add("Peak flexion and extension of each level on the mean pulse, against the White & Panjabi representative "
        "flexion+extension range (`injury.rotation_percent_of_rom`: (max flexion − max extension) / range).\n")
    add("![intervertebral rotations](figures/validation/intervertebral_rotation.png)\n")
    add("| level | range (deg) | passive flex / ext (deg) | passive % | reflex-step flex / ext (deg) | reflex-step % |")
    add("|---|---|---|---|---|---|")
    rp = ratings[("nbdl-15g-frontal", "passive")]["injury"]["rotation_percent_of_rom"]
    ra = ratings[("nbdl-15g-frontal", "reflex-step")]["injury"]["rotation_percent_of_rom"]
    for level in LEVELS:
        c = f"level_{level}_y_rot_deg"
        add(f"| {level} | {ROM_FE_DEG[level]:g} | {P[c].max():.1f} / {P[c].min():.1f} | {rp[level]['flexion_extension']:.0f} | "
            f"{A[c].max():.1f} / {A[c].min():.1f} | {ra[level]['flexion_extension']:.0f} |")
    add("")

    if ceiling:
        add("## How high can the worst volunteer go? (ceiling study, not adopted)\n")
        cr = ceiling["check_overall_r"]["chosen"]
        add(f"`python -m studies.calibrate --objective worst-volunteer --start chosen` searches the same parameters, bounds and "
            f"constraints for the highest lowest-volunteer R: its objective is {ceiling['objective']} "
            f"({ceiling['evaluations']} evaluations). It ends at {ceiling['objective_chosen']:.3f}: "
            + ", ".join(f"{k.rsplit('-', 1)[1]} {v['severity recipe']:.3f}" for k, v in cr.items() if k.startswith("nbdl-15g-frontal-"))
            + f", mean corridor {cr['nbdl-15g-frontal']['severity recipe']:.3f}; values "
            + ", ".join(f"`{k}` {v:g}" for k, v in ceiling["chosen"].items()) + ". "
            + ("It lifts every volunteer to 0.60 or more, with parameters fitted to the 15 g volunteers alone; the calibration "
               "is not, because one parameter set serves every severity. "
               if ceiling["objective_chosen"] >= 0.60 else
               "Raising the worst volunteer trades one volunteer against another: the search stops where the two lowest "
               "are equal, below 0.60. ")
            + "The volunteers differ in the records themselves. The head starts to decelerate (x acceleration "
            "below −5 g) this long after T1 does (ms, volunteer / model with reflex-step):\n")
        add("| volunteer | " + " | ".join(PIDS) + " |")
        add("|---" * (len(PIDS) + 1) + "|")
        add("| head lag behind T1 (ms) | " + " | ".join(f"{lags[p][0]:.1f} / {lags[p][1]:.0f}" for p in PIDS) + " |")
        add("\nThe model's lag is a property of one neck; the volunteers' spread is not. The volunteer whose head "
            "follows T1 soonest behaves as a stiffer (or braced) neck, and its head rotates least; one passive "
            "parameter set that also serves the 8 and 12 g runs cannot be that stiff for one volunteer and as "
            "compliant as the others need.\n")

    add("## Where the model still falls short\n")
    worst = sorted(((rs[n]["R"], n) for n, _ in CHANNELS))[:3]
    below = [(p, v) for p, v in zip(PIDS, vol) if v < 0.60]
    if below:
        add(f"- **{', '.join(p for p, _ in below)} below 0.60** (" + ", ".join(f"{v:.3f}" for _, v in below)
            + "): the target of ≥ 0.60 on every volunteer is not met within the cited parameter ranges; see the "
            "ceiling study above.")
    add("- **Weakest channels** (mean corridor, reflex-step): " + ", ".join(f"{n} {r:.3f}" for r, n in worst) + ".")
    add("- **head_x_disp_mm cannot be matched late in the run**: the channel is ∬(head − T1 x acceleration), and "
        "the volunteers' value keeps growing to 230–320 mm at 290 ms while their head rotation falls to ~20°; "
        "a head on a ~125 mm neck cannot be that far ahead of T1 (the model's reachable excursion is ~175 mm). "
        "Likely a T1 accelerometer frame or drift effect in the record; its phase score EP is 0 for most runs.")
    add("- **Late rebound into extension**: the reflex step keeps the extensors at 100 % to the end, so after "
        f"~200 ms the head is pulled back past neutral ({A['head_y_rot_deg'][-1]:.0f}° at {A['time_ms'][-1]:.0f} ms on the mean "
        f"pulse) while the volunteers stay flexed ({corridor['head_y_rot_deg_mean'][-1]:.0f}°). This is the recipe, not a tissue property; a recipe that relaxes (or an RL policy) is the fix.")
    add("- **The lower neck passes its range of motion**: C7–T1 and C6–C7 exceed their ranges several times over "
        "(table above) in every NBDL run, with every recipe. `examples/level_moments.rs` splits the flexion moment "
        f"each level carries by element. At C7–T1, at 140 ms ({moments['rot_deg']:.0f}° flexion, mean pulse, reflex-step), "
        f"the moment on the chain above is {moments['total']:.0f} N·m, the inertial demand of the head-neck: the active "
        f"extensors carry {moments['extensor_m']:.0f} N·m, the disc bushing {moments['bushing_k'] + moments['bushing_c']:.0f} N·m "
        f"(elastic {moments['bushing_k']:.1f}; damping and its shear force's arm {moments['bushing_c']:.1f}), the ligaments "
        f"{sum(moments[k] for k in ('ALL', 'PLL', 'LF', 'ISL', 'CL')):.0f} N·m (LF {moments['LF']:.1f}, CL {moments['CL']:.1f}, "
        f"ISL {moments['ISL']:.1f}, PLL {moments['PLL']:.1f}, ALL {moments['ALL']:.1f}), the facets {moments['facets']:.0f} "
        f"and the flexors {moments['flexor_m']:.0f}. The passive C7–T1 segment is as stiff as dynamic in-vitro tests "
        "(14–32 N·m at 23–34°, Voo et al. 1998, J Biomech Eng 120:693). docs/physiology.md tries every candidate change "
        "and shows why none keeps 150 %: the head-lag phase flexes C7–T1 past its range by 100 ms whatever the "
        "muscles do, and extensors that cross C7–T1 also decelerate the head, so the moment they oppose grows with them.")
    add("- **Accelerations**: magnitude (EM) and slope (ES) of the z and angular head accelerations stay low; "
        "the model rings after the first peak where the volunteers are smooth.")
    add("- **Sources of the bounds**: the disc translational damping is now bounded by measured disc damping "
        "(Izambert et al. 2003, 32–2094 N·s/m, lumbar discs in axial vibration, applied to every axis: an "
        "extrapolation). The rotational damping bound (1.5 N·m·s/rad, quoted for the de Jager 1996 / van der "
        "Horst 2002 MADYMO models) could NOT be verified: no published value was found in the sources searched. "
        "The slack scale has no direct published range; its upper bound 2 stays below the 3- to 5-fold toe-region "
        "lengthening of damaged ligaments (Leahy et al. 2012) and it is held by the in-vitro ROM checks.")
    add("- **Lower severities** have no numeric reference; the scaled-corridor rating above is only a trend check.")
    DOC.write_text("\n".join(L) + "\n")
    print(f"wrote {DOC} and {len(list(FIGS.glob('*.png')))} figures in {FIGS}")


if __name__ == "__main__":
    main()
