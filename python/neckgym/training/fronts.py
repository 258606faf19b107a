"""Injury–effort fronts of impacts from any direction (neckgym/AnyDirection-v1): each family of
controllers judged on the neck injury index and the effort it spends together.

People do not brace every muscle fully for every jolt: the motor-control literature models the
choice as a trade between the task and the effort, the sum of squared activations (Crowninshield
& Brand 1981; Todorov & Jordan 2002). So every controller is a point (effort, index), effort the
run's mean u² over muscles and 1 ms samples, and each family has a front: its best index at each
effort. The families:

- **open-loop recipes:** the protective recipe grid (neckgym.training.baselines:
  every muscle on at a fixed time and held or not, the direction-aware reflex step, at four
  levels), and passive;
- **closed-loop PID** (`head-pid`): PID feedback on the head's angle after a 20 ms neural delay,
  in space, relative to T1 or a blend, recruiting by direction, as the active human body models
  close the loop (Östh et al. 2015; Putra et al. 2022): a grid of its gains, and passive;
- **learned:** the policies given, grouped by their training seed (run.json): those trained for
  an effort budget (`folds --split directions --effort-budget`: correcting the recipe best within it, held
  within that recipe's effort on every pulse) and those trained with a λ of the protect reward, and passive.

Every setting runs under the env id's reaction latency on the training pulses and on each
held-out set:
- **directions:** the training shapes turned to directions never trained on (30, 135, 225, 315°);
- **amplitudes:** the same, their T1 input scaled by 0.7 and 1.3 (outside the 8–15 g, 0.7–1×
  range the training pulses span);
- **shapes:** pulse shapes never trained on (single NBDL volunteer runs, the Kang frontal and
  oblique sleds, the slower Stemper rear impact) at the held-out directions.

A family's index at an effort budget is that of its setting best on the training pulses within
the budget, rated held out: nothing is chosen on the held-out pulses. The learned family is
judged so per seed, then given as mean ± SD over seeds; its margin at a budget is the best
baseline's index (of the recipes and the PID) less the learned mean, in seed-SDs. The area under
a front is that held-out index integrated over budgets from 0 to 1 (every muscle full for the
whole run): lower is better.

    python -m neckgym.training.fronts --out runs/effort-fronts --policies runs/direction-folds-*/best_model.zip

Writes <out>/fronts.md, fronts.json and fronts_<set>.png (one figure per held-out set). The
ratings are cached (the grids in --grid-cache, default <out>; the policies in <out>), so a second
run with one more policy rates only it.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from neckgym import _core  # noqa: E402
from neckgym.registration import (DIRECTION_SHAPES, HELD_OUT_DIRECTIONS_DEG, TRAIN_DIRECTIONS_DEG,  # noqa: E402
                                  direction_scenarios)

from .baselines import (FAILED_EFFORT, FAILED_INDEX, Point, injury_index, protect_grid,  # noqa: E402
                                  rate_points, within_budget)
from .policy import find_run_json, rate_batched  # noqa: E402

BUDGETS = (0.05, 0.1, 0.2, 0.4, 1.0)
PASSIVE = "passive"
RECIPES, PID = "open-loop recipes", "closed-loop PID"
# the held-out sets' pulses: the training shapes at 0.7 and 1.3 x, and shapes never trained on
AMPLITUDE_FACTORS = (0.7, 1.3)
UNSEEN_SHAPES = ("nbdl-8g-frontal-1587", "nbdl-12g-frontal-1609", "nbdl-15g-frontal-1637", "kang-frontal",
                 "kang-oblique", "stemper-rear-1.8")


def held_out_sets() -> dict[str, list[str]]:
    """Each held-out set's pulses, all at the held-out directions."""
    amplified = [f"{shape}@{k:g}x" for k in AMPLITUDE_FACTORS for shape in DIRECTION_SHAPES]
    return {"directions": direction_scenarios(HELD_OUT_DIRECTIONS_DEG),
            "amplitudes": direction_scenarios(HELD_OUT_DIRECTIONS_DEG, amplified),
            "shapes": direction_scenarios(HELD_OUT_DIRECTIONS_DEG, UNSEEN_SHAPES)}


def pid_grid() -> list[str]:
    """The closed-loop PID's gains (proportional per rad, derivative per rad/s), the angle in
    space or relative to T1, and its saturation level; the neural delay held at 20 ms."""
    return [f"head-pid:kp={kp},ki=0,kd={kd},delay_ms=20,space={space},level={level}"
            for kp, kd, space, level in itertools.product((0, 5, 20), (0.01, 0.03, 0.1, 0.3, 1, 3, 10), (0, 1),
                                                          (0.25, 0.5, 1))]


