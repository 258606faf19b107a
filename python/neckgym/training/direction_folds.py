"""One protective controller for impacts from any direction, rated on directions it never
trained on (neckgym/AnyDirection-v1).

The controller trains on every pulse shape (`registration.DIRECTION_SHAPES`) turned to the
training directions (0, 45, 90, 180, 270°) and is rated on the same shapes turned to the held-out
ones (30, 135, 225, 315°), by the neck injury index (`rating::injury_index`, lower is better).
Beside it, on the same held-out pulses: every literature recipe, passive, the tuned single recipe
and the direction-scheduled recipe (the direction oracle), both tuned on the training pulses only
(neckgym.training.direction_baselines). The policy and the recipes run through
neckgym.training.evaluate: one code path, one report with its plots.

    python -m neckgym.training.direction_folds --config python/neckgym/training/configs/ars_any_direction.yaml --seed 0
    python -m neckgym.training.direction_folds --combine runs/direction-folds-ars_any_direction-s0 \\
        runs/direction-folds-ars_any_direction-s1 --out runs/direction-folds-ars_any_direction   # make direction-folds

Writes <out>/summary.md and summary.json: per held-out direction and overall, each controller's
mean injury index, each of its terms, the peak head excursion, the effort, and the share of
pulses with every ligament below its dynamic failure force; --combine gives mean ± SD over seeds.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from neckgym.formatting import fmt
from neckgym.recipes import LITERATURE
from neckgym.registration import (DIRECTION_SHAPES, HELD_OUT_DIRECTIONS_DEG, TRAIN_DIRECTIONS_DEG,
                                  direction_scenarios)

from . import evaluate, fronts, train
from . import direction_baselines as tuning
from .direction_baselines import INDEX_TERMS
from .eval_report import POLICY

SCHEDULED = "direction-scheduled recipe"
SINGLE = "tuned single recipe"
BUDGET_RECIPE = "recipe within the budget"
# a budgeted run is held within what its recipe spends on each pulse (the env's effort_cap on a
# budget of the recipe's own effort): its mean effort on the training pulses, the one its front
# point is judged by, stays within the recipe's, and so within the budget, whatever the pulses'
# lengths; the policy chooses where and when the effort goes
BUDGET_ENV = {"baseline_effort_budget": 1.0, "effort_cap": True}
MEASURES = ("index", *INDEX_TERMS, "head_excursion_mm", "effort", "ligaments_intact")
# where make direction-folds has neckgym.training.fronts write the seeds' front, beside summary.md
FRONTS_DIR = "fronts"


def episode_measures(result: dict[str, Any]) -> dict[str, float]:
    """The measures of one evaluated episode; a failed one counts every index term at its cap."""
    terms = (result.get("injury") or {}).get("injury_index")
    if not terms or result.get("failure"):
        terms = {k: tuning.FAILED_INDEX for k in ("index", *INDEX_TERMS)}
    return {**{k: float(terms[k]) for k in ("index", *INDEX_TERMS)},
            "head_excursion_mm": float(result.get("head_excursion_mm", float("nan"))),
            "effort": float(result.get("effort", float("nan"))),
            "ligaments_intact": float(terms["ligament"] < 1.0)}


def by_direction(evaluation: dict[str, Any]) -> dict[str, Any]:
    """Per held-out direction and overall (the mean over directions): every controller's mean of
    every measure over that direction's pulses."""
    scenarios = evaluation["scenarios"]
    groups = {f"{d:g}": group for d, group in tuning.by_direction(list(scenarios)).items()}
    controllers = list(next(iter(scenarios.values())))
    rows: dict[str, dict[str, dict[str, float]]] = {}
    for d, group in groups.items():
        rows[d] = {}
        for c in controllers:
            per = [episode_measures(scenarios[s][c]) for s in group]
            rows[d][c] = {m: statistics.fmean(p[m] for p in per) for m in MEASURES}
    overall = {c: {m: statistics.fmean(rows[d][c][m] for d in rows) for m in MEASURES} for c in controllers}
    return {"directions": rows, "overall": overall}


