"""The typed boundary between Python and the Rust core: configs, reset options, states, episode
summaries and ratings cross as dicts; a bad value is refused naming its key path and bound,
never a JSON text position."""

import json
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import neckgym
from neckgym import _core

ENV_ID = "neckgym/NBDLFrontal-v0"
WEIGHTS = neckgym.ENV_CONFIGS[ENV_ID]["scenario_weights"]  # one per NBDL run

# (config keywords, the key path the message names, what else it says: the bound where there is one)
BAD_CONFIGS = [
    ({"onset_jitter_ms": float("nan")}, "onset_jitter_ms", "must be a finite number, got nan"),
    ({"sensory_delay_ms": 1e9}, "sensory_delay_ms", "must lie in [0, 200] ms, got 1000000000"),
    ({"control_interval_ms": "fast"}, "control_interval_ms", 'invalid type: string "fast", expected a number'),
    ({"sensory_dealy_ms": 10}, "sensory_dealy_ms", "unknown field `sensory_dealy_ms`, expected one of `scenarios`"),
    ({"effort_weight": True}, "effort_weight", "invalid type: boolean `true`, expected a number"),
    ({"scenarios": "nbdl-15g-frontal"}, "scenarios", 'invalid type: string "nbdl-15g-frontal", expected a sequence'),
    ({"scenario_weights": [-1.0, *WEIGHTS[1:]]}, "scenario_weights[0]", "must lie in [0, 1000000], got -1"),
    ({"scenario_weights": [1.0, math.inf, *WEIGHTS[2:]]}, "scenario_weights[1]", "must be a finite number, got inf"),
    ({"task": 3}, "task", "invalid type: integer `3`, expected the name of a choice (a string)"),
    ({"scenarios": ["nbdl-15g-frontal", object()]}, "scenarios[1]", "expected a number, string, bool, list, dict or None, got object"),
]
# (reset options, the key the message names, what else it says)
BAD_RESET_OPTIONS = [
    ({"onset_shift_ms": float("nan")}, "onset_shift_ms", "must be a finite number, got nan"),
    ({"onset_shift_ms": 500}, "onset_shift_ms", "must lie in [0, 100] ms, got 500"),
    ({"amplitude_scale": 0}, "amplitude_scale", "must lie in (0, 3], got 0"),
    ({"amplitude_scale": "big"}, "amplitude_scale", 'invalid type: string "big", expected a number'),
    ({"onset": 3}, "['onset']", "allowed: ['scenario', 'onset_shift_ms',"),
    ({"sensor_noise": True}, "sensor_noise", "invalid type: boolean `true`, expected a number"),
    ({"nominal": "yes"}, "nominal", 'invalid type: string "yes", expected a boolean'),
    ({"scenario": ["nbdl-15g-frontal"]}, "scenario", "invalid type: sequence, expected a string"),
    ({"amplitude_scale": np.float32(5.0)}, "amplitude_scale", "must lie in (0, 3], got 5"),
    ({"onset_shift_ms": {"ms": 5}}, "onset_shift_ms", "invalid type: map, expected a number"),
]


def assert_plain(message: str, field: str, says: str) -> None:
    assert f"{field}: " in message or f"{field};" in message, message
    assert says in message, message
    assert "column" not in message and "JSON" not in message, message


@pytest.mark.parametrize("config, field, says", BAD_CONFIGS, ids=[f for _, f, _ in BAD_CONFIGS])
def test_a_bad_config_is_refused_naming_its_key_path_and_bound(config, field, says):
    with pytest.raises(ValueError) as e:
        gym.make(ENV_ID, **config)
    assert_plain(str(e.value), field, says)
    assert str(e.value).startswith("invalid env config: " + field)


@pytest.mark.parametrize("options, field, says", BAD_RESET_OPTIONS, ids=[f for _, f, _ in BAD_RESET_OPTIONS])
def test_a_bad_reset_option_is_refused_naming_its_key_and_bound_and_the_env_goes_on(options, field, says):
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError) as e:
        env.reset(seed=0, options=options)
    assert_plain(str(e.value), field, says)
    env.reset(seed=0, options={"nominal": True})
    assert env.step(np.zeros(72, np.float32))[1] <= 0.0  # still usable


