"""Generalisation to an unseen volunteer: for each NBDL volunteer, train on the other four and
rate the learned policy and every fixed recipe on the held-out one.

    python -m neckgym.training.folds --config python/neckgym/training/configs/ppo_short.yaml --seed 0
    python -m neckgym.training.folds --holdout 1635 1637    # only some folds; the others already
                                                            # in the summary are kept
    python -m neckgym.training.folds --combine runs/folds-ppo_short-s0 runs/folds-ppo_short-s1 \
        --out runs/folds-ppo_short-seeds                     # one table over several seeds' folds
    python -m neckgym.training.folds --rerate runs/folds-ppo_short-s0   # rate the trained folds again
                                                            # (after a change to the env or rating)

Writes runs/folds-<config>-s<seed>/summary.md and summary.json: per fold the held-out
volunteer, the policy's ISO/TS 18571 rating there and whether it beats two fixed recipes: the
best on the held-out volunteer (chosen in hindsight, the bar to beat) and the best on the four
training volunteers (chosen as the policy was); the ratings on the training volunteers; the
budget (env steps, wall time) and seeds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from neckgym.registration import VOLUNTEERS, volunteer_scenario

from . import CONFIGS, RUNS, evaluate, train


def run_folds(config: Path, seed: int, holdouts: list[str], out: Path, progress: bool) -> dict:
    folds = earlier_folds(out, config, seed, rerun=holdouts)
    for v in holdouts:
        start = time.time()
        train.train(config, seed=seed, run_dir=out / f"holdout{v}", holdout=v, progress=progress)
        train_seconds = round(time.time() - start, 1)
        folds.append({**rate_fold(out, v, progress), "train_seconds": train_seconds, "seed": seed})
        folds.sort(key=lambda f: f["held_out"])
        write_summary(out, config, seed, folds)
    return {"config": str(config), "seed": seed, "folds": folds}


def rate_fold(out: Path, volunteer: str, progress: bool) -> dict:
    """Rate fold `volunteer`'s best model and every fixed recipe on the held-out volunteer, and on
    the four it trained on: there the recipe a user would deploy is chosen (the best mean R), as
    the policy was, without seeing the held-out volunteer."""
    run_dir = out / f"holdout{volunteer}"
    policy_file = run_dir / "best_model.zip"
    if not policy_file.is_file():
        raise FileNotFoundError(f"{policy_file} not found: fold {volunteer} was never trained")
    run = json.loads((run_dir / "run.json").read_text())
    scenario = volunteer_scenario(volunteer)
    training = [s for s in run["train_scenarios"] if s != scenario]
    result = evaluate.evaluate(policy_file, [scenario, *training], out_dir=run_dir / "eval", progress=progress)
    best = result["best_fixed"][scenario]

    def rating(s: str, controller: str) -> float:  # an unrated (failed) episode counts as the scale's worst
        return result["scenarios"][s][controller]["overall"] or 0.0

    controllers = list(result["scenarios"][scenario])
    mean_on_training = {c: sum(rating(s, c) for s in training) / len(training) for c in controllers}
    chosen = max((c for c in controllers if c != evaluate.POLICY), key=mean_on_training.get)
    policy = rating(scenario, evaluate.POLICY)
    return {
        "held_out": volunteer, "policy": policy,
        "best_fixed": best["controller"], "best_fixed_overall": best["overall"],
        "beats": result["policy_beats_best_fixed"][scenario],
        "chosen_fixed": chosen, "chosen_fixed_overall": rating(scenario, chosen),
        "beats_chosen": policy > rating(scenario, chosen),
        "policy_training": mean_on_training[evaluate.POLICY], "chosen_fixed_training": mean_on_training[chosen],
        "timesteps": run["timesteps"],
        "report": str((run_dir / "eval" / "report.md").relative_to(out)),
    }


def rerate_folds(out: Path, holdouts: list[str], progress: bool) -> None:
    """Rate the folds of an earlier run again, without training; its summary is rewritten."""
    summary = json.loads((out / "summary.json").read_text())
    folds = [{**f, **rate_fold(out, f["held_out"], progress)} if f["held_out"] in holdouts else f
             for f in summary["folds"]]
    write_summary(out, Path(summary["config"]), summary["seed"], folds)


def earlier_folds(out: Path, config: Path, seed: int, rerun: list[str]) -> list[dict]:
    """The folds a previous run of the same config and seed wrote to `out`, except those rerun now."""
    summary = out / "summary.json"
    if not summary.exists():
        return []
    earlier = json.loads(summary.read_text())
    if earlier.get("config") != str(config) or earlier.get("seed") != seed:
        return []
    return [f for f in earlier["folds"] if f["held_out"] not in rerun]


def write_summary(out: Path, config: Path, seed: int, folds: list[dict]) -> None:
    (out / "summary.json").write_text(json.dumps({"config": str(config), "seed": seed, "folds": folds}, indent=2))
    lines = [
        f"# Held-out volunteer folds ({config.name}, seed {seed})", "",
        "Each fold trains on four NBDL 15 g volunteers and rates on the fifth (nominal pulse, no noise). "
        "The best fixed recipe is the best on the held-out volunteer, chosen in hindsight; the chosen "
        "recipe is the best on the four training volunteers, chosen as the policy was.", "",
        "| held out | policy R | best fixed recipe | its R | policy better | chosen recipe | its R | policy better "
        "| policy R, training four | chosen recipe's | env steps | train time (s) | report |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for f in folds:
        lines.append(f"| {f['held_out']} | {f['policy']:.3f} | `{f['best_fixed']}` | {f['best_fixed_overall']:.3f} | "
                     f"{yes_no(f['beats'])} | `{f['chosen_fixed']}` | {f['chosen_fixed_overall']:.3f} | "
                     f"{yes_no(f['beats_chosen'])} | {f['policy_training']:.3f} | {f['chosen_fixed_training']:.3f} | "
                     f"{f['timesteps']} | {f['train_seconds']} | [report]({f['report']}) |")
    wins = sum(bool(f["beats"]) for f in folds)
    wins_chosen = sum(bool(f["beats_chosen"]) for f in folds)
    lines += ["", f"The policy beats the best fixed recipe on {wins} of {len(folds)} held-out volunteers, "
              f"and the recipe chosen on the training volunteers on {wins_chosen} of {len(folds)}."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def yes_no(flag: bool) -> str:
    return "yes" if flag else "no"


def combine(dirs: list[Path], out: Path) -> None:
    """One summary over several seeds' fold runs: per held-out volunteer, every seed's policy
    R, their mean, the best and the chosen fixed recipe (the same for every seed) and how many
    seeds beat each."""
    runs = [json.loads((d / "summary.json").read_text()) for d in dirs]
    seeds = [r["seed"] for r in runs]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--combine: the runs must have different seeds, got {seeds}")
    by_volunteer: dict[str, list[dict]] = {}
    for r in runs:
        for f in r["folds"]:
            by_volunteer.setdefault(f["held_out"], []).append(f)
    rows = []
    for v in sorted(by_volunteer):
        folds = by_volunteer[v]
        if len(folds) != len(runs):
            raise ValueError(f"--combine: held-out volunteer {v} is in {len(folds)} of the {len(runs)} runs")
        policy = [f["policy"] for f in folds]
        rows.append({"held_out": v, "policy": policy, "policy_mean": sum(policy) / len(policy),
                     "best_fixed": folds[0]["best_fixed"], "best_fixed_overall": folds[0]["best_fixed_overall"],
                     "seeds_beating": sum(bool(f["beats"]) for f in folds),
                     "chosen_fixed": folds[0]["chosen_fixed"], "chosen_fixed_overall": folds[0]["chosen_fixed_overall"],
                     "seeds_beating_chosen": sum(bool(f["beats_chosen"]) for f in folds)})
    summary = {"runs": [str(d) for d in dirs], "configs": sorted({r["config"] for r in runs}), "seeds": seeds, "folds": rows}
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    seed_cols = " | ".join(f"seed {s}" for s in seeds)
    lines = [
        f"# Held-out volunteer folds over seeds {', '.join(map(str, seeds))}", "",
        f"Runs: {', '.join(f'`{d}`' for d in dirs)}.", "",
        f"| held out | {seed_cols} | mean | best fixed recipe | its R | mean better | seeds better "
        "| chosen recipe | its R | mean better | seeds better |",
        "|---|" + "---|" * len(seeds) + "---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        values = " | ".join(f"{p:.3f}" for p in r["policy"])
        lines.append(f"| {r['held_out']} | {values} | {r['policy_mean']:.3f} | `{r['best_fixed']}` | "
                     f"{r['best_fixed_overall']:.3f} | {yes_no(r['policy_mean'] > r['best_fixed_overall'])} | "
                     f"{r['seeds_beating']} of {len(seeds)} | `{r['chosen_fixed']}` | {r['chosen_fixed_overall']:.3f} | "
                     f"{yes_no(r['policy_mean'] > r['chosen_fixed_overall'])} | {r['seeds_beating_chosen']} of {len(seeds)} |")
    means = [r["policy_mean"] for r in rows]
    for key, what in (("best_fixed_overall", "the best fixed recipe of each volunteer (hindsight)"),
                      ("chosen_fixed_overall", "the recipe chosen on each fold's training volunteers")):
        fixed = [r[key] for r in rows]
        lines += ["", f"Mean held-out R {sum(means) / len(means):.3f}, against {sum(fixed) / len(fixed):.3f} for {what}; "
                  f"the seeds' mean beats it on {sum(m > b for m, b in zip(means, fixed))} of {len(rows)} volunteers."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, default=CONFIGS / "ppo_short.yaml")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--holdout", nargs="+", default=list(VOLUNTEERS), help="the folds to run (default: all five)")
    p.add_argument("--out", type=Path, help="output directory (default runs/folds-<config>-s<seed>)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--combine", type=Path, nargs="+", metavar="RUN_DIR",
                   help="do not train: summarise these fold runs of different seeds into --out")
    p.add_argument("--rerate", type=Path, metavar="RUN_DIR",
                   help="do not train: rate this run's trained folds (--holdout: some of them) again")
    args = p.parse_args(argv)
    if args.rerate:
        try:
            rerate_folds(args.rerate, args.holdout, progress=not args.no_progress)
        except (OSError, KeyError, ValueError) as e:
            print(f"folds.py: {e}", file=sys.stderr)
            return 2
        print((args.rerate / "summary.md").read_text())
        return 0
    if args.combine:
        if not args.out:
            p.error("--combine needs --out")
        try:
            combine(args.combine, args.out)
        except (ValueError, OSError) as e:
            print(f"folds.py: {e}", file=sys.stderr)
            return 2
        print((args.out / "summary.md").read_text())
        return 0
    out = args.out or RUNS / f"folds-{args.config.stem}-s{args.seed}"
    out.mkdir(parents=True, exist_ok=True)
    run_folds(args.config, args.seed, args.holdout, out, progress=not args.no_progress)
    print((out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
