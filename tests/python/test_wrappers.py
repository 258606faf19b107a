"""Every registered id under the standard gymnasium and stable-baselines3 wrappers: the
wrappers' own episode statistics (``info["episode"]``) and the env's end-of-episode summary
(``info["episode_summary"]``) both reach the caller."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import NormalizeObservation, RecordEpisodeStatistics, TimeLimit
from gymnasium.wrappers.vector import RecordEpisodeStatistics as VectorRecordEpisodeStatistics
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import SubprocVecEnv, VecMonitor, VecNormalize

import neckgym
from neckgym.registration import ENV_CONFIGS

IDS = sorted(ENV_CONFIGS)
STEPS = 60  # a short episode (ms at 1 ms control), long enough to be rated
KWARGS = {"duration_ms": STEPS}


def check_summary(summary, env_id):
    """The env's summary of a finished episode: injury criteria always, a rating when tracked."""
    assert {"hic15", "nij", "ligament_worst"} <= set(summary["injury"]), summary
    assert summary["steps"] == STEPS
    if ENV_CONFIGS[env_id]["task"] == "track":
        assert 0.0 <= summary["iso_rating"] <= 1.0


def final_info(env, seed=0):
    env.reset(seed=seed)
    env.action_space.seed(seed)
    for _ in range(10 * STEPS):
        *_, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            return info
    raise AssertionError("the episode did not end")


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("wrapper", ["RecordEpisodeStatistics", "NormalizeObservation", "TimeLimit", "Monitor"])
def test_single_env_wrappers_keep_the_summary(env_id, wrapper, tmp_path):
    env = gym.make(env_id, **KWARGS)
    if wrapper == "RecordEpisodeStatistics":
        env = RecordEpisodeStatistics(env)
    elif wrapper == "NormalizeObservation":
        env = NormalizeObservation(env)
    elif wrapper == "TimeLimit":
        env = TimeLimit(env, max_episode_steps=STEPS + 5)
    else:
        env = Monitor(env, str(tmp_path / "monitor"))
    info = final_info(env)
    check_summary(info["episode_summary"], env_id)
    assert info["episode_spec"]["scenario"] in ENV_CONFIGS[env_id]["scenarios"]
    if wrapper in ("RecordEpisodeStatistics", "Monitor"):
        assert info["episode"]["l"] == STEPS, info["episode"]
        assert np.isfinite(info["episode"]["r"])
    else:
        assert "episode" not in info, "the env itself never writes the wrappers' key"


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_vector_envs_keep_the_summary(env_id):
    """AsyncVectorEnv of gym.make envs, and the native vector env under the vector
    RecordEpisodeStatistics: the summary arrives as a dict of arrays, masked per env."""
    envs = {
        "async": gym.vector.AsyncVectorEnv([lambda: gym.make(env_id, **KWARGS)] * 2),
        "native": VectorRecordEpisodeStatistics(gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **KWARGS)),
    }
    for name, vec in envs.items():
        vec.reset(seed=0)
        vec.action_space.seed(0)
        for _ in range(STEPS):
            *_, terminated, truncated, info = vec.step(vec.action_space.sample())
        assert (terminated | truncated).all(), name
        assert info["_episode_summary"].all(), name
        assert np.array_equal(info["episode_summary"]["steps"], [STEPS, STEPS]), name
        assert {"hic15", "nij"} <= set(info["episode_summary"]["injury"]), name
        if name == "native":
            assert np.array_equal(info["episode"]["l"], [STEPS, STEPS])
        vec.close()


def sb3_final_infos(venv):
    venv.seed(0)
    venv.reset()
    actions = np.zeros((venv.num_envs, *venv.action_space.shape), np.float32)
    for _ in range(STEPS):
        _, _, dones, infos = venv.step(actions)
    assert dones.all()
    return infos


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("wrapper", ["VecMonitor", "VecNormalize", "SubprocVecEnv"])
def test_sb3_vec_envs_keep_the_summary(env_id, wrapper):
    if wrapper == "SubprocVecEnv":
        # "neckgym:<id>" imports neckgym in each worker (SB3 starts them by forkserver)
        venv = make_vec_env(f"neckgym:{env_id}", n_envs=2, vec_env_cls=SubprocVecEnv, env_kwargs=KWARGS)
    else:
        venv = neckgym.NeckVecEnv(env_id, num_envs=2, **KWARGS)
        venv = VecMonitor(venv) if wrapper == "VecMonitor" else VecNormalize(VecMonitor(venv))
    try:
        for info in sb3_final_infos(venv):
            check_summary(info["episode_summary"], env_id)
            assert info["episode"]["l"] == STEPS
            assert info["TimeLimit.truncated"] is True
    finally:
        venv.close()
