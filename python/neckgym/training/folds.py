"""Held-out folds: a policy trained on each fold's training scenarios, rated with the baselines
tuned there and every literature recipe on the scenarios the fold holds out. One driver for every
split, each with its measure and grouping:

- ``volunteers`` (neckgym/Frontal15g-v0): each NBDL 15 g volunteer held out in turn (5 folds), by
  ISO/TS 18571 R (higher is better);
- ``severities`` (neckgym/NBDLFrontal-v0): stratified folds of the 21 NBDL runs (3 by default),
  each holding out runs of every severity (each severity's runs, sorted, dealt to the folds in
  turn), by R;
- ``directions`` (neckgym/AnyDirection-v1): every pulse shape turned to 0, 45, 90, 180, 270° for
  training and to 30, 135, 225, 315° held out (one fold), by the neck injury index (lower is better).

Per fold, the tuned single recipe and (over two groups or more) the scheduled one are tuned on
the training scenarios (neckgym.training.baselines), the policy is trained there
(neckgym.training.train; a config with `baseline:` corrects the fold's tuned recipe), and the
policy, the baselines and every literature recipe are rated on the held-out scenarios by
neckgym.training.evaluate: one code path, one report with its plots per fold.

    python -m neckgym.training.folds --split severities --config python/neckgym/training/configs/ars_nbdl.yaml --seed 0
    python -m neckgym.training.folds --split volunteers --folds 2 3       # only these; the folds already run are kept
    python -m neckgym.training.folds --split volunteers --recipes-only    # the baselines alone, no policy
    python -m neckgym.training.folds --split directions --config python/neckgym/training/configs/ars_any_direction.yaml \\
        --effort-budget 0.1                                               # a residual held within its recipe's effort
    python -m neckgym.training.folds --combine runs/severity-folds-ars_nbdl-s0 runs/severity-folds-ars_nbdl-s1 \\
        --out runs/severity-folds-ars_nbdl                                # mean ± SD over seeds
    python -m neckgym.training.folds --rerate runs/volunteer-folds-ppo_short-s0    # rate the trained folds again
    python -m neckgym.training.folds --split directions --policy data/policies/any_direction_ppo_s0/best_model.zip \\
        --directions 60 120                                               # a trained policy on other directions

Writes <out>/summary.md and summary.json: per held-out group (volunteer, severity or direction)
and overall (the mean over groups), each controller's mean of every measure, and the verdict
against the best fixed recipe and each baseline; --combine gives mean ± SD over seeds.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from neckgym.formatting import fmt
from neckgym.recipes import LITERATURE
from neckgym.registration import (DIRECTION_SHAPES, HELD_OUT_DIRECTIONS_DEG, NBDL_RUNS, TRAIN_DIRECTIONS_DEG, VOLUNTEERS,
                                  direction_scenarios, nbdl_severity, scenario_direction, volunteer_scenario)

from . import CONFIGS, RUNS, evaluate, fronts, train
from . import baselines as tuning
from .eval_report import POLICY

BEST_LITERATURE = "best literature recipe (hindsight)"
BUDGET_RECIPE = "recipe within the budget"
# a budgeted run is held within what its recipe spends on each pulse (the env's effort_cap on a
# budget of the recipe's own effort): its mean effort on the training pulses, the one its front
# point is judged by, stays within the recipe's, and so within the budget, whatever the pulses'
# lengths; the policy chooses where and when the effort goes
BUDGET_ENV = {"baseline_effort_budget": 1.0, "effort_cap": True}
INDEX_MEASURES = ("index", *tuning.INDEX_TERMS, "head_excursion_mm", "effort", "ligaments_intact")
# where make direction-folds has neckgym.training.fronts write the seeds' front, beside summary.md
FRONTS_DIR = "fronts"
FOLD_FIGURES = 8  # held-out scenarios per fold given per-scenario figures (each takes about 2 s to draw)


def volunteer_folds(n_folds: int) -> list[list[str]]:
    if n_folds != len(VOLUNTEERS):
        raise ValueError(f"--n-folds: the volunteer split holds out each of the {len(VOLUNTEERS)} volunteers, got {n_folds}")
    return [[volunteer_scenario(v)] for v in VOLUNTEERS]


def stratified_folds(n_folds: int = 3) -> list[list[str]]:
    """The held-out runs of each fold: every severity's runs dealt to the folds in turn."""
    fewest = min(len(r) for r in NBDL_RUNS.values())
    if not 2 <= n_folds <= fewest:
        raise ValueError(f"--n-folds must lie in [2, {fewest}] (the fewest runs of a severity), got {n_folds}")
    folds: list[list[str]] = [[] for _ in range(n_folds)]
    for runs in NBDL_RUNS.values():
        for i, run in enumerate(runs):
            folds[i % n_folds].append(run)
    return folds


