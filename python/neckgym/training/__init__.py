"""Training and evaluation of neck-muscle controllers on the neckgym envs: stable-baselines3 and
sb3-contrib (PPO, SAC, ARS), the tuned fixed-recipe baselines, held-out folds, Ray Tune sweeps
and RLlib. Each command runs from a source checkout, e.g.

    python -m neckgym.training.train --config python/neckgym/training/configs/ars_nbdl.yaml --seed 0
    python -m neckgym.training.evaluate --policy runs/<run>/best_model.zip

Modules, each importing only those listed before it:
- ``algos``: the algorithms a config names; ``episodes``: one controller's nominal episode;
  ``policy``: a saved policy with its run's env config and VecNormalize statistics;
  ``eval_report``: the evaluation's report, plots and JSON;
- ``baselines``: fixed recipes rated and tuned on training scenarios, by R or the injury index;
- ``train``, ``evaluate``, ``record_episode``: train, rate and watch a policy;
- ``fronts``: the injury-effort fronts of impacts from any direction; ``folds``: held-out
  volunteers, severities and directions; ``ray_setup``, ``sweep``, ``rllib_train``: Ray.
The core package ``neckgym`` never imports this one.
"""

from pathlib import Path

# where the commands write by default: runs/ under the working directory, never the package's
RUNS = Path("runs")
# the YAML training configs (package data)
CONFIGS = Path(__file__).resolve().parent / "configs"
