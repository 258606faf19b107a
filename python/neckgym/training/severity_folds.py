"""Held-out NBDL runs at every severity: stratified leave-runs-out folds for the multi-severity
controller (neckgym/NBDLFrontal-v0), against the baselines tuned on each fold's training runs.

Every fold holds out runs of every severity (each severity's runs, sorted, are dealt to the
folds in turn). Per fold, the tuned single and the severity-scheduled recipe are tuned on the
training runs (neckgym.training.baselines), the policy is trained there (neckgym.training.train;
a config with `baseline:` corrects the fold's tuned recipe), and the policy, both baselines and
every literature recipe are rated on the held-out runs by neckgym.training.evaluate: one code path.

    python -m neckgym.training.severity_folds --config python/neckgym/training/configs/ars_nbdl.yaml --seed 0
    python -m neckgym.training.severity_folds --config python/neckgym/training/configs/ars_nbdl.yaml --seed 1 --folds 2
    python -m neckgym.training.severity_folds --combine runs/severity-folds-ars_nbdl-s0 runs/severity-folds-ars_nbdl-s1 \\
        --out runs/severity-folds-ars_nbdl

Writes <out>/summary.md and summary.json: per fold and severity the held-out mean R of the policy
and of each baseline; --combine tabulates seeds side by side, with their mean and spread.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from neckgym.formatting import fmt
from neckgym.recipes import LITERATURE
from neckgym.registration import NBDL_RUNS

from . import CONFIGS, RUNS, evaluate, train
from . import baselines as tuning
from .eval_report import POLICY

N_FOLDS = 3
COLUMNS = (POLICY, "tuned single recipe", "severity-scheduled recipe", "best literature recipe R")


def stratified_folds(n_folds: int = N_FOLDS) -> list[list[str]]:
    """The held-out runs of each fold: every severity's runs dealt to the folds in turn."""
    if not 2 <= n_folds <= min(len(r) for r in NBDL_RUNS.values()):
        raise ValueError(f"--n-folds must lie in [2, {min(len(r) for r in NBDL_RUNS.values())}] (the fewest runs of a severity), got {n_folds}")
    folds: list[list[str]] = [[] for _ in range(n_folds)]
    for runs in NBDL_RUNS.values():
        for i, run in enumerate(runs):
            folds[i % n_folds].append(run)
    return folds


def fold_baselines(out: Path, training: list[str]) -> dict[str, str]:
    """The fold's tuned baselines, cached in <out>/baselines.json (the same for every seed)."""
    cache = out / "baselines.json"
    if cache.is_file():
        cached = json.loads(cache.read_text())
        if cached["training"] == training:
            return cached["baselines"]
    tuned, _ = tuning.tune_on(training)
    out.mkdir(parents=True, exist_ok=True)
    partial = cache.with_suffix(f".{os.getpid()}.tmp")
    partial.write_text(json.dumps({"training": training, "baselines": tuned.named(),
                                   "per_severity": tuned.per_severity, "bounds_g": tuned.bounds_g}, indent=1))
    partial.replace(cache)  # atomic: two seeds may tune the same fold at once
    return tuned.named()


def run_fold(config: Path, seed: int, k: int, held_out: list[str], root: Path, progress: bool) -> dict[str, Any]:
    training = [s for runs in NBDL_RUNS.values() for s in runs if s not in held_out]
    named = fold_baselines(root / f"fold{k}", training)
    run_dir = root / f"fold{k}" / f"s{seed}"
    start = time.time()
    train.train(config, seed=seed, run_dir=run_dir, scenarios=training, baselines=named, progress=progress)
    train_seconds = round(time.time() - start, 1)
    result = evaluate.evaluate(run_dir / "best_model.zip", held_out, LITERATURE, out_dir=run_dir / "eval",
                               progress=progress, baselines=named)
    return {"fold": k, "seed": seed, "held_out": held_out, "baselines": named, "train_seconds": train_seconds,
            "by_severity": result["by_severity"], "report": str((run_dir / "eval" / "report.md").relative_to(root))}


def run_folds(config: Path, seed: int, which: Sequence[int], out: Path, n_folds: int, progress: bool) -> dict:
    folds = stratified_folds(n_folds)
    summary_file = out / f"summary-s{seed}.json"
    done = json.loads(summary_file.read_text())["folds"] if summary_file.is_file() else []
    done = [f for f in done if f["fold"] not in which]
    for k in which:
        done.append(run_fold(config, seed, k, folds[k], out, progress))
        done.sort(key=lambda f: f["fold"])
        summary = {"config": str(config), "seeds": [seed], "n_folds": n_folds, "folds": done}
        summary_file.write_text(json.dumps(summary, indent=1))
    return summary


