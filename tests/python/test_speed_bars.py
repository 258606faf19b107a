"""studies.speed_bars' report: each bar's verdict from the measurements, the best round
counting, and bad arguments refused before anything runs."""

import pytest

from studies import speed_bars


def a_round(physics_s=5e-3, reflex_s=7e-3, mujoco_s=4e-3, cli_s=12e-3, env=30.0, rate=60.0, rollout=45.0,
            all_muscles_s=10e-3, env_step_s=10.5e-3, ours_rolled=50.0):
    return {
        "physics_only": physics_s,
        "with_responses_1ms_reflex-step": reflex_s,
        "implicit_1ms_physics_only": physics_s / 2,
        "with_responses_1ms_all_muscles": all_muscles_s,
        "env": env_step_s,
        "mujoco": {"impact_5ms_s": mujoco_s, "rollout_sim_s_per_s": rollout, "pulse_impact_s": 8 * mujoco_s,
                   "pulse_rollout_sim_s_per_s": rollout / 8, "pulse_sensor_channels": 176},
        "cli": cli_s,
        "batched": {"NeckVecEnv": env, "rate": rate, "rollout": ours_rolled},
    }


def verdicts(text: str) -> dict[str, str]:
    """The verdict column by row name, for the rows that carry one."""
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 5 and cells[4] in ("met", "**not met**"):
            out[cells[0]] = cells[4]
    return out


def test_each_bar_is_judged_on_its_threshold():
    slow = verdicts(speed_bars.report([a_round(reflex_s=9e-3)], "test machine"))
    assert slow["reflex-step physics and responses over MuJoCo"] == "**not met**"  # 9 ms > 2 × 4 ms
    assert slow["CLI over its physics and responses"] == "met"  # 12 ms ≤ 2 × 9 ms
    assert slow["`NeckVecEnv` over `mujoco.rollout`"] == "met"  # 30 ≥ 0.5 × 45 s/s
    assert slow["env over the same physics and responses"] == "met"  # 10.5 ms ≤ 1.1 × 10 ms
    assert slow["`neckgym.rollout` over `mujoco.rollout`"] == "met"  # 50 ≥ 45 s/s
    assert len(slow) == 5  # no absolute-time bar, none against SyncVectorEnv, none on the pulse workload
    short = verdicts(speed_bars.report([a_round(env=20.0, ours_rolled=40.0)], "test machine"))
    assert short["`neckgym.rollout` over `mujoco.rollout`"] == "**not met**"  # 40 < 45 s/s
    assert short["`NeckVecEnv` over `mujoco.rollout`"] == "**not met**"  # 20 < 0.5 × 45 s/s
    fast = verdicts(speed_bars.report([a_round(1.5e-3, 1.9e-3, 2e-3, 3.9e-3, 90.0, 120.0, 45.0)], "test machine"))
    assert fast["reflex-step physics and responses over MuJoCo"] == "met"  # 1.9 ms ≤ 2 × 2 ms
    assert fast["CLI over its physics and responses"] == "**not met**"  # 3.9 ms > 2 × 1.9 ms
    heavy_env = verdicts(speed_bars.report([a_round(env_step_s=11.5e-3)], "test machine"))
    assert heavy_env["env over the same physics and responses"] == "**not met**"  # 11.5 > 11 ms


def test_the_best_round_counts_and_every_round_is_shown():
    # a loaded round only adds time: the bar takes the faster round's 3.6 ms
    text = speed_bars.report([a_round(reflex_s=9e-3, env=20.0), a_round(reflex_s=3.6e-3, env=50.0)], "test machine")
    assert verdicts(text)["reflex-step physics and responses over MuJoCo"] == "met"  # 3.6 ms ≤ 2 × 4 ms
    assert verdicts(text)["`NeckVecEnv` over `mujoco.rollout`"] == "met"  # 50 ≥ 0.5 × 45 s/s
    assert "9.00 ms / 3.60 ms" in text and "20.0 s/s / 50.0 s/s" in text
    assert "2 interleaved rounds" in text


def test_the_pulse_workload_is_set_beside():
    # the peer under the T1 pulse with its sensors takes 8x its own workload here: 32 ms a run
    text = speed_bars.report([a_round()], "test machine")
    assert "176 sensor channels" in text
    assert "| reflex-step physics and responses over MuJoCo under the pulse | 0.22x |" in text  # 7 / 32 ms
    assert "| `neckgym.rollout` over `mujoco.rollout` under the pulse | 8.89x |" in text  # 50 / 5.625 s/s


def test_a_missing_mujoco_is_said_not_judged():
    r = a_round()
    r["mujoco"] = None
    text = speed_bars.report([r], "test machine")
    assert "not measured" in text
    assert set(verdicts(text)) == {"CLI over its physics and responses", "env over the same physics and responses"}


@pytest.mark.parametrize("argv", [["--rounds", "0"], ["--rounds", "11"], ["--cli-runs", "0"], ["--bench-seconds", "-1"],
                                  ["--batch-seconds", "0"]])
def test_out_of_range_arguments_are_refused_before_any_run(argv, capsys):
    with pytest.raises(SystemExit) as exit:
        speed_bars.main(argv)
    assert exit.value.code == 2
    assert "must be" in capsys.readouterr().err