def verdict(table: dict[str, Any]) -> dict[str, Any]:
    """The must-shows on one seed's held-out table: the policy below every fixed recipe and
    passive overall; at or below the direction oracle overall and per direction; ligaments
    intact at least as often as with the best fixed recipe."""
    overall = table["overall"]
    fixed = [c for c in overall if c not in (POLICY, SCHEDULED)]
    best_fixed = min(fixed, key=lambda c: overall[c]["index"])
    policy = overall[POLICY]["index"]
    per_direction = {d: rows[POLICY]["index"] <= rows[SCHEDULED]["index"] for d, rows in table["directions"].items()}
    return {"best_fixed": best_fixed, "best_fixed_index": overall[best_fixed]["index"],
            "below_every_fixed": policy < overall[best_fixed]["index"],
            "at_or_below_oracle": policy <= overall[SCHEDULED]["index"],
            "directions_at_or_below_oracle": sum(per_direction.values()), "per_direction": per_direction,
            "ligaments_as_often": overall[POLICY]["ligaments_intact"] >= overall[best_fixed]["ligaments_intact"]}


def held_out_table(policy: Path, named: dict[str, str], out: Path, progress: bool,
                   held_out: Optional[list[str]] = None) -> dict[str, Any]:
    """Rate `policy`, the named baselines and every literature recipe on the held-out pulses
    (default: every shape at the held-out directions)."""
    held_out = held_out or direction_scenarios(HELD_OUT_DIRECTIONS_DEG)
    evaluation = evaluate.evaluate(policy, held_out, LITERATURE, out_dir=out / "eval", progress=progress,
                                   baselines=named)
    return by_direction(evaluation)


def write_result(out: Path, result: dict[str, Any]) -> dict[str, Any]:
    (out / "summary.json").write_text(json.dumps(result, indent=1) + "\n")
    write_summary(out / "summary.md", [result])
    return result


def run(config: Path, seed: int, out: Path, n_timesteps: Optional[int], progress: bool,
        effort_lambda: Optional[float] = None, effort_budget: Optional[float] = None) -> dict[str, Any]:
    """Tune the baselines, train (with `effort_lambda`, the protect reward's λ, over the
    config's), and rate on the held-out directions; writes <out>/summary.*.

    With `effort_budget` (mean u²) the policy corrects the recipe best on the training pulses
    within the budget (the open-loop front's point there, rated beside it), held within that
    recipe's effort on each run (BUDGET_ENV)."""
    training = direction_scenarios(TRAIN_DIRECTIONS_DEG)
    cache = out / "baselines" / "baselines.json"
    if cache.is_file() and json.loads(cache.read_text())["training"] == training:
        named = json.loads(cache.read_text())["named"]
    else:
        tuned, indices = tuning.tune_on(training)
        tuning.write(out / "baselines", tuned, indices, training)
        named = tuned.named()
    overrides = {} if effort_lambda is None else {"effort_lambda": effort_lambda}
    if effort_budget is not None:
        named[BUDGET_RECIPE] = tuning.budget_recipe(training, effort_budget)
        overrides = {**overrides, "baseline_recipe": named[BUDGET_RECIPE], **BUDGET_ENV}
    start = time.time()
    train.train(config, seed=seed, run_dir=out, scenarios=training, baselines=named, progress=progress,
                n_timesteps=n_timesteps, env_overrides=overrides)
    train_seconds = round(time.time() - start, 1)
    table = held_out_table(out / "best_model.zip", named, out, progress)
    return write_result(out, {"config": str(config), "seed": seed, "effort_lambda": overrides.get("effort_lambda", 0.0),
                              "effort_budget": effort_budget,
                              "train_seconds": train_seconds, "training": training,
                              "held_out": direction_scenarios(HELD_OUT_DIRECTIONS_DEG), "baselines": named, **table,
                              "verdict": verdict(table)})


