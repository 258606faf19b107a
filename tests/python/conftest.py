"""Fixtures shared by the Python tests; the expensive ones are made once per session."""

import json
import multiprocessing
import os
import shutil
import warnings

import pytest

# the tests' torch networks are tiny: intra-op threads only contend with the env's rayon pool
# (and with anything else on a small machine). Set before torch is first imported; the
# training and evaluation subprocesses inherit it.
os.environ.setdefault("OMP_NUM_THREADS", "1")
# SB3's SubprocVecEnv starts its workers by forkserver: fork them from a server that imported
# SB3's worker (and torch) once, instead of importing it anew in each. Each worker still imports
# neckgym itself, from the "neckgym:" prefix of the env id.
multiprocessing.set_forkserver_preload(["stable_baselines3.common.vec_env.subproc_vec_env"])

TINY_RUN_ENV_ID = "neckgym/Frontal15g-v0"
TINY_RUN_ENV_KWARGS = {"action_scale": "symmetric", "action_groups": "symmetric-groups"}


def pytest_addoption(parser):
    parser.addoption("--zero-action-policies", action="store_true",
                     help="test_learned_policies: rate each kept policy's zero action (its recipe) in its place, to show "
                          "that its learning claims fail for a policy that learned nothing (with --runxfail for the "
                          "known-failing ones)")


def pytest_configure(config):
    # `make test` runs the tests on two pytest-xdist workers (--dist loadgroup): the tests of one
    # group run on one worker, one after the other
    config.addinivalue_line("markers", "xdist_group(name): run on the same xdist worker as the group's other tests")
    # an open target: a strict xfail while unmet, run by `make targets` with its xfail lifted
    config.addinivalue_line("markers", "target: an open target, xfail(strict=True) until it is met (make targets)")


@pytest.fixture
def no_warnings():
    """Fail on any warning raised inside the block."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield caught
    assert not caught, [str(w.message) for w in caught]


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A tiny training run laid out as neckgym.training.train lays one out: PPO for 256 steps on
    the batched env under VecNormalize (best_model.zip, vecnormalize_best.pkl, run.json). Tests
    that write beside the policy take a copy (`copy_tiny_run`)."""
    import neckgym
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    run = tmp_path_factory.mktemp("tiny_run")
    venv = VecNormalize(neckgym.NeckVecEnv(TINY_RUN_ENV_ID, num_envs=2, seed=0, **TINY_RUN_ENV_KWARGS))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=256)
    model.save(run / "best_model.zip")
    venv.save(run / "vecnormalize_best.pkl")
    meta = {"algo": "ppo", "env_id": TINY_RUN_ENV_ID, "env_kwargs": TINY_RUN_ENV_KWARGS, "seed": 0, "config": {},
            "versions": {}, "git_revision": "test"}
    (run / "run.json").write_text(json.dumps(meta))
    return run


@pytest.fixture(scope="session")
def copy_tiny_run(tiny_run):
    """Copies the tiny run's files into a directory and returns it: for a test that writes beside
    the policy, or changes its files."""

    def copy(into):
        into.mkdir(parents=True, exist_ok=True)
        for name in ("best_model.zip", "vecnormalize_best.pkl", "run.json"):
            shutil.copy(tiny_run / name, into / name)
        return into

    return copy
