"""The validation matrix of docs/validation.md: one row per load case, the NBDL runs
against the physiological constraint, the Stemper levels, the Kang side loads, their figures
and what is out of reach. Used by studies.validation_report, which owns the CLI runs."""
from __future__ import annotations

import csv
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import neckgym  # noqa: E402
from neckgym import _core  # noqa: E402

from . import REPO  # noqa: E402
from .nbdl_cases import CHANNELS, HELD_OUT, NBDL_RUNS, SEVERITY_RECIPE as RECIPE, cases  # noqa: E402

SCEN = REPO / "data" / "scenarios"
LEVEL_ORDER = ["C0_C1", "C1_C2", "C2_C3", "C3_C4", "C4_C5", "C5_C6", "C6_C7", "C7_T1"]
NBDL_CHANNELS = [ch for ch, _ in CHANNELS]
PMHS = {"stemper-rear-1.8": ("Stemper 2004 PMHS rear", "1.8 m/s"), "stemper-rear-2.6": ("Stemper 2004 PMHS rear", "2.6 m/s"),
        "kang-side": ("Kang 2018 PMHS side", "14 km/h"), "kang-oblique": ("Kang 2018 PMHS oblique", "14 km/h, 45°"),
        "kang-frontal": ("Kang 2018 PMHS frontal", "14 km/h")}
KANG_TWO = ("kang-side", "kang-oblique")
LATERAL = ("lateral-7g", "reflex-step")
ROM_LIMIT, LIGAMENT_LIMIT = 150.0, 100.0
AXES = {"flexion_extension": "FE", "lateral_bending": "LB", "axial_rotation": "AR"}
# The anchor on the same cases: SAFER HBM v11 rated with ISO/TS 18571 by the SAFER HBM validation catalogue
# (github.com/saferhbm/validation, branch build_jupyter_book, Kang-2018-head-neck/data/processed/SAFER11.0/
# {side,oblique}/ISO_*.csv, Apache-2.0), each channel to 1.2 x its reference peak time, as these cases are rated
SAFER_KANG = {
    "kang-side": {"ax": 0.633, "az": 0.84, "rotx": 0.772, "Mx": 0.539, "Fy": 0.474, "Fz": 0.846},
    "kang-oblique": {"ax": 0.67, "ay": 0.683, "az": 0.615, "rotx": 0.822, "roty": 0.842, "rotz": 0.76, "Mx": 0.434,
                     "My": 0.445, "Mz": 0.772, "Fx": 0.574, "Fy": 0.817, "Fz": 0.616},
}
SAFER_OVERALL = {"kang-side": 0.684, "kang-oblique": 0.671}
# SAFER HBM v11's Kang responses (saferhbm/validation, validation/Kang-2018-head-neck/SAFER_11.0/)
# rated over the whole record (0-200 ms) instead of the catalogue's window, with the catalogue's rating
SAFER_WHOLE_RECORD = {"kang-side": 0.39, "kang-oblique": 0.39}
KANG = ("kang-side", "kang-oblique", "kang-frontal")


def kang_columns(case: str) -> dict:
    """The catalogue's channel -> this model's response column, as the scenario's derivation
    (scripts/derive_pmhs_scenarios.py) names it in the reference table's `# channels` line."""
    path = SCEN / f"pmhs_{case.replace('-', '_')}_reference.csv"
    line = next(text_line for text_line in path.read_text().splitlines() if text_line.startswith("# channels"))
    pairs = (p.split(" (sign")[0].split(" -> ") for p in line.split(": ", 1)[1].split("; "))
    return {src.strip(): col.strip() for src, col in pairs}

def load_cell_offset_mm():
    """The Kang cell's section relative to C7/T1 (mm, sled axes), as derive_model stores it."""
    path = SCEN / "kang_load_cell.json"
    return [1e3 * v for v in json.loads(path.read_text())["section_from_t1_endplate_m"]]


def parse_table(lines):
    """Columns of a CSV table (a scenario file or a `neckgym simulate` output), `#` lines skipped."""
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    return {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(rows[0])}


