"""Type stub of the Rust extension `neckgym._core` (hand-written; see src/python.rs and src/python/boundary.rs)."""

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

# A config, reset options and an env state cross as dicts of plain values: str keys; bool, int,
# finite float, str, None, and lists, tuples and dicts of them; numpy scalars and arrays (as
# `.tolist()` gives them) and any object with `__index__` (an int) or `__float__` too. A
# non-finite number raises ValueError naming its key path (`scenario_weights[1]: must be a
# finite number, got nan`), a value of another type ValueTypeError; a key or value the Rust side
# refuses, ValueError naming the key and its bound. What Rust returns is built as `json.loads`
# would build it: dicts in field order, ints and floats as written, NaN as None.
JsonDict = dict[str, Any]

class ValueTypeError(TypeError, ValueError):
    """A config, reset option or state value of a Python type none of them takes (an object,
    a set, a complex number, a non-str key); a ValueError as every other refused input is."""

__version__: str
MAX_ENVS: int  # most envs one Core holds
DEFAULT_MODEL_JSON: str  # the embedded model file (src/model/default_model.json)
RENDER_PX: tuple[int, int]  # smallest and largest frame side (px)
# per level ("C0_C1" .. "C7_T1"): representative range of motion (deg), flexion + extension,
# lateral bending to one side, axial rotation to one side (White & Panjabi 1990; the injury report's)
RANGE_OF_MOTION_DEG: dict[str, tuple[float, float, float]]
# IV-NIC's injury thresholds: {direction: {level: (mean, 95 % low, 95 % high, source)}};
# low and high are None where no value is published
IV_NIC_THRESHOLDS: dict[str, dict[str, tuple[float, Optional[float], Optional[float], str]]]
HEAD_CHANNELS: list[str]  # the rated head channels: the head columns of a sagittal (NBDL) sled-test CSV, in order

