#!/usr/bin/env python3
"""Generate the ISO/TS 18571 parity fixture for neckgym's Rust rating.

Builds deterministic signal pairs (reference, model) of the kinds neckgym rates:
half-sine, haversine, Gaussian and triangular pulses, damped oscillations,
biphasic pulses, sines and ramp-to-plateau curves, sampled every 1 ms (about
300 samples, plus a few other lengths to exercise the window rounding).  The
models are time-shifted (+-2 %, +-10 %, +-25 % of the interval), scaled (0.5,
0.9, 1.1, 2, 3), offset, noisy (numpy default_rng with fixed seeds), reshaped,
inverted, all-negative or nearly constant versions of the references.

Every input value is rounded to 6 significant digits first; the reference
scores Z (corridor), EP (phase), EM (magnitude), ES (slope) and R (overall) are
then computed FROM THE ROUNDED values with the open reference implementation
objective-rating-metrics 1.3 (VSI TU Graz, PyPI), class
objective_rating_metrics.rating.ISO18571 with its default ISO/TS 18571
parameters, unrounded (ndigits=-1).  The result is written to
    tests/fixtures/iso18571_parity.json
one signal pair per line.  tests/integration/iso18571_parity.rs checks the Rust port
against it.

Rerun (numpy comes with the package):
    python3 -m venv /tmp/isovenv
    /tmp/isovenv/bin/pip install objective-rating-metrics==1.3
    /tmp/isovenv/bin/python scripts/make_iso18571_fixtures.py [OUTPUT_JSON]
"""
import json
import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
from objective_rating_metrics.rating import ISO18571

REPO = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO / "tests" / "fixtures" / "iso18571_parity.json"
PACKAGE = "objective-rating-metrics"
STEP_S = 0.001
N = 300


def t_ms(n=N):
    """Sample times in ms: 0, 1, ..., n-1."""
    return np.arange(n, dtype=float)


def half_sine(t, start, dur, peak):
    """Half-sine pulse of `peak` from `start` lasting `dur` (ms), zero elsewhere."""
    x = np.clip((t - start) / dur, 0.0, 1.0)
    return np.where(x < 1.0, peak * np.sin(np.pi * x), 0.0)  # sin(pi) is 1.2e-16, not 0


def haversine(t, start, dur, peak):
    """Haversine (1 - cos) pulse of `peak` from `start` lasting `dur` (ms)."""
    x = np.clip((t - start) / dur, 0.0, 1.0)
    return peak * 0.5 * (1.0 - np.cos(2.0 * np.pi * x))


def gaussian(t, centre, sigma, peak):
    """Gaussian pulse of `peak` at `centre` with SD `sigma` (ms)."""
    return peak * np.exp(-0.5 * ((t - centre) / sigma) ** 2)


def triangle(t, start, rise, fall, peak):
    """Triangle pulse: linear rise over `rise` ms from `start`, linear fall over `fall` ms."""
    up = np.clip((t - start) / rise, 0.0, 1.0)
    down = np.clip((t - start - rise) / fall, 0.0, 1.0)
    return peak * (up - down)


def damped(t, start, freq_hz, tau_ms, amp):
    """Damped sine from `start`: amp * exp(-(t-start)/tau) * sin(2 pi f (t-start)), zero before."""
    s = np.maximum(t - start, 0.0)
    return amp * np.exp(-s / tau_ms) * np.sin(2.0 * np.pi * freq_hz * s / 1000.0)


def ramp_plateau(t, start, rise, level):
    """Smooth-cornered ramp from 0 at `start` to `level` after `rise` ms, then a plateau."""
    x = np.clip((t - start) / rise, 0.0, 1.0)
    return level * x * x * (3.0 - 2.0 * x)


def biphasic(t, start, dur, peak):
    """One full sine period over `dur` ms from `start`: a positive then a negative lobe."""
    x = np.clip((t - start) / dur, 0.0, 1.0)
    return np.where(x < 1.0, peak * np.sin(2.0 * np.pi * x), 0.0)


def shifted(f, samples, **kw):
    """Signal `f` delayed by `samples` ms (negative: advanced): shifts its `start`/`centre`."""
    key = "centre" if "centre" in kw else "start"
    kw = dict(kw)
    kw[key] = kw[key] + samples
    return lambda t: f(t, **kw)


def noise(n, sd, seed):
    """Gaussian white noise of standard deviation `sd` from a fixed seed."""
    return np.random.default_rng(seed).normal(0.0, sd, n)


