"""IV-NIC per run and level beside its cited thresholds: the section "IV-NIC per run" of
docs/physiology.md and docs/figures/physiology/iv_nic.png.

Every NBDL run and mean with the recipe declared for its severity
(data/validation/nbdl_severity_recipe.txt), the PMHS cases passive as the specimens, and
`lateral-7g` with `reflex-step`. Each row gives, per level, the IV-NIC in the run's governing
direction: the one whose largest IV-NIC over its threshold mean is the largest (the term of the
injury index). The thresholds and the limits are the package's (`neckgym._core.IV_NIC_THRESHOLDS`,
`neckgym flexibility`).

Usage: python -m studies.iv_nic_table (about a minute on 2 cores).
"""
from __future__ import annotations

import json
import re
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import neckgym  # noqa: E402
from neckgym import _core  # noqa: E402

from . import REPO  # noqa: E402
from .nbdl_cases import HELD_OUT, PMHS_CASES, SEVERITY_RECIPE, cases  # noqa: E402
from .validation_matrix import governing_iv_nic, parse_table  # noqa: E402

DOC = REPO / "docs" / "physiology.md"
FIGURE = REPO / "docs" / "figures" / "physiology" / "iv_nic.png"
BEGIN, END = "<!-- iv-nic: begin -->", "<!-- iv-nic: end -->"
# C7-T1 first, as the other tables of the page
LEVELS = ("C7_T1", "C6_C7", "C5_C6", "C4_C5", "C3_C4", "C2_C3", "C1_C2", "C0_C1")
DIRECTIONS = tuple(_core.IV_NIC_THRESHOLDS)


def jobs():
    """(scenario, controller, recipe label, the load's direction) of every row."""
    out = [(s, SEVERITY_RECIPE, "declared", "flexion") for _, s, _ in cases()]
    load = {"stemper": "extension", "kang-side": "lateral_right", "kang-oblique": "flexion", "kang-frontal": "flexion"}
    out += [(s, "passive", "passive", next(d for k, d in load.items() if s.startswith(k))) for s in PMHS_CASES]
    out.append(("lateral-7g", "reflex-step", "`reflex-step`", "lateral_right"))
    return out


def threshold(direction, level):
    return _core.IV_NIC_THRESHOLDS[direction][level]


def cell(value, direction, level):
    mean, _, high, _ = threshold(direction, level)
    text = f"{value:.1f}"
    if high is not None and value > high:
        return f"**{text}**†"
    return f"**{text}**" if value > mean else text


def moment_accounts(scenario, controller):
    """`neckgym moments` of every level: {level: {column: array}} (N·m, deg, ms)."""
    out = {}
    for lv in LEVELS:
        text = subprocess.run([str(REPO / "target" / "release" / "neckgym"), "moments", "--scenario", scenario,
                               "--controller", controller, "--level", lv], capture_output=True, text=True,
                              check=True).stdout.splitlines()
        out[lv] = parse_table(text)
    return out


def account_rows(accounts):
    """Per level, at its peak flexion-resisting section moment: time, rotation and each part's share."""
    rows = []
    for lv, t in accounts.items():
        i = int(np.argmax(t["section_y_nm"]))
        ligaments = sum(v[i] for k, v in t.items() if k.startswith("ligament_") and k.endswith("_y_nm"))
        parts = {"disc": t["disc_y_nm"][i], "facets": t["facets_y_nm"][i], "muscles": t["muscles_y_nm"][i],
                 "ligaments": ligaments}
        rows.append((lv, t["time_ms"][i], t["rot_y_deg"][i], t["section_y_nm"][i], parts))
    return rows