def direction_fold(n_folds: int) -> list[list[str]]:
    if n_folds != 1:
        raise ValueError(f"--n-folds: the direction split is one fold (the held-out directions), got {n_folds}")
    return [direction_scenarios(HELD_OUT_DIRECTIONS_DEG)]


@dataclass(frozen=True)
class Split:
    """How scenarios are held out: the folds, a fold's training scenarios, the table row a held-out
    scenario counts in, and the baselines' task (measure and grouping)."""
    name: str
    row_name: str  # what a row of the table is: a volunteer, a severity, a direction
    task: tuning.Task
    n_folds: int
    held_out: Callable[[int], list[list[str]]]  # every fold's held-out scenarios, given the number of folds
    training: Callable[[list[str]], list[str]]  # a fold's training scenarios, given its held-out ones
    row: Callable[[str], str]
    schedule: bool  # whether the training scenarios span groups to schedule between
    config: str  # the default training config

    def folds(self, n_folds: Optional[int] = None) -> list[tuple[list[str], list[str]]]:
        """(training, held-out) per fold."""
        return [(self.training(h), h) for h in self.held_out(n_folds or self.n_folds)]


SPLITS = {s.name: s for s in (
    Split("volunteers", "volunteer", tuning.SEVERITY, len(VOLUNTEERS), volunteer_folds,
          lambda held: [volunteer_scenario(v) for v in VOLUNTEERS if volunteer_scenario(v) not in held],
          lambda s: s.rsplit("-", 1)[1], False, "ppo_short.yaml"),
    Split("severities", "severity", tuning.SEVERITY, 3, stratified_folds,
          lambda held: [s for runs in NBDL_RUNS.values() for s in runs if s not in held],
          lambda s: f"{nbdl_severity(s)}g", True, "ars_nbdl.yaml"),
    Split("directions", "direction", tuning.DIRECTION, 1, direction_fold,
          lambda held: direction_scenarios(TRAIN_DIRECTIONS_DEG),
          lambda s: f"{scenario_direction(s):g}", True, "ars_any_direction.yaml"),
)}


def main_measure(task: tuning.Task) -> str:
    return "R" if task.higher_is_better else "index"


def episode_measures(task: tuning.Task, result: dict[str, Any]) -> dict[str, float]:
    """The measures of one evaluated episode: its R, or every index term, the head's peak
    excursion, the effort and whether every ligament held; a failed episode counts R 0 or every
    index term at its cap."""
    if task.higher_is_better:
        return {"R": result.get("overall") or 0.0}
    terms = (result.get("injury") or {}).get("injury_index")
    if not terms or result.get("failure"):
        terms = {k: tuning.FAILED_INDEX for k in ("index", *tuning.INDEX_TERMS)}
    return {**{k: float(terms[k]) for k in ("index", *tuning.INDEX_TERMS)},
            "head_excursion_mm": float(result.get("head_excursion_mm", float("nan"))),
            "effort": float(result.get("effort", float("nan"))),
            "ligaments_intact": float(terms["ligament"] < 1.0)}