def rate_policy(policy: Path, scenarios: Sequence[str]) -> Point:
    """A trained policy's mean (effort, index) over `scenarios`, run in its env, batched."""
    runs = rate_batched(policy, scenarios)
    index = [FAILED_INDEX if r["failure"] else injury_index(r) for r in runs]
    effort = [FAILED_EFFORT if r["failure"] else r["effort"]["mean_u2"] for r in runs]
    return statistics.fmean(effort), statistics.fmean(index)


def front(points: dict[str, Point]) -> list[str]:
    """The settings no other beats on both effort and index, by effort."""
    best, kept = float("inf"), []
    for name, (_, index) in sorted(points.items(), key=lambda kv: kv[1]):
        if index < best:
            best, kept = index, kept + [name]
    return kept


def area_under_front(train: dict[str, Point], held_out: dict[str, Point], steps: int = 1000) -> float:
    """The held-out index of the training-chosen setting, integrated over budgets 0 to 1."""
    total = 0.0
    for k in range(steps):
        name = within_budget(train, (k + 0.5) / steps)
        total += (held_out[name][1] if name else FAILED_INDEX) / steps
    return total


def family_summary(train: dict[str, Point], held_out: dict[str, Point]) -> dict:
    budgets = {}
    for b in BUDGETS:
        name = within_budget(train, b)
        budgets[f"{b:g}"] = {"setting": name, "train": train[name], "held_out": held_out[name]} if name else None
    return {"budgets": budgets, "area": area_under_front(train, held_out),
            "front": front(held_out), "points": {"train": train, "held_out": held_out}}


def learned_stats(per_seed: dict[str, dict], baselines: Sequence[dict]) -> dict:
    """The learned family over seeds (each seed's `family_summary`): at each budget its held-out
    index's mean, SD and number of seeds, the best baseline family's index there and the margin
    (that less the mean; in seed-SDs too), and the area's mean and SD."""
    budgets = {}
    for b in BUDGETS:
        key = f"{b:g}"
        values = [fam["budgets"][key]["held_out"][1] for fam in per_seed.values()]
        best = min((f["budgets"][key]["held_out"][1] for f in baselines if f["budgets"][key]), default=FAILED_INDEX)
        mean = statistics.fmean(values)
        sd = statistics.stdev(values) if len(values) > 1 else float("nan")
        margin = best - mean
        budgets[key] = {"mean": mean, "sd": sd, "n": len(values), "best_baseline": best, "margin": margin,
                        "margin_sd": margin / sd if sd > 0 else float("nan"),
                        "effort": statistics.fmean(fam["budgets"][key]["held_out"][0] for fam in per_seed.values())}
    areas = [fam["area"] for fam in per_seed.values()]
    return {"budgets": budgets, "area": statistics.fmean(areas),
            "area_sd": statistics.stdev(areas) if len(areas) > 1 else float("nan")}


def policy_seed(policy: Path) -> str:
    """The training seed of a policy, from its run.json."""
    return str(json.loads(find_run_json(policy).read_text()).get("seed"))


