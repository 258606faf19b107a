"""The NBDL frontal volunteer cases of the validation (issue 16), shared by calibrate,
validation_report, validation_matrix and physiology_study."""
from . import REPO

# the shared runs per nominal severity (g), as src/scenario/mod.rs ships them
NBDL_RUNS = {8: ("1587", "1590", "1592", "1593", "1594", "1595", "1597", "1649"),
             12: ("1607", "1608", "1609", "1611", "1613", "1614", "1615", "1617"),
             15: ("1635", "1636", "1637", "1638", "1639")}
# the recipe chosen for each severity: one severity-scheduled spec (data/validation/README.md)
SEVERITY_RECIPE = (REPO / "data" / "validation" / "nbdl_severity_recipe.txt").read_text().strip()

# the six rated head channels of every NBDL record, with their plot labels
CHANNELS = [("head_x_accel_g", "head x acceleration (g)"), ("head_z_accel_g", "head z acceleration (g)"),
            ("head_y_rot_accel_rad_s2", "head y angular acceleration (rad/s²)"), ("head_y_rot_deg", "head y rotation (deg)"),
            ("head_x_disp_mm", "head x displacement rel. T1 (mm)"), ("head_z_disp_mm", "head z displacement rel. T1 (mm)")]
# White & Panjabi representative flexion+extension ranges (deg), as src/rating/injury.rs
ROM_FE_DEG = {"C0_C1": 25, "C1_C2": 20, "C2_C3": 10, "C3_C4": 15, "C4_C5": 20, "C5_C6": 20, "C6_C7": 17, "C7_T1": 9}


def cases():
    """(severity g, scenario name, is the mean corridor) for every mean and run, severity by severity."""
    for g, runs in NBDL_RUNS.items():
        yield g, f"nbdl-{g}g-frontal", True
        for r in runs:
            yield g, f"nbdl-{g}g-frontal-{r}", False
