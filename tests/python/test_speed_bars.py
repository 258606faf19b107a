"""neckgym.studies.speed_bars' report: each bar's verdict from the measurements, the best round
counting, and bad arguments refused before anything runs."""

import pytest

from neckgym.studies import speed_bars


def a_round(physics_s=5e-3, reflex_s=7e-3, mujoco_s=4e-3, cli_s=12e-3, batched=30_000.0, sync=8_000.0):
    return {
        "physics_only": physics_s,
        "with_responses_1ms_reflex-step": reflex_s,
        "implicit_1ms_physics_only": physics_s / 2,
        "mujoco_5ms": mujoco_s,
        "cli": cli_s,
        "env": {
            "NeckVecEnv_1": batched / 3,
            "NeckVecEnv_64": batched,
            "SyncVectorEnv_64": sync,
            "explicit_NeckVecEnv_1": batched / 9,
            "explicit_NeckVecEnv_64": batched / 6,
        },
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
    slow = verdicts(speed_bars.report([a_round()], "test machine"))
    assert slow["physics, passive, 0.5 ms (`physics_only`)"] == "**not met**"  # 5 ms > 2 ms
    assert slow["`physics_only` over MuJoCo"] == "**not met**"  # 5 ms > 4 ms
    assert slow["CLI over its physics and responses"] == "met"  # 12 ms ≤ 2 × 7 ms
    assert slow["NeckVecEnv over SyncVectorEnv, N = 64"] == "**not met**"  # 3.75x < 5x
    assert slow["NeckVecEnv over the explicit step, N = 64"] == "met"  # 6x ≥ 5x
    fast = verdicts(speed_bars.report([a_round(1.5e-3, 1.9e-3, 2e-3, 3.9e-3, 45_000.0, 8_000.0)], "test machine"))
    assert fast["physics, passive, 0.5 ms (`physics_only`)"] == "met"
    assert fast["physics and 1 ms responses, reflex-step, 0.5 ms"] == "met"
    assert fast["`physics_only` over MuJoCo"] == "met"
    assert fast["CLI over its physics and responses"] == "**not met**"  # 3.9 ms > 2 × 1.9 ms
    assert fast["NeckVecEnv over SyncVectorEnv, N = 64"] == "met"  # 5.6x


def test_the_best_round_counts_and_every_round_is_shown():
    # a loaded round only adds time: the bar takes the faster round's 1.8 ms
    text = speed_bars.report([a_round(physics_s=9e-3), a_round(physics_s=1.8e-3)], "test machine")
    assert verdicts(text)["physics, passive, 0.5 ms (`physics_only`)"] == "met"
    assert "9.00 ms / 1.80 ms" in text
    assert "2 interleaved rounds" in text


def test_a_missing_mujoco_is_said_not_judged():
    r = a_round()
    r["mujoco_5ms"] = None
    text = speed_bars.report([r], "test machine")
    assert "not measured" in text
    assert "`physics_only` over MuJoCo" not in verdicts(text)


@pytest.mark.parametrize("argv", [["--rounds", "0"], ["--rounds", "11"], ["--cli-runs", "0"], ["--bench-seconds", "-1"]])
def test_out_of_range_arguments_are_refused_before_any_run(argv, capsys):
    with pytest.raises(SystemExit) as exit:
        speed_bars.main(argv)
    assert exit.value.code == 2
    assert "must be" in capsys.readouterr().err
