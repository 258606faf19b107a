"""A Ray Tune sweep of the fixed reflex-step recipe: activation level × reflex delay ×
threshold × severity, each trial rated on the NBDL mean record and the five volunteers'
records at that severity (see ``neckgym.sweeps``) with ISO/TS 18571 and injury criteria.

    python -m neckgym.training.sweep                           # 125 trials, embedded Ray
    python -m neckgym.training.sweep --levels 0 0.5 1 --delays 0 50 --severities 3 15 --out runs/small
    python -m neckgym.training.sweep --address auto            # on a running Ray cluster

Writes <out>/results.csv (one row per trial), <out>/summary.md (the rating grid per severity,
the best setting per severity and the trend check) and <out>/rating_vs_level.png,
<out>/rating_vs_delay.png. Ray's own trial records go to <out>/ray/.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

from neckgym.registration import VOLUNTEERS
from neckgym.sweeps import recipe_trial

from . import RUNS, ray_setup
PARAMETERS = ("level", "delay_ms", "threshold_g", "severity_g")


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--levels", type=float, nargs="+", default=[0.0, 0.25, 0.5, 0.75, 1.0], help="excitation levels (0-1)")
    p.add_argument("--delays", type=float, nargs="+", default=[0.0, 12.5, 25.0, 37.5, 50.0], help="reflex delays (ms)")
    p.add_argument("--thresholds", type=float, nargs="+", default=[0.5], help="T1 trigger thresholds (g)")
    p.add_argument("--severities", type=float, nargs="+", default=[3.0, 6.0, 9.0, 12.0, 15.0], help="pulse peaks (g)")
    p.add_argument("--volunteers", nargs="+", default=list(VOLUNTEERS), help="the volunteer records rated at each severity")
    p.add_argument("--cpus-per-trial", type=float, default=1.0, help="Ray CPUs per trial (its runs share them)")
    p.add_argument("--out", type=Path, default=RUNS / "sweep", help="output directory")
    p.add_argument("--no-progress", action="store_true")
    ray_setup.add_arguments(p)
    args = p.parse_args(argv)
    for name in ("levels", "delays", "thresholds", "severities"):
        values = getattr(args, name)
        if len(set(values)) != len(values):
            raise SystemExit(f"--{name}: repeated values {values}")
    if any(not 0 <= x <= 1 for x in args.levels):
        raise SystemExit(f"--levels must be in [0, 1], got {args.levels}")
    if any(x < 0 for x in args.delays + args.thresholds):
        raise SystemExit("--delays and --thresholds must be non-negative")
    return args


def run_sweep(args: argparse.Namespace) -> list[dict[str, Any]]:
    from ray import tune

    threads = max(1, int(args.cpus_per_trial))
    trials = len(args.levels) * len(args.delays) * len(args.thresholds) * len(args.severities)
    space = {
        "level": tune.grid_search(args.levels),
        "delay_ms": tune.grid_search(args.delays),
        "threshold_g": tune.grid_search(args.thresholds),
        "severity_g": tune.grid_search(args.severities),
        "volunteers": list(args.volunteers),
        "num_threads": threads,
    }
    tuner = tune.Tuner(
        tune.with_resources(recipe_trial, {"cpu": args.cpus_per_trial}),
        param_space=space,
        # one trial is ~0.3 s of simulation: reusing the worker processes saves their start-up
        tune_config=tune.TuneConfig(metric="overall", mode="max", reuse_actors=True),
        run_config=tune.RunConfig(name="sweep", storage_path=str((args.out / "ray").resolve()), verbose=0,
                                  callbacks=[progress_callback(trials, args.no_progress)]),
    )
    grid = tuner.fit()
    rows = []
    for result in grid:
        if result.error:
            raise RuntimeError(f"trial {result.config} failed: {result.error}")
        rows.append({**{k: result.config[k] for k in PARAMETERS}, **result.metrics})
    keep = {*PARAMETERS, "controller", "overall", "overall_mean_record", "failed", "nij", "hic15",
            "head_rel_t1_y_rot_deg", *(f"r_{v}" for v in args.volunteers)}
    rows = [{k: v for k, v in r.items() if k in keep} for r in rows]
    return sorted(rows, key=lambda r: tuple(r[k] for k in ("severity_g", "threshold_g", "level", "delay_ms")))


def progress_callback(trials: int, disable: bool):
    """A progress bar over the finished trials (Tune's own tables are too long for a sweep)."""
    from ray import tune
    from tqdm import tqdm

    class Progress(tune.Callback):
        def __init__(self) -> None:
            self.bar = tqdm(total=trials, desc="sweep", unit="trial", disable=disable)

        def on_trial_complete(self, iteration, trials, trial, **info) -> None:
            self.bar.update(1)
            overall = (trial.last_result or {}).get("overall")
            if overall is not None:
                self.bar.set_postfix(last=f"R {overall:.3f}")

        def on_experiment_end(self, trials, **info) -> None:
            self.bar.close()

    return Progress()


def best_by_severity(rows: list[dict[str, Any]]) -> dict[float, dict[str, Any]]:
    best: dict[float, dict[str, Any]] = {}
    for r in rows:
        b = best.get(r["severity_g"])
        if b is None or r["overall"] > b["overall"]:
            best[r["severity_g"]] = r
    return dict(sorted(best.items()))


def best_delay_at_level(rows: list[dict[str, Any]], level: float) -> dict[float, float]:
    """Per severity, the best-rated delay (ms) among the trials at `level`."""
    best: dict[float, dict[str, Any]] = {}
    for r in rows:
        if r["level"] == level and (r["severity_g"] not in best or r["overall"] > best[r["severity_g"]]["overall"]):
            best[r["severity_g"]] = r
    return {g: b["delay_ms"] for g, b in sorted(best.items())}


def trend(best: dict[float, dict[str, Any]], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The published trend: lower activation or a longer delay fits lower
    severities better. Checked between the lowest and the highest severity swept, and as a
    monotone trend of the best level over all severities."""
    low, high = best[min(best)], best[max(best)]
    levels = [b["level"] for b in best.values()]
    return {
        "best_delay_at_full_level": best_delay_at_level(rows, max(r["level"] for r in rows)),
        "lowest_g": min(best), "highest_g": max(best),
        "lower_level_at_lowest": low["level"] < high["level"],
        "longer_delay_at_lowest": low["delay_ms"] > high["delay_ms"],
        "holds": low["level"] < high["level"] or low["delay_ms"] > high["delay_ms"],
        "best_level_never_falls_with_severity": all(a <= b for a, b in zip(levels, levels[1:])),
    }


def write_report(out: Path, rows: list[dict[str, Any]], args: argparse.Namespace, seconds: float) -> dict[str, Any]:
    import csv

    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    best = best_by_severity(rows)
    check = trend(best, rows)
    runs = len(rows) * (1 + len(args.volunteers))
    lines = [
        "# Reflex-step sweep", "",
        f"{len(rows)} trials ({runs} rated runs) in {seconds:.0f} s on Ray Tune. Each cell: mean ISO/TS 18571 R "
        f"over the NBDL mean record and volunteers {', '.join(args.volunteers)}, each at the severity "
        "(below 15 g: input and reference scaled linearly, a crude reference, read the trend).", "",
    ]
    for threshold in args.thresholds:
        for g in sorted(args.severities):
            cells = {(r["level"], r["delay_ms"]): r for r in rows if r["severity_g"] == g and r["threshold_g"] == threshold}
            lines += [f"## {g:g} g (threshold {threshold:g} g)", "",
                      "| level \\ delay (ms) | " + " | ".join(f"{d:g}" for d in args.delays) + " |",
                      "|---" * (len(args.delays) + 1) + "|"]
            for level in args.levels:
                lines.append(f"| {level:g} | " + " | ".join(f"{cells[(level, d)]['overall']:.3f}" for d in args.delays) + " |")
            lines.append("")
    lines += ["## Best setting per severity", "",
              "| severity (g) | level | delay (ms) | threshold (g) | R | R on mean record | Nij | HIC15 | head flexion rel. T1 (deg) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for g, b in best.items():
        lines.append(f"| {g:g} | {b['level']:g} | {b['delay_ms']:g} | {b['threshold_g']:g} | {b['overall']:.3f} | "
                     f"{b['overall_mean_record']:.3f} | {b['nij']:.2f} | {b['hic15']:.1f} | {b['head_rel_t1_y_rot_deg']:.0f} |")
    verdict = "reproduced" if check["holds"] else "NOT reproduced"
    lines += ["", f"**Published trend** (lower activation or a longer delay fits lower severities better): {verdict}: "
              f"at {check['lowest_g']:g} g the best level is {best[check['lowest_g']]['level']:g} with "
              f"{best[check['lowest_g']]['delay_ms']:g} ms delay, at {check['highest_g']:g} g level "
              f"{best[check['highest_g']]['level']:g} with {best[check['highest_g']]['delay_ms']:g} ms. "
              f"The best level {'never falls' if check['best_level_never_falls_with_severity'] else 'does not rise monotonically'} "
              "with severity. At the highest level swept the best delay per severity is "
              + ", ".join(f"{d:g} ms at {g:g} g" for g, d in check["best_delay_at_full_level"].items()) + ".", "",
              "![rating against level](rating_vs_level.png)", "", "![rating against delay](rating_vs_delay.png)", ""]
    failed = sum(r["failed"] for r in rows)
    if failed:
        lines.append(f"{failed} runs went non-finite; their trials average the runs that finished.")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    plot(out, rows, args)
    return check


def plot(out: Path, rows: list[dict[str, Any]], args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    threshold = args.thresholds[0]
    severities = sorted(args.severities)
    for x_key, line_key, x_label, line_label, name in (
        ("level", "delay_ms", "excitation level", "delay {:g} ms", "rating_vs_level.png"),
        ("delay_ms", "level", "reflex delay (ms)", "level {:g}", "rating_vs_delay.png"),
    ):
        fig, axes = plt.subplots(1, len(severities), figsize=(3.2 * len(severities), 3.2), sharey=True, squeeze=False)
        for ax, g in zip(axes[0], severities):
            for value in sorted({r[line_key] for r in rows}):
                pts = sorted((r[x_key], r["overall"]) for r in rows
                             if r["severity_g"] == g and r[line_key] == value and r["threshold_g"] == threshold)
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, label=line_label.format(value))
            ax.set_title(f"{g:g} g")
            ax.set_xlabel(x_label)
            ax.grid(alpha=0.3)
        axes[0][0].set_ylabel("ISO/TS 18571 R (mean of records)")
        axes[0][-1].legend(fontsize=7)
        fig.suptitle(f"reflex-step sweep (threshold {threshold:g} g)", fontsize=10)
        fig.tight_layout()
        fig.savefig(out / name, dpi=100)
        plt.close(fig)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    import ray

    ray_setup.init(args)
    start = time.time()
    try:
        rows = run_sweep(args)
    finally:
        ray.shutdown()
    write_report(args.out, rows, args, time.time() - start)
    print((args.out / "summary.md").read_text())
    print(f"results: {args.out / 'results.csv'}; report: {args.out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