def table(folds: list[dict]) -> dict[str, dict[str, list[float]]]:
    """Per severity (and overall) and column: one held-out mean R per seed, pooled over the folds
    (each fold's severity mean weighted by its held-out runs)."""
    seeds = sorted({f["seed"] for f in folds})
    cells: dict[str, dict[str, list[float]]] = {}
    for seed in seeds:
        mine = [f for f in folds if f["seed"] == seed]
        severities = sorted({g for f in mine for g in f["by_severity"]["severities"]}, key=lambda g: int(g[:-1]))
        per_severity = {}
        for g in severities:
            rows = [f["by_severity"]["severities"][g] for f in mine if g in f["by_severity"]["severities"]]
            n = sum(len(r["runs"]) for r in rows)
            per_severity[g] = {c: sum(r[c] * len(r["runs"]) for r in rows) / n for c in COLUMNS}
        per_severity["overall"] = {c: statistics.fmean(per_severity[g][c] for g in severities) for c in COLUMNS}
        for g, values in per_severity.items():
            for c, v in values.items():
                cells.setdefault(g, {}).setdefault(c, []).append(v)
    return cells


def write_summary(out: Path, folds: list[dict], config: str) -> None:
    seeds = sorted({f["seed"] for f in folds})
    cells = table(folds)
    (out / "summary.json").write_text(json.dumps({"config": config, "seeds": seeds, "folds": folds, "table": cells}, indent=1))

    def cell(values: list[float]) -> str:
        if len(values) == 1:
            return fmt(values[0])
        return f"{statistics.fmean(values):.3f} ± {statistics.stdev(values):.3f} ({', '.join(f'{v:.3f}' for v in values)})"

    lines = [f"# Held-out NBDL runs at every severity ({Path(config).name}, seeds {', '.join(map(str, seeds))})", "",
             f"{len({f['fold'] for f in folds})} stratified folds; each holds out runs of every severity, and the "
             "baselines are tuned on its training runs. Held-out mean R per severity over all folds' held-out runs; "
             "overall = the mean over severities. Policy: mean ± SD over seeds (each seed's value in brackets).", "",
             "| severity | policy | tuned single recipe | severity-scheduled recipe | best literature recipe (hindsight) "
             "| policy − tuned single | policy − scheduled |", "|---|---|---|---|---|---|---|"]
    for g, c in cells.items():
        policy = statistics.fmean(c[POLICY])
        single = statistics.fmean(c["tuned single recipe"])
        scheduled = statistics.fmean(c["severity-scheduled recipe"])
        lines.append(f"| {g} | {cell(c[POLICY])} | {single:.3f} | {scheduled:.3f} | "
                     f"{statistics.fmean(c['best literature recipe R']):.3f} | {policy - single:+.3f} | {policy - scheduled:+.3f} |")
    lines += ["", "| fold | seed | held out | severity-scheduled recipe | train time (s) | report |", "|---|---|---|---|---|---|"]
    for f in sorted(folds, key=lambda f: (f["fold"], f["seed"])):
        lines.append(f"| {f['fold']} | {f['seed']} | {', '.join(s.replace('nbdl-', '').replace('-frontal', '') for s in f['held_out'])} "
                     f"| `{f['baselines']['severity-scheduled recipe'].replace('|', chr(92) + '|')}` | {f['train_seconds']} | [report]({f['report']}) |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, default=CONFIGS / "ars_nbdl.yaml")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-folds", type=int, default=N_FOLDS)
    p.add_argument("--folds", type=int, nargs="+", help="only these folds (default: all); the others already run are kept")
    p.add_argument("--out", type=Path, help="output directory (default runs/severity-folds-<config>)")
    p.add_argument("--combine", type=Path, nargs="+", metavar="DIR", help="do not train: one summary over these directories' seeds")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    out = args.out or RUNS / f"severity-folds-{args.config.stem}"
    out.mkdir(parents=True, exist_ok=True)
    try:
        if args.combine:
            runs = [json.loads(f.read_text()) for d in args.combine for f in sorted(d.glob("summary-s*.json"))]
            if not runs:
                raise ValueError(f"no summary-s<seed>.json in {', '.join(map(str, args.combine))}")
            write_summary(out, [f for r in runs for f in r["folds"]], runs[0]["config"])
        else:
            which = args.folds if args.folds is not None else list(range(args.n_folds))
            if any(not 0 <= k < args.n_folds for k in which):
                raise ValueError(f"--folds must lie in [0, {args.n_folds - 1}], got {which}")
            summary = run_folds(args.config, args.seed, which, out, args.n_folds, progress=not args.no_progress)
            write_summary(out, summary["folds"], str(args.config))
    except (ValueError, OSError) as e:
        print(f"severity_folds.py: {e}", file=sys.stderr)
        return 2
    print((out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
