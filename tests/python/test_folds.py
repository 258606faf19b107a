"""neckgym.training.folds: one driver for every split, its baselines tuned on each fold's
training scenarios and rated on the held-out ones; several seeds combined into one table."""

import json
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

from neckgym.training import baselines, folds
from neckgym.training.eval_report import POLICY

ROOT = Path(__file__).parents[2]
SPECS = ["passive", "onset-and-hold", "reflex-step:delay_ms=15", "onset-and-hold:onset_ms=60"]


def test_each_volunteer_fold_tunes_on_the_other_four_and_rates_the_held_out_one(tmp_path):
    assert folds.main(["--split", "volunteers", "--recipes-only", "--grid", *SPECS, "--out", str(tmp_path),
                       "--no-progress"]) == 0
    ratings = json.loads((tmp_path / "grid.json").read_text())["ratings"]
    assert set(ratings) == set(SPECS) and all(len(r) == 5 for r in ratings.values())
    assert all(0 < x <= 1 for r in ratings.values() for x in r.values())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [f["fold"] for f in summary["folds"]] == [0, 1, 2, 3, 4]
    for fold in summary["folds"]:
        [held] = fold["held_out"]
        assert held not in fold["training"] and len(fold["training"]) == 4
        means = {s: statistics.fmean(r[v] for v in fold["training"]) for s, r in ratings.items()}
        tuned = fold["baselines"][baselines.SINGLE]
        assert tuned == max(means, key=means.get)  # chosen without the held-out volunteer
        assert set(fold["baselines"]) == {baselines.SINGLE}  # one severity: nothing to schedule between
        # the evaluation's episode of the tuned recipe is the batch rating's run, bit for bit
        assert fold["measures"][held][baselines.SINGLE]["R"] == pytest.approx(ratings[tuned][held], abs=1e-12)
        # the passive neck rotates too far, as published: the literature's onset-and-hold, at its
        # published timing, tracks every volunteer better
        assert fold["measures"][held]["passive"]["R"] < fold["measures"][held]["onset-and-hold"]["R"]
    rows = summary["rows"]
    assert list(rows) == ["1635", "1636", "1637", "1638", "1639"]
    for v, row in rows.items():  # the best literature recipe of each volunteer, chosen in hindsight
        literature = [c for c in row if c not in (baselines.SINGLE,)]
        assert summary["best_literature"][v]["R"] == max(row[c]["R"] for c in literature)
    assert POLICY not in summary["overall"] and "beats_every_fixed" not in summary["verdict"]
    assert "| tuned single recipe |" in (tmp_path / "summary.md").read_text()


def test_a_bad_spec_or_fold_is_refused_by_name(tmp_path):
    out = subprocess.run([sys.executable, "-m", "neckgym.training.folds", "--split", "volunteers", "--recipes-only",
                          "--grid", "onset-and-hold:onset=60", "--out", str(tmp_path)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "onset" in out.stderr, out.stderr
    assert not (tmp_path / "summary.md").exists()
    assert folds.main(["--split", "volunteers", "--recipes-only", "--folds", "5", "--out", str(tmp_path)]) == 2
    assert folds.main(["--split", "severities", "--recipes-only", "--n-folds", "6", "--out", str(tmp_path)]) == 2
    with pytest.raises(SystemExit):  # the effort terms are the protect task's
        folds.main(["--split", "severities", "--effort-budget", "0.1", "--out", str(tmp_path)])


def synthetic_seed(seed: int, policy: dict[str, float]) -> dict:
    """A volunteer split's result whose policy rates `policy` per volunteer against two recipes."""
    fold_list = []
    for k, (v, r) in enumerate(policy.items()):
        s = f"nbdl-15g-frontal-{v}"
        measures = {s: {POLICY: {"R": r}, baselines.SINGLE: {"R": 0.605}, "onset-and-hold": {"R": 0.62}}}
        fold_list.append({"fold": k, "training": [], "held_out": [s], "baselines": {baselines.SINGLE: "fixed-onset"},
                          "train_seconds": 10.0, "measures": measures, "report": f"fold{k}/eval/report.md"})
    opts = folds.Options(config=Path("ppo_short.yaml"), seed=seed)
    return folds.seed_result(folds.SPLITS["volunteers"], opts, 5, fold_list)


def test_folds_of_several_seeds_combine_into_one_table(tmp_path):
    def seed_dir(seed: int, policy: dict[str, float]) -> Path:
        d = tmp_path / f"s{seed}"
        d.mkdir()
        (d / "summary.json").write_text(json.dumps(synthetic_seed(seed, policy)))
        return d

    a = seed_dir(0, {"1635": 0.63, "1636": 0.60})
    b = seed_dir(1, {"1635": 0.60, "1636": 0.61})
    first = json.loads((a / "summary.json").read_text())
    assert first["verdict"]["best_fixed"] == "onset-and-hold" and not first["verdict"]["beats_every_fixed"]
    assert first["verdict"]["baselines"][baselines.SINGLE] == {"at_least_as_good": True, "rows_at_least_as_good": 1,
                                                             "rows": 2}
    out = subprocess.run([sys.executable, "-m", "neckgym.training.folds", "--combine", str(a), str(b), "--out",
                          str(tmp_path / "all")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    # per volunteer the seeds' mean ± SD: 1635 (0.63, 0.60), 1636 (0.60, 0.61); overall (0.615, 0.605)
    assert f"| {POLICY} | 0.615 ± 0.021 | 0.605 ± 0.007 | 0.610 ± 0.007 |" in out.stdout
    assert "| best literature recipe (hindsight) | 0.620 ± 0.000 (`onset-and-hold`) |" in out.stdout
    combined = json.loads((tmp_path / "all" / "summary.json").read_text())
    assert [r["seed"] for r in combined["seeds"]] == [0, 1]
    out = subprocess.run([sys.executable, "-m", "neckgym.training.folds", "--combine", str(a), str(a), "--out",
                          str(tmp_path / "bad")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "different seeds" in out.stderr
