"""`NeckVectorEnv`: N head-neck envs stepped natively in parallel (Rust, rayon), as a
gymnasium `VectorEnv` with NEXT_STEP autoreset."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _common


class NeckVectorEnv(VectorEnv):
    """``num_envs`` :class:`neckgym.NeckEnv` episodes stepped together in one Rust call.

    Autoreset is NEXT_STEP: the step after an episode ends resets that env (its action is
    ignored) and returns its first observation with reward 0. ``reset(seed=s)`` seeds env i
    with ``s + i``; ``options={"reset_mask": mask, ...}`` resets only the selected envs.
    Infos are dicts of arrays with ``_key`` masks, as gymnasium's vector envs give them.
    Other keyword arguments are env config keys, as for :class:`neckgym.NeckEnv`.
    """

    metadata = {
        "render_modes": list(_common.RENDER_MODES),
        "render_fps": 50,  # one frame per step in 20× slow motion: see NeckEnv
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: Optional[str] = None,
        model_path: Optional[str] = None,
        render_size: tuple[int, int] = _common.DEFAULT_RENDER_SIZE,
        **config: Any,
    ) -> None:
        _common.check_render_mode(render_mode)
        self.num_envs = _common.check_num_envs(num_envs)
        self.render_mode = render_mode
        self.render_size = _common.check_render_size(render_size)
        self._model_path = model_path
        self._config = dict(config)
        self._core = _common.make_core(self.num_envs, self._config, model_path)
        self.single_observation_space, self.single_action_space = _common.single_spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.metadata = {**type(self).metadata, "render_fps": _common.render_fps(self._core)}
        self._all = np.ones(self.num_envs, dtype=bool)
        self._started = False

    @property
    def core(self):
        return self._core

    def reset(
        self,
        *,
        seed: Optional[int | Sequence[Optional[int]]] = None,
        options: Optional[dict[str, Any]] = None,
    ):
        seeds = _common.seeds_for(seed, self.num_envs)
        super().reset(seed=seeds[0] if isinstance(seed, (int, np.integer)) else None)
        mask = self._all
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask must have shape ({self.num_envs},), got {mask.shape}")
        indices = np.flatnonzero(mask).tolist()
        obs = self._core.reset(indices, [seeds[i] for i in indices], _common.reset_options(options))
        self._started = True
        infos: dict[str, Any] = {}
        for i in indices:
            infos = self._add_info(infos, _common.reset_info(self._core, i), i)
        return obs, infos

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = _common.as_actions(actions, self.num_envs, self._core.action_size)
        out = self._core.step(a, "next-step")
        obs, rewards, terminated, truncated, terms, clipped, was_reset, times, t1, _ = out
        infos: dict[str, Any] = {
            "time_ms": times * 1e3,
            "_time_ms": self._all,
            "reward_terms": {n: terms[:, j] for j, n in enumerate(self._core.term_names)},
            "_reward_terms": self._all,
            "clipped_actions": clipped,
            "_clipped_actions": self._all,
            "t1_accel_m_s2": t1,
            "_t1_accel_m_s2": self._all,
        }
        for i, (failure, summary, _) in _common.extras_by_env(out).items():
            extra: dict[str, Any] = {}
            if failure is not None:
                extra["failure"] = failure
            if summary is not None:
                extra.update(_common.summary_info(summary))
            infos = self._add_info(infos, extra, i)
        for i in np.flatnonzero(was_reset):
            infos = self._add_info(infos, {"episode_start": True, _common.SPEC_KEY: _common.episode_spec(self._core, int(i))}, int(i))
        return obs, rewards, terminated, truncated, infos

    def render(self):
        if self.render_mode == "rgb_array":
            return tuple(self._core.render_rgb(i, *self.render_size) for i in range(self.num_envs))
        if self.render_mode == "ansi":
            return "".join(self._core.render_text(i) + "\n" for i in range(self.num_envs))
        return None

    def __getstate__(self) -> dict[str, Any]:
        return {
            "num_envs": self.num_envs,
            "render_mode": self.render_mode,
            "render_size": self.render_size,
            "model_path": self._model_path,
            "model_json": self._core.model_json,
            "config": self._config,
            "core_states": [self._core.get_state(i) for i in range(self.num_envs)],
            "started": self._started,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        from . import _core

        self.__init__(state["num_envs"], state["render_mode"], None, state["render_size"], **state["config"])
        if state["model_json"] is not None:
            self._core = _core.Core(self.num_envs, _common.as_dict(self._config, "env config"), state["model_json"])
        self._model_path = state["model_path"]
        for i, s in enumerate(state["core_states"]):
            self._core.set_state(i, s)
        self._started = state["started"]
