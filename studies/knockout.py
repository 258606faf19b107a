"""What a protective controller can gain over full co-contraction, per impact direction: each
muscle group (both sides) left off while every other muscle is fully on, as early as the
unaware occupant's reaction latency allows, over the neckgym/AnyDirection-v1 training pulses.
Prints and writes <out>/knockout.json: the change of the mean neck injury index per direction
(negative: leaving the group off protects better there).

    python -m studies.knockout --out runs/knockout      # ~2 min on 2 cores
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Optional, Sequence

import numpy as np
from tqdm import tqdm

import neckgym
from neckgym.registration import ENV_CONFIGS, TRAIN_DIRECTIONS_DEG, direction_scenarios
from neckgym.training.baselines import DIRECTION

ENV_ID = "neckgym/AnyDirection-v1"


def indices(env: neckgym.NeckEnv, action: np.ndarray, scenarios: Sequence[str]) -> dict[str, float]:
    """The injury index of each scenario's nominal episode under a constant action."""
    out = {}
    for s in scenarios:
        env.reset(seed=0, options={"scenario": s, "nominal": True})
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        out[s] = info["episode_summary"]["injury"]["injury_index"]["index"]
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("runs") / "knockout")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    scenarios = direction_scenarios(TRAIN_DIRECTIONS_DEG)
    config = {**ENV_CONFIGS[ENV_ID], "scenarios": scenarios, "action_groups": "symmetric-groups",
              "control_interval_ms": 10, "onset_jitter_ms": 0, "amplitude_jitter": 0, "sensor_noise": 0}
    env = neckgym.NeckEnv(**config)
    n = env.action_space.shape[0]
    groups = env.action_names
    bar = tqdm(total=n + 1, desc="knockout", disable=args.no_progress)
    full = DIRECTION.group_means(indices(env, np.ones(n, np.float32), scenarios))
    bar.update()
    rows = {}
    for g in range(n):
        action = np.ones(n, np.float32)
        action[g] = 0.0
        off = DIRECTION.group_means(indices(env, action, scenarios))
        rows[groups[g]] = {d: off[d] - full[d] for d in full}
        bar.update()
    bar.close()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "knockout.json").write_text(json.dumps({"full_co_contraction": full, "change_off": rows}, indent=1) + "\n")
    print("group | " + " | ".join(f"{d}°" for d in full))
    print("(every muscle on) | " + " | ".join(f"{v:.3f}" for v in full.values()))
    for name, change in rows.items():
        print(f"{name} off | " + " | ".join(f"{v:+.3f}" for v in change.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
