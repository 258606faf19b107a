"""Rendering: rgb_array frames have the requested shape and dtype and change over an episode,
the caption band changes with the time, render_fps counts simulated time, RecordVideo writes
a video, and neckgym.training.record_episode writes a GIF and a frame grid with clear errors."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import neckgym

ROOT = Path(__file__).parents[2]
SIZE = (320, 180)
# the caption's two text lines at 180 px high (1× text, 11 px lines): above the views
CAPTION_ROWS = slice(0, 24)


def rollout_frames(**config):
    """Frames at reset and after every step of a short passive 15 g episode (100 ms)."""
    env = neckgym.NeckEnv(render_mode="rgb_array", render_size=SIZE, scenarios=["nbdl-15g-frontal"], duration_ms=100, **config)
    env.reset(seed=0, options={"scenario": "nbdl-15g-frontal", "nominal": True})
    frames = [env.render()]
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    while True:
        *_, terminated, truncated, _ = env.step(zero)
        frames.append(env.render())
        if terminated or truncated:
            return frames


def test_frames_have_the_requested_shape_and_change_over_the_episode():
    frames = rollout_frames()
    assert len(frames) == 101
    for f in frames[::25]:
        assert f.shape == (SIZE[1], SIZE[0], 3) and f.dtype == np.uint8
    views = [f[CAPTION_ROWS.stop :] for f in frames]
    # the head moves and the lab grid sweeps by: the pictures below the caption differ
    assert not np.array_equal(views[0], views[-1])
    assert len({v.tobytes() for v in views[::10]}) == len(views[::10])


def test_the_caption_shows_the_time_changing():
    frames = rollout_frames()
    # the time field "t   0.0 ms" is the first ~10 characters of the first line (6 px each)
    time_field = (slice(0, 12), slice(0, 66))
    first, later = frames[0][time_field], frames[37][time_field]
    assert (first < 100).any(), "dark caption text is drawn"
    assert not np.array_equal(first, later)
    assert not np.array_equal(frames[37][time_field], frames[38][time_field])


def test_render_fps_plays_every_step_in_twenty_fold_slow_motion():
    assert neckgym.NeckEnv(render_mode="rgb_array").metadata["render_fps"] == 50
    coarse = neckgym.NeckEnv(render_mode="rgb_array", control_interval_ms=5)
    assert coarse.metadata["render_fps"] == 10
    assert type(coarse).metadata["render_fps"] == 50, "the class default is not overwritten"
    vector = neckgym.NeckVectorEnv(2, render_mode="rgb_array", control_interval_ms=2)
    assert vector.metadata["render_fps"] == 25
    vector.reset(seed=0)
    assert [f.shape for f in vector.render()] == [(360, 640, 3)] * 2


@pytest.mark.skipif(importlib.util.find_spec("moviepy") is None, reason="RecordVideo needs moviepy (pip install moviepy)")
def test_record_video_writes_an_mp4(tmp_path):
    from gymnasium.wrappers import RecordVideo

    env = neckgym.NeckEnv(render_mode="rgb_array", render_size=SIZE, duration_ms=40, control_interval_ms=2, sensory_delay_ms=20)
    # at the env's own render_fps (25: 20× slow motion at 2 ms steps)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda episode: True)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(zero)
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def run_script(*args):
    return subprocess.run([sys.executable, "-m", "neckgym.training.record_episode", *args, "--no-progress"],
                          capture_output=True, text=True, cwd=ROOT)


def test_record_episode_writes_a_gif_and_a_grid(tmp_path):
    from PIL import Image

    gif = tmp_path / "reflex.gif"
    done = run_script("--controller", "reflex-step", "--scenario", "rear-4.5g", "--frame-ms", "20", "--size", "160x90", "--out", str(gif))
    assert done.returncode == 0, done.stderr
    with Image.open(gif) as image:
        # rear-4.5g lasts 300 ms: frames at 0, 20, ..., 300 ms
        assert image.n_frames == 16 and image.size == (160, 90)
        assert image.info["duration"] == 50
    png = tmp_path / "grid.png"
    done = run_script("--controller", "passive", "--grid", "0,50,100", "--columns", "3", "--size", "160x90", "--out", str(png))
    assert done.returncode == 0, done.stderr
    with Image.open(png) as image:
        assert image.size == (3 * 160 + 2 * 4, 90)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--controller", "reflex-step", "--grid", "0,abc"], "'abc' is not a time in ms"),
        (["--controller", "reflex-step", "--grid", "0,5000"], "no frame at 5000 ms"),
        (["--controller", "reflex-step", "--scenario", "nowhere-9g"], "unknown scenario"),
        (["--controller", "no-such-recipe"], "no-such-recipe"),
        (["--policy", "missing/best_model.zip"], "policy file not found"),
        (["--controller", "passive", "--grid", "0", "--out", "x.gif"], "written as .png"),
    ],
)
def test_record_episode_refuses_bad_arguments_clearly(args, message):
    done = run_script(*args)
    assert done.returncode == 2 and message in done.stderr, done.stderr


def test_record_episode_needs_exactly_one_source():
    done = run_script("--policy", "a.zip", "--controller", "passive")
    assert done.returncode == 2 and "not allowed with" in done.stderr


def test_record_episode_plays_a_trained_policy_with_its_vecnormalize_stats(copy_tiny_run, tmp_path):
    """A tiny PPO run saved as neckgym.training.train saves one; the GIF lands beside the policy by default."""
    from PIL import Image

    run = copy_tiny_run(tmp_path)
    done = run_script("--policy", str(run / "best_model.zip"), "--frame-ms", "50", "--size", "160x90")
    assert done.returncode == 0, done.stderr
    with Image.open(run / "policy_nbdl-15g-frontal.gif") as image:
        assert image.n_frames >= 6
    (run / "vecnormalize_best.pkl").unlink()
    done = run_script("--policy", str(run / "best_model.zip"))
    assert done.returncode == 2 and "no VecNormalize stats" in done.stderr