def rate_policy(policy: Path, out: Path, progress: bool, directions: Sequence[float] = HELD_OUT_DIRECTIONS_DEG,
                shapes: Sequence[str] = DIRECTION_SHAPES) -> dict[str, Any]:
    """Rate an already trained policy (its run.json beside it) on `shapes` turned to
    `directions` (default: the held-out set), none of which it may have trained on."""
    run_info = json.loads((policy.parent / "run.json").read_text())
    held_out = direction_scenarios(directions, shapes)
    trained = set(run_info["env_kwargs"].get("scenarios") or []) & set(held_out)
    if trained:
        raise ValueError(f"{policy} was trained on {sorted(trained)[:3]}: not held out")
    named = {name: run_info["baselines"][name] for name in (SINGLE, SCHEDULED) if name in (run_info["baselines"] or {})}
    if len(named) < 2:
        named = tuning.tune_on(direction_scenarios(TRAIN_DIRECTIONS_DEG))[0].named()
    out.mkdir(parents=True, exist_ok=True)
    table = held_out_table(policy, named, out, progress, held_out)
    return write_result(out, {"config": run_info["config"].get("algo", ""), "seed": run_info["seed"],
                              "train_seconds": run_info.get("train_seconds"),
                              "training": run_info["env_kwargs"].get("scenarios") or direction_scenarios(TRAIN_DIRECTIONS_DEG),
                              "held_out": held_out, "baselines": named, **table,
                              "verdict": verdict(table)})


def column_order(controllers: Sequence[str]) -> list[str]:
    """The policy, the two tuned baselines, then the literature's recipes."""
    first = [c for c in (POLICY, SCHEDULED, SINGLE) if c in controllers]
    return first + [c for c in controllers if c not in first]


def spread(values: list[float]) -> str:
    """mean ± SD over seeds (the mean alone for one seed)."""
    if len(values) == 1:
        return fmt(values[0])
    return f"{statistics.fmean(values):.3f} ± {statistics.stdev(values):.3f}"


def write_summary(path: Path, results: list[dict[str, Any]]) -> None:
    """The held-out tables of one or more seeds: each cell the mean (± SD over seeds)."""
    first = results[0]
    controllers = column_order(list(first["overall"]))
    directions = list(first["directions"])
    lines = [f"# One protective controller for any direction: held out at {', '.join(d + '°' for d in directions)}", "",
             f"Trained on {len(first['training'])} pulses ({', '.join(f'{d}°' for d in TRAIN_DIRECTIONS_DEG)}); "
             f"rated on {len(first['held_out'])} held-out pulses; {len(results)} seed(s): "
             f"{', '.join(str(r['seed']) for r in results)}. Neck injury index, lower is better (1: every "
             "criterion at its threshold).", "",
             "## Mean injury index per held-out direction", "",
             "| controller | " + " | ".join(f"{d}°" for d in directions) + " | overall |",
             "|---|" + "---|" * (len(directions) + 1)]
    for c in controllers:
        cells = [spread([r["directions"][d][c]["index"] for r in results]) for d in directions]
        lines.append(f"| {c} | " + " | ".join(cells) + f" | {spread([r['overall'][c]['index'] for r in results])} |")
    lines += ["", "## Overall, every term (mean over the held-out directions)", "",
              "| controller | " + " | ".join(MEASURES) + " |", "|---|" + "---|" * len(MEASURES)]
    for c in controllers:
        lines.append(f"| {c} | " + " | ".join(spread([r["overall"][c][m] for r in results]) for m in MEASURES) + " |")
    lines += ["", "head_excursion_mm: the head CG's peak distance from its start, relative to T1. effort: mean u². "
              "ligaments_intact: the share of pulses with every ligament below its dynamic failure force.", "",
              "## Verdict per seed", ""]
    for r in results:
        v = r["verdict"]
        lines.append(f"- seed {r['seed']}: policy {r['overall'][POLICY]['index']:.3f}; best fixed `{v['best_fixed']}` "
                     f"{v['best_fixed_index']:.3f}; direction oracle {r['overall'][SCHEDULED]['index']:.3f}. Below every "
                     f"fixed recipe: {v['below_every_fixed']}; at or below the oracle: {v['at_or_below_oracle']} "
                     f"({v['directions_at_or_below_oracle']} of {len(v['per_direction'])} directions); ligaments intact "
                     f"as often as the best fixed recipe: {v['ligaments_as_often']}. Trained in {r['train_seconds']} s.")
    lines += ["", "Baselines (tuned on the training pulses):", ""]
    lines += [f"- {name}: `{spec}`" for name, spec in first["baselines"].items()]
    lines += front_section(path.parent / FRONTS_DIR)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def front_section(fronts_dir: Path) -> list[str]:
    """The injury–effort front of these seeds' policies on the held-out directions, beside the
    open-loop recipes' and the closed-loop PID's, if `neckgym.training.fronts` wrote it there."""
    result = fronts_dir / "fronts.json"
    if not result.is_file():
        return []
    table = json.loads(result.read_text()).get("directions")
    if not table:
        return []
    lines = ["", "## Injury against effort, held out", "",
             "Each family's index at an effort budget (mean u²): its setting best on the training pulses within "
             "the budget, rated on the held-out directions (its held-out effort in brackets); the policies are "
             f"these seeds' (`{FRONTS_DIR}/fronts.md`).", "", *fronts.budget_header(), *fronts.family_rows(table)]
    return lines + ["", f"![injury against effort]({FRONTS_DIR}/fronts_directions.png)"]


