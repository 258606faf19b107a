"""The non-learned baselines of impacts from any direction (neckgym/AnyDirection-v1), tuned on
training pulses as a policy is, by the neck injury index (lower is better).

- **Tuned single recipe:** the setting of the protective recipe grid (`protect_grid`: the
  literature's recipes, and grids over level and timing of the timed ones, of the
  direction-aware reflex and of co-contraction, bracing from the start included) with the
  lowest mean injury index over every training pulse, every direction weighted alike.
- **Direction-scheduled recipe:** per training direction, the grid setting best on that
  direction's training pulses, chosen in the run by the direction of T1's early push (the
  `direction-scheduled` controller: the sector of the nearest training direction). The direction
  oracle: what a hand-made controller that senses where the impact comes from can do.

Direction-aware recipes (reflex-step) recruit the muscles that resist the impact's true
direction, so even a single fixed recipe knows which side to brace. Every recipe runs under the
env id's reaction latency: no muscle acts until 25 ms after T1 passes 0.5 g, as for the policy.

    python -m neckgym.training.direction_baselines --out runs/direction-baselines
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional, Sequence

import neckgym
from neckgym.registration import ENV_CONFIGS, TRAIN_DIRECTIONS_DEG, direction_scenarios, scenario_direction

from neckgym.recipes import LITERATURE, Recipe

from .baselines import grouped, mean_of_group_means

# the direction-scheduled recipe's sensing: T1's mean push over the first 20 ms after it passes
# 0.5 g, long enough to average the pulse's onset and short of the neck's response (~50 ms)
WINDOW_MS = 20.0
THRESHOLD_G = 0.5
# the terms of the neck injury index (rating/injury_index.rs), as the protect task names them
INDEX_TERMS = ("nij", "nic", "head_angular_accel", "ligament", "iv_nic")
# the env id's unaware occupant, under which the recipes are tuned as the policy trains
REACTION_LATENCY_MS = ENV_CONFIGS["neckgym/AnyDirection-v1"]["reaction_latency_ms"]
# a run that went non-finite counts as every term at its cap, and every muscle full
FAILED_INDEX = 5.0
FAILED_EFFORT = 1.0

Indices = dict[str, dict[str, float]]  # spec -> scenario -> injury index
Point = tuple[float, float]  # (effort: mean u², injury index)


def injury_index(result: dict) -> float:
    """The injury index of one `neckgym.rate` result."""
    if "error" in result:
        return FAILED_INDEX
    return float(result["injury"]["injury_index"]["index"])


def protect_grid() -> list[str]:
    """The literature's recipes, then grids over each family's level and timing (each setting
    once): every muscle on at a fixed time (0 ms: braced before the pulse) and held or not, and
    the reflex step on the muscles that resist the impact's direction (all=0) or on every muscle
    (all=1: co-contraction)."""
    grid = []
    for level, onset in itertools.product((0.25, 0.5, 0.75, 1), (0, 25, 50, 75)):
        grid.append(f"fixed-onset:level={level},onset_ms={onset}")
    for level, onset, hold in itertools.product((0.5, 0.75, 1), (0, 25, 50, 74), (100, 150, 225)):
        grid.append(f"onset-and-hold:level={level},onset_ms={onset},hold_ms={hold}")
    for level, delay, every in itertools.product((0.25, 0.5, 0.75, 1), (0, 10, 25, 50), (0, 1)):
        grid.append(f"reflex-step:level={level},delay_ms={delay},all={every}")
    literature = {Recipe(s).spec for s in LITERATURE}
    return list(LITERATURE) + [s for s in dict.fromkeys(grid) if Recipe(s).spec not in literature]


def rate_indices(specs: Sequence[str], scenarios: Sequence[str], num_threads: Optional[int] = None) -> Indices:
    """Every spec's injury index on every scenario, simulated in Rust under the reaction latency."""
    pairs = [(spec, s) for spec in specs for s in scenarios]
    results = neckgym.rate([(s, spec) for spec, s in pairs], num_threads=num_threads,
                           reaction_latency_ms=REACTION_LATENCY_MS)
    indices: Indices = {spec: {} for spec in specs}
    for (spec, s), result in zip(pairs, results):
        indices[spec][s] = injury_index(result)
    return indices


def rate_points(specs: Sequence[str], scenarios: Sequence[str]) -> dict[str, Point]:
    """Every spec's mean (effort, index) over `scenarios`, simulated in Rust under the latency."""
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