def pairs():
    """The (name, reference, model) signal pairs, unrounded."""
    t = t_ms()
    hs = dict(start=40.0, dur=100.0, peak=15.0)  # a T1-like 15 g half-sine
    ref_hs = half_sine(t, **hs)
    g = dict(centre=120.0, sigma=25.0, peak=-40.0)  # a head-angle-like pulse
    ref_g = gaussian(t, **g)
    ref_d = damped(t, 30.0, 12.0, 80.0, 1200.0)  # head angular acceleration ringing
    out = [
        ("half-sine identical", ref_hs, ref_hs.copy()),
        ("half-sine shift +2%", ref_hs, shifted(half_sine, 6, **hs)(t)),
        ("half-sine shift -2%", ref_hs, shifted(half_sine, -6, **hs)(t)),
        ("half-sine shift +10%", ref_hs, shifted(half_sine, 30, **hs)(t)),
        ("half-sine shift -10%", ref_hs, shifted(half_sine, -30, **hs)(t)),
        ("half-sine shift +25%", ref_hs, shifted(half_sine, 75, **hs)(t)),
        ("half-sine shift -25%", half_sine(t, 115.0, 100.0, 15.0), shifted(half_sine, -75, start=115.0, dur=100.0,
                                                                             peak=15.0)(t)),
        ("half-sine scale 0.5", ref_hs, 0.5 * ref_hs),
        ("half-sine scale 0.9", ref_hs, 0.9 * ref_hs),
        ("half-sine scale 1.1", ref_hs, 1.1 * ref_hs),
        ("half-sine scale 2", ref_hs, 2.0 * ref_hs),
        ("gaussian noise 2%", ref_g, ref_g + noise(N, 0.8, 1)),
        ("gaussian noisy ref and model", ref_g + noise(N, 0.4, 2), ref_g + noise(N, 1.2, 3)),
        ("gaussian offset +10%", ref_g, ref_g + 4.0),
        ("gaussian scale 3 (outside corridor)", ref_g, 3.0 * ref_g),
        ("gaussian wider, shift +5%", ref_g, gaussian(t, 135.0, 32.0, -36.0)),
        ("damped oscillation other frequency", ref_d, damped(t, 30.0, 10.5, 80.0, 1200.0)),
        ("damped oscillation less damped, shift +5 ms", ref_d, damped(t, 35.0, 12.0, 120.0, 1000.0)),
        ("damped oscillation inverted", ref_d, -ref_d),
        ("ramp-plateau slower, higher", ramp_plateau(t, 20.0, 80.0, 0.6), ramp_plateau(t, 30.0, 110.0, 0.7)),
        ("ramp-plateau shift -10%, noise", ramp_plateau(t, 60.0, 90.0, -1.1),
         ramp_plateau(t, 30.0, 90.0, -1.1) + noise(N, 0.02, 4)),
        ("triangle vs half-sine", triangle(t, 40.0, 30.0, 70.0, 15.0), ref_hs),
        ("triangle vs gaussian", triangle(t, 70.0, 50.0, 50.0, -40.0), ref_g),
        ("haversine vs half-sine", haversine(t, 40.0, 100.0, 15.0), ref_hs),
        ("biphasic shift +2%, noise", biphasic(t, 50.0, 120.0, 900.0),
         biphasic(t, 56.0, 120.0, 850.0) + noise(N, 30.0, 5)),
        ("biphasic vs half-sine", biphasic(t, 50.0, 120.0, 900.0), half_sine(t, 50.0, 60.0, 900.0)),
        ("sine shift 10%, scale 1.1", 2.0 * np.sin(2 * np.pi * t / 200.0),
         2.2 * np.sin(2 * np.pi * (t - 30.0) / 200.0)),
        ("all-negative signals", -5.0 - gaussian(t, 150.0, 40.0, 3.0), -5.5 - gaussian(t, 160.0, 35.0, 3.3)),
        ("nearly constant", 9.81 + 0.01 * np.sin(2 * np.pi * t / 150.0),
         9.80 + 0.012 * np.sin(2 * np.pi * (t - 10.0) / 150.0)),
        ("model nearly zero", ref_hs, 0.01 * ref_hs + noise(N, 0.005, 6)),
        ("model pure noise", ref_hs, noise(N, 3.0, 7)),
        ("offset model, scale 0.9", ref_d, 0.9 * ref_d + 150.0),
    ]
    # other lengths, to exercise floor(0.2 N) and ceil(0.1 N) on non-round N
    for n, seed in ((157, 8), (301, 9), (1000, 10)):
        tn = t_ms(n)
        r = half_sine(tn, 0.15 * n, 0.4 * n, 10.0)
        m = half_sine(tn, 0.18 * n, 0.38 * n, 11.0) + noise(n, 0.3, seed)
        out.append((f"half-sine {n} samples, shift, noise", r, m))
    return out


def round6(a):
    """Round every value to 6 significant digits (and turn -0.0 into 0.0)."""
    return [float(f"{v:.6g}") + 0.0 for v in a]


def scores(ref, model):
    """The package's unrounded Z, EP, EM, ES, R of `model` against `ref` (lists)."""
    t = np.arange(len(ref)) * STEP_S
    iso = ISO18571(np.column_stack([t, ref]), np.column_stack([t, model]), dt=STEP_S)
    return {
        "R": iso.overall_rating(ndigits=-1),
        "Z": iso.corridor_rating(ndigits=-1),
        "EP": iso.phase_rating(ndigits=-1),
        "EM": iso.magnitude_rating(ndigits=-1),
        "ES": iso.slope_rating(ndigits=-1),
    }


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT
    lines = []
    for name, ref, model in pairs():
        ref, model = round6(ref), round6(model)
        expected = {k: float(v) for k, v in scores(np.array(ref), np.array(model)).items()}
        pair = {"name": name, "expected": expected, "reference": ref, "model": model}
        lines.append(json.dumps(pair, separators=(",", ":")))
    header = json.dumps({"package": f"{PACKAGE} {version(PACKAGE)}", "step_s": STEP_S,
                         "generator": "scripts/make_iso18571_fixtures.py"})[:-1]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(header + ',"pairs":[\n' + ",\n".join(lines) + "\n]}\n")
    print(f"wrote {len(lines)} pairs to {out}")


if __name__ == "__main__":
    main()
