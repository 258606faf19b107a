"""The gymnasium env: API checks on every registered id, determinism single vs batched,
reward bookkeeping, pickling, bad input, rendering, recipes through the env."""

import copy
import math
import pickle
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import neckgym
from neckgym import recipes

IDS = sorted(neckgym.ENV_CONFIGS)
NOMINAL = {"nominal": True}


def rollout(env, seed, steps=None, policy=None, options=None):
    """Observations, rewards and the last info of one episode with a fixed action sequence."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed, options=options)
    observations, rewards = [obs], []
    while True:
        action = policy.act(env) if policy else rng.uniform(0, 1, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated or (steps and len(rewards) == steps):
            return np.array(observations), np.array(rewards), info


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env_passes_without_warnings(env_id, no_warnings):
    check_env(gym.make(env_id).unwrapped)


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env_passes_and_only_the_documented_default_warns(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(gym.make(env_id, action_scale="symmetric").unwrapped)
    assert not caught, [str(w.message) for w in caught]
    # the default [0, 1] excitation scale draws SB3's advice to use [-1, 1], and nothing else
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(gym.make(env_id).unwrapped)
    assert [("symmetric and normalized Box action space" in str(w.message)) for w in caught] == [True]


def test_same_seed_same_rollout_across_runs_and_seeds_differ():
    a = rollout(gym.make("neckgym/Frontal15g-v0"), seed=3, steps=120)
    b = rollout(gym.make("neckgym/Frontal15g-v0"), seed=3, steps=120)
    c = rollout(gym.make("neckgym/Frontal15g-v0"), seed=4, steps=120)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])


def test_single_and_batched_rollouts_are_bit_identical():
    n, steps = 3, 80
    singles = [rollout(gym.make("neckgym/Frontal15g-v0"), seed=10 + i, steps=steps) for i in range(n)]
    actions = [np.random.default_rng(10 + i).uniform(0, 1, (steps, 72)).astype(np.float32) for i in range(n)]

    vec = gym.make_vec("neckgym/Frontal15g-v0", num_envs=n, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, neckgym.NeckVectorEnv)
    obs, _ = vec.reset(seed=10)
    for k in range(steps):
        for i in range(n):
            assert np.array_equal(obs[i], singles[i][0][k]), (i, k)
        obs, rewards, *_ = vec.step(np.stack([actions[i][k] for i in range(n)]))
        assert np.array_equal(rewards, [singles[i][1][k] for i in range(n)])

    sb3 = neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=n, seed=10)
    obs = sb3.reset()
    for k in range(steps):
        assert all(np.array_equal(obs[i], singles[i][0][k]) for i in range(n))
        obs, rewards, _, _ = sb3.step(np.stack([actions[i][k] for i in range(n)]))
        assert np.array_equal(rewards, np.float32([singles[i][1][k] for i in range(n)]))


def test_each_batched_info_is_its_own_envs():
    # env i gets i out-of-range excitations, so a row given to the wrong env shows in its count
    n, steps = 3, 6
    actions = np.random.default_rng(5).uniform(0, 1, (steps, n, 72)).astype(np.float32)
    for i in range(n):
        actions[:, i, :i] = 1.5
    singles = [gym.make("neckgym/Frontal15g-v0") for _ in range(n)]
    for i, env in enumerate(singles):
        env.reset(seed=20 + i)
    sb3 = neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=n, seed=20)
    sb3.reset()
    for k in range(steps):
        _, _, _, infos = sb3.step(actions[k])
        for i, env in enumerate(singles):
            *_, info = env.step(actions[k, i])
            assert info["clipped_actions"] == infos[i]["clipped_actions"] == i
            assert info["reward_terms"] == infos[i]["reward_terms"]
            assert info["time_ms"] == infos[i]["time_ms"] == pytest.approx(k + 1)
            assert np.array_equal(info["t1_accel_m_s2"], infos[i]["t1_accel_m_s2"])


def test_reward_terms_sum_exactly_to_the_reward_and_the_episode_is_rated():
    env = gym.make("neckgym/Frontal15g-v0")
    env.reset(seed=0, options=NOMINAL)
    policy = recipes.reflex_step()
    steps = 0
    while True:
        _, reward, terminated, truncated, info = env.step(policy.act(env))
        steps += 1
        assert sum(info["reward_terms"].values()) == reward
        assert list(info["reward_terms"]) == env.unwrapped.core.term_names
        if terminated or truncated:
            break
    assert truncated and not terminated
    summary = info["episode_summary"]
    assert 0.0 < summary["iso_rating"] <= 1.0
    assert set(summary["iso_channels"]) == {
        "head_x_accel_g", "head_z_accel_g", "head_y_rot_accel_rad_s2",
        "head_y_rot_deg", "head_x_disp_mm", "head_z_disp_mm",
    }
    assert {"hic15", "nij", "ligament_worst", "rotation_percent_of_rom"} <= set(summary["injury"])
    assert set(summary["inside_corridor"]) == set(summary["iso_channels"])
    assert all(0.0 <= f <= 1.0 for f in summary["inside_corridor"].values())
    assert summary["steps"] == steps and info["episode_spec"]["scenario"].startswith("nbdl-15g-frontal")


def test_learned_and_fixed_control_share_one_path():
    # a recipe acting through the env's actions rates as the recipe simulated in Rust, to the bit
    # (that activation rates better than passive is tests/integration/calibration.rs's)
    for name, policy in [("passive", recipes.passive()), ("reflex-step", recipes.reflex_step())]:
        env = gym.make("neckgym/Frontal15g-v0")
        *_, info = rollout(env, seed=0, policy=policy, options={"nominal": True, "scenario": "nbdl-15g-frontal"})
        assert info["episode_summary"]["iso_rating"] == neckgym.rate([("nbdl-15g-frontal", name)])[0]["overall"], name


def test_pickle_and_deepcopy_preserve_the_state_mid_episode():
    env = gym.make("neckgym/Frontal15g-v0")
    rng = np.random.default_rng(0)
    env.reset(seed=5)
    for _ in range(40):
        env.step(rng.uniform(0, 1, 72).astype(np.float32))
    for twin in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        actions = np.random.default_rng(1).uniform(0, 1, (30, 72)).astype(np.float32)
        a = [twin.step(x)[:2] for x in actions]
        b = [copy.deepcopy(env).step(x)[:2] for x in actions[:1]]
        assert np.array_equal(a[0][0], b[0][0]) and a[0][1] == b[0][1]
    # the original and a copy continue identically over many steps
    twin = pickle.loads(pickle.dumps(env))
    for x in np.random.default_rng(2).uniform(0, 1, (50, 72)).astype(np.float32):
        o1, r1, *_ = env.step(x)
        o2, r2, *_ = twin.step(x)
        assert np.array_equal(o1, o2) and r1 == r2


def test_batched_envs_pickle():
    vec = neckgym.NeckVectorEnv(num_envs=2)
    vec.reset(seed=1)
    vec.step(np.full((2, 72), 0.3, np.float32))
    twin = pickle.loads(pickle.dumps(vec))
    x = np.full((2, 72), 0.7, np.float32)
    assert np.array_equal(vec.step(x)[0], twin.step(x)[0])
    sb3 = neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=2, seed=1)
    sb3.reset()
    sb3.step(np.full((2, 72), 0.3, np.float32))
    twin = pickle.loads(pickle.dumps(sb3))
    assert np.array_equal(sb3.step(x)[0], twin.step(x)[0])


def test_bad_actions_raise_value_errors_naming_the_problem_and_clipping_is_counted():
    env = gym.make("neckgym/Frontal15g-v0")
    env.reset(seed=0)
    a = np.full(72, 0.5, np.float32)
    a[7] = np.nan
    with pytest.raises(ValueError, match="component 7 .* nan: actions must be finite"):
        env.step(a)
    a[7] = np.inf
    with pytest.raises(ValueError, match="must be finite"):
        env.step(a)
    with pytest.raises(ValueError, match=r"shape \(1, 72\) \(or \(72,\)\), got \(71,\)"):
        env.step(np.zeros(71, np.float32))
    with pytest.raises(ValueError, match="numeric"):
        env.step("up")
    a[7] = 1.5
    a[0] = -3
    *_, info = env.step(a)
    assert info["clipped_actions"] == 2
    vec = neckgym.NeckVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 72\)"):
        vec.step(np.zeros((3, 72)))


def test_bad_config_options_and_render_mode_list_the_allowed_values():
    with pytest.raises(ValueError, match="sensory_delay_ms"):
        gym.make("neckgym/Frontal15g-v0", sensory_dealy_ms=10)
    with pytest.raises(ValueError, match="`track` or `protect`"):
        gym.make("neckgym/Frontal15g-v0", task="win")
    with pytest.raises(ValueError, match="has no reference response"):
        gym.make("neckgym/Frontal15g-v0", scenarios=["rear-4.5g"])
    with pytest.raises(ValueError, match="render_mode must be one of"):
        neckgym.NeckEnv(render_mode="human")
    env = gym.make("neckgym/Frontal15g-v0")
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['onset'\]; allowed"):
        env.reset(options={"onset": 3})
    with pytest.raises(ValueError, match="unknown scenario"):
        env.reset(options={"scenario": "moon-landing"})
    for missing_model in (lambda p: neckgym.NeckEnv(model_path=p), lambda p: neckgym.rate([("rear-4.5g", "passive")], model_path=p),
                          lambda p: neckgym.rollout(None, ["rear-4.5g"], np.zeros((1, 5, 72), np.float32), model_path=p)):
        with pytest.raises(ValueError, match="model_path: no such file"):
            missing_model("/nonexistent/model.json")


def test_a_failing_simulation_ends_the_episode_cleanly(tmp_path):
    import json

    model = json.loads((Path(__file__).parents[2] / "src/model/default_model.json").read_text())
    model["integrator"], model["timestep_s"] = "explicit", 1e-3  # far past the explicit step's stability limit
    path = tmp_path / "unstable.json"
    path.write_text(json.dumps(model))
    env = neckgym.NeckEnv(model_path=str(path))
    obs, _ = env.reset(seed=0, options=NOMINAL)
    policy = recipes.reflex_step()
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(env))
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
        if terminated or truncated:
            break
    assert terminated and "simulation" in info["failure"]
    with pytest.raises(ValueError, match="reset"):
        env.step(np.zeros(72, np.float32))


def test_next_step_autoreset_and_sb3_same_step_reset():
    vec = neckgym.NeckVectorEnv(num_envs=2, duration_ms=60)
    vec.reset(seed=0)
    x = np.zeros((2, 72), np.float32)
    for _ in range(59):
        _, _, term, trunc, _ = vec.step(x)
        assert not (term | trunc).any()
    _, _, term, trunc, info = vec.step(x)
    assert trunc.all() and not term.any() and info["_episode_summary"].all()
    assert (info["episode_summary"]["iso_rating"] > 0).all()
    obs, rewards, term, trunc, info = vec.step(x)  # NEXT_STEP: this call resets
    assert (rewards == 0).all() and not (term | trunc).any() and info["episode_start"].all()
    assert np.array_equal(info["time_ms"], [0.0, 0.0])

    sb3 = neckgym.NeckVecEnv(num_envs=2, duration_ms=60, seed=0)
    sb3.reset()
    for _ in range(59):
        _, _, dones, _ = sb3.step(x)
        assert not dones.any()
    obs, _, dones, infos = sb3.step(x)
    assert dones.all()
    for i in range(2):
        assert infos[i]["TimeLimit.truncated"] is True
        assert infos[i]["time_ms"] == pytest.approx(60.0), "the info describes the final step, not the reset"
        assert infos[i]["terminal_observation"].shape == (297,)
        assert infos[i]["episode_summary"]["iso_rating"] is not None
        assert not np.array_equal(infos[i]["terminal_observation"], obs[i])


def test_action_groups_and_scales():
    for groups, size in [("muscles", 72), ("pairs", 36), ("groups", 20), ("symmetric-groups", 10)]:
        env = gym.make("neckgym/Frontal15g-v0", action_groups=groups, action_scale="symmetric")
        assert env.action_space.shape == (size,)
        assert env.action_space.low.min() == -1 and env.action_space.high.max() == 1
        env.reset(seed=0, options=NOMINAL)
        env.step(recipes.reflex_step().act(env))


def test_a_residual_env_at_zero_correction_is_its_recipe_and_recipes_refuse_it():
    """The zero correction of a residual env (10 ms decisions) rates exactly as its recipe does
    through the plain env (1 ms), and the responses record the recipe's excitations."""
    options = {"nominal": True, "scenario": "nbdl-15g-frontal-1636"}
    plain = gym.make("neckgym/Frontal15g-v0")
    *_, recipe_info = rollout(plain, seed=0, policy=recipes.Recipe("onset-and-hold"), options=options)
    env = gym.make("neckgym/Frontal15g-v0", action_scale="symmetric", action_groups="symmetric-groups",
                   control_interval_ms=10, baseline_recipe="onset-and-hold")
    assert env.action_space.shape == (10,) and env.action_space.low.min() == -1
    env.reset(seed=0, options=options)
    while True:
        *_, terminated, truncated, info = env.step(np.zeros(10, np.float32))
        if terminated or truncated:
            break
    assert info["episode_summary"]["iso_rating"] == recipe_info["episode_summary"]["iso_rating"]
    columns, table = env.unwrapped.core.responses(0)
    u = table[:, columns.index("muscle_splen_cap_sklc6_excitation")]
    t = table[:, columns.index("time_ms")]
    # on over (74, 174] ms: the recipe switches at 74 ms even though decisions fall every 10 ms
    assert np.array_equal(u, ((t > 74.5) & (t < 174.5)).astype(float))
    with pytest.raises(ValueError, match="baseline_recipe"):
        recipes.Recipe("passive").act(env)


