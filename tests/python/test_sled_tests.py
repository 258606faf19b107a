"""A user's sled test from a pulse alone: the example files of examples/sled_tests (written by
scripts/derive_sled_examples.py) and a one-channel pulse run through the command line,
`neckgym.rate` and `gym.make(..., scenarios=[file])`; a byte-order mark changes nothing."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import neckgym

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "sled_tests"


def rated(result: dict) -> dict:
    """A rating without the scenario's name (nor the note that quotes it)."""
    return {k: v for k, v in result.items() if k not in ("scenario", "note")}


def test_the_examples_rate_as_their_sources_and_a_pulse_alone_on_injury():
    lateral, frontal, oblique = (str(EXAMPLES / n) for n in
                                 ("lateral_with_corridor.csv", "frontal_pulse.csv", "oblique_pulse.csv"))
    kang, user, pulse, push = neckgym.rate([("kang-side", "passive"), (lateral, "passive"),
                                            (frontal, "passive"), (oblique, "passive")])
    # T1 y alone with the Kang side reference is the built-in case, number for number
    assert rated(user) == rated(kang)
    assert 0.0 < user["overall"] < 1.0 and len(user["channels"]) == 6
    for r in (pulse, push):
        assert r["overall"] is None and r["channels"] == {} and "no reference corridor" in r["note"]
        assert 0.0 < r["injury"]["injury_index"]["index"] < 10.0
    # the NBDL 15 g T1 x alone still throws the head into flexion (+y), as the full run does
    assert pulse["peaks"]["head_y_rot_deg"] > 10.0


def one_channel_pulse(directory: Path) -> Path:
    """A 12 g, 60 ms half-sine pushing T1 to +y (a struck right side), from 20 ms, at 1 ms: T1's y
    column alone."""
    t_ms = np.arange(0, 201)
    g = np.where((t_ms >= 20) & (t_ms < 80), 12.0 * np.sin(np.pi * (t_ms - 20) / 60.0), 0.0)
    pulse = directory / "my_pulse.csv"
    pulse.write_text("time_ms,t1_y_accel_g\n" + "\n".join(f"{t},{a:.6g}" for t, a in zip(t_ms, g)) + "\n")
    return pulse


@pytest.mark.parametrize("name", ["lateral_with_corridor.csv", "frontal_pulse.csv", "oblique_pulse.csv", "one channel"])
def test_each_sled_test_runs_through_the_cli_rate_and_gym_make(name, tmp_path):
    path = str(one_channel_pulse(tmp_path) if name == "one channel" else EXAMPLES / name)
    cli = subprocess.run([sys.executable, "-m", "neckgym.cli", "rate", "--scenario", path, "--controller", "reflex-step",
                          "--json"], capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0, cli.stderr
    [rating] = neckgym.rate([(path, "reflex-step")])
    # the command line and the batch rating are one simulation, number for number
    assert rated(json.loads(cli.stdout)) == rated(rating)
    assert 0.0 < rating["injury"]["injury_index"]["index"] < 10.0
    env = gym.make("neckgym/AnyDirection-v1", scenarios=[path])
    env.reset(seed=0, options={"nominal": True})
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
        assert np.isfinite(reward)
        done = terminated or truncated
    assert truncated and info["episode_summary"]["injury"]["injury_index"]["index"] > 0.0


def test_a_byte_order_mark_rates_as_the_file_without_it(tmp_path):
    text = (EXAMPLES / "oblique_pulse.csv").read_text()
    marked = tmp_path / "excel.csv"
    marked.write_text("\ufeff" + text, encoding="utf-8")
    assert marked.read_bytes()[:3] == b"\xef\xbb\xbf"
    plain, bom = neckgym.rate([(str(EXAMPLES / "oblique_pulse.csv"), "reflex-step"), (str(marked), "reflex-step")])
    assert rated(bom) == rated(plain)


def test_a_one_channel_pulse_runs_as_a_protect_episode(tmp_path):
    pulse = one_channel_pulse(tmp_path)
    env = gym.make("neckgym/Lateral7g-v2", scenarios=[str(pulse)])
    obs, info = env.reset(seed=0)
    assert info["episode_spec"]["scenario"] == str(pulse)
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape))
        assert np.isfinite(reward) and np.all(np.isfinite(obs))
    # the record's end truncates the episode (gymnasium's time limit), rated on the injury index
    assert truncated and not terminated and info["time_ms"] == pytest.approx(200.0)
    summary = info["episode_summary"]
    assert 0.0 < summary["injury"]["injury_index"]["index"] < 10.0 and summary["steps"] == 200, summary
    # the track task needs a reference: a pulse alone is refused, and says what to use
    with pytest.raises(ValueError, match='has no reference response.*use task "protect"'):
        gym.make("neckgym/Frontal15g-v0", scenarios=[str(pulse)])


def episode_terms(env_id: str, scenario: str) -> dict[str, float]:
    """Each reward term summed over one nominal zero-action episode of `scenario`."""
    env = gym.make(env_id, scenarios=[scenario], control_interval_ms=10)
    env.reset(seed=0, options={"nominal": True})
    totals: dict[str, float] = {}
    truncated = terminated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
        for k, v in info["reward_terms"].items():
            totals[k] = totals.get(k, 0.0) + v
    return totals


def test_a_users_lateral_corridor_is_the_track_reward(tmp_path):
    lateral = EXAMPLES / "lateral_with_corridor.csv"
    terms = episode_terms("neckgym/Frontal15g-v0", str(lateral))
    channels = ["head_local_y_accel_g", "head_local_z_accel_g", "head_rel_t1_x_rot_deg",
                "load_cell_fy_n", "load_cell_fz_n", "load_cell_mx_nm"]
    assert list(terms) == channels + ["rating", "effort", "termination"]
    # passive, the model leaves the 2-PMHS band (its lateral R is about 0.5): every channel pays
    assert all(terms[c] < 0.0 for c in channels), terms
    # the same test with a band wide enough to hold any response pays nothing on its channels
    lines = lateral.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("time_ms"))
    names = lines[header].split(",")
    widest = {"_g_sd": "1000", "_deg_sd": "360", "_n_sd": "1e5", "_nm_sd": "1e4"}  # each unit's bound
    wide_sd = {n: next((w for unit, w in widest.items() if n.endswith(unit)), None) for n in names}
    wide = [lines[header]] + [",".join(wide_sd[n] or c for n, c in zip(names, row.split(",")))
                              for row in lines[header + 1:]]
    (tmp_path / "wide.csv").write_text("\n".join(wide) + "\n")
    terms = episode_terms("neckgym/Frontal15g-v0", str(tmp_path / "wide.csv"))
    assert all(terms[c] == 0.0 for c in channels), terms