def plot(path: Path, families: dict[str, dict], learned: Optional[dict], title: str) -> None:
    """The baseline families' held-out fronts and their budget points; each learned seed's front,
    thin, and the learned mean ± SD at each budget."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (name, fam), colour in zip(families.items(), ("C0", "C3")):
        held = fam["points"]["held_out"]
        ax.scatter(*zip(*held.values()), s=8, color=colour, alpha=0.3)
        step_front(ax, fam, colour, f"{name} (area {fam['area']:.3f})", lw=1.5)
        ax.plot(*zip(*[b["held_out"] for b in fam["budgets"].values() if b]), "o", color=colour, mfc="white")
    if learned:
        for fam in learned["seeds"].values():
            step_front(ax, fam, "C2", None, lw=0.7, alpha=0.6)
        stats = learned["stats"]["budgets"]
        ax.errorbar([v["effort"] for v in stats.values()], [v["mean"] for v in stats.values()],
                    yerr=[0.0 if v["sd"] != v["sd"] else v["sd"] for v in stats.values()], fmt="s", color="C2",
                    capsize=3, label=f"learned, {len(learned['seeds'])} seed(s) (area {learned['stats']['area']:.3f})")
    for b in BUDGETS[:-1]:
        ax.axvline(b, color="0.85", lw=0.8, zorder=0)
    ax.set(xlabel="effort: mean u² over muscles and time", ylabel="neck injury index (lower is better)",
           title=title, xlim=(0, 1))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def step_front(ax, fam: dict, colour: str, label: Optional[str], **style) -> None:
    held = fam["points"]["held_out"]
    edge = [held[n] for n in fam["front"]]
    ax.step([e for e, _ in edge] + [1.0], [i for _, i in edge] + [edge[-1][1]], where="post", color=colour,
            label=label, **style)


def budget_header() -> list[str]:
    return ["| family | " + " | ".join(f"≤ {b:g}" if b < 1 else "unlimited" for b in BUDGETS) + " | area |",
            "|---|" + "---|" * (len(BUDGETS) + 1)]


def family_rows(result: dict) -> list[str]:
    """One held-out set's table rows: each baseline family's index (held-out effort) at every
    budget and its area, then the learned family's mean ± SD over seeds."""
    rows = []
    for name, fam in result["families"].items():
        cells = [f"{b['held_out'][1]:.3f} ({b['held_out'][0]:.2f})" if b else "–" for b in fam["budgets"].values()]
        rows.append(f"| {name} | " + " | ".join(cells) + f" | {fam['area']:.3f} |")
    learned = result.get("learned")
    if learned:
        stats = learned["stats"]
        spread = lambda mean, sd: f"{mean:.3f}" + (f" ± {sd:.3f}" if sd == sd else "")  # noqa: E731 (no SD of one seed)
        cells = [f"{spread(v['mean'], v['sd'])} ({v['effort']:.2f})" for v in stats["budgets"].values()]
        rows.append(f"| learned ({len(learned['seeds'])} seeds) | " + " | ".join(cells)
                    + f" | {spread(stats['area'], stats['area_sd'])} |")
    return rows


def report(results: dict[str, dict], sets: dict[str, list[str]]) -> str:
    """fronts.md: per held-out set, each family's index at each budget and its area, the learned
    family's mean ± SD over seeds and its margin over the best baseline; then the chosen settings."""
    lines = ["# Injury–effort fronts, held out", "",
             "Each family's held-out index at an effort budget (mean u²): its setting best on the training "
             f"pulses (every shape at {', '.join(f'{d:g}°' for d in TRAIN_DIRECTIONS_DEG)}) within the budget, "
             "rated held out (its held-out effort in brackets). Learned: mean ± SD over seeds, each seed's "
             "policies judged apart. Margin: the best baseline's index less the learned mean, in seed-SDs. "
             "Area: the index integrated over budgets 0–1. Lower is better.", ""]
    for set_name, result in results.items():
        lines += [f"## {set_name} ({len(sets[set_name])} pulses at "
                  f"{', '.join(f'{d:g}°' for d in HELD_OUT_DIRECTIONS_DEG)})", "", *budget_header()]
        lines += family_rows(result)
        learned = result.get("learned")
        if learned:
            stats = learned["stats"]
            cells = [f"{v['margin']:+.3f}" + (f" ({v['margin_sd']:+.1f} SD)" if v["margin_sd"] == v["margin_sd"] else "")
                     for v in stats["budgets"].values()]
            lines.append("| learned margin | " + " | ".join(cells) + " | |")
        lines += ["", f"![{set_name}](fronts_{set_name}.png)", ""]
    first = next(iter(results.values()))
    lines += ["## The chosen settings (on the training pulses)", ""]
    for name, fam in first["families"].items():
        lines += [f"- {name}, budget {b}: `{c['setting']}`" for b, c in fam["budgets"].items() if c]
    for seed, fam in (first.get("learned") or {}).get("seeds", {}).items():
        lines += [f"- learned seed {seed}, budget {b}: `{c['setting']}`" for b, c in fam["budgets"].items() if c]
    return "\n".join(lines) + "\n"


def read_cache(cache: Path) -> dict:
    """A cache's entries, or none if it was written by another build of the simulator (its
    extension module's path, size and time): a changed model re-rates everything."""
    core = Path(_core.__file__).stat()
    build = f"{_core.__file__}|{core.st_size}|{core.st_mtime_ns}"
    kept = json.loads(cache.read_text()) if cache.is_file() else {}
    return kept if kept.get("build") == build else {"build": build}