def grid_ratings(split: Split, out: Path, n_folds: int, grid: Optional[Sequence[str]] = None) -> tuning.Ratings:
    """The grid (default: the task's) rated on every fold's training scenarios, cached in <out>/grid.json."""
    scenarios = list(dict.fromkeys(s for training, _ in split.folds(n_folds) for s in training))
    grid = list(dict.fromkeys(grid)) if grid else split.task.grid()
    cache = out / "grid.json"
    if cache.is_file():
        cached = json.loads(cache.read_text())
        if cached["scenarios"] == scenarios and cached["grid"] == grid:
            return cached["ratings"]
    ratings = split.task.rate(grid, scenarios, None)
    out.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps({"scenarios": scenarios, "grid": grid, "ratings": ratings}) + "\n")
    return ratings


def fold_baselines(split: Split, ratings: tuning.Ratings, training: list[str], run_dir: Path) -> dict[str, str]:
    """The fold's tuned baselines, written to <run_dir>/baselines (read by the evaluation for the
    in-sample ceiling)."""
    own = {spec: {s: r[s] for s in training} for spec, r in ratings.items()}
    tuned = tuning.tune(own, training, split.task, schedule=split.schedule)
    tuning.write(run_dir / "baselines", tuned, own, training)
    return tuned.named()


@dataclass
class Options:
    config: Optional[Path] = None
    seed: int = 0
    n_timesteps: Optional[int] = None
    effort_lambda: Optional[float] = None
    effort_budget: Optional[float] = None  # mean u²
    recipes_only: bool = False
    progress: bool = True
    grid: Optional[list[str]] = None  # the settings the baselines are tuned over (default: the task's grid)
    figures_for: Optional[int] = FOLD_FIGURES  # held-out scenarios per fold given figures (None: all)


def fold_dir(out: Path, k: int, n_folds: int) -> Path:
    return out if n_folds == 1 else out / f"fold{k}"


def run_fold(split: Split, k: int, training: list[str], held_out: list[str], ratings: tuning.Ratings, out: Path,
             n_folds: int, opts: Options) -> dict[str, Any]:
    """Tune the baselines on the fold's training scenarios, train the policy there (unless
    recipes only) and rate everything on the held-out scenarios."""
    run_dir = fold_dir(out, k, n_folds)
    named = fold_baselines(split, ratings, training, run_dir)
    overrides: dict[str, Any] = {} if opts.effort_lambda is None else {"effort_lambda": opts.effort_lambda}
    if opts.effort_budget is not None:
        named[BUDGET_RECIPE] = tuning.budget_recipe(training, opts.effort_budget)
        overrides = {**overrides, "baseline_recipe": named[BUDGET_RECIPE], **BUDGET_ENV}
    train_seconds = None
    if not opts.recipes_only:
        start = time.time()
        train.train(opts.config, seed=opts.seed, run_dir=run_dir, scenarios=training, baselines=named,
                    progress=opts.progress, n_timesteps=opts.n_timesteps, env_overrides=overrides)
        train_seconds = round(time.time() - start, 1)
    return rate_fold(split, k, run_dir, out, training, held_out, named, train_seconds, opts)


def rate_fold(split: Split, k: int, run_dir: Path, out: Path, training: list[str], held_out: list[str],
              named: dict[str, str], train_seconds: Optional[float], opts: Options,
              policy: Optional[Path] = None) -> dict[str, Any]:
    """Rate the fold's policy (default: <run_dir>/best_model.zip; none if recipes only), its
    baselines and every literature recipe on its held-out scenarios; the report in <run_dir>/eval."""
    policy = None if opts.recipes_only else (policy or run_dir / "best_model.zip")
    if policy is not None and not policy.is_file():
        raise FileNotFoundError(f"{policy} not found: fold {k} was never trained")
    evaluation = evaluate.evaluate(policy, held_out, LITERATURE, out_dir=run_dir / "eval", progress=opts.progress,
                                   baselines=named, figures_for=opts.figures_for)
    measures = {s: {c: episode_measures(split.task, r) for c, r in by_controller.items()}
                for s, by_controller in evaluation["scenarios"].items()}
    return {"fold": k, "training": training, "held_out": held_out, "baselines": named, "train_seconds": train_seconds,
            "measures": measures, "report": str((run_dir / "eval" / "report.md").relative_to(out))}


