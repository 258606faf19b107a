"""The learning algorithms a training config can name, and their classes."""

from __future__ import annotations

ALGOS = ("ppo", "sac", "ars")


def algo_class(algo: str):
    """The stable-baselines3 (PPO, SAC) or sb3-contrib (ARS) class of `algo`, one of ALGOS."""
    from stable_baselines3 import PPO, SAC

    if algo == "ars":
        from sb3_contrib import ARS

        return ARS
    return {"ppo": PPO, "sac": SAC}[algo]