def read_reference(name):
    with open(SCEN / name) as f:
        return parse_table(f)


def worst(rating, axes=tuple(AXES)):
    """The worst ligament (name, % of dynamic failure) and level ("C7_T1 LB", % of its range, over `axes`) of a rating."""
    inj = rating["injury"]
    rom = max(((f"{k} {AXES[a]}", v[a]) for k, v in inj["rotation_percent_of_rom"].items() for a in axes),
              key=lambda kv: kv[1])
    return tuple(inj["ligament_worst"]), rom


def governing_iv_nic(iv):
    """The (level, direction) of a report's `injury.iv_nic` whose IV-NIC over its threshold mean is
    the largest: the one the injury index takes."""
    thresholds = _core.IV_NIC_THRESHOLDS
    return max(((lv, d) for lv in iv for d in iv[lv]), key=lambda k: iv[k[0]][k[1]] / thresholds[k[1]][k[0]][0])


def worst_iv_nic(rating):
    """The governing level and direction of a rating: (label, IV-NIC, threshold mean)."""
    iv = rating["injury"]["iv_nic"]
    level, d = governing_iv_nic(iv)
    return f"{level.replace('_', '–')} {d.replace('_', ' ')}", iv[level][d], _core.IV_NIC_THRESHOLDS[d][level][0]


def iv_nic_cell(worst_of):
    label, value, threshold = worst_of
    return f"{label} {value:.1f} ({threshold:.1f})"


def signed_peak(v):
    v = np.asarray(v)
    return float(v[np.argmax(np.abs(v))])


def collect(cli):
    """Every rating and run the matrix needs: NBDL means and runs with the severity recipe and
    passive, PMHS cases passive."""
    nbdl = {s: {c: cli.rate(s, c) for c in (RECIPE, "passive")} for _, s, _ in cases()}
    pmhs = {s: cli.rate(s, "passive") for s in PMHS}
    pmhs[LATERAL[0]] = cli.rate(*LATERAL)
    tables = {s: cli.simulate(s, "passive") for s in PMHS}
    whole = dict(zip(KANG, neckgym.rate([(s, "passive") for s in KANG], whole_record=True)))
    means = {g: {c: cli.simulate(f"nbdl-{g}g-frontal", c) for c in (RECIPE, "passive")} for g in (8, 12)}
    return {"nbdl": nbdl, "pmhs": pmhs, "tables": tables, "means": means, "whole": whole}


def stemper_levels(case, table):
    """Per rated angle: (channel, corridor peak bounds (lo, hi), corridor mean peak, model peak, inside)."""
    ref = read_reference(f"pmhs_{case.replace('-', '_')}_reference.csv")
    n = len(ref["time_ms"])
    out = []
    for ch in [k[:-5] for k in ref if k.endswith("_mean")]:
        mean, sd = ref[ch + "_mean"], ref[ch + "_sd"]
        # both bounds' extremes in the direction the midline peaks (extension, negative)
        sign = np.sign(signed_peak(mean))
        a, b = sorted(sign * max(sign * (mean + k * sd)) for k in (1, -1))
        model = signed_peak(table[ch][:n])
        out.append((ch, (a, b), signed_peak(mean), model, a <= model <= b))
    return out


def kang_peaks(table, case="kang-side"):
    """Per channel: (channel, PMHS mean peak, time ms, model peak, time ms)."""
    ref = read_reference(f"pmhs_{case.replace('-', '_')}_reference.csv")
    t = ref["time_ms"]
    out = []
    for ch in [k[:-5] for k in ref if k.endswith("_mean")]:
        r, m = ref[ch + "_mean"], table[ch][: len(t)]
        out.append((ch, signed_peak(r), float(t[np.argmax(np.abs(r))]), signed_peak(m), float(t[np.argmax(np.abs(m))])))
    return out, ref