def test_render_modes():
    env = gym.make("neckgym/Frontal15g-v0", render_mode="rgb_array", render_size=(320, 180))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (180, 320, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3, "a picture, not a blank"
    text_env = gym.make("neckgym/Frontal15g-v0", render_mode="ansi")
    text_env.reset(seed=0)
    assert "head flexion rel T1" in text_env.render()


def test_sb3_learns_on_the_batched_env_with_vecnormalize():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=2, seed=0, action_scale="symmetric"))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=64)
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2, 72)


def test_write_model_gives_an_explicit_env_that_the_implicit_default_tracks(tmp_path):
    """The embedded model's 0.5 ms implicit step follows the explicit step (0.05 ms, what
    write_model gives it): the same constant excitation gives an episode return within 2 %;
    and a written implicit model's rollout is bit-identical single and batched."""
    path = neckgym.write_model(tmp_path / "implicit.json", integrator="implicit")
    returns = {}
    for name, model_path in [("explicit", neckgym.write_model(tmp_path / "explicit.json", integrator="explicit")),
                             ("implicit", None)]:
        env = gym.make("neckgym/Frontal15g-v0", model_path=model_path)
        env.reset(seed=3, options=NOMINAL)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, _ = env.step(np.full(72, 0.3, np.float32))
            total, done = total + reward, terminated or truncated
        returns[name] = total
    assert returns["implicit"] == pytest.approx(returns["explicit"], rel=0.02), returns

    single, _, _ = rollout(gym.make("neckgym/Frontal15g-v0", model_path=path), seed=5, steps=50)
    batch = neckgym.NeckVecEnv("neckgym/Frontal15g-v0", num_envs=2, seed=5, model_path=path)
    first = batch.reset()
    rng = np.random.default_rng(5)
    observations = [first[0]]
    for _ in range(50):
        action = rng.uniform(0, 1, 72).astype(np.float32)
        obs, _, _, _ = batch.step(np.stack([action, action]))
        observations.append(obs[0])
    np.testing.assert_array_equal(np.array(observations), single)


