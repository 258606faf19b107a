"""Helpers shared by the single, gymnasium-vector and stable-baselines3 envs."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np
from gymnasium import spaces

from . import _core

RENDER_MODES = ("rgb_array", "ansi")
DEFAULT_RENDER_SIZE = (640, 360)
RENDER_SLOW_MOTION = 20  # a video of one frame per step plays this many times slower than the impact
# reset options the Rust core understands (see _core.pyi); "reset_mask" is the vector envs'
RESET_OPTION_KEYS = ("scenario", "onset_shift_ms", "amplitude_scale", "sensor_noise", "nominal")


def make_core(num_envs: int, config: Mapping[str, Any], model_path: Optional[str | os.PathLike]) -> _core.Core:
    """Build the batched core; config keys and values are checked in Rust (unknown keys list the
    allowed ones, a bad value names its key and bound)."""
    return _core.Core(check_num_envs(num_envs), as_dict(config, "env config"), read_model(model_path))


def read_model(model_path: Optional[str | os.PathLike]) -> Optional[str]:
    """A model file's JSON text (None: the embedded model); a missing file raises ValueError."""
    if model_path is None:
        return None
    path = Path(model_path)
    if not path.is_file():
        raise ValueError(f"model_path: no such file: {path}")
    return path.read_text()


def check_num_envs(num_envs: Any) -> int:
    """A batch size in [1, MAX_ENVS] as an int; anything else raises ValueError naming num_envs."""
    if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)):
        raise ValueError(f"num_envs must be a whole number, got {type(num_envs).__name__} {num_envs!r:.40}")
    if not 1 <= num_envs <= _core.MAX_ENVS:
        raise ValueError(f"num_envs: must lie in [1, {_core.MAX_ENVS}], got {num_envs}")
    return int(num_envs)


def as_dict(mapping: Any, what: str) -> dict[str, Any]:
    """A config or options mapping as the dict the Rust core reads. Its values stay as given:
    the core takes numpy scalars and arrays, and refuses a non-finite number or a value of
    another type naming its key path (``scenario_weights[2]: must be a finite number, got nan``)."""
    if not isinstance(mapping, Mapping):
        raise ValueError(f"{what} must be a mapping of keys to values, got {type(mapping).__name__}")
    return dict(mapping)


def render_fps(core: _core.Core) -> float:
    """Video frame rate for one frame per step, in 20× slow motion: 50 fps at 1 ms steps."""
    interval_ms = float(core.config["control_interval_ms"])
    return 1000.0 / interval_ms / RENDER_SLOW_MOTION


RENDER_PX: tuple[int, int] = _core.RENDER_PX  # each side of a frame (px)


def check_render_size(render_size: Any) -> tuple[int, int]:
    """(width, height) in pixels, each in [16, 4096]; anything else raises ValueError at construction."""
    try:
        width, height = render_size
        if isinstance(width, bool) or isinstance(height, bool):
            raise TypeError
        size = (int(width), int(height))
        if size != (width, height):
            raise TypeError
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"render_size must be (width, height), two whole numbers of pixels, got {render_size!r:.60}") from None
    lo, hi = RENDER_PX
    if not all(lo <= n <= hi for n in size):
        raise ValueError(f"render_size: width and height must each lie in [{lo}, {hi}] px, got {size[0]} × {size[1]}")
    return size


def check_render_mode(render_mode: Optional[str]) -> None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {render_mode!r}")


def single_spaces(core: _core.Core) -> tuple[spaces.Box, spaces.Box]:
    low, high = core.action_bounds
    action = spaces.Box(low=low, high=high, shape=(core.action_size,), dtype=np.float32)
    limit = core.observation_limit
    observation = spaces.Box(low=-limit, high=limit, shape=(core.observation_size,), dtype=np.float32)
    return observation, action


def reset_options(options: Optional[Mapping[str, Any]]) -> Optional[dict[str, Any]]:
    """The reset options the core reads (None for none): the vector envs' reset_mask dropped,
    an unknown key refused listing the allowed ones."""
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise ValueError(f"reset options must be a dict, got {type(options).__name__}")
    options = {k: v for k, v in options.items() if k != "reset_mask"}
    unknown = sorted(set(options) - set(RESET_OPTION_KEYS), key=repr)
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; allowed: {list(RESET_OPTION_KEYS)} (and reset_mask for vector envs)")
    return options or None


ACTION_MAGNITUDE_LIMIT = 1e6


