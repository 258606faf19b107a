"""studies.integrator_accuracy's one-body picture of the muscles' filter mode
(docs/integrator.md, "Why the step stays at 0.5 ms"), and its refusals of bad arguments."""

import math

import pytest

from studies import integrator_accuracy as study


def test_the_exact_filter_mode_is_the_maxwell_element_on_a_mass():
    # with no spring, m·s² + c·s/(τ·s + 1) = 0 leaves m·τ·s² + m·s + c = 0: the mode rings at
    # √(4·m·τ·c − m²)/(2·m·τ) rad/s and decays at 1/(2τ), whatever c
    for m, c, tau in [(4.0, 5e3, 2e-3), (0.2, 2e4, 2e-3), (4.0, 8e4, 8e-3)]:
        frequency_hz, decay_per_s = study.filter_mode(m, c, tau, 0.0)
        omega = math.sqrt(4 * m * tau * c - m * m) / (2 * m * tau)
        assert frequency_hz == pytest.approx(omega / (2 * math.pi), rel=1e-9)
        assert decay_per_s == pytest.approx(1 / (2 * tau), rel=1e-9)


def test_the_shipped_step_takes_the_mode_to_second_order():
    # the frequency error shrinks about 4x per halving of the step, and the 1 ms step is off by
    # about 4x the 0.5 ms step's (the table of docs/integrator.md)
    m, c, tau, k = 4.0, 5e3, 2e-3, 2e3
    exact, _ = study.filter_mode(m, c, tau, k)
    error = {h: exact - study.filter_mode(m, c, tau, k, h)[0] for h in (2.5e-4, 5e-4, 1e-3)}
    assert all(e > 0 for e in error.values()), error  # the step lags the mode
    assert 3.5 < error[5e-4] / error[2.5e-4] < 4.5, error
    assert 3.0 < error[1e-3] / error[5e-4] < 4.5, error
    assert error[1e-3] / exact > 0.03  # the 1 ms step's 4 % at 119 Hz


@pytest.mark.parametrize("argv", [["--steps-ms", "0"], ["--steps-ms", "2"], ["--filter-ms", "0.01"],
                                  ["--filter-ms", "2", "100"]])
def test_out_of_range_arguments_are_refused_before_any_run(argv, monkeypatch, capsys):
    monkeypatch.setattr("sys.argv", ["integrator_accuracy", *argv])
    with pytest.raises(SystemExit) as exit:
        study.main()
    assert exit.value.code == 2
    assert "must be" in capsys.readouterr().err