def short(channel):
    """A rated channel's short name: `head_rel_t1_y_rot_deg` head–T1, `level_C4_C5_y_rot_deg` C4–C5."""
    name = (channel.replace("head_rel_t1", "head–T1").replace("level_", "").replace("upper_neck_", "upper-neck ")
            .replace("lower_neck_", "C7/T1 ").replace("load_cell_", "T1 load cell ").replace("head_local_", "head "))
    return name.replace("_y_rot_deg", "").replace("_x_rot_deg", " roll").replace("_", "–")


def matrix(data):
    """The markdown of the matrix and its detail tables."""
    nb, pm = data["nbdl"], data["pmhs"]
    L = []
    add = L.append
    add("## Validation matrix\n")
    add(f"Every load case with shared data. NBDL volunteers run the recipe chosen for their severity, one "
        f"`severity-scheduled` spec for all (`data/validation/nbdl_severity_recipe.txt`: it senses the early T1 peak; "
        f"three settings of level and timing in all, never one per run), and passive for comparison; PMHS run passive "
        f"(no muscle tone). R: ISO/TS 18571 overall rating, mean over the case's channels (excellent ≥ 0.86, good ≥ 0.65, "
        f"fair ≥ 0.44). Inside: fraction of the rated 1 ms samples within the corridor, mean over channels. "
        f"Worst ligament: peak force over its dynamic failure force (2.7 × static); worst level, over the three axes: "
        f"(max flexion − max extension) over its White & Panjabi range (FE), and the largest lateral bending (LB) or "
        f"axial rotation (AR) over its one-side range; the physiological limits are {LIGAMENT_LIMIT:g} % and {ROM_LIMIT:g} %. "
        "Worst IV-NIC: the level and direction whose IV-NIC is the largest over its cited threshold (in brackets; "
        "docs/physiology.md, IV-NIC per run). "
        "The Kang cases are rated to 1.2 × each channel's reference peak time, as the SAFER catalogue rates its model.\n")
    add("| load case | data | controller | R | inside | worst ligament | worst level | worst IV-NIC | HIC15 | Nij |")
    add("|---|---|---|---|---|---|---|---|---|---|")

    def cells(r):
        lig, rom = worst(r)
        inside = r["inside_corridor"]
        ins = f"{100 * np.mean(list(inside.values())):.0f} %" if inside else "–"
        inj = r["injury"]
        return (f"{r['overall']:.3f} | {ins} | {lig[0]} {lig[1]:.0f} % | {rom[0].replace('_', '–')} {rom[1]:.0f} % | "
                f"{iv_nic_cell(worst_iv_nic(r))} | {inj['hic15']:.0f} | {inj['nij']:.2f}")

    for g, runs in NBDL_RUNS.items():
        for c, label in ((RECIPE, "severity recipe"), ("passive", "passive")):
            add(f"| NBDL {g} g, mean pulse | {len(runs)} runs' mean ± 1 SD | {label} | {cells(nb[f'nbdl-{g}g-frontal'][c])} |")
        rs = [nb[f"nbdl-{g}g-frontal-{r}"][RECIPE] for r in runs]
        rv = [r["overall"] for r in rs]
        ligs = [worst(r)[0] for r in rs]
        roms = [worst(r)[1] for r in rs]
        wl, wr = max(ligs, key=lambda kv: kv[1]), max(roms, key=lambda kv: kv[1])
        wi = max((worst_iv_nic(r) for r in rs), key=lambda w: w[1] / w[2])
        ins = np.mean([np.mean(list(r["inside_corridor"].values())) for r in rs])
        add(f"| NBDL {g} g, each run | its own response (± the severity's SD) | severity recipe | {np.mean(rv):.3f} "
            f"({min(rv):.3f}–{max(rv):.3f}; {sum(v >= 0.60 for v in rv)}/{len(rv)} ≥ 0.60) | {100 * ins:.0f} % | "
            f"{wl[0]} {wl[1]:.0f} % | {wr[0].replace('_', '–')} {wr[1]:.0f} % | {iv_nic_cell(wi)} | "
            f"{max(r['injury']['hic15'] for r in rs):.0f} | {max(r['injury']['nij'] for r in rs):.2f} |")
    for s, (what, sev) in PMHS.items():
        add(f"| {what}, {sev} (`{s}`) | {'corridor' if 'stemper' in s else ('2 PMHS, mean ± half spread' if s in KANG_TWO else 'one curve, no band')} "
            f"| passive | {cells(pm[s])} |")
    lat = pm[LATERAL[0]]
    lig, rom = worst(lat)
    add(f"| 7 g lateral half-sine (`{LATERAL[0]}`) | no reference | {LATERAL[1]} | – | – | {lig[0]} {lig[1]:.0f} % | "
        f"{rom[0].replace('_', '–')} {rom[1]:.0f} % | {iv_nic_cell(worst_iv_nic(lat))} | {lat['injury']['hic15']:.0f} | "
        f"{lat['injury']['nij']:.2f} |")

    add("\nPer channel R, NBDL mean pulses:\n")
    add("| case | controller | " + " | ".join(NBDL_CHANNELS) + " |")
    add("|---" * (len(NBDL_CHANNELS) + 2) + "|")
    for g in NBDL_RUNS:
        for c, label in ((RECIPE, "severity recipe"), ("passive", "passive")):
            ch = nb[f"nbdl-{g}g-frontal"][c]["channels"]
            add(f"| NBDL {g} g | {label} | " + " | ".join(f"{ch[n]['R']:.3f}" for n in NBDL_CHANNELS) + " |")
    for s in PMHS:
        ch = pm[s]["channels"]
        ins = pm[s]["inside_corridor"]
        add(f"\n`{s}` (passive), R (inside corridor): " + ", ".join(
            f"{n} {v['R']:.3f}" + (f" ({100 * ins[n]:.0f} %)" if n in ins else "") for n, v in ch.items()) + ".")

    add("\n### The NBDL runs against the physiological constraint\n")
    add("With the severity recipe. A run keeps the constraint when its worst ligament stays below 100 % of its dynamic "
        "failure force and its worst level below 150 % of its range (docs/physiology.md: why no model change found "
        "keeps the range half).\n")
    add("| case | R | passive R | worst ligament | worst level | within |")
    add("|---|---|---|---|---|---|")
    kept = lig_kept = 0
    for s, r in nb.items():
        lig, rom = worst(r[RECIPE])
        ok = lig[1] <= LIGAMENT_LIMIT and rom[1] <= ROM_LIMIT
        if s.count("-") == 3:
            kept += ok
            lig_kept += lig[1] <= LIGAMENT_LIMIT
        add(f"| `{s}` | {r[RECIPE]['overall']:.3f} | {r['passive']['overall']:.3f} | {lig[0]} {lig[1]:.0f} % | "
            f"{rom[0].replace('_', '–')} {rom[1]:.0f} % | {'yes' if ok else 'no'} |")
    add(f"\n{kept} of 21 runs keep both limits; {lig_kept} of 21 keep every ligament below its failure force.\n")

    add("### Stemper rear impact, per level\n")
    add("Peak of each angle (deg, extension negative; passive) against the corridor's extremes at its peak.\n")
    add("| case | angle | corridor at its peak | corridor midline peak | model peak | inside | R |")
    add("|---|---|---|---|---|---|---|")
    for s in ("stemper-rear-1.8", "stemper-rear-2.6"):
        for ch, (a, b), mid, model, inside in stemper_levels(s, data["tables"][s]):
            add(f"| `{s}` | {short(ch)} | {a:.1f} … {b:.1f} | {mid:.1f} | {model:.1f} | {'yes' if inside else '**no**'} | "
                f"{pm[s]['channels'][ch]['R']:.3f} |")

    for s in KANG_TWO:
        what, sev = PMHS[s]
        add(f"\n### {what}, {sev}, beside the SAFER HBM\n")
        whole = data["whole"][s]
        add(f"Passive. SAFER HBM v11 on the same case, rated the same way by the SAFER catalogue: overall {SAFER_OVERALL[s]:.3f} "
            f"(this model: {pm[s]['overall']:.3f}). Over the whole record (0–200 ms, `neckgym rate --whole-record`): this "
            f"model {whole['overall']:.3f}, SAFER ≈ {SAFER_WHOLE_RECORD[s]:.2f}.\n")
        peaks, _ = kang_peaks(data["tables"][s], s)
        peak = {ch: (rp, rt, mp, mt) for ch, rp, rt, mp, mt in peaks}
        add("| channel | response column | PMHS mean peak | at (ms) | model peak | at (ms) | R | SAFER R | R, whole record |")
        add("|---|---|---|---|---|---|---|---|---|")
        columns = kang_columns(s)
        for k, safer in SAFER_KANG[s].items():
            ch = columns[k]
            rp, rt, mp, mt = peak[ch]
            add(f"| {k} | `{ch}` | {rp:.1f} | {rt:.0f} | {mp:.1f} | {mt:.0f} | {pm[s]['channels'][ch]['R']:.3f} | {safer:.3f} | "
                f"{whole['channels'][ch]['R']:.3f} |")
    add(f"\n`kang-frontal` (passive; the catalogue has no SAFER figure for it): R {pm['kang-frontal']['overall']:.3f} on the "
        f"catalogue's window, {data['whole']['kang-frontal']['overall']:.3f} over the whole record.\n")
    add("\n### Every level in all three axes: the lateral and oblique cases\n")
    add("Peak of each level's rotation as a % of its range (FE: span over the flexion+extension range; LB, AR: largest "
        "to one side over the one-side range); the limit is 150 %.\n")
    add("| case | controller | " + " | ".join(f"{lvl.replace('_', '–')} FE / LB / AR" for lvl in LEVEL_ORDER) + " |")
    add("|---|---" + "|---" * len(LEVEL_ORDER) + "|")
    for s, c in [(k, "passive") for k in KANG_TWO] + [LATERAL]:
        rom = pm[s]["injury"]["rotation_percent_of_rom"]
        add(f"| `{s}` | {c} | " + " | ".join(" / ".join(f"{rom[lvl][a]:.0f}" for a in AXES) for lvl in LEVEL_ORDER) + " |")
    peaks, ref = kang_peaks(data["tables"]["kang-side"])
    return L, peaks, ref