def combine(dirs: Sequence[Path], out: Path) -> int:
    results = [json.loads((d / "summary.json").read_text()) for d in dirs]
    write_summary(out / "summary.md", results)
    (out / "summary.json").write_text(json.dumps({"seeds": results}, indent=1) + "\n")
    print((out / "summary.md").read_text())
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, help="a training config (training/configs/*.yaml)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, help="override the config's n_timesteps (a smoke run)")
    p.add_argument("--out", type=Path, help="default: runs/direction-folds-<config>[-effort<λ>]-s<seed>")
    p.add_argument("--effort-lambda", type=float, help="the protect reward's λ over the config's env_kwargs: "
                   "return = -injury_weight x (index + λ x effort), effort the mean u² (in [0, 100])")
    p.add_argument("--effort-budget", type=float, help="train for this effort budget (mean u², in (0, 1]): correct the "
                   "recipe best within it, never spending more than it on a pulse")
    p.add_argument("--combine", type=Path, nargs="+", help="tabulate finished seeds' directories side by side")
    p.add_argument("--policy", type=Path, help="rate this trained policy (run.json beside it) held out, without training")
    p.add_argument("--directions", type=float, nargs="+", help="with --policy: the directions (deg) to rate at "
                   f"(default {' '.join(map(str, HELD_OUT_DIRECTIONS_DEG))})")
    p.add_argument("--shapes", nargs="+", help="with --policy: the pulse shapes (scenario names) to turn (default: the env id's)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.combine:
        return combine(args.combine, args.out or Path("runs") / "direction-folds")
    if args.policy:
        out = args.out or args.policy.parent / "held-out"
        try:
            rate_policy(args.policy, out, not args.no_progress, args.directions or HELD_OUT_DIRECTIONS_DEG,
                        args.shapes or DIRECTION_SHAPES)
        except (ValueError, FileNotFoundError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print((out / "summary.md").read_text())
        return 0
    if not args.config:
        p.error("--config is required (or --combine, or --policy)")
    if args.timesteps is not None and args.timesteps <= 0:
        p.error(f"--timesteps must be positive, got {args.timesteps}")
    if args.effort_lambda is not None and not 0.0 <= args.effort_lambda <= 100.0:
        p.error(f"--effort-lambda must lie in [0, 100], got {args.effort_lambda}")
    if args.effort_budget is not None and not 0.0 < args.effort_budget <= 1.0:
        p.error(f"--effort-budget must lie in (0, 1], got {args.effort_budget}")
    tag = "" if args.effort_lambda is None else f"-effort{args.effort_lambda:g}"
    tag += "" if args.effort_budget is None else f"-budget{args.effort_budget:g}"
    out = args.out or Path("runs") / f"direction-folds-{args.config.stem}{tag}-s{args.seed}"
    try:
        result = run(args.config, args.seed, out, args.timesteps, not args.no_progress, args.effort_lambda,
                     args.effort_budget)
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print((out / "summary.md").read_text())
    return 0 if result else 1


if __name__ == "__main__":
    sys.exit(main())