def as_actions(actions: Any, num_envs: int, size: int) -> np.ndarray:
    """Actions as a C-contiguous float32 (num_envs, size) array; wrong shapes and non-finite values raise."""
    if np.iscomplexobj(actions):
        raise ValueError("actions must be real numbers, got complex values")
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"actions must be numeric, got {type(actions).__name__}: {e}") from None
    expected = (num_envs, size)
    if a.shape == (size,) and num_envs == 1:
        a = a.reshape(expected)
    if a.shape != expected:
        single = f" (or ({size},))" if num_envs == 1 else ""
        raise ValueError(f"action must have shape {expected}{single}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        env, component = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"action component {component} of env {env} is {a[env, component]}: actions must be finite")
    # values past float32's range are still out of range, so clipped and counted, never inf
    return np.ascontiguousarray(np.clip(a, -ACTION_MAGNITUDE_LIMIT, ACTION_MAGNITUDE_LIMIT), dtype=np.float32)


SEED_LIMIT = 2**64  # seeds are the Rust generator's u64


def check_seed(seed: Any) -> Optional[int]:
    """A seed as a Python int in [0, 2⁶⁴), or None; anything else raises ValueError."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer in [0, 2^64) or None, got {type(seed).__name__} {seed!r:.40}")
    if not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"seed must be an integer in [0, 2^64), got {seed}")
    return int(seed)


def seeds_for(seed: Optional[int | Sequence[Optional[int]]], num_envs: int) -> list[Optional[int]]:
    """gymnasium's convention: an int seeds env i with seed + i."""
    if seed is None:
        return [None] * num_envs
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
        first = check_seed(seed)
        return [check_seed(first + i) for i in range(num_envs)]
    try:
        if isinstance(seed, (str, bytes, Mapping)):
            raise TypeError
        seeds = list(seed)
    except TypeError:
        raise ValueError(f"seed must be an integer, a list of {num_envs} integers, or None; got {type(seed).__name__}") from None
    if len(seeds) != num_envs:
        raise ValueError(f"{len(seeds)} seeds for {num_envs} envs")
    return [check_seed(s) for s in seeds]


# The env's own info keys. "episode" is left alone: gymnasium's RecordEpisodeStatistics and
# SB3's Monitor reserve it for their return/length statistics.
SPEC_KEY = "episode_spec"
SUMMARY_KEY = "episode_summary"


def summary_info(s: Mapping[str, Any]) -> dict[str, Any]:
    """End-of-episode info from the core's episode summary (a dict): the ISO/TS 18571 rating
    and injury criteria of the whole episode, under ``episode_summary``, and the episode's spec
    under ``episode_spec``."""
    summary = {
        "iso_rating": s.get("overall"),
        "iso_channels": {k: v["R"] for k, v in s.get("channels", {}).items()},
        "iso_scores": s.get("channels", {}),
        "inside_corridor": s.get("inside_corridor", {}),
        "peaks": s.get("peaks", {}),
        "injury": s.get("injury", {}),
        # mean_u2 (mean u² over muscles and 1 ms samples), integral_u2_s; protect: over_budget
        "effort": s.get("effort", {}),
        "steps": s.get("steps"),
        **({"rating_note": s["note"]} if s.get("note") else {}),
    }
    return {SUMMARY_KEY: summary, SPEC_KEY: s.get("episode", {})}


def step_infos(core: _core.Core, out: tuple, extras: dict[int, tuple]) -> list[dict[str, Any]]:
    """Every env's info dict from a core.step result. Its arrays are new on every step, so each
    env's T1 acceleration is a row of one of them."""
    _, _, _, _, terms, clipped, _, times, t1, _ = out
    names = core.term_names  # a new list on every access
    infos = [
        {
            "time_ms": time_s * 1e3,
            "reward_terms": dict(zip(names, row)),
            "clipped_actions": n_clipped,
            "t1_accel_m_s2": accel,
        }
        for time_s, row, n_clipped, accel in zip(times.tolist(), terms.tolist(), clipped.tolist(), t1)
    ]
    for i, (failure, summary, _) in extras.items():
        if failure is not None:
            infos[i]["failure"] = failure
        if summary is not None:
            infos[i].update(summary_info(summary))
    return infos


def episode_spec(core: _core.Core, i: int) -> dict[str, Any]:
    """Env `i`'s current episode: scenario, onset shift (ms), amplitude scale, sensor noise ({} before the first reset)."""
    return core.episode(i) or {}


def reset_info(core: _core.Core, i: int) -> dict[str, Any]:
    return {
        "time_ms": float(core.times_s[i]) * 1e3,
        SPEC_KEY: episode_spec(core, i),
        "t1_accel_m_s2": core.t1_accelerations_m_s2[i].copy(),
    }


def extras_by_env(out: tuple) -> dict[int, tuple]:
    return {i: (failure, summary, final) for i, failure, summary, final in out[9]}


def finite_or_raise(x: float, what: str) -> float:
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite, got {x}")
    return x
