"""Fit every level's lateral-bending and axial-rotation stiffness to the in-vitro spine.

Targets: Panjabi, Crisco, Vasavada et al. 2001, "Mechanical properties of the human cervical spine
as shown by three-dimensional load-displacement curves", Spine 26(24):2692-2700: 16 C0-C7
specimens under pure moments of ±1.5 N·m; the range of motion per level (deg, mean ± SD) in
lateral bending and axial rotation, as tabulated in J Orthop Surg Res (2024) 19, doi
10.1186/s13018-024-04567-5, Table 2 (the same table gives the flexion-extension ranges that
tests/integration/passive_stiffness.rs already checks).

- **Ranges are totals, left plus right.** The same table sums flexion and extension, the
  abstract's C1-C2 axial range (56.7°) cannot be one side of the 40° in-vivo range, and the
  same laboratory's tectorial-membrane study (Oda et al. 1992, Clin Biomech 7:201) reports a
  5.9° change in C0-C2 axial rotation as 7.8 %: a 76° intact range, the sum of both sides.
- **C7-T1 is not in the C0-C7 specimens.** Its target is C6-C7's, scaled by the White & Panjabi
  ratio of the two levels' one-side ranges (lateral 4/7, axial 2/6).

The fit: the ligamentous spine of the current model (examples/passive_rom: muscles removed, pure
head moment, static equilibrium) is loaded with ±1.5 N·m about x and about z; each level's disc
(or upper-cervical bushing) stiffness about that axis is scaled by its model range over its
target, until every level is within FIT_TOLERANCE of its target mean. Flexion-extension is not
touched. Writes data/validation/invitro_3d_fit.json, which studies.derive_model reads.

Usage: cargo build --release --example passive_rom && python -m studies.fit_invitro
then python -m studies.derive_model (or all of it: make validation).
"""
import argparse
import json
import subprocess
import tempfile
from pathlib import Path

from . import REPO, derive_model

# the in-vitro tables (Moroney 1988, Panjabi 2001), with their sources
INVITRO = json.loads((REPO / "data" / "validation" / "invitro.json").read_text())
SOURCE = INVITRO["panjabi_2001"]["source"]
# (mean, SD) deg, total range (left + right) at ±1.5 N·m
LATERAL_DEG = {level: tuple(v) for level, v in INVITRO["panjabi_2001"]["lateral_bending_deg"].items()}
AXIAL_DEG = {level: tuple(v) for level, v in INVITRO["panjabi_2001"]["axial_rotation_deg"].items()}
# C7-T1: C6-C7's target x the White & Panjabi one-side range ratio (derive_model.WHITE_PANJABI_ONE_SIDE_DEG)
_WP = derive_model.WHITE_PANJABI_ONE_SIDE_DEG
C7_T1_SCALE = (_WP["C7_T1"][0] / _WP["C6_C7"][0], _WP["C7_T1"][1] / _WP["C6_C7"][1])
MOMENT_NM = 1.5
FIT_TOLERANCE = 0.01  # of each target mean
MAX_ITERATIONS = 30


def targets():
    """{axis: {level: mean deg}} for x (lateral bending) and z (axial rotation), C7-T1 included."""
    lateral = {lvl: m for lvl, (m, _) in LATERAL_DEG.items()}
    axial = {lvl: m for lvl, (m, _) in AXIAL_DEG.items()}
    lateral["C7_T1"] = LATERAL_DEG["C6_C7"][0] * C7_T1_SCALE[0]
    axial["C7_T1"] = AXIAL_DEG["C6_C7"][0] * C7_T1_SCALE[1]
    return {"x": lateral, "z": axial}


def total_ranges(passive_rom, model, workdir):
    """{axis: {level: deg}}: each level's rotation at +1.5 minus at -1.5 N·m about x and z."""
    path = Path(workdir) / "fit.json"
    path.write_text(json.dumps(model))
    rom = json.loads(subprocess.run([passive_rom, str(path)], capture_output=True, text=True, check=True).stdout)
    return {axis: {lvl: rom[f"{axis} {MOMENT_NM}"][lvl] - rom[f"{axis} {-MOMENT_NM}"][lvl]
                   for lvl in rom[f"{axis} {MOMENT_NM}"]} for axis in "xz"}


def fit(passive_rom):
    model = derive_model.build_model()
    goal = targets()
    with tempfile.TemporaryDirectory() as tmp:
        for iteration in range(1, MAX_ITERATIONS + 1):
            ranges = total_ranges(passive_rom, model, tmp)
            worst = max(abs(ranges[a][lvl] / goal[a][lvl] - 1.0) for a in "xz" for lvl in goal[a])
            print(f"iteration {iteration}: worst level {100 * worst:.2f} % off its target", flush=True)
            if worst <= FIT_TOLERANCE:
                break
            for b in model["bushings"]:
                k = b["rotational_stiffness_nm_per_rad"]
                for i, a in ((0, "x"), (2, "z")):
                    k[i] *= ranges[a][b["name"]] / goal[a][b["name"]]
        else:
            raise SystemExit(f"no fit within {FIT_TOLERANCE:.0%} after {MAX_ITERATIONS} iterations")
    stiffness = {b["name"]: [round(b["rotational_stiffness_nm_per_rad"][i], 3) for i in (0, 2)] for b in model["bushings"]}
    return {
        "source": SOURCE,
        "c7_t1": "C6-C7's target x the White & Panjabi one-side range ratio (lateral 4/7, axial 2/6)",
        "moment_nm": MOMENT_NM,
        "targets_deg": {"lateral_bending": {lvl: list(v) for lvl, v in LATERAL_DEG.items()},
                        "axial_rotation": {lvl: list(v) for lvl, v in AXIAL_DEG.items()},
                        "c7_t1_lateral_axial": [round(goal["x"]["C7_T1"], 3), round(goal["z"]["C7_T1"], 3)]},
        "achieved_deg": {"lateral_bending": {lvl: round(v, 3) for lvl, v in ranges["x"].items()},
                         "axial_rotation": {lvl: round(v, 3) for lvl, v in ranges["z"].items()}},
        "rotational_stiffness_nm_per_rad": stiffness,
        "note": "[lateral bending about x, axial rotation about z] per bushing; flexion is derive_model's",
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--passive-rom", default=str(REPO / "target" / "release" / "examples" / "passive_rom"))
    parser.add_argument("--out", default=str(derive_model.INVITRO_3D_FIT))
    args = parser.parse_args()
    result = fit(args.passive_rom)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