def row_order(key: str) -> float:
    number = re.match(r"[\d.]+", key)
    return float(number[0]) if number else float("inf")


def table(split: Split, folds: list[dict[str, Any]]) -> dict[str, Any]:
    """Per row (held-out group) and overall (the mean over rows): every controller's mean of every
    measure over the row's held-out scenarios, pooled over the folds; and per row the literature
    recipe best there, chosen in hindsight."""
    per_scenario = {s: m for f in folds for s, m in f["measures"].items()}
    groups: dict[str, list[str]] = {}
    for s in per_scenario:
        groups.setdefault(split.row(s), []).append(s)
    groups = dict(sorted(groups.items(), key=lambda kv: row_order(kv[0])))
    controllers = list(next(iter(per_scenario.values())))
    measures = list(next(iter(per_scenario.values()))[controllers[0]])
    main = main_measure(split.task)
    rows = {g: {c: {m: statistics.fmean(per_scenario[s][c][m] for s in group) for m in measures} for c in controllers}
            for g, group in groups.items()}
    literature = [c for c in controllers if c in LITERATURE]
    best = {g: split.task.best(literature, lambda c: rows[g][c][main]) for g in rows}
    best_literature = {g: {"recipe": best[g], main: rows[g][best[g]][main]} for g in rows}
    overall = {c: {m: statistics.fmean(rows[g][c][m] for g in rows) for m in measures} for c in controllers}
    best_literature["overall"] = {"recipe": None, main: statistics.fmean(best_literature[g][main] for g in rows)}
    return {"measure": main, "rows": rows, "overall": overall, "best_literature": best_literature}


def verdict(split: Split, t: dict[str, Any], baselines: Sequence[str]) -> dict[str, Any]:
    """The policy against the best fixed recipe (overall; the scheduled recipe, an oracle of the
    group, apart) and against each baseline, overall and per row."""
    main, task, overall = t["measure"], split.task, t["overall"]
    at_least = (lambda a, b: a >= b) if task.higher_is_better else (lambda a, b: a <= b)
    scheduled = task.scheduled_name
    fixed = [c for c in overall if c not in (POLICY, scheduled)]
    best_fixed = task.best(fixed, lambda c: overall[c][main])
    v: dict[str, Any] = {"best_fixed": best_fixed, "best_fixed_value": overall[best_fixed][main]}
    if POLICY not in overall:
        return v
    policy = overall[POLICY][main]
    v["beats_every_fixed"] = policy != overall[best_fixed][main] and at_least(policy, overall[best_fixed][main])
    v["beats_best_literature"] = (policy != t["best_literature"]["overall"][main]
                                  and at_least(policy, t["best_literature"]["overall"][main]))
    v["baselines"] = {b: {"at_least_as_good": at_least(policy, overall[b][main]),
                          "rows_at_least_as_good": sum(at_least(r[POLICY][main], r[b][main]) for r in t["rows"].values()),
                          "rows": len(t["rows"])} for b in baselines if b in overall}
    if "ligaments_intact" in overall[POLICY]:
        v["ligaments_as_often"] = overall[POLICY]["ligaments_intact"] >= overall[best_fixed]["ligaments_intact"]
    return v


