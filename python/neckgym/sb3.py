"""`NeckVecEnv`: the natively batched core as a stable-baselines3 `VecEnv` (same-step reset)."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from . import _common
from .registration import resolve_kwargs


class NeckVecEnv(VecEnv):
    """``num_envs`` neck envs stepped together in Rust, for stable-baselines3.

    When an episode ends the env is reset in the same step, as SB3 expects: ``dones[i]`` is
    true, ``infos[i]["terminal_observation"]`` holds the final observation and
    ``infos[i]["TimeLimit.truncated"]`` says whether it was cut at the scenario's end.

    Args:
        env_id: a registered id (``"neckgym/Frontal15g-v0"``) whose config is the base, or None.
        num_envs: number of envs.
        seed: seeds env i with ``seed + i`` at the first reset (as ``VecEnv.seed``).
        render_mode, model_path, render_size, **config: as for :class:`neckgym.NeckEnv`.
    """

    def __init__(
        self,
        env_id: Optional[str] = None,
        num_envs: int = 1,
        seed: Optional[int] = None,
        render_mode: Optional[str] = None,
        model_path: Optional[str] = None,
        render_size: tuple[int, int] = _common.DEFAULT_RENDER_SIZE,
        **config: Any,
    ) -> None:
        _common.check_render_mode(render_mode)
        self.env_id = env_id
        self.render_mode = render_mode
        self.render_size = _common.check_render_size(render_size)
        self._config = resolve_kwargs(env_id, config)
        self._model_path = model_path
        self._core = _common.make_core(num_envs, self._config, model_path)
        observation_space, action_space = _common.single_spaces(self._core)
        super().__init__(int(num_envs), observation_space, action_space)
        self.metadata["render_fps"] = _common.render_fps(self._core)  # VecVideoRecorder's rate
        self._actions: Optional[np.ndarray] = None
        if seed is not None:
            self.seed(seed)

    @property
    def core(self):
        return self._core

    def reset(self):
        seeds = [_common.check_seed(s) for s in self._seeds]
        options = self._options[0] if all(o == self._options[0] for o in self._options) else None
        if options is None:
            raise ValueError("NeckVecEnv takes the same reset options for every env")
        obs = self._core.reset(list(range(self.num_envs)), seeds, _common.reset_options(options))
        self.reset_infos = [_common.reset_info(self._core, i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = _common.as_actions(actions, self.num_envs, self._core.action_size)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        out = self._core.step(self._actions, "same-step")
        self._actions = None
        obs, rewards, terminated, truncated, _, _, was_reset, _, _, _ = out
        extras = _common.extras_by_env(out)
        infos = _common.step_infos(self._core, out, extras)
        for i in np.flatnonzero(was_reset):
            final = extras[int(i)][2]
            infos[i]["terminal_observation"] = final
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            self.reset_infos[i] = _common.reset_info(self._core, int(i))
        dones = terminated | truncated
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        if method_name == "render":
            return [self._render_one(i) for i in self._indices(indices)]
        raise AttributeError(f"NeckVecEnv has no per-env method {method_name!r} (available: render)")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def _render_one(self, i: int):
        if self.render_mode == "rgb_array":
            return self._core.render_rgb(i, *self.render_size)
        if self.render_mode == "ansi":
            return self._core.render_text(i)
        return None

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        return [self._core.render_rgb(i, *self.render_size) for i in range(self.num_envs)]

    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if k != "_core"}
        state["core_states"] = [self._core.get_state(i) for i in range(self.num_envs)]
        state["model_json"] = self._core.model_json
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        from . import _core

        core_states = state.pop("core_states")
        model_json = state.pop("model_json")
        self.__dict__.update(state)
        self._core = _core.Core(self.num_envs, _common.as_dict(self._config, "env config"), model_json)
        for i, s in enumerate(core_states):
            self._core.set_state(i, s)