class Core:
    """N environments over one model, stepped in parallel in Rust.

    Args:
        num_envs: number of envs, in [1, MAX_ENVS].
        config: the env config, a dict (None: the defaults); missing keys take their defaults
            (`default_config()`, with each key's unit in its name: `_ms`, `_deg`, …); an unknown
            key or a value out of its range raises ValueError naming the allowed ones.
        model_json: a model file's text (default: the embedded model).
    """

    def __init__(self, num_envs: int, config: Optional[JsonDict] = None, model_json: Optional[str] = None) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def observation_limit(self) -> float:
        """Every observation entry lies within ± this (normalised units)."""
    @property
    def action_size(self) -> int: ...
    @property
    def action_bounds(self) -> tuple[float, float]:
        """(0, 1) for action_scale "unit", (-1, 1) for "symmetric"."""
    @property
    def action_names(self) -> list[str]: ...
    @property
    def observation_names(self) -> list[str]: ...
    @property
    def muscle_names(self) -> list[str]: ...
    @property
    def muscle_action_index(self) -> list[int]:
        """The action component driving each muscle."""
    @property
    def term_names(self) -> list[str]:
        """Reward terms, in summation order."""
    @property
    def config(self) -> JsonDict:
        """The full config, defaults filled in (a new dict on every access)."""
    @property
    def model_json(self) -> Optional[str]: ...
    @property
    def scenarios(self) -> list[str]: ...
    @property
    def times_s(self) -> npt.NDArray[np.float64]:
        """Simulated time of every env (s), shape (N,)."""
    @property
    def t1_accelerations_m_s2(self) -> npt.NDArray[np.float64]:
        """T1 acceleration of every env now (m/s², lab frame), shape (N, 3)."""
    def reset(
        self, indices: list[int], seeds: list[Optional[int]], options: Optional[JsonDict] = None
    ) -> npt.NDArray[np.float32]:
        """Reset the envs in `indices` with their `seeds` (u64; None continues the env's generator).

        Options (a dict, None: none): scenario (a name or a sled-test CSV path), onset_shift_ms
        (pulse onset delay, ms, in [0, 100]), amplitude_scale (pulse factor, in (0, 3]),
        sensor_noise (noise SD, normalised units, in [0, 1]), nominal (bool: fix every option
        not given: no shift, amplitude 1, no noise). Returns every env's observation, shape
        (N, observation_size).
        """
    def step(
        self, actions: npt.NDArray[np.float32], autoreset: str
    ) -> tuple[
        npt.NDArray[np.float32],  # observations (N, D)
        npt.NDArray[np.float64],  # rewards (N,)
        npt.NDArray[np.bool_],  # terminated (N,)
        npt.NDArray[np.bool_],  # truncated (N,)
        npt.NDArray[np.float64],  # reward terms (N, len(term_names)), summing to the rewards
        npt.NDArray[np.uint32],  # clipped action components (N,)
        npt.NDArray[np.bool_],  # reset during this call (N,)
        npt.NDArray[np.float64],  # time after the step (s) (N,)
        npt.NDArray[np.float64],  # T1 acceleration after the step (m/s², lab) (N, 3)
        list[tuple[int, Optional[str], Optional[JsonDict], Optional[npt.NDArray[np.float32]]]],
        # (env, failure, end-of-episode summary, final observation) for envs with any
    ]:
        """Step every env with actions of shape (N, action_size).

        autoreset: "disabled" (stepping an ended env raises), "next-step" (gymnasium: the
        next call resets it instead) or "same-step" (stable-baselines3: reset right away,
        final observation returned aside). Non-finite actions or a wrong shape raise
        ValueError before any env moves; out-of-range components are clipped and counted.
        """
    def rollout(
        self,
        scenarios: list[str],
        actions: npt.NDArray[np.float32],
        seeds: list[int],  # one reset seed per scenario
        options: Optional[JsonDict] = None,
        record: bool = False,
        num_threads: Optional[int] = None,
    ) -> list[
        tuple[
            float,  # the sum of the rewards
            int,  # control steps run
            bool,  # the episode ended within the actions
            Optional[str],  # why it terminated early
            Optional[JsonDict],  # the final step's episode summary (None if it did not end)
            Optional[tuple[list[str], npt.NDArray[np.float64]]],  # (columns, samples × columns) if record
        ]
    ]:
        """Open-loop rollouts in this core's config: for scenario i a fresh env, reset with `seeds[i]`
        and `options` (as `reset`'s), stepped with actions[i, k] (shape (rollouts, steps, action_size))
        to its episode's end or the last row, each in one task, in parallel outside the GIL."""
    def episode(self, index: int) -> Optional[JsonDict]:
        """Env `index`'s episode spec (None before its first reset): scenario, onset_shift_ms
        (ms), amplitude_scale (dimensionless), sensor_noise (normalised units)."""
    def responses(self, index: int) -> tuple[list[str], npt.NDArray[np.float64]]:
        """Responses recorded every 1 ms of env `index`'s episode: (columns, samples+1 × columns)."""
    def reference(
        self, index: int
    ) -> list[tuple[str, npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
        """The episode's reference at the 1 ms sample times: (channel, values, corridor SD) per rated channel."""
    def recipe_action(self, index: int, recipe: Recipe) -> npt.NDArray[np.float32]:
        """The action `recipe` takes now in env `index` (its times counted from the pulse's start), in the env's action format."""
    def render_rgb(self, index: int, width: int, height: int) -> npt.NDArray[np.uint8]:
        """Env `index`'s sagittal (seen from the right) and coronal (from the front) views, shape
        (height, width, 3), width and height ≥ 16: the camera follows T1 (a fixed lab window
        around it that holds every named scenario's head-neck, passive or braced) over a 10 cm
        lab grid; muscles coloured by activation; a caption (frames ≥ ~72 px high) with the
        time (ms), the episode's scenario and the head's flexion and roll relative to T1 (deg)."""
    def render_text(self, index: int) -> str:
        """One line: time, scenario, head flexion, neck angle, head x acceleration, mean activations."""
    def get_state(self, index: int) -> JsonDict:
        """Env `index`'s generator and episode (spec, and every action as f32 bits), a dict of
        plain values (ints, floats, lists) that pickles and restores bit for bit."""
    def set_state(self, index: int, state: JsonDict | str) -> npt.NDArray[np.float32]:
        """Restore env `index` by replaying `state` (`get_state`'s dict, or the JSON text of one, as
        the earlier string API gave it); returns its last observation. A malformed state raises
        ValueError, one that does not replay RuntimeError."""

class Recipe:
    """A fixed activation recipe, e.g. "reflex-step:level=0.5,delay_ms=15" (stateful per episode)."""

    def __init__(self, spec: str) -> None: ...
    @property
    def spec(self) -> str: ...
    def reset(self) -> None: ...

def scenario_catalogue() -> list[tuple[str, str]]: ...
def default_config() -> JsonDict:
    """Every env config key with its default, in the config's field order (units in the names: ms, deg, …)."""
def early_peak_g(scenario: str, window_ms: float = 30.0, threshold_g: float = 0.5) -> float: ...
def rate(
    jobs: list[tuple[str, str]],
    model_json: str | None = None,
    gravity: bool = False,
    num_threads: int | None = None,
    duration_ms: float | None = None,
    reaction_latency_ms: float | None = None,
    whole_record: bool = False,
) -> list[JsonDict]:
    """Simulate and rate each (scenario, controller) job in parallel (the first `duration_ms`
    (ms) of each, default the whole record; no excitation before `reaction_latency_ms` (ms, in
    [0, 200]) after T1 passes 0.5 g, if given; every channel over the whole record if
    `whole_record`, not the scenario's window) on `num_threads` threads (in [1, 1024]; default
    rayon's pool); one rating dict per job (`neckgym rate --json`'s report), in order, or
    {"scenario", "controller", "error"} for a run that failed."""