def seed_result(split: Split, opts: Options, n_folds: int, folds: list[dict[str, Any]]) -> dict[str, Any]:
    t = table(split, folds)
    names = list(dict.fromkeys(b for f in folds for b in f["baselines"]))
    return {"split": split.name, "config": str(opts.config) if opts.config else None, "seed": opts.seed,
            "n_folds": n_folds, "effort_lambda": opts.effort_lambda, "effort_budget": opts.effort_budget,
            "folds": sorted(folds, key=lambda f: f["fold"]), **t, "verdict": verdict(split, t, names)}


def write_result(out: Path, split: Split, result: dict[str, Any]) -> dict[str, Any]:
    (out / "summary.json").write_text(json.dumps(result, indent=1) + "\n")
    write_summary(out / "summary.md", split, [result])
    return result


def earlier_folds(out: Path, split: Split, opts: Options, n_folds: int, rerun: Sequence[int]) -> list[dict[str, Any]]:
    """The folds a previous run of the same split, config, seed and folds wrote to `out`, except those rerun now."""
    summary = out / "summary.json"
    if not summary.is_file():
        return []
    earlier = json.loads(summary.read_text())
    same = (earlier.get("split"), earlier.get("config"), earlier.get("seed"), earlier.get("n_folds"))
    if same != (split.name, str(opts.config) if opts.config else None, opts.seed, n_folds):
        return []
    return [f for f in earlier["folds"] if f["fold"] not in rerun]


def run(split: Split, out: Path, opts: Options, n_folds: Optional[int] = None,
        which: Optional[Sequence[int]] = None) -> dict[str, Any]:
    """Run the folds `which` (default: all) of `split`, keeping the others already in <out>; writes
    <out>/summary.* after each fold."""
    n_folds = n_folds or split.n_folds
    folds = split.folds(n_folds)
    which = list(range(n_folds)) if which is None else list(which)
    if any(not 0 <= k < n_folds for k in which):
        raise ValueError(f"--folds must lie in [0, {n_folds - 1}], got {which}")
    out.mkdir(parents=True, exist_ok=True)
    ratings = grid_ratings(split, out, n_folds, opts.grid)
    done = earlier_folds(out, split, opts, n_folds, which)
    result: dict[str, Any] = {}
    for k in which:
        training, held_out = folds[k]
        done.append(run_fold(split, k, training, held_out, ratings, out, n_folds, opts))
        result = write_result(out, split, seed_result(split, opts, n_folds, done))
    return result


def rerate(out: Path, which: Optional[Sequence[int]], progress: bool, figures_for: Optional[int] = FOLD_FIGURES) -> dict[str, Any]:
    """Rate the trained folds of an earlier run again (all, or `which`), without training."""
    earlier = json.loads((out / "summary.json").read_text())
    split = SPLITS[earlier["split"]]
    opts = Options(config=Path(earlier["config"]) if earlier["config"] else None, seed=earlier["seed"],
                   effort_lambda=earlier.get("effort_lambda"), effort_budget=earlier.get("effort_budget"),
                   recipes_only=earlier["config"] is None, progress=progress, figures_for=figures_for)
    n_folds = earlier["n_folds"]
    folds = [rate_fold(split, f["fold"], fold_dir(out, f["fold"], n_folds), out, f["training"], f["held_out"],
                       f["baselines"], f["train_seconds"], opts)
             if which is None or f["fold"] in which else f for f in earlier["folds"]]
    return write_result(out, split, seed_result(split, opts, n_folds, folds))


