"""neckgym.training.recipe_folds: fixed recipes tuned on four volunteers and rated on the fifth."""

import json
import subprocess
import sys
from pathlib import Path

from neckgym.training import recipe_folds

ROOT = Path(__file__).parents[2]

SPECS = ["passive", "onset-and-hold", "reflex-step:delay_ms=15", "onset-and-hold:onset_ms=60"]


def test_each_fold_tunes_on_the_other_four_and_rates_the_held_out_one(tmp_path):
    assert recipe_folds.main(["--specs", *SPECS, "--out", str(tmp_path)]) == 0
    saved = json.loads((tmp_path / "ratings.json").read_text())
    ratings, folds = saved["ratings"], saved["folds"]
    assert set(ratings) == set(SPECS) and all(len(r) == 5 for r in ratings.values())
    assert all(0 < x <= 1 for r in ratings.values() for x in r.values())
    for fold in folds:
        v = fold["held_out"]
        training = [u for u in ratings["passive"] if u != v]
        means = {s: sum(r[u] for u in training) / 4 for s, r in ratings.items()}
        assert fold["tuned"] == max(means, key=means.get)  # chosen without the held-out volunteer
        assert fold["tuned_overall"] == ratings[fold["tuned"]][v]
        assert fold["best_grid_overall"] == max(r[v] for r in ratings.values())
        # the literature's recipes here are all but the 60 ms variant
        literature = [s for s in SPECS if s != "onset-and-hold:onset_ms=60"]
        assert fold["best_literature_overall"] == max(ratings[s][v] for s in literature)
        # the passive neck rotates too far, as published: the literature's onset-and-hold, at its
        # published timing, tracks every volunteer better (an early full step, delay 15 ms, need not)
        assert ratings["passive"][v] < ratings["onset-and-hold"][v]
    assert "| 1637 |" in (tmp_path / "summary.md").read_text()


def test_a_bad_spec_is_refused_by_name(tmp_path):
    out = subprocess.run([sys.executable, "-m", "neckgym.training.recipe_folds", "--specs", "onset-and-hold:onset=60",
                          "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "onset" in out.stderr, out.stderr
    assert not (tmp_path / "summary.md").exists()
