"""The non-learned baselines, tuned on training scenarios as a policy is trained there: one tuner,
parametrised by the task's measure and grouping (`SEVERITY`, `DIRECTION`).

- **Tuned single recipe:** the grid setting best over every training scenario, every group
  weighted alike. What a user without RL would pick.
- **Scheduled recipe:** per group, the grid setting best on that group's training scenarios,
  chosen in the run by what T1's first milliseconds show (the `severity-scheduled` or
  `direction-scheduled` controller). The strongest non-learned baseline.
- **In-sample ceiling:** each scenario's own best grid setting.

The two tasks:
- `SEVERITY`, the NBDL frontal runs by ISO/TS 18571 R (higher is better), on `recipe_grid`; the
  schedule's bounds lie at the geometric means of neighbouring severities' mean early T1 peaks
  (the peak over the first 30 ms after T1 passes 0.5 g): the nearest severity on a log scale.
- `DIRECTION`, turned pulses by the neck injury index (lower is better), on `protect_grid`, under
  the id's 25 ms reaction latency (no muscle acts until 25 ms after T1 passes 0.5 g, as for the
  policy); the schedule picks the sector of the nearest training direction from T1's mean push
  over the first 20 ms after 0.5 g, short of the neck's response (~50 ms).

    python -m neckgym.training.baselines                        # the 21 NBDL runs: runs/baselines
    python -m neckgym.training.baselines --task direction       # the training directions: runs/direction-baselines
    python -m neckgym.training.baselines --scenarios nbdl-8g-frontal-1587 nbdl-15g-frontal-1635 ... --out runs/b
    python -m neckgym.training.baselines --recipe-file data/validation/nbdl_severity_recipe.txt  # the validation's recipe

Writes <out>/baselines.json (the specs, and every setting's rating on every scenario) and
<out>/summary.md; with --recipe-file also the scheduled spec alone.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import statistics
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

import neckgym
from neckgym import _core
from neckgym.recipes import LITERATURE, Recipe
from neckgym.registration import (ENV_CONFIGS, NBDL_RUNS, TRAIN_DIRECTIONS_DEG, direction_scenarios, nbdl_severity,
                                  scenario_direction)

from . import RUNS

Ratings = dict[str, dict[str, float]]  # spec -> scenario -> rating (R or injury index)
Point = tuple[float, float]  # (effort: mean u², injury index)
SINGLE = "tuned single recipe"
# the terms of the neck injury index (rating/injury_index.rs), as the protect task names them
INDEX_TERMS = ("nij", "nic", "head_angular_accel", "ligament", "iv_nic")
# the direction id's unaware occupant, under which its recipes are tuned as the policy trains
REACTION_LATENCY_MS = ENV_CONFIGS["neckgym/AnyDirection-v1"]["reaction_latency_ms"]
# a run that went non-finite counts as every index term at its cap and every muscle full, and R 0
FAILED_INDEX = 5.0
FAILED_EFFORT = 1.0


def unique_after_literature(grid: list[str]) -> list[str]:
    """The literature's recipes, then each grid setting once (a grid point may be a literature default)."""
    literature = {Recipe(s).spec for s in LITERATURE}
    return list(LITERATURE) + [s for s in dict.fromkeys(grid) if Recipe(s).spec not in literature]


def recipe_grid() -> list[str]:
    """The tracking grid: the literature's recipes, then grids over each timed family's parameters
    (onset-and-hold: level, onset, hold; reflex-step: level, delay; trigger-reflex-curve: level,
    onset, peak, end)."""
    grid = []
    for level, onset, hold in itertools.product((0.5, 0.75, 1), (50, 60, 70, 74, 80, 90), (50, 100, 150, 225)):
        grid.append(f"onset-and-hold:level={level},onset_ms={onset},hold_ms={hold}")
    for level, delay in itertools.product((0.5, 0.75, 1), (0, 10, 15, 20, 25, 35, 50)):
        grid.append(f"reflex-step:level={level},delay_ms={delay}")
    for level, onset, peak, end in itertools.product((0.75, 1), (60, 70, 80), (85, 95, 110), (150, 250)):
        grid.append(f"trigger-reflex-curve:level={level},onset_ms={onset},peak_ms={peak},end_ms={end}")
    return unique_after_literature(grid)


