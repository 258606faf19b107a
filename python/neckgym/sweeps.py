"""Parametric sweeps of the fixed reflex-step recipe: the scenarios a trial rates and the trial.

A trial is one ``reflex-step`` (excitation `level` of the extensors, `delay_ms` after T1 exceeds
`threshold_g`) at one severity. It is rated on the NBDL mean record and on each volunteer's own
record scaled to that severity (``<record>@<N>g``: T1 input and reference response both scaled
by N/15, as the MADYMO study rated lower severities; a crude reference, since no volunteer data
exist below 15 g). All of a trial's runs go to the Rust core as one parallel batch
(:func:`neckgym.rate`). Pure and deterministic: the same config gives the same numbers, so a
trial can run anywhere (a Ray Tune worker, a test, a notebook).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from . import rate
from .registration import VOLUNTEERS

NBDL_PEAK_G = 15.0
MEAN_RECORD = "nbdl-15g-frontal"


def severity_scenarios(severity_g: float, volunteers: Sequence[str] = VOLUNTEERS) -> list[str]:
    """The mean record and each volunteer's record at `severity_g` (unscaled at 15 g)."""
    if not 0 < severity_g <= 30:
        raise ValueError(f"severity_g must be in (0, 30] g, got {severity_g}")
    unknown = sorted(set(volunteers) - set(VOLUNTEERS))
    if unknown:
        raise ValueError(f"unknown volunteers {unknown}; the NBDL 15 g volunteers are {list(VOLUNTEERS)}")
    records = [MEAN_RECORD, *(f"{MEAN_RECORD}-{v}" for v in volunteers)]
    if math.isclose(severity_g, NBDL_PEAK_G):
        return records
    return [f"{r}@{severity_g:g}g" for r in records]


def reflex_step_spec(level: float, delay_ms: float, threshold_g: float) -> str:
    return f"reflex-step:level={level:g},delay_ms={delay_ms:g},threshold_g={threshold_g:g}"


def recipe_trial(config: Mapping[str, Any]) -> dict[str, Any]:
    """Rate one reflex-step setting at one severity; the metrics of a sweep's row.

    `config`: ``level`` (0-1), ``delay_ms``, ``threshold_g``, ``severity_g``, optional
    ``volunteers`` (default all five) and ``num_threads`` (the Rust batch's threads).
    Returns ``overall`` (mean ISO/TS 18571 R over the trial's scenarios), ``overall_mean_record``,
    ``r_<pid>`` per volunteer, the mean record's ``nij``, ``hic15`` and peak head flexion
    relative to T1 ``head_rel_t1_y_rot_deg`` (deg), and ``failed`` (runs that went non-finite).
    """
    volunteers = tuple(config.get("volunteers", VOLUNTEERS))
    spec = reflex_step_spec(float(config["level"]), float(config["delay_ms"]), float(config["threshold_g"]))
    scenarios = severity_scenarios(float(config["severity_g"]), volunteers)
    threads = config.get("num_threads")
    results = rate([(s, spec) for s in scenarios], num_threads=None if threads is None else int(threads))
    rated = [r["overall"] for r in results if r.get("overall") is not None]
    mean_record = results[0]
    metrics: dict[str, Any] = {
        "controller": spec,
        "overall": sum(rated) / len(rated) if rated else math.nan,
        "overall_mean_record": mean_record.get("overall", math.nan),
        "failed": sum("error" in r for r in results),
    }
    for v, r in zip(volunteers, results[1:]):
        metrics[f"r_{v}"] = r.get("overall", math.nan)
    injury, peaks = mean_record.get("injury", {}), mean_record.get("peaks", {})
    metrics["nij"] = injury.get("nij", math.nan)
    metrics["hic15"] = injury.get("hic15", math.nan)
    metrics["head_rel_t1_y_rot_deg"] = peaks.get("head_rel_t1_y_rot_deg", math.nan)
    return metrics
