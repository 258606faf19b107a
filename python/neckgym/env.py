"""`NeckEnv`: one head-neck impact episode stream as a gymnasium `Env`."""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym

from . import _common


class NeckEnv(gym.Env):
    """Neck muscle control during an impact.

    Each step sets one neural excitation per muscle (or per action group) for one control
    interval (1 ms by default); the observation is what a nervous system could know (see
    docs/env-api.md, Observation); the default reward tracks the volunteers' response corridor.

    Keyword arguments other than those below are env config keys (``neckgym.default_config()``
    lists them with their defaults); an unknown key or value raises ``ValueError`` naming the
    allowed ones.

    Args:
        render_mode: ``"rgb_array"`` (sagittal + coronal picture, camera on T1, captioned with
            the time, scenario and head angles relative to T1) or ``"ansi"`` (one text line).
            ``metadata["render_fps"]`` plays one frame per step in 20× slow motion.
        model_path: a model JSON file (default: the embedded model).
        render_size: (width, height) of ``rgb_array`` frames in pixels.
    """

    # render_fps (set per instance from the control interval) plays a video of one frame per
    # step in 20× slow motion: a 200 ms impact lasts 4 s, as RecordVideo records it by default
    metadata = {"render_modes": list(_common.RENDER_MODES), "render_fps": 50}

    def __init__(
        self,
        render_mode: Optional[str] = None,
        model_path: Optional[str] = None,
        render_size: tuple[int, int] = _common.DEFAULT_RENDER_SIZE,
        **config: Any,
    ) -> None:
        _common.check_render_mode(render_mode)
        self.render_mode = render_mode
        self.render_size = _common.check_render_size(render_size)
        self._model_path = model_path
        self._config = dict(config)
        self._core = _common.make_core(1, self._config, model_path)
        self.observation_space, self.action_space = _common.single_spaces(self._core)
        self.metadata = {**type(self).metadata, "render_fps": _common.render_fps(self._core)}
        self._started = False

    @property
    def core(self):
        """The Rust core (one env); recipes act through it."""
        return self._core

    @property
    def config(self) -> dict[str, Any]:
        """The full config, defaults filled in."""
        return self._core.config

    @property
    def action_names(self) -> list[str]:
        return self._core.action_names

    @property
    def observation_names(self) -> list[str]:
        return self._core.observation_names

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None):
        seed = _common.check_seed(seed)
        super().reset(seed=seed)
        obs = self._core.reset([0], [seed], _common.reset_options(options))[0]
        self._started = True
        return obs, _common.reset_info(self._core, 0)

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        actions = _common.as_actions(action, 1, self._core.action_size)
        out = self._core.step(actions, "disabled")
        obs, reward, terminated, truncated = out[0], out[1], out[2], out[3]
        (info,) = _common.step_infos(self._core, out, _common.extras_by_env(out))
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        if self.render_mode == "rgb_array":
            return self._core.render_rgb(0, *self.render_size)
        if self.render_mode == "ansi":
            return self._core.render_text(0) + "\n"
        return None

    # pickling (SubprocVecEnv, deepcopy, saving): the config and the core's replayable state
    def __getstate__(self) -> dict[str, Any]:
        return {
            "render_mode": self.render_mode,
            "render_size": self.render_size,
            "model_path": self._model_path,
            "model_json": self._core.model_json,
            "config": self._config,
            "core_state": self._core.get_state(0),
            "started": self._started,
            "np_random": self._np_random,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        from . import _core

        self.render_mode = state["render_mode"]
        self.render_size = state["render_size"]
        self._model_path = state["model_path"]
        self._config = state["config"]
        self._core = _core.Core(1, _common.as_dict(self._config, "env config"), state["model_json"])
        self.observation_space, self.action_space = _common.single_spaces(self._core)
        self.metadata = {**type(self).metadata, "render_fps": _common.render_fps(self._core)}
        self._core.set_state(0, state["core_state"])
        self._started = state["started"]
        self._np_random = state["np_random"]
        self._np_random_seed = None
