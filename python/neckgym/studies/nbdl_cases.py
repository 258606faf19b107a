"""The NBDL frontal volunteer cases of the validation (issue 16), shared by calibrate,
validation_report, validation_matrix and physiology_study. Every fact comes from the package:
the runs from the scenario catalogue, the channels and ranges of motion from ``neckgym._core``."""

from neckgym import _core
from neckgym.formatting import channel_label
from neckgym.registration import NBDL_RUNS as NBDL_SCENARIOS

from . import REPO

# the shared runs per nominal severity (g), by run number: {8: ("1587", ...), 12: ..., 15: ...}
NBDL_RUNS = {g: tuple(s.rsplit("-", 1)[1] for s in runs) for g, runs in NBDL_SCENARIOS.items()}
# the recipe chosen for each severity: one severity-scheduled spec (data/validation/README.md)
SEVERITY_RECIPE = (REPO / "data" / "validation" / "nbdl_severity_recipe.txt").read_text().strip()

# the six rated head channels of every NBDL record, with their plot labels
CHANNELS = [(ch, channel_label(ch, displacement="displacement rel. T1")) for ch in _core.HEAD_CHANNELS]
# White & Panjabi representative flexion+extension range per level (deg), as the injury report rates it
ROM_FE_DEG = {level: rom[0] for level, rom in _core.RANGE_OF_MOTION_DEG.items()}


def cases():
    """(severity g, scenario name, is the mean corridor) for every mean and run, severity by severity."""
    for g, runs in NBDL_RUNS.items():
        yield g, f"nbdl-{g}g-frontal", True
        for r in runs:
            yield g, f"nbdl-{g}g-frontal-{r}", False
