"""The fixed activation recipes of the literature as policies that act through
the env, so learned and fixed control are evaluated by the same code path.

A recipe senses what the literature's recipes sense: the true T1 acceleration and the time
since the pulse started (the episode's start, later by a jittered onset shift; not the env's
delayed observation). Each env keeps its own recipe state, which restarts when its episode
does.

    env = gymnasium.make("neckgym/Frontal15g-v0")
    policy = neckgym.recipes.reflex_step(level=1.0, delay_ms=25)
    obs, info = env.reset(seed=0, options={"nominal": True})
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(env))
        if terminated or truncated:
            break
    info["episode_summary"]["iso_rating"]
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _core


class Recipe:
    """A fixed recipe from a spec such as ``"reflex-step:level=0.5,delay_ms=15"``."""

    def __init__(self, spec: str) -> None:
        self._probe = _core.Recipe(spec)  # validates the spec
        self._spec = self._probe.spec
        self._per_env: dict[tuple[int, int], _core.Recipe] = {}

    @property
    def spec(self) -> str:
        """The spec with every default filled in."""
        return self._spec

    def __repr__(self) -> str:
        return f"Recipe({self._spec!r})"

    def act(self, env: Any) -> np.ndarray:
        """The action for a NeckEnv (shape (A,)) or a batched env (shape (N, A)) now."""
        core = getattr(env, "core", None) or env.unwrapped.core
        times = core.times_s
        actions = []
        for i in range(core.num_envs):
            key = (id(core), i)
            recipe = self._per_env.get(key)
            if recipe is None:
                recipe = self._per_env[key] = _core.Recipe(self._spec)
            if times[i] == 0.0:
                recipe.reset()
            actions.append(core.recipe_action(i, recipe))
        batch = np.stack(actions)
        is_single = not hasattr(env, "num_envs") and not hasattr(getattr(env, "unwrapped", None), "num_envs")
        return batch[0] if is_single else batch


def passive() -> Recipe:
    return Recipe("passive")


def reflex_step(level: float = 1.0, delay_ms: float = 25.0, threshold_g: float = 0.5, all: bool = False) -> Recipe:
    """u steps to `level` `delay_ms` after T1 exceeds `threshold_g`; the muscles resisting
    the load (frontal: extensors), or every muscle with `all` (MADYMO curved-muscle study)."""
    return Recipe(f"reflex-step:level={level},delay_ms={delay_ms},threshold_g={threshold_g},all={int(all)}")


def fixed_onset(level: float = 1.0, onset_ms: float = 75.0) -> Recipe:
    """All muscles to `level` from `onset_ms` on (visualNastran study)."""
    return Recipe(f"fixed-onset:level={level},onset_ms={onset_ms}")


def trigger_reflex_curve(level: float = 1.0, onset_ms: float = 70.0, peak_ms: float = 95.0, end_ms: float = 250.0) -> Recipe:
    """Ramp from `onset_ms` to `level` at `peak_ms`, off at `end_ms` (mixed dummy-human study)."""
    return Recipe(f"trigger-reflex-curve:level={level},onset_ms={onset_ms},peak_ms={peak_ms},end_ms={end_ms}")


def onset_and_hold(level: float = 1.0, onset_ms: float = 74.0, hold_ms: float = 100.0) -> Recipe:
    """All muscles from `onset_ms`, held `hold_ms`, then off (LS-DYNA neck study)."""
    return Recipe(f"onset-and-hold:level={level},onset_ms={onset_ms},hold_ms={hold_ms}")


def severity_scheduled(recipes: Sequence[str], bounds_g: Sequence[float], window_ms: float = 30.0,
                       threshold_g: float = 0.5) -> Recipe:
    """The recipe for the sensed severity: the peak |T1 acceleration| over `window_ms` after it
    passes `threshold_g` picks ``recipes[i]``, the first whose upper bound ``bounds_g[i]`` (g)
    it stays below (the last above them all). One bound fewer than recipes, rising."""
    if len(bounds_g) != len(recipes) - 1:
        raise ValueError(f"severity_scheduled: needs one bound fewer than recipes, got {len(recipes)} recipes and {len(bounds_g)} bounds")
    parts = [f"severity-scheduled:window_ms={window_ms},threshold_g={threshold_g}", str(recipes[0])]
    for bound, recipe in zip(bounds_g, recipes[1:]):
        parts += [repr(float(bound)), str(recipe)]
    return Recipe("|".join(parts))


# every fixed recipe of the literature with its published parameter variants
LITERATURE = (
    "passive",
    "reflex-step",
    "reflex-step:level=0.25",
    "reflex-step:level=0.5",
    "reflex-step:delay_ms=0",
    "reflex-step:delay_ms=15",
    "reflex-step:delay_ms=50",
    "fixed-onset",
    "trigger-reflex-curve",
    "onset-and-hold",
)


def literature() -> list[Recipe]:
    """Every fixed recipe of the literature with its variants."""
    return [Recipe(s) for s in LITERATURE]
