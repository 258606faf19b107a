"""The NBDL frontal volunteer cases of the validation, shared by calibrate,
validation_report, validation_matrix and physiology_study. Every fact comes from the package:
the runs from the scenario catalogue, the channels and ranges of motion from ``neckgym._core``."""

import json

from neckgym import _core
from neckgym.formatting import channel_label
from neckgym.registration import NBDL_RUNS as NBDL_SCENARIOS

from . import REPO

# the shared runs per nominal severity (g), by run number: {8: ("1587", ...), 12: ..., 15: ...}
NBDL_RUNS = {g: tuple(s.rsplit("-", 1)[1] for s in runs) for g, runs in NBDL_SCENARIOS.items()}
# the recipe chosen for each severity: one severity-scheduled spec (data/validation/README.md)
SEVERITY_RECIPE = (REPO / "data" / "validation" / "nbdl_severity_recipe.txt").read_text().strip()

# the PMHS cases of the validation matrix, rated passive as the specimens
PMHS_CASES = ("stemper-rear-1.8", "stemper-rear-2.6", "kang-side", "kang-oblique", "kang-frontal")
# the validation's held-out case family (data/validation/README.md): never rated by the calibration
HELD_OUT = tuple(json.loads((REPO / "data" / "validation" / "held_out.json").read_text())["scenarios"])

# the six rated head channels of every NBDL record, with their plot labels
CHANNELS = [(ch, channel_label(ch, displacement="displacement rel. T1")) for ch in _core.HEAD_CHANNELS]
# White & Panjabi representative flexion+extension range per level (deg), as the injury report rates it
ROM_FE_DEG = {level: rom[0] for level, rom in _core.RANGE_OF_MOTION_DEG.items()}


def cases(held_out=True):
    """(severity g, scenario name, is the mean corridor) for every mean and run, severity by severity;
    without the held-out runs if ``held_out`` is False."""
    for g, runs in NBDL_RUNS.items():
        yield g, f"nbdl-{g}g-frontal", True
        for r in runs:
            if held_out or f"nbdl-{g}g-frontal-{r}" not in HELD_OUT:
                yield g, f"nbdl-{g}g-frontal-{r}", False
