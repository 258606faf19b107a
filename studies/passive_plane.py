"""Can the passive tissue alone hold the PMHS and keep the volunteers? (docs/notes/lateral.md)

In every Kang case the shipped model follows the PMHS rotation to ~70 ms, then goes on where
the specimens stop: side roll 84° against 54°, frontal flexion 94° against 67°. The muscles'
parallel elastic element (PE) is the passive tissue that a PMHS neck is mostly made of, and its
law is uncertain (the MADYMO set starts it at 1.2 × the neutral fibre length, the FE
neck law at 1.0). This study rates the whole matrix over the law's plane (rest length × strain
at Fmax × shape), two end-of-range stop stiffnesses, and the lateral stops' position as a
fraction of the White & Panjabi one-side ranges (the in-vivo videofluoroscopy of Lan et al. 2014,
BMC Musculoskelet Disord 15:273, 46 healthy adults, puts C2-C3..C6-C7 at 0.77-0.90 of them):
  * the NBDL mean corridors with the declared severity recipe (data/validation/nbdl_severity_recipe.txt);
  * Stemper rear and the three Kang cases, passive, as the PMHS.
It reports each model's ratings, the head's peak rotation in Kang side and frontal, and the
worst level's % of its range, then the Pareto front between the NBDL means and Kang side.

Each candidate is the embedded model (``neckgym._core.DEFAULT_MODEL_JSON``) with the muscles'
PE law and the stops changed, written to a temporary file and rated in process
(``neckgym.rate(..., model_path=...)``); the shipped model is never modified. Stops stiffer than
3000 N·m/rad leave the 0.5 ms step (10000 diverges in Kang side at 98 ms: docs/notes/lateral.md).

Usage: python -m studies.passive_plane [--rest 1.0 1.175 ...] [--strain ...] [--shape ...]
[--stops ...] [--out runs/passive_plane.md] [--lateral-range ...] (or `make passive-plane`, under a minute on 2 cores).
"""
from __future__ import annotations

import argparse
import itertools
import copy
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
from tqdm import tqdm

import neckgym
from neckgym import _core

from .nbdl_cases import PMHS_CASES as PMHS
from .nbdl_cases import SEVERITY_RECIPE, cases
from .validation_matrix import worst

NBDL_MEANS = [name for _, name, is_mean in cases() if is_mean]
# the grid, and each axis's bounds (the validator's own are wider; these keep to the literature)
GRID = {"rest": (1.0, 1.1, 1.1625, 1.25), "strain": (0.2, 0.3, 0.45, 0.6, 0.8), "shape": (2.0, 4.0, 7.0, 10.0),
        "stops": (1000.0, 3000.0), "lateral_range": (1.0, 0.8, 0.6)}
BOUNDS = {"rest": (1.0, 1.5), "strain": (0.1, 1.0), "shape": (1.0, 12.0), "stops": (100.0, 3000.0),
          "lateral_range": (0.4, 1.0)}
# the PE law a model file gets where it names none: the MADYMO set's (src/model/file.rs)
MODEL_FILE_PE_DEFAULTS = {"pe_rest_length_factor": 1.2, "pe_strain_at_fmax": 0.8, "pe_shape": 10.0}
NBDL_BAR = 0.70  # the bar on each severity's mean corridor


def candidate(base: dict, rest: float, strain: float, shape: float, stops: float, lateral_range: float = 1.0) -> dict:
    """The model `base` (a model file's JSON object) with its PE law and its stops' stiffness set,
    and its lateral-bending stops moved to `lateral_range` × their range."""
    m = copy.deepcopy(base)
    m["muscle_parameters"].update(pe_rest_length_factor=rest, pe_strain_at_fmax=strain, pe_shape=shape)
    for b in m["bushings"]:
        b["stop_stiffness_nm_per_rad"] = [stops if k > 0 else 0.0 for k in b["stop_stiffness_nm_per_rad"]]
        if b["rotation_limit_rad"][0] is not None:
            b["rotation_limit_rad"][0] *= lateral_range
    return m


def summarise(jobs, results) -> dict:
    """Overall R per scenario (None for a run that went non-finite), the head's peaks and the worst level."""
    out = {"overall": {}, "peak_deg": {}, "worst_rom_percent": 0.0, "errors": []}
    for (scenario, _), r in zip(jobs, results):
        if "error" in r:
            out["overall"][scenario] = None
            out["errors"].append(f"{scenario}: {r['error']}")
            continue
        out["overall"][scenario] = r["overall"]
        out["peak_deg"][scenario] = {a: r["peaks"].get(f"head_rel_t1_{a}_rot_deg", 0.0) for a in "xy"}
        _, (_, rom) = worst(r)
        out["worst_rom_percent"] = max(out["worst_rom_percent"], rom)
    return out


def shipped(base: dict) -> dict:
    """The grid point of the model `base`: its PE law and its stops' stiffness, lateral stops at 1 × range."""
    mp = {**MODEL_FILE_PE_DEFAULTS, **base["muscle_parameters"]}
    stops = max(k for b in base["bushings"] for k in b["stop_stiffness_nm_per_rad"])
    return {"rest": mp["pe_rest_length_factor"], "strain": mp["pe_strain_at_fmax"], "shape": mp["pe_shape"],
            "stops": stops, "lateral_range": 1.0}


def nbdl_average(summary: dict) -> float:
    """The NBDL mean corridors' average overall R of one model's summary."""
    return float(np.mean([summary["overall"][c] for c in NBDL_MEANS]))