def test_write_model_refuses_a_bad_integrator_or_step(tmp_path):
    with pytest.raises(ValueError, match="integrator"):
        neckgym.write_model(tmp_path / "m.json", integrator="rk4")
    with pytest.raises(ValueError, match="timestep_s"):
        neckgym.write_model(tmp_path / "m.json", integrator="implicit", timestep_s=3e-4)
    assert not (tmp_path / "m.json").exists()


BAD_CONFIGS = [  # (kwargs, the field the error names, what it says)
    ({"control_interval_ms": -1}, "control_interval_ms", "must lie in [1, 100] ms"),
    ({"control_interval_ms": "fast"}, "control_interval_ms", "expected a number"),
    ({"task": 3}, "task", "expected the name of a choice"),
    ({"sensor_noise": float("nan")}, "sensor_noise", "must be a finite number"),
    ({"scenarios": "nbdl-15g-frontal"}, "scenarios", "expected a sequence"),
    ({"observe_only": [1, 2]}, "observe_only[0]", "expected a string"),
    ({"effort_budget": 2}, "effort_budget", "must lie in [0, 1]"),
    ({"gravity": "yes"}, "gravity", "expected a boolean"),
    ({"duration_ms": [1]}, "duration_ms", "expected a number"),
    ({"scenario_weights": [float("inf")] * 5}, "scenario_weights[0]", "must be a finite number, got inf"),
]
BAD_RESET_OPTIONS = [
    ({"onset_shift_ms": float("nan")}, "onset_shift_ms", "must be a finite number"),
    ({"onset_shift_ms": "x"}, "onset_shift_ms", "expected a number"),
    ({"onset_shift_ms": 500}, "onset_shift_ms", "must lie in [0, 100] ms"),
    ({"amplitude_scale": 5}, "amplitude_scale", "must lie in (0, 3]"),
    ({"amplitude_scale": 0}, "amplitude_scale", "must lie in (0, 3]"),
    ({"nominal": "yes"}, "nominal", "expected a boolean"),
    ({"sensor_noise": -1}, "sensor_noise", "must lie in [0, 1]"),
    ({"sensor_noise": float("inf")}, "sensor_noise", "must be a finite number"),
    ({"scenario": 3}, "scenario", "expected a string"),
    ({"seed": 1}, "['seed']", "allowed"),
]


@pytest.mark.parametrize("kwargs, field, says", BAD_CONFIGS)
def test_a_bad_config_value_names_its_field_and_bound_not_a_json_position(kwargs, field, says):
    with pytest.raises(ValueError) as e:
        gym.make("neckgym/Frontal15g-v0", **kwargs)
    message = str(e.value)
    assert f"{field}:" in message and says in message, message
    assert " at line " not in message and "JSON" not in message, message


@pytest.mark.parametrize("options, field, says", BAD_RESET_OPTIONS)
def test_a_bad_reset_option_names_its_field_and_bound_not_a_json_position(options, field, says):
    env = gym.make("neckgym/Frontal15g-v0")
    with pytest.raises(ValueError) as e:
        env.reset(seed=0, options=options)
    message = str(e.value)
    assert field in message and says in message, message
    assert " at line " not in message and "JSON" not in message, message
    env.reset(seed=0)  # the env is still usable
