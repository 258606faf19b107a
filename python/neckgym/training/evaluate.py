"""Evaluate a learned policy against every fixed activation recipe of the literature.

Each controller (the policy and each recipe of ``neckgym.recipes.LITERATURE``) runs one nominal
episode (no onset shift, no amplitude jitter, no sensor noise; seed 0) per scenario through
``neckgym.NeckEnv``, and is rated by the env's own end-of-episode summary: ISO/TS 18571 R per
channel and overall, peaks and injury criteria. The results go to a JSON file, a markdown report
and PNG plots.

    python -m neckgym.training.evaluate --policy runs/<run>/best_model.zip
    python -m neckgym.training.evaluate --policy runs/<run>/final_model.zip --scenario nbdl-15g-frontal-1635 \\
        --scenario my_sled_test.csv --recipes passive reflex-step --json out.json
    python -m neckgym.training.evaluate --no-policy --out-dir runs/recipes     # the fixed recipes only

The policy's env is built from its run's ``run.json`` (``env_id`` + ``env_kwargs``) with
``scenarios`` set to the evaluated scenario and ``task`` set to ``"track"`` when the scenario
has a reference response, else ``"protect"``. The recipes run in the same config but with the
default action format (``action_groups="muscles"``, ``action_scale="unit"``, 1 ms control, no
``baseline_recipe``): a recipe sets each muscle's excitation, which coarse action groups cannot
always express, and the action format never changes the physics or the rating.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
from tqdm import tqdm

import neckgym
from neckgym import recipes
from neckgym.formatting import fmt
from neckgym.registration import VOLUNTEERS, nbdl_severity, resolve_kwargs, volunteer_scenario

from .episodes import (DEFAULT_ENV_ID, RECIPE_ACTION_FORMAT, Controller, Episode, has_reference, recipe_controller,
                       run_episode, scenario_kwargs)
from .eval_report import CEILING, POLICY, write_outputs
from .policy import LearnedPolicy, RunInfo, check_policy_file, find_vecnormalize, load_run

DEFAULT_SCENARIOS = ("nbdl-15g-frontal", *(volunteer_scenario(v) for v in VOLUNTEERS))


# ---------------------------------------------------------------- evaluation


def best_fixed(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The fixed recipe with the highest overall rating of one scenario (None without ratings)."""
    rated = [(r["overall"], spec) for spec, r in results.items() if spec != POLICY and r["overall"] is not None]
    if not rated:
        return {"controller": None, "overall": None}
    overall, spec = max(rated, key=lambda x: x[0])
    return {"controller": spec, "overall": overall}


def policy_beats(results: dict[str, dict[str, Any]], best: dict[str, Any]) -> Optional[bool]:
    """Whether the policy's overall rating exceeds the best fixed recipe's (None if either is missing)."""
    policy = results.get(POLICY)
    if policy is None or policy["overall"] is None or best["overall"] is None:
        return None
    return policy["overall"] > best["overall"]