def protect_grid() -> list[str]:
    """The protective grid: the literature's recipes, then grids over each family's level and
    timing: every muscle on at a fixed time (0 ms: braced before the pulse) and held or not, and
    the reflex step on the muscles that resist the impact's direction (all=0) or on every muscle
    (all=1: co-contraction)."""
    grid = []
    for level, onset in itertools.product((0.25, 0.5, 0.75, 1), (0, 25, 50, 75)):
        grid.append(f"fixed-onset:level={level},onset_ms={onset}")
    for level, onset, hold in itertools.product((0.5, 0.75, 1), (0, 25, 50, 74), (100, 150, 225)):
        grid.append(f"onset-and-hold:level={level},onset_ms={onset},hold_ms={hold}")
    for level, delay, every in itertools.product((0.25, 0.5, 0.75, 1), (0, 10, 25, 50), (0, 1)):
        grid.append(f"reflex-step:level={level},delay_ms={delay},all={every}")
    return unique_after_literature(grid)


def injury_index(result: dict) -> float:
    """The injury index of one `neckgym.rate` result."""
    if "error" in result:
        return FAILED_INDEX
    return float(result["injury"]["injury_index"]["index"])


def overall_r(result: dict) -> float:
    """The ISO/TS 18571 overall R of one `neckgym.rate` result (0 for a run gone non-finite)."""
    return result.get("overall") or 0.0


def rate_with(measure: Callable[[dict], float], specs: Sequence[str], scenarios: Sequence[str],
              num_threads: Optional[int] = None, reaction_latency_ms: Optional[float] = None) -> Ratings:
    """Every spec's `measure` on every scenario, in one parallel Rust batch (``neckgym.rate``)."""
    pairs = [(spec, s) for spec in specs for s in scenarios]
    results = neckgym.rate([(s, spec) for spec, s in pairs], num_threads=num_threads,
                           reaction_latency_ms=reaction_latency_ms)
    ratings: Ratings = {spec: {} for spec in specs}
    for (spec, s), result in zip(pairs, results):
        ratings[spec][s] = measure(result)
    return ratings


def rate_grid(specs: Sequence[str], scenarios: Sequence[str], num_threads: Optional[int] = None) -> Ratings:
    """Every spec's overall R on every scenario."""
    return rate_with(overall_r, specs, scenarios, num_threads)


def rate_indices(specs: Sequence[str], scenarios: Sequence[str], num_threads: Optional[int] = None) -> Ratings:
    """Every spec's injury index on every scenario, under the direction id's reaction latency."""
    return rate_with(injury_index, specs, scenarios, num_threads, REACTION_LATENCY_MS)


def rate_points(specs: Sequence[str], scenarios: Sequence[str]) -> dict[str, Point]:
    """Every spec's mean (effort, index) over `scenarios`, under the reaction latency."""
    results = neckgym.rate([(s, spec) for spec in specs for s in scenarios], reaction_latency_ms=REACTION_LATENCY_MS)
    points = {}
    for k, spec in enumerate(specs):
        runs = results[k * len(scenarios):(k + 1) * len(scenarios)]
        effort = [FAILED_EFFORT if "error" in r else r["effort"]["mean_u2"] for r in runs]
        points[spec] = (statistics.fmean(effort), statistics.fmean(injury_index(r) for r in runs))
    return points


def within_budget(points: dict[str, Point], budget: float) -> Optional[str]:
    """The setting with the lowest index among those whose effort fits the budget (mean u²)."""
    fitting = [name for name, (effort, _) in points.items() if effort <= budget + 1e-12]
    return min(fitting, key=lambda n: points[n][1]) if fitting else None


def budget_recipe(scenarios: Sequence[str], budget: float) -> Optional[str]:
    """The recipe of the protective grid (or passive) with the lowest mean index on `scenarios`
    among those whose mean effort there fits the budget: the open-loop recipes' point of the front."""
    return within_budget(rate_points(["passive", *protect_grid()], scenarios), budget)


def severity_schedule(per_group: dict[str, str], groups: dict[Any, list[str]]) -> tuple[str, dict[str, Any]]:
    """The severity-scheduled spec switching between `per_group`'s settings at the geometric
    midpoints of neighbouring severities' early T1 peaks; with the peaks and bounds (g)."""
    window_ms, threshold_g = 30.0, 0.5  # the window in which the shared runs' severities separate
    peaks = {s: _core.early_peak_g(s, window_ms, threshold_g) for runs in groups.values() for s in runs}
    centres = [math.exp(statistics.fmean(math.log(peaks[s]) for s in runs)) for runs in groups.values()]
    bounds = [round(math.sqrt(a * b), 2) for a, b in zip(centres, centres[1:])]
    parts = [f"severity-scheduled:window_ms={window_ms:g},threshold_g={threshold_g:g}"]
    for i, spec in enumerate(per_group.values()):
        parts += [f"{bounds[i - 1]:g}", spec] if i else [spec]
    return "|".join(parts), {"bounds_g": bounds, "early_peaks_g": peaks}