def out_of_reach(data, peaks, ref):
    """The 'what is out of reach, and why' notes, with their numbers."""
    nb, pm = data["nbdl"], data["pmhs"]
    L = ["\n### What is out of reach, and why\n"]
    add = L.append
    roms = {g: max((worst(nb[f"nbdl-{g}g-frontal-{r}"][RECIPE])[1] for r in runs), key=lambda kv: kv[1]) for g, runs in NBDL_RUNS.items()}
    add("- **NBDL, every severity: the lower neck's range of motion.** The worst level passes 150 % of its range in "
        "every run (" + ", ".join(f"{g} g up to {roms[g][1]:.0f} % at {roms[g][0].replace('_', '–')}" for g in NBDL_RUNS)
        + "). In the head-lag phase the lower neck flexes to carry the head's forward translation before the muscles "
        "are up, and afterwards the lowest levels carry the head-neck's inertial moment; every candidate change "
        "tried, in bounds or far outside, leaves a level past 150 % (docs/physiology.md).")
    add("- **NBDL, every severity: head x displacement late in the run.** The channel is ∬(head − T1 x acceleration); "
        "the volunteers' value keeps growing to 230–320 mm at 290 ms while their head rotation falls, farther than a "
        "head on a ~125 mm neck can be ahead of T1. Likely a T1 accelerometer frame or drift effect in the records.")
    low = [(r, nb[f"nbdl-15g-frontal-{r}"][RECIPE]["overall"]) for r in NBDL_RUNS[15] if nb[f"nbdl-15g-frontal-{r}"][RECIPE]["overall"] < 0.60]
    if low:
        add("- **NBDL 15 g: " + ", ".join(f"volunteer {r} ({v:.3f})" for r, v in low) + " below 0.60.** Its head "
            "follows T1 soonest of the five, as a stiffer or braced neck; one neck for every run and severity cannot be "
            "that stiff for one and as compliant as the others need (the worst-volunteer ceiling study below lifts it "
            "only with parameters fitted to the 15 g volunteers alone).")
    miss = [(s, ch, model, a, b) for s in ("stemper-rear-1.8", "stemper-rear-2.6")
            for ch, (a, b), _, model, inside in stemper_levels(s, data["tables"][s]) if not inside]
    for s, ch, model, a, b in miss:
        add(f"- **`{s}` {short(ch)}**: peaks at {model:.1f}° against {a:.1f} … {b:.1f}°: the level is stiffer in "
            "extension than these specimens (its disc stiffness comes from the in-vitro Moroney 1988 mean).")
    p = {ch: (rp, rt, mp, mt) for ch, rp, rt, mp, mt in peaks}
    roll, mx = p["head_rel_t1_x_rot_deg"], p["load_cell_mx_nm"]
    i = int(np.argmax(np.abs(ref["load_cell_mx_nm_mean"])))
    side_table = data["tables"]["kang-side"]
    at_peak = {k: side_table[k][i] for k in ("load_cell_mx_nm", "lower_neck_mx_nm", "load_cell_fy_n")}
    cell = load_cell_offset_mm()
    side = pm["kang-side"]
    add(f"- **Kang side: head roll** (R {side['channels']['head_rel_t1_x_rot_deg']['R']:.3f}, SAFER "
        f"{SAFER_KANG['kang-side']['rotx']:.3f}): the PMHS roll peaks at {roll[0]:.0f}° at {roll[1]:.0f} ms and comes "
        f"back; the passive model reaches {roll[2]:.0f}° at {roll[3]:.0f} ms (116° at 156 ms before the end-of-range "
        "stops). Up to ~70 ms the two agree; then every level is at its stop and the model's head keeps its momentum "
        "while the PMHS's rebounds: these specimens kept their muscles, skin and fascia, whose stiffness from the "
        "neutral posture on a rigid-body neck does not have (muscle tissue loading from neutral, the FE study's "
        "passive law, reaches a roll R of 0.81 but costs the volunteers' NBDL ratings 0.13–0.14; the calibration "
        "keeps the PE rest length near the MADYMO value; docs/notes/lateral.md).")
    add(f"- **Kang side: the T1 load cell's Mx** (R {side['channels']['load_cell_mx_nm']['R']:.3f}, SAFER "
        f"{SAFER_KANG['kang-side']['Mx']:.3f}; model peak {mx[2]:.0f} N·m against the PMHS mean {mx[0]:.0f} N·m). "
        f"The model's cell is the catalogue's section, {-cell[2]:.0f} mm below and {-cell[0]:.0f} mm behind C7/T1 "
        "(scripts/derive_kang_load_cell.py), zeroed at rest and filtered as the catalogue filters it (CFC 60 forces, "
        f"CFC 180 moments). The PMHS moment peaks at {mx[1]:.0f} ms, when the head has rolled only "
        f"{np.interp(mx[1], ref['time_ms'], ref['head_rel_t1_x_rot_deg_mean']):.0f}° and the shear is "
        f"{ref['load_cell_fy_n_mean'][i]:.0f} N; the model's cell then reads {at_peak['load_cell_mx_nm']:.0f} N·m "
        f"({at_peak['lower_neck_mx_nm']:.0f} about C7/T1) under {at_peak['load_cell_fy_n']:.0f} N: its moment "
        "comes with the head's roll, the PMHS's before it.")
    low_rom = max(((s_, worst(pm[s_], ("lateral_bending", "axial_rotation"))[1]) for s_ in (*KANG_TWO, LATERAL[0])),
                  key=lambda kv: kv[1][1])
    add(f"- **Lateral and axial ranges in the lateral cases.** The stops bring the worst level from 760 % (C7–T1 axial "
        f"in `{LATERAL[0]}`) to {low_rom[1][1]:.0f} % ({low_rom[1][0].replace('_', '–')} in `{low_rom[0]}`), still past "
        "150 %: at 3000 N·m/rad the stops hold every level within 135 %, but the 0.5 ms step then diverges at C1 in "
        "the 29.6 g random-excitation property test and misses |ΔR| ≤ 0.005 on Kang side; 1000 N·m/rad is the "
        "estimate and the bound (studies.calibrate).")
    rz = pm["kang-oblique"]["peaks"]["head_rel_t1_z_rot_deg"]
    add(f"- **Kang oblique: axial rotation** (R {pm['kang-oblique']['channels']['head_rel_t1_z_rot_deg']['R']:.3f}, SAFER "
        f"{SAFER_KANG['kang-oblique']['rotz']:.3f}): to 80 ms the model and the PMHS turn the same way, towards the "
        "side the head bends to, as the lower cervical levels couple the two (Panjabi 2001); then the PMHS turn back "
        f"(+22° at the end of the record) while the model's head goes on to {rz:.0f}°, held at its lateral stops, "
        "as its roll is.")
    add(f"- **Kang frontal** (R {pm['kang-frontal']['overall']:.3f}): one curve per channel, no band, from one setup; "
        "rated for completeness.")
    return L