def rate_policy(split: Split, policy: Path, out: Path, held_out: list[str], progress: bool,
                figures_for: Optional[int] = FOLD_FIGURES) -> dict[str, Any]:
    """Rate an already trained policy (its run.json beside it) on `held_out`, none of which it
    may have trained on, beside the baselines it was trained with (or, without them, those tuned
    on the split's first fold)."""
    run_info = json.loads((policy.parent / "run.json").read_text())
    trained_on = run_info["env_kwargs"].get("scenarios") or split.folds()[0][0]
    trained = set(trained_on) & set(held_out)
    if trained:
        raise ValueError(f"{policy} was trained on {sorted(trained)[:3]}: not held out")
    out.mkdir(parents=True, exist_ok=True)
    named = dict(run_info.get("baselines") or {})
    if tuning.SINGLE not in named:
        named = fold_baselines(split, grid_ratings(split, out, split.n_folds), split.folds()[0][0], out)
    opts = Options(seed=run_info["seed"], progress=progress, figures_for=figures_for)
    fold = rate_fold(split, 0, out, out, trained_on, held_out, named, run_info.get("train_seconds"), opts, policy)
    return write_result(out, split, seed_result(split, opts, 1, [fold]))


def spread(values: list[float]) -> str:
    """mean ± SD over seeds (the mean alone for one seed)."""
    if len(values) == 1:
        return fmt(values[0])
    return f"{statistics.fmean(values):.3f} ± {statistics.stdev(values):.3f}"


def column_order(controllers: Sequence[str], baselines: Sequence[str]) -> list[str]:
    """The policy, the baselines, then the literature's recipes."""
    first = [c for c in (POLICY, *baselines) if c in controllers]
    return first + [c for c in controllers if c not in first]


def write_summary(path: Path, split: Split, results: list[dict[str, Any]]) -> None:
    """The held-out tables of one or more seeds: each cell the mean (± SD over seeds)."""
    first = results[0]
    main, task = first["measure"], split.task
    rows = list(first["rows"])
    names = list(dict.fromkeys(b for r in results for f in r["folds"] for b in f["baselines"]))
    controllers = column_order(list(first["overall"]), names)
    held = sorted({s for f in first["folds"] for s in f["held_out"]})
    training = sorted({s for f in first["folds"] for s in f["training"]})
    lines = [f"# Held-out {split.name}: {len(first['folds'])} fold(s), by {task.measure.removeprefix('mean ')}", "",
             f"Trained on {len(training)} scenarios, rated on {len(held)} held out; {len(results)} seed(s): "
             f"{', '.join(str(r['seed']) for r in results)}. Each cell the mean over a {split.row_name}'s held-out "
             f"scenarios ({'higher' if task.higher_is_better else 'lower'} is better); overall = the mean over "
             f"{split.row_name} rows; with several seeds, mean ± SD over them.", "",
             f"## {main} per held-out {split.row_name}", "",
             "| controller | " + " | ".join(rows) + " | overall |", "|---|" + "---|" * (len(rows) + 1)]
    for c in controllers:
        cells = [spread([r["rows"][g][c][main] for r in results]) for g in rows]
        lines.append(f"| {c} | " + " | ".join(cells) + f" | {spread([r['overall'][c][main] for r in results])} |")
    best = [spread([r["best_literature"][g][main] for r in results]) + f" (`{first['best_literature'][g]['recipe']}`)"
            for g in rows]
    lines.append(f"| {BEST_LITERATURE} | " + " | ".join(best)
                 + f" | {spread([r['best_literature']['overall'][main] for r in results])} |")
    measures = list(first["overall"][controllers[0]])
    if len(measures) > 1:
        lines += ["", f"## Overall, every measure (the mean over {split.row_name} rows)", "",
                  "| controller | " + " | ".join(measures) + " |", "|---|" + "---|" * len(measures)]
        for c in controllers:
            lines.append(f"| {c} | " + " | ".join(spread([r["overall"][c][m] for r in results]) for m in measures) + " |")
        lines += ["", "head_excursion_mm: the head CG's peak distance from its start, relative to T1. effort: mean u². "
                  "ligaments_intact: the share of pulses with every ligament below its dynamic failure force."]
    lines += ["", "## Verdict per seed", ""]
    for r in results:
        v = r["verdict"]
        text = f"- seed {r['seed']}: best fixed recipe `{v['best_fixed']}` {v['best_fixed_value']:.3f}"
        if POLICY in r["overall"]:
            text += (f"; policy {r['overall'][POLICY][main]:.3f}, better than every fixed recipe: {v['beats_every_fixed']}, "
                     f"than the best literature recipe of each {split.row_name}: {v['beats_best_literature']}")
            for b, w in v["baselines"].items():
                text += (f"; at least as good as the {b} ({r['overall'][b][main]:.3f}): {w['at_least_as_good']}, "
                         f"in {w['rows_at_least_as_good']} of {w['rows']} {split.row_name} rows")
            if "ligaments_as_often" in v:
                text += f"; ligaments intact as often as with the best fixed recipe: {v['ligaments_as_often']}"
        lines.append(text + ".")
    lines += ["", "## Folds", "", "| fold | seed | held out | baselines (tuned on its training scenarios) | train time (s) | report |",
              "|---|---|---|---|---|---|"]
    for r in results:
        for f in r["folds"]:
            specs = "; ".join(f"{n}: `{s.replace('|', chr(92) + '|')}`" for n, s in f["baselines"].items())
            lines.append(f"| {f['fold']} | {r['seed']} | {', '.join(sorted({split.row(s) for s in f['held_out']}, key=row_order))} "
                         f"| {specs} | {f['train_seconds'] if f['train_seconds'] is not None else '—'} | [report]({f['report']}) |")
    lines += front_section(path.parent / FRONTS_DIR)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def front_section(fronts_dir: Path) -> list[str]:
    """The injury–effort front of these seeds' policies on the held-out directions, beside the
    open-loop recipes' and the closed-loop PID's, if `neckgym.training.fronts` wrote it there."""
    result = fronts_dir / "fronts.json"
    if not result.is_file():
        return []
    t = json.loads(result.read_text()).get("directions")
    if not t:
        return []
    lines = ["", "## Injury against effort, held out", "",
             "Each family's index at an effort budget (mean u²): its setting best on the training pulses within "
             "the budget, rated on the held-out directions (its held-out effort in brackets); the policies are "
             f"these seeds' (`{FRONTS_DIR}/fronts.md`).", "", *fronts.budget_header(), *fronts.family_rows(t)]
    return lines + ["", f"![injury against effort]({FRONTS_DIR}/fronts_directions.png)"]