def direction_schedule(per_group: dict[str, str], groups: dict[Any, list[str]]) -> tuple[str, dict[str, Any]]:
    """The direction-scheduled spec: each training direction's setting in its sector."""
    parts = ["direction-scheduled:window_ms=20,threshold_g=0.5"]
    for d, spec in per_group.items():
        parts += [d, spec]
    return "|".join(parts), {}


@dataclass(frozen=True)
class Task:
    """What the baselines are tuned for: the grid, how a setting is rated on a scenario and which
    way is better, and the grouping the schedule switches between."""
    group: str  # the grouping, "severity" or "direction"
    plural: str
    unit: str  # the group key's unit, "g" or "°"
    measure: str  # what a rating is
    higher_is_better: bool
    grid: Callable[[], list[str]]
    rate: Callable[[Sequence[str], Sequence[str], Optional[int]], Ratings]
    key: Callable[[str], Any]  # a scenario's group (None: not of this task)
    refusal: str  # why a scenario without a group is refused
    schedule: Callable[[dict[str, str], dict[Any, list[str]]], tuple[str, dict[str, Any]]]

    @property
    def scheduled_name(self) -> str:
        return f"{self.group}-scheduled recipe"

    def best(self, candidates, score: Callable[[str], float]) -> str:
        return (max if self.higher_is_better else min)(candidates, key=score)

    def groups(self, scenarios: Sequence[str]) -> dict[Any, list[str]]:
        """The scenarios grouped by their key, in the keys' order; a scenario without one is refused."""
        groups: dict[Any, list[str]] = {}
        for s in scenarios:
            k = self.key(s)
            if k is None:
                raise ValueError(f"{s!r} {self.refusal}")
            groups.setdefault(k, []).append(s)
        return dict(sorted(groups.items()))

    def balanced_mean(self, values: dict[str, float], scenarios: Sequence[str]) -> float:
        """The mean over groups of each group's mean of `values`: every group counts alike."""
        return statistics.fmean(statistics.fmean(values[s] for s in group) for group in self.groups(scenarios).values())

    def group_means(self, values: dict[str, float]) -> dict[str, float]:
        """The mean of `values` (per scenario) over each group's scenarios, keyed by the group as text."""
        return {f"{k:g}": statistics.fmean(values[s] for s in group) for k, group in self.groups(list(values)).items()}


SEVERITY = Task("severity", "severities", "g", "mean ISO/TS 18571 R", True, recipe_grid, rate_grid, nbdl_severity,
                "is not an NBDL frontal run (nbdl-<N>g-frontal-<run>)", severity_schedule)
DIRECTION = Task("direction", "directions", "°", "mean neck injury index", False, protect_grid, rate_indices, scenario_direction,
                 "names no direction (<shape>@<deg>deg)", direction_schedule)
TASKS = {t.group: t for t in (SEVERITY, DIRECTION)}


@dataclass
class Baselines:
    task: str  # the Task's group
    single: str  # the tuned single recipe
    scheduled: Optional[str]  # the scheduled recipe (None: the scenarios are of one group)
    per_group: dict[str, str]  # the setting tuned per group (its key as text: g or deg)
    sensing: dict[str, Any] = field(default_factory=dict)  # the severity schedule's early peaks and bounds (g)

    def named(self) -> dict[str, str]:
        scheduled = {TASKS[self.task].scheduled_name: self.scheduled} if self.scheduled else {}
        return {SINGLE: self.single, **scheduled}


def tune(ratings: Ratings, scenarios: Sequence[str], task: Task = SEVERITY, schedule: bool = True) -> Baselines:
    """The tuned single and (with `schedule`: scenarios of two groups or more) scheduled recipes of
    `ratings` on `scenarios`."""
    groups = task.groups(scenarios)
    if schedule and len(groups) < 2:
        raise ValueError(f"a {task.group} schedule needs scenarios of two {task.plural} or more, got "
                         f"{', '.join(f'{k:g} {task.unit}' for k in groups)}")
    single = task.best(ratings, lambda spec: task.balanced_mean(ratings[spec], scenarios))
    per_group = {f"{k:g}": task.best(ratings, lambda spec: statistics.fmean(ratings[spec][s] for s in runs))
                 for k, runs in groups.items()}
    scheduled, sensing = task.schedule(per_group, groups) if schedule else (None, {})
    return Baselines(task=task.group, single=single, scheduled=scheduled, per_group=per_group, sensing=sensing)