def channel_figure(path, title, runs, reference, sd=None):
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.2))
    for ax, (ch, label) in zip(axes.flat, CHANNELS):
        t = reference["time_ms"]
        if sd is not None:
            ax.fill_between(t, reference[ch + "_mean"] - sd[ch], reference[ch + "_mean"] + sd[ch], color="0.8", label="volunteers mean ± SD")
            ax.plot(t, reference[ch + "_mean"], color="k", lw=1, label="volunteers mean")
        else:
            ax.plot(t, reference[ch], color="k", lw=1.2, label="volunteer")
        for name, (table, style) in runs.items():
            ax.plot(table["time_ms"], table[ch], style, lw=1.2, label=name)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("time (ms)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def figures(data, figs):
    """The NBDL 8 and 12 g mean-corridor plots, the Stemper angles and the Kang side and oblique channels."""
    for g in (8, 12):
        corridor = read_reference(f"nbdl_{g}g_frontal_corridor.csv")
        sd = {ch: corridor[ch + "_sd"] for ch, _ in CHANNELS}
        runs = {"severity recipe": (data["means"][g][RECIPE], "C3-"), "passive": (data["means"][g]["passive"], "C0--")}
        channel_figure(figs / f"nbdl_{g}g_mean_corridor.png",
                       f"NBDL {g} g frontal, mean pulse: passive and the severity recipe against the runs' corridor", runs, corridor, sd)
    for group, members in (("stemper", ["stemper-rear-1.8", "stemper-rear-2.6"]), ("kang_side", ["kang-side"]),
                           ("kang_oblique", ["kang-oblique"])):
        # one panel per (case, channel), six to a row
        panels = []
        for s in members:
            ref = read_reference(f"pmhs_{s.replace('-', '_')}_reference.csv")
            panels += [(s, ref, ch) for ch in (k[:-5] for k in ref if k.endswith("_mean"))]
        rows = -(-len(panels) // 6)
        fig, axes = plt.subplots(rows, 6, figsize=(13.8, 2.4 * rows), squeeze=False)
        for ax, (s, ref, ch) in zip(axes.flat, panels):
            t, table = ref["time_ms"], data["tables"][s]
            ax.fill_between(t, ref[ch + "_mean"] - ref[ch + "_sd"], ref[ch + "_mean"] + ref[ch + "_sd"], color="0.8")
            ax.plot(t, ref[ch + "_mean"], "k", lw=1, label="PMHS")
            ax.plot(table["time_ms"], table[ch], "C0-", lw=1.2, label="model, passive")
            until = ref["time_ms"][np.argmax(np.abs(ref[ch + "_mean"]))] * 1.2 if s.startswith("kang") else None
            if until is not None:
                ax.axvline(until, color="C3", lw=0.8, ls=":", label="rated to")
            ax.set_title(f"{s}: {short(ch)}", fontsize=7)
            ax.tick_params(labelsize=6)
            ax.grid(alpha=0.3)
        for ax in list(axes.flat)[len(panels):]:
            ax.set_visible(False)
        axes[0][0].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(figs / f"{group}.png", dpi=100)
        plt.close(fig)


def in_vitro(rom):
    """The ligamentous spine at ±1.5 N·m in three axes against Panjabi et al. 2001 (`rom`: examples/passive_rom)."""
    from .calibrate import PANJABI_2001
    from .fit_invitro import AXIAL_DEG, LATERAL_DEG
    L = ["\n### In vitro, three axes\n",
         "The ligamentous spine (muscles removed) under pure moments of ±1.5 N·m, each level's range (left + right, "
         "flexion + extension; deg) against Panjabi et al. 2001 (C0–C7 specimens, mean ± SD, as tabulated in J Orthop "
         "Surg Res 2024, doi 10.1186/s13018-024-04567-5; the tables: `data/validation/invitro.json`). "
         "`tests/integration/passive_stiffness.rs` holds every level within ±1 SD but two named deviations, C0–C1 in "
         "flexion-extension and the C0–C7 total (up to 1.8 and 1.2 SD), and a fused level fails it. C7–T1 is not in "
         "those specimens.\n",
         "| level | flexion-extension | Panjabi | lateral bending | Panjabi | axial rotation | Panjabi |",
         "|---|---|---|---|---|---|---|"]
    for lvl in LEVEL_ORDER[:-1]:
        cells = []
        for key, table in (("", PANJABI_2001), ("x ", LATERAL_DEG), ("z ", AXIAL_DEG)):
            value = rom[f"{key}1.5"][lvl] - rom[f"{key}-1.5"][lvl]
            mean, sd = table[lvl]
            cells.append(f"{value:.1f} | {mean} ± {sd}")
        L.append(f"| {lvl.replace('_', '–')} | " + " | ".join(cells) + " |")
    return L


def held_out(data):
    """The held-out family against its bars (tests/integration/held_out.rs)."""
    nb, pm = data["nbdl"], data["pmhs"]
    L = ["\n### Held out of the calibration\n",
         "`studies.calibrate` never rates these cases (`data/validation/held_out.json`: two NBDL runs per severity "
         "drawn by seed, and Stemper rear 1.8 m/s), in its objective or its constraints; every other row of this page is "
         "calibration conformance. Their bars were fixed before the calibration was rerun without them "
         "(`tests/integration/held_out.rs`): R ≥ 0.60 on each NBDL run with the severity recipe, passive lower, and the "
         "Stemper head-to-T1 angle R ≥ 0.80 with every level's peak inside its corridor. The NBDL mean corridors, "
         "which the calibration rates, include these runs, and the severity recipe was tuned on all 21 before it was fixed.\n",
         "| case | controller | R | bar | passive R | worst ligament |", "|---|---|---|---|---|---|"]
    for case in HELD_OUT:
        if case in nb:
            r, passive, controller, bar = nb[case][RECIPE], nb[case]["passive"]["overall"], "severity recipe", 0.60
            value = r["overall"]
        else:
            r, passive, controller, bar = pm[case], None, "passive", 0.80
            value = r["channels"]["head_rel_t1_y_rot_deg"]["R"]
        name, pct = r["injury"]["ligament_worst"]
        shown = f"{value:.3f}" + ("" if case in nb else " (head–T1)")
        L.append(f"| {case} | {controller} | {shown} | ≥ {bar:.2f} {'met' if value >= bar else '**not met**'} | "
                 f"{'–' if passive is None else f'{passive:.3f}'} | {name} {pct:.0f} % |")
    return L


def section(data, figs):
    L, peaks, ref = matrix(data)
    L += held_out(data)
    L += in_vitro(data["rom"])
    L += out_of_reach(data, peaks, ref)
    figures(data, figs)
    L += ["\n### Plots\n", "![NBDL 8 g](figures/validation/nbdl_8g_mean_corridor.png)\n",
          "![NBDL 12 g](figures/validation/nbdl_12g_mean_corridor.png)\n",
          "The 15 g plots are under *NBDL 15 g in detail* below.\n",
          "![Stemper](figures/validation/stemper.png)\n", "![Kang side](figures/validation/kang_side.png)\n",
          "![Kang oblique](figures/validation/kang_oblique.png)\n"]
    return L