def combine(dirs: Sequence[Path], out: Path) -> dict[str, Any]:
    """One summary over several seeds' runs of the same split (each directory's summary.json)."""
    results = [json.loads((d / "summary.json").read_text()) for d in dirs]
    splits = {r["split"] for r in results}
    if len(splits) != 1:
        raise ValueError(f"--combine: the runs must be of one split, got {sorted(splits)}")
    seeds = [r["seed"] for r in results]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--combine: the runs must have different seeds, got {seeds}")
    out.mkdir(parents=True, exist_ok=True)
    write_summary(out / "summary.md", SPLITS[splits.pop()], results)
    combined = {"runs": [str(d) for d in dirs], "seeds": results}
    (out / "summary.json").write_text(json.dumps(combined, indent=1) + "\n")
    return combined


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--split", choices=sorted(SPLITS), help="how scenarios are held out")
    p.add_argument("--config", type=Path, help="a training config (default: the split's, in training/configs)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-folds", type=int, help="the number of folds (severities: 2 to 5, default 3)")
    p.add_argument("--folds", type=int, nargs="+", help="only these folds (default: all); the others already run are kept")
    p.add_argument("--timesteps", type=int, help="override the config's n_timesteps (a smoke run)")
    p.add_argument("--out", type=Path, help="default: runs/<row>-folds-<config>[-effort<λ>][-budget<b>]-s<seed>")
    p.add_argument("--recipes-only", action="store_true", help="no policy: tune and rate the baselines and recipes alone")
    p.add_argument("--grid", nargs="+", metavar="SPEC", help="tune the baselines over these recipe specs "
                   "(default: the task's grid, neckgym.training.baselines)")
    p.add_argument("--effort-lambda", type=float, help="directions: the protect reward's λ over the config's: "
                   "return = -injury_weight x (index + λ x effort), effort the mean u² (in [0, 100])")
    p.add_argument("--effort-budget", type=float, help="directions: train for this effort budget (mean u², in (0, 1]): "
                   "correct the recipe best within it, never spending more than it on a pulse")
    p.add_argument("--combine", type=Path, nargs="+", metavar="RUN_DIR", help="do not train: one summary over these "
                   "runs of different seeds, into --out")
    p.add_argument("--rerate", type=Path, metavar="RUN_DIR", help="do not train: rate this run's trained folds "
                   "(--folds: some of them) again")
    p.add_argument("--policy", type=Path, help="do not train: rate this trained policy (run.json beside it) held out")
    p.add_argument("--directions", type=float, nargs="+", help="with --policy: the directions (deg) to rate at "
                   f"(default {' '.join(map(str, HELD_OUT_DIRECTIONS_DEG))})")
    p.add_argument("--shapes", nargs="+", help="with --policy: the pulse shapes (scenario names) to turn (default: the env id's)")
    p.add_argument("--figures", default=str(FOLD_FIGURES), metavar="N",
                   help=f"per-scenario figures for N held-out scenarios a fold, spread evenly, or 'all' (default {FOLD_FIGURES})")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    progress = not args.no_progress
    if args.figures != "all" and not (args.figures.isdigit() and int(args.figures) >= 0):
        p.error(f"--figures must be a count (0 or more) or 'all', got {args.figures!r}")
    figures_for = None if args.figures == "all" else int(args.figures)
    try:
        if args.combine:
            if not args.out:
                p.error("--combine needs --out")
            combine(args.combine, args.out)
            out = args.out
        elif args.rerate:
            rerate(args.rerate, args.folds, progress, figures_for)
            out = args.rerate
        else:
            if not args.split:
                p.error("--split is required (or --combine, or --rerate)")
            split = SPLITS[args.split]
            if args.policy:
                held_out = (direction_scenarios(args.directions or HELD_OUT_DIRECTIONS_DEG, args.shapes or DIRECTION_SHAPES)
                            if split is SPLITS["directions"] else split.folds()[0][1])
                out = args.out or args.policy.parent / "held-out"
                rate_policy(split, args.policy, out, held_out, progress, figures_for)
            else:
                if args.timesteps is not None and args.timesteps <= 0:
                    p.error(f"--timesteps must be positive, got {args.timesteps}")
                if (args.effort_lambda is not None or args.effort_budget is not None) and split.task.higher_is_better:
                    p.error("--effort-lambda and --effort-budget apply to the protect task (--split directions)")
                if args.effort_lambda is not None and not 0.0 <= args.effort_lambda <= 100.0:
                    p.error(f"--effort-lambda must lie in [0, 100], got {args.effort_lambda}")
                if args.effort_budget is not None and not 0.0 < args.effort_budget <= 1.0:
                    p.error(f"--effort-budget must lie in (0, 1], got {args.effort_budget}")
                config = None if args.recipes_only else (args.config or CONFIGS / split.config)
                opts = Options(config, args.seed, args.timesteps, args.effort_lambda, args.effort_budget,
                               args.recipes_only, progress, args.grid, figures_for)
                tag = "" if args.effort_lambda is None else f"-effort{args.effort_lambda:g}"
                tag += "" if args.effort_budget is None else f"-budget{args.effort_budget:g}"
                name = "recipes" if config is None else config.stem
                out = args.out or RUNS / f"{split.row_name}-folds-{name}{tag}-s{args.seed}"
                run(split, out, opts, args.n_folds, args.folds)
    except (ValueError, OSError, KeyError) as e:
        print(f"folds: {e}", file=sys.stderr)
        return 2
    print((out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