def account_section(declared, passive, limits):
    L = ["### Each level's moment, accounted for\n"]
    add = L.append
    add("`neckgym moments --level <level>` splits a level's section moment (the chain above on the body below, "
        "about the level's disc centre on that body, in its axes) into the disc, the facets, each ligament and the "
        "muscles that cross the level; the section moment itself comes from the motion of the chain above "
        "(Newton–Euler), and the parts sum to it at every sample (to rounding; the bar of `tests/integration/moment_account.rs` is 1 %). "
        "At each level's peak flexion-resisting moment, NBDL 15 g mean pulse (N·m; + resists flexion):\n")
    add("| level | controller | at (ms) | rotation (deg) | section | disc | facets | ligaments | muscles |")
    add("|---|---|---|---|---|---|---|---|---|")
    for label, accounts in (("declared", declared), ("passive", passive)):
        for lv, t, rot, section, parts in account_rows(accounts):
            add(f"| {lv.replace('_', '–')} | {label} | {t:.0f} | {rot:.1f} | {section:.1f} | "
                + " | ".join(f"{parts[k]:.1f}" for k in ("disc", "facets", "ligaments", "muscles")) + " |")
    dec = {lv: (t, rot, section, parts) for lv, t, rot, section, parts in account_rows(declared)}
    up = {lv: (t, rot, section, parts) for lv, t, rot, section, parts in account_rows(passive)}
    flex = {lv: float(np.max(passive[lv]["rot_y_deg"])) for lv in ("C0_C1", "C1_C2")}
    add("\n**Why C0–C1 and C1–C2 do not flex with the declared recipe.** Not their passive properties: under the "
        f"flexibility test's 1.5 N·m they flex {limits['C0_C1']['flexion_deg']:.1f}° and "
        f"{limits['C1_C2']['flexion_deg']:.1f}°, more than any lower level. The muscles that cross them carry the "
        f"head's flexion moment: {dec['C0_C1'][3]['muscles']:.0f} of {dec['C0_C1'][2]:.0f} N·m at C0–C1 and "
        f"{dec['C1_C2'][3]['muscles']:.0f} of {dec['C1_C2'][2]:.0f} N·m at C1–C2, with the recipe's skull extensors "
        f"active, so the two levels sit at {dec['C0_C1'][1]:.1f}° and {dec['C1_C2'][1]:.1f}° at that moment. Even "
        f"passive the muscles carry {up['C0_C1'][3]['muscles']:.0f} of {up['C0_C1'][2]:.0f} N·m at C0–C1: the long "
        "skull extensors, above all semispinalis capitis (skull to T1), are stretched by the whole neck's flexion, "
        "and their parallel elastic force holds the head back (669 N a side at 140 ms, 2.8 × its maximum isometric "
        "force, with no activation: `examples/level_moments.rs C0_C1 passive` with `PER_MUSCLE=1`). Passive, C0–C1 "
        f"and C1–C2 flex at most {flex['C0_C1']:.1f}° and {flex['C1_C2']:.1f}°, about their 1.5 N·m limits, and the "
        "rest of the head's flexion relative to T1 is taken below C2. That is the model's muscle geometry and "
        "passive law, not a measured behaviour: one semispinalis capitis fascicle with a 68 mm optimal fibre length "
        "spans seven levels here. The NBDL analyses describe head lag (the upper neck extends while the head "
        "translates) and then flexion of the whole neck; the model shows the lag (C1–C2 extends to about −18° at "
        "100 ms) but not the upper-cervical flexion after it. Splitting the long extensors into fascicles per level "
        "and revisiting their fibre lengths is the next step; it changes the muscle set and with it every recipe, "
        "policy and calibration.\n")
    add("**The lower levels' passive tissue against dynamic flexion in vitro.** Voo et al. (1998) flexed single "
        "cervical levels dynamically to failure at 22.9–34.4° and 14.0–31.8 N·m. At each lower level's peak "
        "flexion-resisting moment, the passive tissue (disc, facets and ligaments) carries:\n")
    add("| level | controller | rotation (deg) | passive tissue (N·m) | against Voo et al. 1998 |")
    add("|---|---|---|---|---|")
    for label, rows in (("declared", dec), ("passive", up)):
        for lv in ("C7_T1", "C6_C7", "C5_C6", "C4_C5"):
            _, rot, _, parts = rows[lv]
            tissue = parts["disc"] + parts["facets"] + parts["ligaments"]
            if rot > 34.4:
                verdict = f"past the failure range by {rot - 34.4:.1f}°"
            elif rot >= 22.9:
                verdict = ("inside the failure range" if tissue <= 31.8 else
                           f"inside its rotations, {tissue - 31.8:.1f} N·m above its moments")
            else:
                verdict = "below the failure range"
            add(f"| {lv.replace('_', '–')} | {label} | {rot:.1f} | {tissue:.1f} | {verdict} |")
    return "\n".join(L)


