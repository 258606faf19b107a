"""The reference page of the registered environments (docs/envs.md), built from the envs
themselves: each id's scenarios, config, spaces, reward terms and versions, and the `gym.make`
kwargs of the trained setups behind the README's results.

    python -m neckgym.env_reference [--out docs/envs.md]   # `-` prints it
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym

from . import default_config
from .registration import ENV_CONFIGS, ENV_DOCS, resolve_kwargs

# the training configs behind the README's results (python/neckgym/training/configs)
CONFIGS = Path(__file__).resolve().parent / "training" / "configs"
HEADLINE_CONFIGS = ("ars_nbdl.yaml", "ppo_any_direction.yaml", "ars_any_direction.yaml", "ppo_nbdl_residual.yaml")

# what every id shares (docs/env-api.md holds the tables)
COMMON = """\
Every id shares:
- **Observation:** float32, every entry within ±100: the delayed vestibular (head angular
  velocity, head specific force), trunk (T1 specific force) and muscle senses (CE length,
  lengthening velocity, force), and the active state; `env.unwrapped.observation_names` names
  each entry ([env-api.md](env-api.md), Observation).
- **Action:** one neural excitation per muscle or group in [0, 1] (`action_scale: symmetric`:
  [-1, 1]); out-of-range values are clipped and counted in `info["clipped_actions"]`.
- **Episodes:** truncated at the scenario's end; terminated when the simulation goes
  non-finite or a joint passes `max_level_rotation_deg`, with `info["failure"]`.
- **Arguments:** any env config key (`neckgym.default_config()`, [env-api.md](env-api.md), Config),
  `render_mode`, `render_size`, `model_path`.
- **Info:**

| key | when | content |
|---|---|---|
| `time_ms` | every step | simulated time |
| `reward_terms` | every step | the reward's terms (each id's, below; they sum to the reward) |
| `clipped_actions` | every step | action components clipped this step |
| `t1_accel_m_s2` | every step | T1's true acceleration (m/s², lab) |
| `episode_spec` | reset, last step | scenario, onset shift (ms), amplitude scale, sensor noise |
| `episode_summary` | last step | `iso_rating` (overall R, or None without a reference), `iso_channels` (R per channel), `iso_scores` (R, Z, EP, EM, ES per channel), `inside_corridor` (fraction of the time within the band, per channel), `peaks`, `injury` (HIC, Nij, NIC, ligament % of failure, % of range of motion, …), `effort` (`mean_u2`: mean u² over muscles and 1 ms samples; `integral_u2_s`; in protect, `over_budget`: the run's mean u² above its budget, which λ prices), `steps`, and `rating_note` when it could not be rated |
| `failure` | on termination | why it ended early |
"""


def shown(value: Any) -> str:
    """A config value for a table cell: long lists by their length and first entries."""
    if isinstance(value, list) and len(value) > 4:
        return f"{len(value)} entries: {', '.join(map(str, value[:3]))}, …"
    return f"`{value}`"


def id_section(env_id: str) -> list[str]:
    env = gym.make(env_id)
    try:
        core = env.unwrapped.core
        description, versions = ENV_DOCS[env_id]
        defaults = default_config()
        changed = {k: v for k, v in ENV_CONFIGS[env_id].items() if k != "scenarios" and defaults.get(k) != v}
        scenarios = ENV_CONFIGS[env_id]["scenarios"]
        lines = [f"## `{env_id}`", "", description, "",
                 f"- **Scenarios** ({len(scenarios)}): {', '.join(f'`{s}`' for s in scenarios)}",
                 f"- **Config over the defaults:** {', '.join(f'`{k}` {shown(v)}' for k, v in changed.items()) or 'none'}",
                 f"- **Observation:** `{env.observation_space}`",
                 f"- **Action:** `{env.action_space}`",
                 f"- **Reward terms** (`info[\"reward_terms\"]`, summed in this order): "
                 f"{', '.join(f'`{t}`' for t in core.term_names)}",
                 "- **Versions:** " + "; ".join(versions), ""]
    finally:
        env.close()
    return lines


def trained_setups() -> list[str]:
    import yaml

    lines = ["## Trained setups", "",
             "The `gym.make` kwargs of the configs behind the README's results: the id, then these over its "
             "config (`python -m neckgym.training.train --config python/neckgym/training/configs/<file>`).", ""]
    for name in HEADLINE_CONFIGS:
        config = yaml.safe_load((CONFIGS / name).read_text())
        kwargs = config.get("env_kwargs") or {}
        resolve_kwargs(config["env_id"], kwargs)  # an id the registry knows
        args = ", ".join(f"{k}={v!r}" for k, v in kwargs.items())
        tuned = (f"; and `baseline_recipe`, the {config['baseline']} recipe the run tunes on its training "
                 "scenarios (its run.json)") if config.get("baseline") else ""
        lines += [f"- `{name}` ({config['algo'].upper()}): `gym.make(\"{config['env_id']}\", {args})`{tuned}"]
    return lines + ["", "The kept policies' exact kwargs, tuned recipe included: `data/policies/*/run.json`.", ""]


def page() -> str:
    lines = ["# The registered environments", "",
             "Generated by `python -m neckgym.env_reference --out docs/envs.md` from the registry "
             "(`neckgym.registration`) and the envs it makes; do not edit by hand.", "", COMMON]
    for env_id in ENV_CONFIGS:
        lines += id_section(env_id)
    return "\n".join(lines + trained_setups())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="-", help="the page's path, or - for standard output (default)")
    args = p.parse_args(argv)
    text = page()
    if args.out == "-":
        sys.stdout.write(text)
    else:
        Path(args.out).write_text(text)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