def rate_model(model: dict) -> dict:
    jobs = [(s, SEVERITY_RECIPE) for s in NBDL_MEANS] + [(s, "passive") for s in PMHS]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.json"
        path.write_text(json.dumps(model))
        return summarise(jobs, neckgym.rate(jobs, model_path=path))


def pareto(points):
    """Indices of the points (a, b) that no other point beats in both (larger is better), by a."""
    front = [i for i, (a, b) in enumerate(points)
             if not any(a2 >= a and b2 >= b and (a2, b2) != (a, b) for a2, b2 in points)]
    return sorted(front, key=lambda i: points[i][0])


def fmt(x):
    return "diverged" if x is None else f"{x:.3f}"


def table(rows) -> list[str]:
    lines = ["| rest | strain at Fmax | shape | stops (N·m/rad) | lateral stops (× range) | NBDL 8 / 12 / 15 g | Stemper 1.8 / 2.6 | Kang side / oblique "
             "/ frontal | side roll peak (°) | frontal flexion peak (°) | worst level (% of range) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p, s in rows:
        o, pk = s["overall"], s["peak_deg"]
        lines.append(f"| {p['rest']:g} | {p['strain']:g} | {p['shape']:g} | {p['stops']:g} | {p['lateral_range']:g} | "
                     + " / ".join(fmt(o[c]) for c in NBDL_MEANS) + " | "
                     + " / ".join(fmt(o[c]) for c in PMHS[:2]) + " | " + " / ".join(fmt(o[c]) for c in PMHS[2:]) + " | "
                     + f"{pk.get('kang-side', {}).get('x', float('nan')):.0f} | {pk.get('kang-frontal', {}).get('y', float('nan')):.0f} | "
                     + f"{s['worst_rom_percent']:.0f} |")
    return lines


def report(rows) -> str:
    ok = [(p, s) for p, s in rows if not s["errors"]]
    nbdl = [nbdl_average(s) for _, s in ok]
    side = [s["overall"]["kang-side"] for _, s in ok]
    front = [ok[i] for i in pareto(list(zip(nbdl, side)))]
    keeping = [(p, s) for p, s in ok if all(s["overall"][c] >= NBDL_BAR for c in NBDL_MEANS)]
    best = max(keeping, key=lambda r: r[1]["overall"]["kang-side"], default=None)
    out = [f"# The passive tissue's plane: {len(rows)} models, {len(rows) - len(ok)} diverged", "",
           "NBDL means with the severity recipe; Stemper and Kang passive (ISO/TS 18571 overall R).", "",
           "## Pareto front: the NBDL means' average against Kang side", ""] + table(front)
    out += ["", f"## Every NBDL mean ≥ {NBDL_BAR}: the best Kang side", ""]
    out += table([best]) if best else ["none keeps the bar"]
    out += ["", "## Every model", ""] + table(rows)
    for p, s in rows:
        for e in s["errors"]:
            out.append(f"- {p}: {e}")
    return "\n".join(out) + "\n"


def plot(rows, path: Path):
    """Each model's NBDL means' average against its Kang side R, by the lateral stops' position."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [(p, s) for p, s in rows if not s["errors"]]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for lateral, marker in zip(sorted({p["lateral_range"] for p, _ in ok}, reverse=True), "os^vD"):
        pts = [(nbdl_average(s), s["overall"]["kang-side"]) for p, s in ok if p["lateral_range"] == lateral]
        ax.scatter(*zip(*pts), s=14, marker=marker, alpha=0.7, label=f"lateral stops at {lateral:g} × range")
    ship = shipped(json.loads(_core.DEFAULT_MODEL_JSON))
    for s in [s for p, s in ok if p == ship][:1]:
        ax.scatter([nbdl_average(s)], [s["overall"]["kang-side"]], s=90, facecolors="none", edgecolors="k",
                   label="shipped")
    ax.axvline(NBDL_BAR, color="0.5", lw=0.8, ls="--")
    ax.axhline(0.65, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel("NBDL 8 / 12 / 15 g mean corridors, average R (severity recipe)")
    ax.set_ylabel("Kang side R (passive)")
    ax.set_title("The muscles' passive law and the stops: volunteers against PMHS")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bounded(name):
    lo, hi = BOUNDS[name]

    def parse(text):
        v = float(text)
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{name} {v:g} outside [{lo:g}, {hi:g}]")
        return v
    return parse


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for name in GRID:
        ap.add_argument(f"--{name.replace('_', '-')}", dest=name, type=bounded(name), nargs="+", default=list(GRID[name]),
                        help=f"values in [{BOUNDS[name][0]:g}, {BOUNDS[name][1]:g}] (default: %(default)s)")
    ap.add_argument("--out", type=Path, help="write the report here (default: standard output)")
    ap.add_argument("--plot", type=Path, help="also draw every model's NBDL against Kang side R to this PNG")
    args = ap.parse_args(argv)
    base = json.loads(_core.DEFAULT_MODEL_JSON)
    points = [dict(zip(GRID, v)) for v in itertools.product(*(getattr(args, n) for n in GRID))]
    rows = [(p, rate_model(candidate(base, **p))) for p in tqdm(points, unit="model", desc="passive plane")]
    text = report(rows)
    if args.plot:
        plot(rows, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        print(text, end="")


if __name__ == "__main__":
    main()