def budget_recipe(scenarios: Sequence[str], budget: float) -> str:
    """The recipe of the grid (or passive) with the lowest mean index on `scenarios` among those
    whose mean effort there fits the budget: the open-loop recipes' point of the front."""
    return within_budget(rate_points(["passive", *protect_grid()], scenarios), budget)


def by_direction(scenarios: Sequence[str]) -> dict[float, list[str]]:
    """The scenarios grouped by direction (deg); a scenario that is not turned is refused."""
    return grouped(scenarios, scenario_direction, "names no direction (<shape>@<deg>deg)")


def mean_by_direction(values: dict[str, float]) -> dict[str, float]:
    """The mean of `values` (per turned scenario) over each direction's scenarios, keyed by the
    direction as text (deg)."""
    return {f"{d:g}": statistics.fmean(values[s] for s in group) for d, group in by_direction(list(values)).items()}


def balanced_mean(values: dict[str, float], scenarios: Sequence[str]) -> float:
    """The mean over directions of each direction's mean over its pulses."""
    return mean_of_group_means(values, by_direction(scenarios))


@dataclass
class DirectionBaselines:
    single: str  # the tuned single recipe
    scheduled: str  # the direction-scheduled recipe
    per_direction: dict[str, str]  # the setting tuned per direction (deg, as text)

    def named(self) -> dict[str, str]:
        return {"tuned single recipe": self.single, "direction-scheduled recipe": self.scheduled}


def tune(indices: Indices, scenarios: Sequence[str]) -> DirectionBaselines:
    """The tuned single and direction-scheduled recipes of `indices` on `scenarios` (turned
    pulses of at least two directions)."""
    groups = by_direction(scenarios)
    if len(groups) < 2:
        raise ValueError(f"a direction schedule needs pulses of two directions or more, got {sorted(groups)}")
    single = min(indices, key=lambda spec: balanced_mean(indices[spec], scenarios))
    per_direction = {
        f"{d:g}": min(indices, key=lambda spec: statistics.fmean(indices[spec][s] for s in group))
        for d, group in groups.items()
    }
    parts = [f"direction-scheduled:window_ms={WINDOW_MS:g},threshold_g={THRESHOLD_G:g}"]
    for d, spec in per_direction.items():
        parts += [d, spec]
    return DirectionBaselines(single=single, scheduled="|".join(parts), per_direction=per_direction)


def tune_on(scenarios: Sequence[str], num_threads: Optional[int] = None) -> tuple[DirectionBaselines, Indices]:
    """Rate the grid on `scenarios` and tune both baselines there."""
    indices = rate_indices(protect_grid(), scenarios, num_threads)
    return tune(indices, scenarios), indices


def write(out: Path, tuned: DirectionBaselines, indices: Indices, scenarios: Sequence[str]) -> None:
    """<out>/baselines.json (the specs and every setting's index on every pulse) and summary.md."""
    out.mkdir(parents=True, exist_ok=True)
    named = tuned.named()
    (out / "baselines.json").write_text(json.dumps(
        {"training": list(scenarios), "named": named, **asdict(tuned), "indices": indices}, indent=1) + "\n")
    lines = ["# Fixed recipes tuned on the training directions, by the neck injury index", "",
             f"{len(indices)} grid settings on {len(scenarios)} training pulses (lower is better).", "",
             "| direction | setting tuned there | its mean index there | the single recipe's |", "|---|---|---|---|"]
    for d, group in by_direction(scenarios).items():
        spec = tuned.per_direction[f"{d:g}"]
        mean = lambda s: statistics.fmean(indices[s][x] for x in group)  # noqa: E731
        lines.append(f"| {d:g}° | `{spec}` | {mean(spec):.3f} | {mean(tuned.single):.3f} |")
    lines += ["", f"Tuned single recipe: `{tuned.single}`, mean index {balanced_mean(indices[tuned.single], scenarios):.3f}.",
              "", f"Direction-scheduled recipe: `{tuned.scheduled}`."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenarios", nargs="+", help="training pulses (default: every shape at the training directions)")
    p.add_argument("--out", type=Path, default=Path("runs") / "direction-baselines")
    p.add_argument("--threads", type=int, default=None)
    args = p.parse_args(argv)
    scenarios = args.scenarios or direction_scenarios(TRAIN_DIRECTIONS_DEG)
    try:
        tuned, indices = tune_on(scenarios, args.threads)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    write(args.out, tuned, indices, scenarios)
    print((args.out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