def tune_on(scenarios: Sequence[str], task: Task = SEVERITY, threads: Optional[int] = None) -> tuple[Baselines, Ratings]:
    """Rate the task's grid on `scenarios` and tune both baselines there."""
    ratings = task.rate(task.grid(), scenarios, threads)
    return tune(ratings, scenarios, task), ratings


def task_of(scenarios: Sequence[str]) -> Task:
    """The task a set of training scenarios is tuned for: turned pulses by the injury index, NBDL runs by R."""
    return DIRECTION if all(scenario_direction(s) is not None for s in scenarios) else SEVERITY


def ceiling(ratings: Ratings, scenarios: Sequence[str], task: Task) -> dict[str, float]:
    """Each scenario's best rating over the grid."""
    return {s: ratings[task.best(ratings, lambda spec: ratings[spec][s])][s] for s in scenarios}


def write(out: Path, baselines: Baselines, ratings: Ratings, scenarios: Sequence[str]) -> None:
    """<out>/baselines.json and <out>/summary.md: per group the setting tuned there, and each
    baseline's mean rating there and overall (every group weighted alike)."""
    task = TASKS[baselines.task]
    out.mkdir(parents=True, exist_ok=True)
    best = ceiling(ratings, scenarios, task)
    (out / "baselines.json").write_text(json.dumps(
        {"training": list(scenarios), "named": baselines.named(), "baselines": asdict(baselines), "ceiling": best,
         "ratings": ratings}, indent=1) + "\n")
    rows = [(name, spec, ratings[spec] if spec in ratings else task.rate([spec], scenarios, None)[spec])
            for name, spec in baselines.named().items()]
    rows.append(("each scenario's best setting (in-sample ceiling)", "—", best))
    groups = task.groups(scenarios)
    lines = [f"# Baselines tuned on the training scenarios, by {task.group}", "",
             f"{len(ratings)} grid settings rated on {len(scenarios)} scenarios, each cell the {task.measure} "
             f"({'higher' if task.higher_is_better else 'lower'} is better); overall = the mean over {task.plural}.", "",
             "| baseline | spec | " + " | ".join(f"{k:g} {task.unit} ({len(r)})" for k, r in groups.items()) + " | overall |",
             "|" + "---|" * (len(groups) + 3)]
    for name, spec, values in rows:
        cells = " | ".join(f"{statistics.fmean(values[s] for s in runs):.3f}" for runs in groups.values())
        lines.append(f"| {name} | `{spec.replace('|', chr(92) + '|')}` | {cells} | {task.balanced_mean(values, scenarios):.3f} |")
    lines += ["", "Per group, the setting tuned there: "
              + "; ".join(f"{k} {task.unit}: `{spec}`" for k, spec in baselines.per_group.items()) + "."]
    if baselines.sensing.get("early_peaks_g"):
        lines += ["", "Early T1 peak (g, first 30 ms after 0.5 g) per run: "
                  + ", ".join(f"{s} {p:.1f}" for s, p in baselines.sensing["early_peaks_g"].items())
                  + f"; bounds {', '.join(f'{b:g} g' for b in baselines.sensing['bounds_g'])}."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", choices=sorted(TASKS), default="severity",
                   help="severity: NBDL runs by R; direction: turned pulses by the injury index")
    p.add_argument("--scenarios", "--runs", nargs="+", help="training scenarios (default: every shared NBDL "
                   "frontal run, or every pulse shape at the training directions)")
    p.add_argument("--out", type=Path, help="default: runs/baselines or runs/direction-baselines")
    p.add_argument("--threads", type=int, help="simulation threads (default: all cores)")
    p.add_argument("--recipe-file", type=Path, help="also write the scheduled spec to this file")
    args = p.parse_args(argv)
    task = TASKS[args.task]
    default = ([s for runs in NBDL_RUNS.values() for s in runs] if task is SEVERITY
               else direction_scenarios(TRAIN_DIRECTIONS_DEG))
    scenarios = args.scenarios or default
    out = args.out or RUNS / ("baselines" if task is SEVERITY else "direction-baselines")
    try:
        baselines, ratings = tune_on(scenarios, task, args.threads)
    except ValueError as e:
        print(f"baselines.py: {e}", file=sys.stderr)
        return 2
    write(out, baselines, ratings, scenarios)
    if args.recipe_file:
        args.recipe_file.write_text(baselines.scheduled + "\n")
    print((out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
