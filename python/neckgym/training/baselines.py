"""The non-learned baselines of the NBDL frontal task, tuned on training runs as a policy is.

- **Tuned single recipe:** the setting of the recipe grid (`recipe_folds.default_grid`: the
  literature's recipes and grids over their level and timing) with the best mean R over the
  training runs, every severity weighted alike. What a user without RL would pick.
- **Severity-scheduled recipe:** per severity, the grid setting best on that severity's
  training runs, chosen in the run by the early T1 peak (the `severity-scheduled` controller).
  The bounds lie at the geometric means of neighbouring severities' mean early peaks on the
  training runs: the nearest severity on a log scale. The strongest non-learned baseline.
- **In-sample ceiling:** each run's own best grid setting, the best any fixed schedule does on a
  run it was tuned on.

    python -m neckgym.training.baselines                  # tuned on the 21 shared runs
    python -m neckgym.training.baselines --runs nbdl-8g-frontal-1587 nbdl-15g-frontal-1635 ... --out runs/b
    python -m neckgym.training.baselines --recipe-file data/validation/nbdl_severity_recipe.txt  # the validation's recipe

Writes <out>/baselines.json (the specs, and every setting's R on every run) and <out>/summary.md;
with --recipe-file also the severity-scheduled spec alone (the validation's recipe per severity).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

import neckgym
from neckgym import _core
from neckgym.registration import NBDL_RUNS, nbdl_severity

from . import RUNS
from .recipe_folds import default_grid, rate_grid

# the severity-scheduled recipe's sensing: the peak over the first 30 ms after T1 passes
# 0.5 g, the window in which the shared runs' severities separate (controller/scheduled.rs)
WINDOW_MS = 30.0
THRESHOLD_G = 0.5

Ratings = dict[str, dict[str, float]]  # spec -> scenario -> overall R


def grouped(scenarios: Sequence[str], key: Callable[[str], Any], refusal: str) -> dict[Any, list[str]]:
    """The scenarios grouped by `key`, in the keys' order; a scenario whose key is None is refused
    (ValueError: the scenario's name, then `refusal`)."""
    groups: dict[Any, list[str]] = {}
    for s in scenarios:
        k = key(s)
        if k is None:
            raise ValueError(f"{s!r} {refusal}")
        groups.setdefault(k, []).append(s)
    return dict(sorted(groups.items()))


def mean_of_group_means(values: dict[str, float], groups: dict[Any, list[str]]) -> float:
    """The mean over groups of each group's mean of `values`: every group counts alike."""
    return statistics.fmean(statistics.fmean(values[s] for s in group) for group in groups.values())


def by_severity(scenarios: Sequence[str]) -> dict[int, list[str]]:
    """The scenarios grouped by nominal severity (g); a scenario that is no NBDL run is refused."""
    return grouped(scenarios, nbdl_severity, "is not an NBDL frontal run (nbdl-<N>g-frontal-<run>)")


def balanced_mean(values: dict[str, float], scenarios: Sequence[str]) -> float:
    """The mean over severities of each severity's mean over its runs."""
    return mean_of_group_means(values, by_severity(scenarios))


@dataclass
class Baselines:
    single: str  # the tuned single recipe
    scheduled: str  # the severity-scheduled recipe
    per_severity: dict[int, str]  # the setting tuned per severity (g)
    bounds_g: list[float]  # the early-peak bounds between them
    early_peaks_g: dict[str, float]  # every training run's early peak

    def named(self) -> dict[str, str]:
        return {"tuned single recipe": self.single, "severity-scheduled recipe": self.scheduled}


def tune(ratings: Ratings, scenarios: Sequence[str]) -> Baselines:
    """The tuned single and severity-scheduled recipes of `ratings` on `scenarios` (NBDL runs
    of at least two severities)."""
    groups = by_severity(scenarios)
    if len(groups) < 2:
        raise ValueError(f"a severity schedule needs runs of two severities or more, got {sorted(groups)} g")
    single = max(ratings, key=lambda spec: balanced_mean(ratings[spec], scenarios))
    per_severity = {g: max(ratings, key=lambda spec: statistics.fmean(ratings[spec][s] for s in runs))
                    for g, runs in groups.items()}
    peaks = {s: _core.early_peak_g(s, WINDOW_MS, THRESHOLD_G) for s in scenarios}
    centres = [math.exp(statistics.fmean(math.log(peaks[s]) for s in runs)) for runs in groups.values()]
    bounds = [round(math.sqrt(a * b), 2) for a, b in zip(centres, centres[1:])]
    parts = [f"severity-scheduled:window_ms={WINDOW_MS:g},threshold_g={THRESHOLD_G:g}"]
    for i, spec in enumerate(per_severity.values()):
        parts += [f"{bounds[i - 1]:g}", spec] if i else [spec]
    return Baselines(single=single, scheduled="|".join(parts), per_severity=per_severity, bounds_g=bounds,
                     early_peaks_g=peaks)


def ceiling(ratings: Ratings, scenarios: Sequence[str]) -> dict[str, float]:
    """Each run's best rating over the grid."""
    return {s: max(r[s] for r in ratings.values()) for s in scenarios}


def tune_on(scenarios: Sequence[str], threads: Optional[int] = None) -> tuple[Baselines, Ratings]:
    """Rate the grid on `scenarios` and tune both baselines there."""
    ratings = rate_grid(default_grid(), scenarios, threads)
    return tune(ratings, scenarios), ratings


def write(out: Path, baselines: Baselines, ratings: Ratings, scenarios: Sequence[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    best = ceiling(ratings, scenarios)
    (out / "baselines.json").write_text(json.dumps(
        {"named": baselines.named(), "baselines": asdict(baselines), "runs": list(scenarios), "ceiling": best, "ratings": ratings}, indent=1) + "\n")
    scheduled = {s: r["overall"] or 0.0 for s, r in zip(scenarios, neckgym.rate([(s, baselines.scheduled) for s in scenarios]))}
    rows = [("tuned single recipe", baselines.single, ratings[baselines.single]),
            ("severity-scheduled recipe", baselines.scheduled, scheduled),
            ("each run's best setting (in-sample ceiling)", "—", best)]
    groups = by_severity(scenarios)
    header = "| baseline | spec | " + " | ".join(f"{g} g ({len(r)} runs)" for g, r in groups.items()) + " | overall |"
    lines = ["# Baselines tuned on the training runs", "",
             f"{len(ratings)} grid settings rated with ISO/TS 18571 on {len(scenarios)} runs; "
             "overall = the mean over severities of each severity's mean R.", "",
             header, "|" + "---|" * (len(groups) + 3)]
    for name, spec, values in rows:
        cells = " | ".join(f"{statistics.fmean(values[s] for s in runs):.3f}" for runs in groups.values())
        lines.append(f"| {name} | `{spec.replace('|', chr(92) + '|')}` | {cells} | {balanced_mean(values, scenarios):.3f} |")
    lines += ["", "Early T1 peak (g, first 30 ms after 0.5 g) per run: "
              + ", ".join(f"{s} {p:.1f}" for s, p in baselines.early_peaks_g.items())
              + f"; bounds {', '.join(f'{b:g} g' for b in baselines.bounds_g)}."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", nargs="+", default=[s for runs in NBDL_RUNS.values() for s in runs],
                   help="training runs (default: every shared NBDL frontal run)")
    p.add_argument("--out", type=Path, default=RUNS / "baselines")
    p.add_argument("--threads", type=int, help="simulation threads (default: all cores)")
    p.add_argument("--recipe-file", type=Path, help="also write the severity-scheduled spec to this file")
    args = p.parse_args(argv)
    try:
        baselines, ratings = tune_on(args.runs, args.threads)
    except ValueError as e:
        print(f"baselines.py: {e}", file=sys.stderr)
        return 2
    write(args.out, baselines, ratings, args.runs)
    if args.recipe_file:
        args.recipe_file.write_text(baselines.scheduled + "\n")
    print((args.out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