def finite_or_none(x: Any) -> Any:
    """`x` with every non-finite float replaced by None (valid JSON)."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    return x


def evaluate(
    policy_path: Optional[str | Path],
    scenarios: Optional[Sequence[str]] = None,
    recipe_specs: Sequence[str] = recipes.LITERATURE,
    out_dir: Optional[str | Path] = None,
    vecnormalize_path: Optional[str | Path] = None,
    progress: bool = True,
    *,
    normalize_observations: bool = True,
    baselines: Optional[dict[str, str]] = None,
    figures_for: Optional[int] = None,
) -> dict[str, Any]:
    """Rate the policy (None: none) and each recipe on each scenario; write the report, plots and JSON.

    Args:
        policy_path: an SB3 model zip of a run directory (run.json beside it or one level up).
        scenarios: scenario names or sled-test CSV paths. Default: the policy's training
            scenarios with the mean pulse of each NBDL severity among them (without a policy,
            the NBDL 15 g volunteers and their mean).
        recipe_specs: fixed recipe specs (``neckgym.recipes.LITERATURE`` by default).
        out_dir: where report.md, evaluation.json and the PNGs go (default: <run dir>/eval).
        vecnormalize_path: the VecNormalize stats (default: the policy's matching file).
        progress: show a progress bar over scenario × controller.
        normalize_observations: False for a policy trained without VecNormalize.
        baselines: named recipe specs rated beside the literature's (``neckgym.training.baselines``:
            the tuned single and the severity-scheduled recipe), reported by name. Default: the
            ones the policy's run tuned on its training scenarios (run.json), if any.
        figures_for: draw the per-scenario figures for at most this many scenarios, spread evenly
            over them (None: every scenario; each takes about 2 s).

    Returns:
        The evaluation (the JSON written to <out_dir>/evaluation.json).
    """
    policy_file = check_policy_file(policy_path)
    run = load_run(policy_file) if policy_file else None
    env_kwargs = run.env_kwargs if run else resolve_kwargs(DEFAULT_ENV_ID, {})
    stats = None
    if policy_file and normalize_observations:
        stats = Path(vecnormalize_path) if vecnormalize_path else find_vecnormalize(policy_file)
        if not stats.is_file():
            raise FileNotFoundError(f"VecNormalize stats not found: {stats}")
    out = Path(out_dir) if out_dir else default_out_dir(run)
    baselines = dict(baselines if baselines is not None else (run.baselines if run else {}))
    clash = sorted(set(baselines) & {POLICY, *recipe_specs})
    if clash:
        raise ValueError(f"baseline names must differ from the policy's and the recipes', got {clash}")
    controllers = {spec: recipe_controller(spec) for spec in recipe_specs}
    controllers.update({name: recipe_controller(spec) for name, spec in baselines.items()})
    scenarios = list(dict.fromkeys(scenarios if scenarios else default_scenarios(env_kwargs if run else None)))
    references = {s: has_reference(env_kwargs, s) for s in scenarios}

    episodes: dict[str, dict[str, Episode]] = {}
    policy: Optional[LearnedPolicy] = None
    bar = tqdm(total=len(scenarios) * (len(controllers) + bool(policy_file)), desc="evaluate", disable=not progress)
    for scenario in scenarios:
        kwargs = scenario_kwargs(env_kwargs, scenario, references[scenario])
        episodes[scenario] = {}
        if policy_file:
            env = neckgym.NeckEnv(**kwargs)
            policy = policy or LearnedPolicy(policy_file, run, stats, kwargs)
            episodes[scenario][POLICY] = run_tracked(bar, scenario, POLICY, env, policy)
        recipe_env = neckgym.NeckEnv(**{**kwargs, **RECIPE_ACTION_FORMAT})
        for spec, controller in controllers.items():
            episodes[scenario][spec] = run_tracked(bar, scenario, spec, recipe_env, controller)
    bar.close()

    evaluation = summarise(policy_file, stats, episodes)
    evaluation["baselines"] = baselines
    ceiling_file = run.run_dir / "baselines" / "baselines.json" if run else None
    ceiling = json.loads(ceiling_file.read_text()).get("ceiling") if ceiling_file and ceiling_file.is_file() else None
    if ceiling:  # the NBDL baselines' in-sample ceiling (the direction baselines have none)
        evaluation["in_sample_ceiling"] = ceiling
    evaluation["by_severity"] = by_severity(evaluation, baselines)
    write_outputs(out, evaluation, episodes, env_kwargs, figures_for)
    return evaluation


def default_scenarios(env_kwargs: Optional[dict[str, Any]]) -> list[str]:
    """The mean pulse of each NBDL severity trained on, then the training scenarios."""
    if env_kwargs is None:
        return list(DEFAULT_SCENARIOS)
    training = list(env_kwargs.get("scenarios") or DEFAULT_SCENARIOS[1:])
    severities = sorted({g for g in map(nbdl_severity, training) if g is not None})
    return [f"nbdl-{g}g-frontal" for g in severities] + training


def default_out_dir(run: Optional[RunInfo]) -> Path:
    """<run dir>/eval, or runs/recipes/eval without a policy."""
    return (run.run_dir if run else Path("runs") / "recipes") / "eval"


def run_tracked(bar: tqdm, scenario: str, name: str, env: neckgym.NeckEnv, controller: Controller) -> Episode:
    """run_episode with the progress bar advanced."""
    bar.set_postfix_str(f"{scenario} · {name}")
    episode = run_episode(env, scenario, controller)
    bar.update()
    return episode


def summarise(policy_file: Optional[Path], stats: Optional[Path], episodes: dict[str, dict[str, Episode]]) -> dict[str, Any]:
    """The evaluation JSON from every episode."""
    results = {s: {c: finite_or_none(e.result) for c, e in by.items()} for s, by in episodes.items()}
    best = {s: best_fixed(r) for s, r in results.items()}
    return {
        "policy": None if policy_file is None else str(policy_file),
        "vecnormalize": None if stats is None else str(stats),
        "scenarios": results,
        "best_fixed": best,
        "policy_beats_best_fixed": {s: policy_beats(r, best[s]) for s, r in results.items()},
    }


def by_severity(evaluation: dict[str, Any], baselines: dict[str, str]) -> dict[str, Any]:
    """Per NBDL severity over its evaluated runs (the means excluded): the mean R of the policy,
    of each baseline and of the literature recipe best at that severity; and overall, the mean
    over severities. Empty without NBDL runs."""
    groups: dict[int, list[str]] = {}
    for s in evaluation["scenarios"]:
        if nbdl_severity(s) is not None and re.search(r"-\d+$", s):
            groups.setdefault(nbdl_severity(s), []).append(s)
    if not groups:
        return {}

    def mean(controller: str, runs: list[str]) -> Optional[float]:
        values = [(evaluation["scenarios"][s].get(controller) or {}).get("overall") for s in runs]
        return None if any(v is None for v in values) else float(np.mean(values))

    literature = [c for c in next(iter(evaluation["scenarios"].values())) if c != POLICY and c not in baselines]
    ceiling = evaluation.get("in_sample_ceiling") or {}
    rows = {}
    for g, runs in sorted(groups.items()):
        means = {c: mean(c, runs) for c in literature}
        best = max((c for c in literature if means[c] is not None), key=means.get, default=None)
        rows[f"{g}g"] = {"runs": runs, POLICY: mean(POLICY, runs), "best literature recipe": best,
                         "best literature recipe R": means.get(best) if best else None,
                         **{name: mean(name, runs) for name in baselines},
                         CEILING: float(np.mean([ceiling[s] for s in runs])) if all(s in ceiling for s in runs) else None}
    columns = [POLICY, "best literature recipe R", *baselines, CEILING]
    overall = {c: (None if any(r[c] is None for r in rows.values()) else float(np.mean([r[c] for r in rows.values()])))
               for c in columns}
    return {"severities": rows, "overall": overall}


# ---------------------------------------------------------------- command line


def parse_args(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--policy", help="an SB3 model zip of a run directory (best_model.zip, final_model.zip, checkpoints/...)")
    which.add_argument("--no-policy", action="store_true", help="evaluate only the fixed recipes")
    norm = parser.add_mutually_exclusive_group()
    norm.add_argument("--vecnormalize", help="VecNormalize stats (default: the policy's matching .pkl)")
    norm.add_argument("--no-vecnormalize", action="store_true", help="the policy was trained without VecNormalize")
    parser.add_argument("--scenario", action="append", help="a scenario name or sled-test CSV, repeatable (default: the policy's training scenarios and their "
                        f"severities' mean pulses; without a policy {', '.join(DEFAULT_SCENARIOS)})")
    parser.add_argument("--recipes", nargs="+", default=["all"], metavar="SPEC", help="fixed recipe specs, or 'all' (neckgym.recipes.LITERATURE, default)")
    parser.add_argument("--json", help="also write the evaluation JSON here")
    parser.add_argument("--out-dir", help="report, plots and evaluation.json (default: <run dir>/eval)")
    parser.add_argument("--figures", type=int, metavar="N",
                        help="per-scenario figures for at most N scenarios, spread evenly (default: every one)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.figures is not None and args.figures < 0:
        parser.error(f"--figures must be 0 or more, got {args.figures}")
    return args


def recipe_specs(args: list[str]) -> list[str]:
    """The recipe specs of --recipes ('all' expands to every literature recipe)."""
    specs: list[str] = []
    for spec in args:
        specs += recipes.LITERATURE if spec == "all" else [spec]
    return list(dict.fromkeys(specs))


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    try:
        evaluation = evaluate(
            None if args.no_policy else args.policy,
            args.scenario,
            recipe_specs(args.recipes),
            args.out_dir,
            vecnormalize_path=args.vecnormalize,
            progress=not args.no_progress,
            normalize_observations=not args.no_vecnormalize,
            figures_for=args.figures,
        )
    except (FileNotFoundError, ValueError) as e:
        print(f"evaluate.py: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(evaluation, indent=1) + "\n")
    for scenario, best in evaluation["best_fixed"].items():
        policy = (evaluation["scenarios"][scenario].get(POLICY) or {}).get("overall")
        print(f"{scenario}: policy R={fmt(policy)}  best fixed {best['controller']} R={fmt(best['overall'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