def rate_grids(grids: dict[str, list[str]], pulses: dict[str, list[str]], cache: Path) -> dict[str, dict]:
    """Every grid's points on every pulse set, kept in `cache` (JSON): a set whose settings and
    pulses are unchanged is read from it, not re-rated."""
    kept = read_cache(cache)
    rated = {}
    for name, specs in grids.items():
        rated[name] = {}
        for set_name, scenarios in pulses.items():
            entry = kept.get(name, {}).get(set_name)
            if entry and entry["specs"] == specs and entry["scenarios"] == scenarios:
                rated[name][set_name] = {k: tuple(v) for k, v in entry["points"].items()}
                continue
            print(f"{name}: {len(specs)} settings on {len(scenarios)} {set_name} pulses", flush=True)
            rated[name][set_name] = rate_points(specs, scenarios)
            kept.setdefault(name, {})[set_name] = {"specs": specs, "scenarios": scenarios, "points": rated[name][set_name]}
            cache.write_text(json.dumps(kept) + "\n")
    return rated


def rate_policies(policies: Sequence[Path], pulses: dict[str, list[str]], cache: Path) -> dict[Path, dict]:
    """Every policy's point on every pulse set, kept in `cache` (JSON) by the policy file's path,
    size and time: an unchanged policy on unchanged pulses is read from it, not re-rated."""
    kept = read_cache(cache)
    rated = {}
    for k, policy in enumerate(policies):
        stat = policy.stat()
        key = f"{policy.resolve()}|{stat.st_size}|{stat.st_mtime_ns}"
        entry = kept.get(key)
        if not entry or entry["pulses"] != pulses:
            print(f"learned {k + 1}/{len(policies)}: {policy}", flush=True)
            entry = {"pulses": pulses, "points": {n: rate_policy(policy, v) for n, v in pulses.items()}}
            kept[key] = entry
            cache.write_text(json.dumps(kept) + "\n")
        rated[policy] = {n: tuple(p) for n, p in entry["points"].items()}
    return rated


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policies", type=Path, nargs="*", default=[], help="trained policies (best_model.zip, run.json beside it)")
    p.add_argument("--sets", nargs="+", choices=tuple(held_out_sets()), help="the held-out sets (default: all)")
    p.add_argument("--out", type=Path, default=Path("runs") / "fronts")
    p.add_argument("--grid-cache", type=Path, help="the directory whose grids.json keeps the rated grids (default: "
                   "--out): another target's, to share its ratings")
    args = p.parse_args(argv)
    missing = [str(x) for x in args.policies if not x.is_file()]
    if missing:
        print(f"error: no policy at {', '.join(missing)}", file=sys.stderr)
        return 2
    sets = {k: v for k, v in held_out_sets().items() if not args.sets or k in args.sets}
    pulses = {"train": direction_scenarios(TRAIN_DIRECTIONS_DEG), **sets}
    grids = {RECIPES: [PASSIVE, *protect_grid()], PID: [PASSIVE, *pid_grid()]}
    grid_cache = args.grid_cache or args.out
    for d in (args.out, grid_cache):
        d.mkdir(parents=True, exist_ok=True)
    rated = rate_grids(grids, pulses, grid_cache / "grids.json")
    learned = defaultdict(dict)  # seed -> pulse set -> policy -> point
    for policy, points in rate_policies(args.policies, pulses, args.out / "policies.json").items():
        seed = learned[policy_seed(policy)]
        for set_name, point in points.items():
            seed.setdefault(set_name, {PASSIVE: rated[RECIPES][set_name][PASSIVE]})[str(policy)] = point
    results = {}
    for set_name in sets:
        families = {n: family_summary(r["train"], r[set_name]) for n, r in rated.items()}
        result = {"families": families}
        if learned:
            per_seed = {s: family_summary(pts["train"], pts[set_name]) for s, pts in sorted(learned.items())}
            result["learned"] = {"seeds": per_seed, "stats": learned_stats(per_seed, list(families.values()))}
        results[set_name] = result
    for set_name, result in results.items():
        plot(args.out / f"fronts_{set_name}.png", result["families"], result.get("learned"),
             f"held out: {set_name}, at " + ", ".join(f"{d:g}°" for d in HELD_OUT_DIRECTIONS_DEG))
    (args.out / "fronts.json").write_text(json.dumps(results, indent=1) + "\n")
    (args.out / "fronts.md").write_text(report(results, sets))
    print((args.out / "fronts.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
