"""Held-out folds for fixed recipes: a recipe's parameters tuned on four NBDL volunteers, as a
policy is trained on them, and rated on the fifth.

    python -m neckgym.training.recipe_folds                # the default grid -> runs/recipe-folds
    python -m neckgym.training.recipe_folds --specs onset-and-hold "onset-and-hold:onset_ms=60" --out runs/two

The default grid: the literature's recipes with their variants (neckgym.recipes.LITERATURE), and
a grid over the parameters of each timed family (onset-and-hold: level, onset, hold; reflex-step:
level, delay; trigger-reflex-curve: level, onset, peak, end). Every setting is simulated and rated
with ISO/TS 18571 on each volunteer's nominal record, in one parallel Rust batch
(``neckgym.rate``). Per fold it reports the setting with the best mean R on the four training
volunteers and its R on the held-out one, against the literature recipe best on the held-out
one (the bar `neckgym.training.folds` sets a policy) and the grid's best there (both chosen in
hindsight).

Writes <out>/summary.md and <out>/ratings.json (every setting's R on every volunteer).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path
from typing import Optional, Sequence

import neckgym
from neckgym.formatting import fmt
from neckgym.recipes import LITERATURE, Recipe
from neckgym.registration import VOLUNTEERS, volunteer_scenario

from . import RUNS


def default_grid() -> list[str]:
    """The literature's recipes, then a grid over each timed family's parameters (each setting once)."""
    grid = []
    for level, onset, hold in itertools.product((0.5, 0.75, 1), (50, 60, 70, 74, 80, 90), (50, 100, 150, 225)):
        grid.append(f"onset-and-hold:level={level},onset_ms={onset},hold_ms={hold}")
    for level, delay in itertools.product((0.5, 0.75, 1), (0, 10, 15, 20, 25, 35, 50)):
        grid.append(f"reflex-step:level={level},delay_ms={delay}")
    for level, onset, peak, end in itertools.product((0.75, 1), (60, 70, 80), (85, 95, 110), (150, 250)):
        grid.append(f"trigger-reflex-curve:level={level},onset_ms={onset},peak_ms={peak},end_ms={end}")
    literature = {Recipe(s).spec for s in LITERATURE}  # a grid point may be a literature default
    return list(LITERATURE) + [s for s in dict.fromkeys(grid) if Recipe(s).spec not in literature]


def rate_grid(specs: Sequence[str], scenarios: Sequence[str], num_threads: Optional[int]) -> dict[str, dict[str, float]]:
    """Every spec's overall R on every scenario; a run that went non-finite rates 0."""
    pairs = [(spec, s) for spec in specs for s in scenarios]
    results = neckgym.rate([(s, spec) for spec, s in pairs], num_threads=num_threads)
    ratings: dict[str, dict[str, float]] = {spec: {} for spec in specs}
    for (spec, v), result in zip(pairs, results):
        ratings[spec][v] = result.get("overall") or 0.0
    return ratings


def fold_rows(ratings: dict[str, dict[str, float]], volunteers: Sequence[str]) -> list[dict]:
    """Per held-out volunteer: the setting tuned on the others, the literature's and the grid's best on it."""
    literature = [s for s in ratings if s in LITERATURE]
    rows = []
    for held_out in volunteers:
        training = [v for v in volunteers if v != held_out]
        on_training = {s: sum(r[v] for v in training) / len(training) for s, r in ratings.items()}
        tuned = max(ratings, key=on_training.get)
        best_literature = max(literature, key=lambda s: ratings[s][held_out]) if literature else None
        best_grid = max(ratings, key=lambda s: ratings[s][held_out])
        rows.append({
            "held_out": held_out, "tuned": tuned, "tuned_training": on_training[tuned],
            "tuned_overall": ratings[tuned][held_out],
            "best_literature": best_literature,
            "best_literature_overall": None if best_literature is None else ratings[best_literature][held_out],
            "best_grid": best_grid, "best_grid_overall": ratings[best_grid][held_out],
        })
    return rows


def write_summary(out: Path, ratings: dict[str, dict[str, float]], rows: list[dict]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "ratings.json").write_text(json.dumps({"ratings": ratings, "folds": rows}, indent=1) + "\n")
    lines = [
        "# Fixed recipes tuned on four volunteers, rated on the fifth", "",
        f"{len(ratings)} settings, each rated with ISO/TS 18571 on every NBDL 15 g volunteer's nominal record. "
        "Tuned: the best mean R on the four training volunteers. Best literature recipe and best setting: "
        "the best on the held-out volunteer (hindsight).", "",
        "| held out | tuned setting | its R, training four | its R, held out | best literature recipe | its R "
        "| best setting | its R |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['held_out']} | `{r['tuned']}` | {r['tuned_training']:.3f} | {r['tuned_overall']:.3f} | "
                     f"`{r['best_literature']}` | {fmt(r['best_literature_overall'])} | `{r['best_grid']}` | "
                     f"{r['best_grid_overall']:.3f} |")
    beats = sum(r["best_literature_overall"] is not None and r["tuned_overall"] > r["best_literature_overall"] for r in rows)
    lines += ["", f"The tuned setting beats the best literature recipe on {beats} of {len(rows)} held-out volunteers."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--specs", nargs="+", help="recipe specs to rate instead of the default grid")
    p.add_argument("--out", type=Path, default=RUNS / "recipe-folds", help="output directory")
    p.add_argument("--threads", type=int, help="simulation threads (default: all cores)")
    args = p.parse_args(argv)
    specs = list(dict.fromkeys(args.specs)) if args.specs else default_grid()
    try:
        by_scenario = rate_grid(specs, [volunteer_scenario(v) for v in VOLUNTEERS], args.threads)
    except ValueError as e:  # a bad spec, named by the core
        print(f"recipe_folds.py: {e}", file=sys.stderr)
        return 2
    ratings = {spec: {v: r[volunteer_scenario(v)] for v in VOLUNTEERS} for spec, r in by_scenario.items()}
    write_summary(args.out, ratings, fold_rows(ratings, VOLUNTEERS))
    print((args.out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
