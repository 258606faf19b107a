"""A short budget of the env API fuzz (studies.fuzz_env; `make fuzz` runs the long one),
and the refusals it relies on, each naming what was wrong."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import neckgym

REPO = Path(__file__).resolve().parents[2]  # the source checkout: `python -m studies.…` runs from it
TARGETS = {"config", "reset options", "action", "seed", "render size", "controller spec", "saved state", "num_envs"}


def test_random_and_malformed_inputs_never_crash_and_leave_the_env_usable(tmp_path):
    """In a child process, so that a hard crash (abort, segfault) fails this test and not the run."""
    out = tmp_path / "fuzz.json"
    run = subprocess.run([sys.executable, "-m", "studies.fuzz_env", "--cases", "2000", "--seed", "3", "--json", str(out)],
                         cwd=REPO, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    counts = json.loads(out.read_text())
    assert counts.pop("crashes") == []
    assert set(counts) == TARGETS, "every part of the API was fuzzed"
    assert sum(c["tried"] for c in counts.values()) == 2000
    for target, c in counts.items():
        assert c["tried"] == c["accepted"] + c["refused"] and c.get("crashed", 0) == 0, (target, c)
    assert all(counts[t]["refused"] > 0 for t in ("config", "reset options", "action", "controller spec")), counts


@pytest.mark.parametrize(
    "config, named",
    [
        ({"sensory_delay_ms": 1e9}, "sensory_delay_ms"),  # once aborted the interpreter allocating 24 GB
        ({"onset_jitter_ms": float("nan")}, "onset_jitter_ms"),
        ({"control_interval_ms": np.inf}, "control_interval_ms"),
        ({"effort_weight": np.float64(-1.0)}, "effort_weight"),
        ({"scenarios": [object()]}, "scenarios"),
    ],
)
def test_an_out_of_range_config_value_is_refused_naming_its_key(config, named):
    with pytest.raises(ValueError, match=named):
        neckgym.NeckEnv(**config)


@pytest.mark.parametrize(
    "options, named",
    [
        ({"onset_shift_ms": 1e9}, "onset_shift_ms"),
        ({"amplitude_scale": 1e9}, "amplitude_scale"),  # once meant a 15e9 g pulse
        ({"amplitude_scale": 0.0}, "amplitude_scale"),
        ({"sensor_noise": float("nan")}, "sensor_noise"),
        ({"scenario": "no-such-scenario"}, "scenario"),
        ({"nominal": "yes"}, "nominal"),
    ],
)
def test_an_out_of_range_reset_option_is_refused_and_the_env_goes_on(options, named):
    env = neckgym.NeckEnv(duration_ms=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=named):
        env.reset(seed=0, options=options)
    env.reset(seed=0, options={"onset_shift_ms": 5.0, "amplitude_scale": 1.2})
    env.step(np.zeros(72, np.float32))


def test_numpy_values_in_a_config_are_taken_as_numbers():
    env = neckgym.NeckEnv(duration_ms=np.int64(5), sensor_noise=np.float32(0.0))
    assert env.config["duration_ms"] == 5 and env.config["sensor_noise"] == 0.0


@pytest.mark.parametrize("size", [(8, 8), (5000, 360), (640,), "640x360", (640.5, 360), None])
def test_a_bad_render_size_is_refused_at_construction(size):
    with pytest.raises(ValueError, match="render_size"):
        neckgym.NeckEnv(render_mode="rgb_array", render_size=size)