def test_a_value_of_no_json_type_is_a_type_error_and_a_value_error():
    assert issubclass(_core.ValueTypeError, TypeError) and issubclass(_core.ValueTypeError, ValueError)
    with pytest.raises(TypeError, match=r"^invalid env config: scenarios\[0\]: expected .* got set"):
        _core.Core(1, {"scenarios": [{"a"}]})
    with pytest.raises(TypeError, match=r"invalid env config: keys must be strings, got int 1"):
        _core.Core(1, {1: 2})
    with pytest.raises(TypeError, match=r"invalid env config: expected a dict of keys to values, got list"):
        _core.Core(1, [("task", "protect")])
    with pytest.raises(TypeError, match=r"invalid reset options: scenario: expected .* got complex"):
        _core.Core(1).reset([0], [0], {"scenario": 1j})
    e = pickle.loads(pickle.dumps(_core.ValueTypeError("x")))  # crosses SubprocVecEnv's pipe
    assert type(e) is _core.ValueTypeError and str(e) == "x"


@pytest.mark.parametrize("config", [None, {}, neckgym.default_config(), neckgym.ENV_CONFIGS[ENV_ID]])
def test_a_config_round_trips_through_the_core(config):
    full = _core.Core(1, config).config
    assert full == {**neckgym.default_config(), **(config or {})}
    assert _core.Core(1, full).config == full
    # in the config's field order, as the Rust struct declares it
    assert list(neckgym.default_config())[:3] == ["scenarios", "scenario_order", "scenario_weights"]


def test_the_episode_summary_and_spec_are_plain_dicts_equal_to_their_json_round_trip():
    env = gym.make(ENV_ID, duration_ms=30)
    _, info = env.reset(seed=0, options={"scenario": "nbdl-15g-frontal", "nominal": True})
    assert info["episode_spec"] == {"scenario": "nbdl-15g-frontal", "onset_shift_ms": 0.0, "amplitude_scale": 1.0, "sensor_noise": 0.0}
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(np.full(72, 0.2, np.float32))
    summary = info["episode_summary"]
    assert json.loads(json.dumps(summary, allow_nan=False)) == summary
    assert isinstance(summary["steps"], int) and isinstance(summary["iso_rating"], float)
    assert list(summary["iso_channels"]) == list(summary["iso_scores"])  # the rated channels in order
    assert set(summary["iso_channels"]) <= set(_core.HEAD_CHANNELS)
    # the rollout's summary is the same dict, by the same path
    actions = np.full((1, 30, 72), 0.2, np.float32)
    (r,) = neckgym.rollout(ENV_ID, ["nbdl-15g-frontal"], actions, duration_ms=30)
    assert r["episode_summary"] == summary
    # and a rating is a plain dict too
    (rating,) = neckgym.rate([("nbdl-15g-frontal", "passive")], duration_ms=30)
    assert json.loads(json.dumps(rating, allow_nan=False)) == rating and isinstance(rating["overall"], float)


def test_numpy_numbers_and_arrays_in_a_config_and_options_are_taken_as_python_numbers():
    weights = np.array(WEIGHTS)
    env = gym.make(ENV_ID, sensory_delay_ms=np.int64(10), onset_jitter_ms=np.float64(5.0), amplitude_jitter=np.float32(0.25),
                   observe_time=np.bool_(True), scenario_weights=weights)
    config = env.unwrapped.config
    assert config["sensory_delay_ms"] == 10 and config["onset_jitter_ms"] == 5.0 and config["amplitude_jitter"] == 0.25
    assert config["observe_time"] is True and config["scenario_weights"] == WEIGHTS
    _, info = env.reset(seed=0, options={"onset_shift_ms": np.float64(7.5), "amplitude_scale": np.int32(1), "nominal": np.bool_(True)})
    assert info["episode_spec"]["onset_shift_ms"] == 7.5 and info["episode_spec"]["amplitude_scale"] == 1.0
    with pytest.raises(ValueError, match=r"^invalid env config: sensory_delay_ms: must be a finite number, got nan$"):
        gym.make(ENV_ID, sensory_delay_ms=np.float32("nan"))


def test_a_state_is_a_plain_dict_that_restores_bit_for_bit():
    env = neckgym.NeckEnv(duration_ms=60)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        env.step(rng.uniform(0, 1, 72).astype(np.float32))
    state = env.core.get_state(0)
    assert json.loads(json.dumps(state, allow_nan=False)) == state
    last, *_ = env.step(np.full(72, 0.4, np.float32))
    for saved in (state, json.dumps(state)):  # the dict, or the earlier API's text of it
        twin = neckgym.NeckEnv(duration_ms=60)
        twin.reset(seed=99)  # another episode, which the state replaces
        twin.core.set_state(0, saved)
        obs, *_ = twin.step(np.full(72, 0.4, np.float32))
        assert np.array_equal(obs, last)
    broken = {**state, "rng": "x"}
    with pytest.raises(ValueError, match="^invalid env state: rng: invalid type"):
        env.core.set_state(0, broken)
    with pytest.raises(ValueError, match="^invalid env state: episode.actions"):
        env.core.set_state(0, {**state, "episode": {**state["episode"], "actions": [[math.nan]]}})