def limits_table():
    out = subprocess.run([str(REPO / "target" / "release" / "neckgym"), "flexibility", "--json"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def section(ratings, limits):
    L = [BEGIN, "## IV-NIC per run", ""]
    add = L.append
    add("*Generated by `python -m studies.iv_nic_table`; regenerate with it (about a minute). "
        "Do not edit by hand.*\n")
    add("IV-NIC (Panjabi, Ivancic and co-workers) divides a level's dynamic rotation by its physiological "
        "limit in the same direction: the rotation the intact ligamentous spine reaches under 1.5 N·m on "
        "the head. The limits below are the model's own (`neckgym flexibility`, stored in the model file "
        "as `physiological_limits`). Its thresholds were found on whole cadaveric spines with muscle force "
        "replication on a bench-top sled, as subfailure laxity in a flexibility test after the run: a value "
        "past threshold flags a risk, it proves no fault, and for a volunteer's run it is a figure to "
        "report, not a cap.\n")
    add("**The thresholds**, mean (95 % confidence bounds). The abstracts give the ends of each paper's "
        "range of levels; the levels between are in the papers' tables, which were not at hand, and take "
        "2.0 (the frontal mean) until they are, as does every axial rotation:\n")
    add("| direction | source | " + " | ".join(lv.replace("_", "–") for lv in LEVELS) + " |")
    add("|---|---|" + "---|" * len(LEVELS))
    for d in ("flexion", "extension", "lateral_right", "axial_left"):
        row = []
        for lv in LEVELS:
            mean, lo, hi, _ = threshold(d, lv)
            row.append(f"{mean:.1f} ({lo:.1f}–{hi:.1f})" if lo is not None else "2.0 *")
        source = next((threshold(d, lv)[3] for lv in LEVELS if threshold(d, lv)[1] is not None),
                      "none published")
        name = {"lateral_right": "lateral bending (either side)", "axial_left": "axial rotation (either side)"}.get(d, d)
        add(f"| {name} | {source} | " + " | ".join(row) + " |")
    add("\n\\* not in the sources at hand: 2.0.\n")
    add("**The limits** (deg at 1.5 N·m, the model's ligamentous spine):\n")
    add("| direction | " + " | ".join(lv.replace("_", "–") for lv in LEVELS) + " |")
    add("|---|" + "---|" * len(LEVELS))
    for d in DIRECTIONS:
        add(f"| {d.replace('_', ' ')} | " + " | ".join(f"{limits[lv][d + '_deg']:.2f}" for lv in LEVELS) + " |")
    add("\n**Per run**, the IV-NIC of each level in the direction of the load (flexion in frontal and oblique "
        "runs, extension in rear ones, bending to the right when the right side is struck), and in the governing "
        "direction where that differs (the one whose IV-NIC over its threshold the injury index takes); **bold** "
        "past the threshold's mean, † past its upper 95 % bound as well. NBDL runs with the recipe declared for "
        "their severity (`data/validation/nbdl_severity_recipe.txt`), the PMHS cases passive, `lateral-7g` with "
        "`reflex-step`; held-out cases are marked (h):\n")
    add("| case | recipe | direction | " + " | ".join(lv.replace("_", "–") for lv in LEVELS) + " | index term |")
    add("|---|---|---|" + "---|" * len(LEVELS) + "---|")
    for (scenario, _, recipe, load), r in zip(jobs(), ratings):
        held = " (h)" if scenario in HELD_OUT else ""
        if "error" in r:
            add(f"| `{scenario}`{held} | {recipe} | failed: {r['error']} |" + " |" * (len(LEVELS) + 1))
            continue
        iv = r["injury"]["iv_nic"]
        governing = governing_iv_nic(iv)[1]
        for d in dict.fromkeys([load, governing]):
            term = f"{r['injury']['injury_index']['iv_nic']:.2f}" if d == governing else ""
            add(f"| `{scenario}`{held} | {recipe} | {d.replace('_', ' ')} | "
                + " | ".join(cell(iv[lv][d], d, lv) for lv in LEVELS) + f" | {term} |")
    add(f"\n![IV-NIC per level](figures/physiology/{FIGURE.name})\n")
    add(account_section(moment_accounts("nbdl-15g-frontal", SEVERITY_RECIPE),
                        moment_accounts("nbdl-15g-frontal", "passive"), limits))
    add("")
    add(END)
    return "\n".join(L)


def figure(ratings):
    by_name = {s: r for (s, *_), r in zip(jobs(), ratings) if "error" not in r}
    shown = [("nbdl-8g-frontal", "flexion"), ("nbdl-12g-frontal", "flexion"), ("nbdl-15g-frontal", "flexion"),
             ("stemper-rear-2.6", "extension"), ("kang-side", "lateral_right")]
    fig, ax = plt.subplots(figsize=(9, 4.2))
    x = range(len(LEVELS))
    width = 0.16
    for k, (name, d) in enumerate(shown):
        iv = by_name[name]["injury"]["iv_nic"]
        ax.bar([i + (k - 2) * width for i in x], [iv[lv][d] for lv in LEVELS], width,
               label=f"{name} ({d.replace('_', ' ')})")
    for i, lv in enumerate(LEVELS):
        for d, marker in (("flexion", "v"), ("extension", "^"), ("lateral_right", "s")):
            mean, lo, hi, _ = threshold(d, lv)
            if lo is not None:
                ax.errorbar(i, mean, yerr=[[mean - lo], [hi - mean]], fmt=marker, color="k", capsize=3,
                            label=f"cited threshold, {d.replace('_right', '').replace('_', ' ')}")
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), fontsize=7, ncol=2)
    ax.set_xticks(list(x), [lv.replace("_", "–") for lv in LEVELS])
    ax.set_ylabel("IV-NIC (rotation / rotation at 1.5 N·m)")
    ax.set_title("IV-NIC per level; black: the cited thresholds, mean and 95 % bounds")
    ax.axhline(2.0, color="0.6", lw=0.8, ls="--")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


def with_section(text, new_section):
    """``text`` with its IV-NIC section replaced by ``new_section`` (appended if it has none)."""
    pattern = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if pattern.search(text):
        return pattern.sub(lambda _: new_section, text)
    return text.rstrip("\n") + "\n\n" + new_section + "\n"


def kept_section(text):
    """The IV-NIC section of ``text``, or ''; physiology_study keeps it when it rewrites the page."""
    m = re.search(re.escape(BEGIN) + ".*?" + re.escape(END), text, re.S)
    return m[0] if m else ""


def main():
    ratings = neckgym.rate([(s, c) for s, c, _, _ in jobs()])
    figure(ratings)
    DOC.write_text(with_section(DOC.read_text(), section(ratings, limits_table())))
    print(f"wrote the IV-NIC section of {DOC} and {FIGURE}")


if __name__ == "__main__":
    main()
