"""Derive neckgym's default head-neck model (src/model/default_model.json).

Sources, each named again in the model's "provenance" list:
- Geometry and masses: Mortensen, Vasavada & Merryweather (2018) OpenSim "HYOID" neck
  (../shared/data/mortensen2018): joint centres, body masses, centres of mass, head inertia.
  OpenSim axes (x anterior, y superior, z right) become the lab's +x forward, +y left,
  +z up: lab = (x, -z, y), with the origin moved to the C7/T1 joint centre.
- Lower cervical ligament curves and failure forces: Mattucci & Cronin (2015) mean curves
  (data/ligaments/mattucci2015_mean_curves.json, from scripts/derive_ligament_curves.py).
- Literature values for what the data lacks; each constant below cites its source, and
  values marked ESTIMATE are engineering estimates; the uncertain passive ones (PRIOR) are
  calibrated by studies.calibrate within cited bounds (data/validation/calibration_result.json).

Usage: python -m studies.derive_model [MORTENSEN_DIR [OUTPUT_JSON]]
"""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

from . import REPO

DEFAULT_IN = REPO / ".." / "shared" / "data" / "mortensen2018"
DEFAULT_OUT = REPO / "src" / "model" / "default_model.json"
CURVES = REPO / "data" / "ligaments" / "mattucci2015_mean_curves.json"
CALIBRATION_RESULT = REPO / "data" / "validation" / "calibration_result.json"
INVITRO_3D_FIT = REPO / "data" / "validation" / "invitro_3d_fit.json"
KANG_LOAD_CELL = REPO / "data" / "scenarios" / "kang_load_cell.json"

# Calibrated passive parameters. PRIOR holds the uncalibrated values (the estimates
# below); studies.calibrate searches them within cited bounds against the NBDL 15 g mean
# corridor and writes data/validation/calibration_result.json, whose "chosen" values replace these.
# Every parameter's bounds and sources are in studies.calibrate (PARAMETERS). Status of the sources:
# disc translational damping is bounded by measured disc damping (Izambert et al. 2003, 32-2094 N·s/m);
# the rotational damping upper bound (1.5 N·m·s/rad, quoted for de Jager 1996 / van der Horst 2002) is
# UNVERIFIED: it could not be confirmed in any source searched; the slack scale has no published range.
PRIOR = {
    "disc_translational_damping_n_s_per_m": None,   # every disc axis; None: DISC's 150 shear, 300 axial
    "disc_rotational_damping_nm_s_per_rad": 0.1,    # every bushing and axis
    "disc_rotational_stiffness_scale": 1.0,         # lower discs C2-C3..C7-T1, every axis
    "ligament_force_scale": 1.0,                    # every ligament curve and failure force
    "ligament_slack_scale": 1.0,                    # every ligament's slack beyond neutral length
    "ligament_relaxation_s": 1e-3,                  # ligament damping = linear stiffness x this
    "neck_slice_scale": 1.0,                        # vertebra inertia: neck slice semi-axes x this
    "muscle_stress_scale": 1.0,                     # every muscle's Fmax: sigma_max / 1.0 MPa (MADYMO set)
    "stop_stiffness_nm_per_rad": 1000.0,            # end-of-range stop, lateral bending and axial rotation
    "pe_rest_length_factor": 1.2,                   # muscles' PE rest length / neutral CE length (MADYMO: 1.2)
}
MADYMO_PE_REST_LENGTH_FACTOR = 1.2  # MADYMO set: PE rest length = CE optimum = 1.2 x the neutral CE length


def calibrated():
    """PRIOR with the values chosen by studies.calibrate, if it has been run."""
    params = dict(PRIOR)
    if CALIBRATION_RESULT.exists():
        params.update(json.loads(CALIBRATION_RESULT.read_text())["chosen"])
    return params


# bodies from T1 (driven) up to the head, with their Mortensen names
BODIES = [("T1", None), ("C7", "cerv7"), ("C6", "cerv6"), ("C5", "cerv5"), ("C4", "cerv4"),
          ("C3", "cerv3"), ("C2", "cerv2"), ("C1", "cerv1"), ("head", "skull")]
# joint below each free body (Mortensen joint names: auxt1jnt is C7/T1 ... aux1jnt is C0/C1)
JOINT_BELOW = {"C7": "auxt1jnt", "C6": "aux7jnt", "C5": "aux6jnt", "C4": "aux5jnt",
               "C3": "aux4jnt", "C2": "aux3jnt", "C1": "aux2jnt", "head": "aux1jnt"}

# The linearly implicit midpoint step at 0.5 ms (src/step/implicit.rs, docs/integrator.md): within
# 0.005 of the converged explicit reference (0.02 ms) on all 144 NBDL runs x recipes, where 1 ms
# misses on 10 and the explicit step at 0.1 ms diverges (the stiff discs on this model's 0.2 kg
# vertebrae).
INTEGRATOR = "implicit"
TIMESTEP_S = 5e-4
# The implicit step keeps its matrix for up to 8 steps (4 ms), rebuilding it whenever an element
# starts or stops carrying tension: within 0.0031 of the reference on all 144 (docs/integrator.md).
MATRIX_REFRESH_STEPS = 8

# Vertebra masses: the Mortensen C1-C7 masses (0.42-0.59 kg, 3.42 kg in all) lump the neck's soft
# tissue at about twice its share. de Leva 1996 (J Biomech 29:1223, adjusting Zatsiorsky-Seluyanov):
# head and neck 6.94 % of body mass in males; for the 78 kg 50th-percentile male (Hybrid III) 5.41 kg,
# of which the Mortensen head (skull and jaw) is 4.0 kg: the neck 1.41 kg, so every C1-C7 mass x 0.41.
HEAD_NECK_MASS_FRACTION = 0.0694
BODY_MASS_KG = 78.0

# Vertebra inertias: the Mortensen masses (0.42-0.59 kg) lump the surrounding soft tissue, and
# their inertias are placeholders, so each vertebra is a uniform elliptic-cylinder slice of the
# neck: 50th-percentile male neck breadth and depth about 0.12 m (ANSUR, Gordon et al. 1989,
# neck circumference ~0.38 m), height = spacing of its joint centres.
NECK_SEMI_AXES_M = (0.06, 0.06)

# Disc bushings C2-C3..C7-T1. Motion-segment targets: Moroney et al. 1988 (J Biomech 21:769),
# 1.8 N·m gives about 5.5 deg flexion, 3.5 deg extension, 4.7 deg lateral bending, 1.9 deg axial
# rotation (values as commonly quoted; the bushing carries part, ligaments and facets the rest).
# Compression about 1.3 kN/mm (Moroney 1988, as quoted); shear ESTIMATE 70 N/mm.
DISC = {
    "translational_stiffness_n_per_m": [7.0e4, 7.0e4, 1.3e6],
    "rotational_stiffness_nm_per_rad": [18.0, 16.0, 40.0],
    # damping: ESTIMATE, about 0.2 of critical for the axial mode, light in rotation
    "translational_damping_n_s_per_m": [150.0, 150.0, 300.0],
    "rotational_damping_nm_s_per_rad": [0.1, 0.1, 0.1],
}
# Level-to-level variation: flexion-extension stiffness scales with 1/ROM, using White & Panjabi
# (1990) representative flexion-extension ranges (deg), normalised to the C3-C7 mean that Moroney tested.
WHITE_PANJABI_FE_ROM_DEG = {"C2_C3": 10.0, "C3_C4": 15.0, "C4_C5": 20.0, "C5_C6": 20.0, "C6_C7": 17.0, "C7_T1": 9.0}
MORONEY_LEVELS = tuple(json.loads((REPO / "data" / "validation" / "invitro.json").read_text())["moroney_1988"]["levels"])
# Lateral bending and axial rotation, every level: the linear stiffness about x and z is fitted by
# studies.fit_invitro (data/validation/invitro_3d_fit.json) so that the ligamentous spine
# rotates as Panjabi et al. 2001 (Spine 26:2692) measured at ±1.5 N·m (the fit names the targets);
# without the fit, DISC's and UPPER's values stand.
# End-of-range stops: past a level's range of motion to one side in lateral bending or axial
# rotation (White & Panjabi 1990 representative in-vivo values, as the injury report's
# RANGE_OF_MOTION_DEG), its bushing stiffens by the stop stiffness: the bony and capsular end of
# the range (facets jammed, uncovertebral contact, taut capsules), which the linear disc lacks.
# Stop stiffness ESTIMATE (PRIOR, calibrated within bounds): two articular contacts of cartilage
# on bone, E·A/t = 10 MPa x 55 mm² / 0.7 mm ≈ 0.8 N/µm each, 21 mm either side of the disc
# (the facets), 2 x 0.8e6 x 0.021² ≈ 700 N·m/rad, and the uncinate processes' share with it.
# Flexion-extension has no stop: the NBDL volunteers' heads flex ~70° relative to T1, more than
# the lower levels' ranges add up to at their present share (docs/physiology.md).
WHITE_PANJABI_ONE_SIDE_DEG = {  # (lateral bending, axial rotation) to one side
    "C0_C1": (5.0, 5.0), "C1_C2": (5.0, 40.0), "C2_C3": (10.0, 3.0), "C3_C4": (11.0, 7.0),
    "C4_C5": (11.0, 7.0), "C5_C6": (8.0, 7.0), "C6_C7": (7.0, 6.0), "C7_T1": (4.0, 2.0),
}
# Upper-cervical articulations (condyles on atlas, atlas on axis), lumped as bushings: stiff in
# translation (bony articular contact, ESTIMATE), soft in rotation. Rotations at 1.5 N·m
# (Panjabi et al. 1989, SPIE 1030, O-C7 specimens): C0-C1 flexion 3.5, extension 21.0, lateral
# 5.5, axial 7.2 deg; C1-C2 flexion 11.5, extension 10.9, lateral 6.7, axial 38.9 deg. The
# ligaments engage after their slack and stiffen the ends; the whole-spine check is in
# tests/integration/passive_stiffness.rs (Panjabi et al. 2001 flexion-extension ranges).
UPPER = {
    "C0_C1": [15.6, 3.5, 12.0],
    "C1_C2": [12.8, 4.0, 2.2],
}
UPPER_TRANSLATIONAL = [1.0e5, 1.0e5, 1.3e6]

# Facets C2/C3..C7/T1: superior facet inclination to the transverse plane of the lower vertebra
# (C3..C7: PMC2219934 table 2, mean of left and right; T1: 45 deg ESTIMATE).
FACET_ANGLE_DEG = {"C3": 50.6, "C4": 44.9, "C5": 40.2, "C6": 42.8, "C7": 45.0, "T1": 45.0}
FACET_GAP_M = 0.5e-3             # cartilage gap, as commonly used in FE necks (ESTIMATE)
FACET_STIFFNESS_N_PER_M = 5.0e5  # penalty stiffness (ESTIMATE)
FACET_DAMPING_N_S_PER_M = 100.0  # contact damping (ESTIMATE)

# Ligament attachments relative to the level's joint centre (m, lab axes), (upper, lower).
# Typical lower cervical dimensions: endplate depth ~16 mm, canal sagittal diameter ~15.5 mm
# (C3-C7 means, Japanese radiographic study of 997 adults), facets ~21 mm lateral (ESTIMATE).
LOWER_LIGAMENTS = {
    "ALL": ((0.009, 0.0, 0.004), (0.009, 0.0, -0.004)),
    "PLL": ((-0.009, 0.0, 0.004), (-0.009, 0.0, -0.004)),
    "LF": ((-0.024, 0.0, 0.005), (-0.024, 0.0, -0.005)),
    "ISL": ((-0.040, 0.0, 0.006), (-0.040, 0.0, -0.006)),
    "CL": ((-0.016, 0.021, 0.004), (-0.016, 0.021, -0.004)),  # mirrored to the right side
}
# Slack beyond the neutral length (m, ESTIMATE): ligaments are lax through the neutral zone,
# and the digitised PLL and CL curves start past their toe region (Mattucci & Cronin 2015 data).
# Upper-cervical ligaments get more, for the large upper-cervical neutral zones (Panjabi 1989).
LIGAMENT_SLACK_M = {"ALL": 0.5e-3, "PLL": 1.0e-3, "LF": 1.0e-3, "ISL": 1.5e-3, "CL": 1.0e-3}
UPPER_LIGAMENT_SLACK_M = 2.0e-3
# viscous damping of every ligament = linear stiffness x this relaxation time (ESTIMATE): at impact
# rates (~0.3 m/s over ~3 mm) the force rises ~13 % over static (dynamic failure is ~2.7x static).
# Kept small for the explicit step: summed over all dampers on a vertebra c·dt/m ≈ 1,
# inside the stability limit of 2 (a 10 ms relaxation time gave a limit cycle when stretched).
# (the prior 1 ms is PRIOR["ligament_relaxation_s"]; studies.calibrate bounds it to 0.5-3 ms)

# Upper-cervical ligaments: (name, kind, body_a, body_b, point_a, point_b, curve, mirrored), points
# relative to the C0/C1 ("oc") or C1/C2 ("c12") joint centre. Membranes continue the lower
# ligaments (AAOM/AAAM ~ ALL, PAOM/PAAM ~ LF, tectorial membrane ~ PLL, capsules ~ CL), so they
# take those mean curves; transverse, alar and apical take toe-linear curves below.
UPPER_LIGAMENTS = [
    ("AAOM", "AAOM", "head", "C1", ("oc", (0.010, 0.0, 0.006)), ("oc", (0.012, 0.0, -0.006)), "ALL", False),
    ("PAOM", "PAOM", "head", "C1", ("oc", (-0.030, 0.0, 0.004)), ("oc", (-0.032, 0.0, -0.006)), "LF", False),
    ("CL_C0_C1", "CL", "head", "C1", ("oc", (-0.002, 0.020, 0.003)), ("oc", (-0.002, 0.020, -0.004)), "CL", True),
    ("AAAM", "AAAM", "C1", "C2", ("c12", (0.012, 0.0, 0.004)), ("c12", (0.012, 0.0, -0.008)), "ALL", False),
    ("PAAM", "PAAM", "C1", "C2", ("c12", (-0.032, 0.0, 0.004)), ("c12", (-0.032, 0.0, -0.008)), "LF", False),
    ("CL_C1_C2", "CL", "C1", "C2", ("c12", (-0.002, 0.018, 0.003)), ("c12", (-0.002, 0.018, -0.004)), "CL", True),
    # behind the dens, to the atlas tubercles: resists anterior atlas translation
    ("TL", "transverse", "C1", "C2", ("c12", (0.008, 0.010, 0.008)), ("c12", (0.001, 0.0, 0.008)), "transverse", True),
    ("alar", "alar", "head", "C2", ("oc", (0.004, 0.014, 0.004)), ("c12", (0.006, 0.003, 0.012)), "alar", True),
    ("apical", "apical", "head", "C2", ("oc", (0.008, 0.0, 0.010)), ("c12", (0.006, 0.0, 0.013)), "apical", False),
    ("TM", "tectorial", "head", "C2", ("oc", (0.002, 0.0, 0.010)), ("c12", (-0.004, 0.0, -0.006)), "PLL", False),
]
# toe-linear curves: (linear stiffness N/mm ESTIMATE, toe mm ESTIMATE, static failure force N)
# failure forces: transverse 350 N, alar 200 N (Dvorak et al. 1988, J Orthop Res 6:452);
# apical 100 N ESTIMATE
TOE_LINEAR = {"transverse": (50.0, 1.0, 350.0), "alar": (30.0, 1.0, 200.0), "apical": (20.0, 1.0, 100.0)}


# Muscles (Mortensen 2018, 72 = 36 per side): their bodies in this model. Skull and jaw are the
# head; thorax ("spine"), ribcage, scapulae and clavicles move with T1.
MUSCLE_BODY = {"skull": "head", "jaw": "head", "spine": "T1", "ribcage": "T1", "rscapula": "T1", "lscapula": "T1",
               "rclavicle": "T1", "lclavicle": "T1", **{f"cerv{i}": f"C{i}" for i in range(1, 8)}}


# Fmax scaling by sagittal role (a muscle-stress scaling, as the MADYMO models scale PCSA): with
# the data's forces the T1 strength is flexion 47.1, extension 37.4 N·m (`neckgym strength` at
# scale 1; many extensors here originate on cervical vertebrae and do not cross C7/T1, and the
# lumped hyoid flexors add ~11 N·m). The scales meet the MADYMO model target of Happee &
# Thunnissen: about 100 N·m extension and 44 N·m flexion. The target is a moment at
# T1, so the scales apply to the muscles that cross C7/T1 (only they load T1); the others keep the
# data's force. Scaling those too (as up to commit 16db189) gave the skull extensors 2.7 times their
# force and held the upper neck in extension while the lower neck took the flexion.
MUSCLE_FORCE_SCALE = {"flexors": round(44.0 / 47.10, 3), "extensors": round(100.0 / 37.41, 3)}


def lab(x, y, z):
    """OpenSim (x anterior, y superior, z right) to lab (+x forward, +y left, +z up)."""
    return [x, -z, y]


def read_rows(path):
    with open(path, newline="") as f:
        return {r[next(iter(r))]: r for r in csv.DictReader(f)}


def rounded(v, digits=6):
    return [round(x, digits) for x in v]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def mirror(p):
    return [p[0], -p[1], p[2]]


def neck_mass_scale(bodies):
    """C1-C7 masses x this: the head and neck together HEAD_NECK_MASS_FRACTION of BODY_MASS_KG."""
    head = float(bodies["skull"]["mass_kg"]) + float(bodies["jaw"]["mass_kg"])
    neck = sum(float(bodies[f"cerv{i}"]["mass_kg"]) for i in range(1, 8))
    return (HEAD_NECK_MASS_FRACTION * BODY_MASS_KG - head) / neck


def elliptic_slice_inertia(mass, height, scale=1.0):
    a, b = (x * scale for x in NECK_SEMI_AXES_M)
    return [mass * (b * b / 4 + height * height / 12), mass * (a * a / 4 + height * height / 12), mass * (a * a + b * b) / 4]


def toe_linear_curve(stiffness_n_per_mm, toe_mm, failure_n, n=41):
    """F = k δ²/(2 δ_toe) in the toe region, then linear with slope k; tabulated to failure."""
    k, toe = stiffness_n_per_mm * 1e3, toe_mm * 1e-3
    fail_disp = failure_n / k + toe / 2
    step = fail_disp / (n - 1)
    force = [k * d * d / (2 * toe) if d < toe else k * (d - toe / 2) for d in (i * step for i in range(n))]
    return {"deflection_step_m": step, "force_n": rounded(force, 3)}


def vertebra_plane_heights(centre_below, names):
    """z of each vertebra's horizontal plane: midway between its lower and upper joint centres."""
    return {names[i]: 0.5 * (centre_below[names[i]][2] + centre_below[names[i + 1]][2]) for i in range(1, len(names) - 1)}


def with_via_points(path, names, plane_z):
    """Insert a via point on every vertebra strictly between two consecutive path points' bodies,
    where the initial straight line of action crosses that vertebra's horizontal plane (the
    curved-muscle model); a segment that does not cross a plane gets no via point there."""
    out = [path[0]]
    for (body_a, pa), (body_b, pb) in zip(path, path[1:]):
        ia, ib = names.index(body_a), names.index(body_b)
        step = 1 if ib > ia else -1
        for k in range(ia + step, ib, step):
            z = plane_z[names[k]]
            if (pa[2] - z) * (pb[2] - z) < 0:
                f = (z - pa[2]) / (pb[2] - pa[2])
                out.append((names[k], [a + f * (b - a) for a, b in zip(pa, pb)]))
        out.append((body_b, pb))
    return out


def symmetric_pairs(paths):
    """Make each left path the exact mirror of its right one, both the mean of the pair: the
    data's Geniohyoid and Stylohyoid pairs differ from mirror images by up to 1.2 mm."""
    for name, right in paths.items():
        left = paths.get(name + "_L")
        if left is None:
            continue
        assert [b for b, _ in left] == [b for b, _ in right], f"{name}: the sides pass different bodies"
        mean = [(b, [(r[0] + left_point[0]) / 2, (r[1] - left_point[1]) / 2, (r[2] + left_point[2]) / 2]) for (b, r), (_, left_point) in zip(right, left)]
        paths[name] = mean
        paths[name + "_L"] = [(b, mirror(p)) for b, p in mean]


def role_at_t1(path):
    """"flexors" or "extensors" for a muscle that crosses C7/T1, as src/model/mod.rs classifies it:
    the sign of the y moment of a unit tension on the bodies above T1, about the C7/T1 joint
    centre (the origin)."""
    moment = 0.0
    for (ba, pa), (bb, pb) in zip(path, path[1:]):
        d = [b - a for a, b in zip(pa, pb)]
        n = math.sqrt(sum(x * x for x in d))
        # y component of r x u for u = d / n on a (pulled towards b) and -u on b
        if ba != "T1":
            moment += (pa[2] * d[0] - pa[0] * d[2]) / n
        if bb != "T1":
            moment -= (pb[2] * d[0] - pb[0] * d[2]) / n
    return "flexors" if moment > 0 else "extensors"


def muscles(src, origin, names, centre_below):
    rows = list(csv.DictReader(open(src / "mortensen2018_muscles.csv", newline="")))
    points = {}
    for r in csv.DictReader(open(src / "mortensen2018_muscle_pathpoints.csv", newline="")):
        p = [c - o for c, o in zip(lab(*(float(r[f"{a}_ground_m"]) for a in "xyz")), origin)]
        points.setdefault(r["muscle"], []).append((int(r["order"]), MUSCLE_BODY[r["body"]], p))
    plane_z = vertebra_plane_heights(centre_below, names)
    paths = {name: [(b, p) for _, b, p in sorted(pts)] for name, pts in points.items()}
    symmetric_pairs(paths)
    out = []
    for r in rows:
        curved = with_via_points(paths[r["muscle"]], names, plane_z)
        # the strength scale where the strength target is measured: on the muscles that load T1
        scale = MUSCLE_FORCE_SCALE[role_at_t1(curved)] if any(b == "T1" for b, _ in curved) else 1.0
        out.append({
            "name": r["muscle"],
            "side": "left" if r["muscle"].endswith("_L") else "right",
            "max_isometric_force_n": round(float(r["max_isometric_force_N"]) * scale, 4),
            "optimal_fiber_length_m": float(r["optimal_fiber_length_m"]),
            "tendon_slack_length_m": float(r["tendon_slack_length_m"]),
            "path": [{"body": b, "point_m": rounded(p)} for b, p in curved],
        })
    return out


def build_model(src=DEFAULT_IN, params=None):
    """The model as a dict, with the passive parameters `params` (default: calibrated())."""
    cal = calibrated() if params is None else dict(PRIOR, **params)
    bodies = read_rows(src / "mortensen2018_bodies.csv")
    joints = read_rows(src / "mortensen2018_joints.csv")
    t1 = joints["auxt1jnt"]
    origin = lab(*(float(t1[f"joint_center_ground_{a}_m"]) for a in "xyz"))

    def ground(row, prefix):
        return [c - o for c, o in zip(lab(*(float(row[f"{prefix}_{a}_m"]) for a in "xyz")), origin)]

    centre_below = {b: ground(joints[j], "joint_center_ground") for b, j in JOINT_BELOW.items()}
    names = [b for b, _ in BODIES]
    level_centre = {f"{'C0' if up == 'head' else up}_{names[i]}": centre_below[up] for i, up in enumerate(names[1:])}

    body_list = [{"name": "T1", "mass_kg": 0.0, "inertia_kg_m2": [0.0, 0.0, 0.0], "com_m": [0.0, 0.0, 0.0]}]
    for i, (name, os_name) in enumerate(BODIES[1:], start=1):
        row = bodies[os_name]
        mass, com = float(row["mass_kg"]), ground(row, "com_ground")
        if name == "head":
            # skull plus the welded jaw (Mortensen); skull inertia from the data (OpenSim Ixx, Izz, Iyy
            # map to lab x, y, z), jaw as a point mass (its listed inertia is a placeholder)
            jaw = bodies["jaw"]
            jaw_mass, jaw_com = float(jaw["mass_kg"]), ground(jaw, "com_ground")
            total = mass + jaw_mass
            com_total = [(mass * c + jaw_mass * j) / total for c, j in zip(com, jaw_com)]
            d = [j - c for j, c in zip(jaw_com, com_total)]
            s = [mass * (c - ct) for c, ct in zip(com, com_total)]
            inertia = [float(row["Ixx_kgm2"]), float(row["Izz_kgm2"]), float(row["Iyy_kgm2"])]
            for axis in range(3):
                others = [a for a in range(3) if a != axis]
                inertia[axis] += jaw_mass * sum(d[a] ** 2 for a in others) + sum(s[a] ** 2 for a in others) / mass
            mass, com = total, com_total
        else:
            mass *= neck_mass_scale(bodies)
            height = centre_below[names[i + 1]][2] - centre_below[name][2]
            inertia = elliptic_slice_inertia(mass, height, cal["neck_slice_scale"])
        body_list.append({"name": name, "mass_kg": round(mass, 6), "inertia_kg_m2": rounded(inertia, 8), "com_m": rounded(com)})

    fit = json.loads(INVITRO_3D_FIT.read_text())["rotational_stiffness_nm_per_rad"] if INVITRO_3D_FIT.exists() else {}
    bushings = []
    for i in range(1, len(names)):
        lower, upper = names[i - 1], names[i]
        level = f"{'C0' if upper == 'head' else upper}_{lower}"
        c_t = cal["disc_translational_damping_n_s_per_m"]
        disc = dict(DISC, translational_damping_n_s_per_m=DISC["translational_damping_n_s_per_m"] if c_t is None else [c_t] * 3,
                    rotational_damping_nm_s_per_rad=[cal["disc_rotational_damping_nm_s_per_rad"]] * 3)
        params = dict(disc)
        if level in WHITE_PANJABI_FE_ROM_DEG:
            mean_rom = sum(WHITE_PANJABI_FE_ROM_DEG[k] for k in MORONEY_LEVELS) / len(MORONEY_LEVELS)
            k = [x * cal["disc_rotational_stiffness_scale"] for x in DISC["rotational_stiffness_nm_per_rad"]]
            k[1] = k[1] * mean_rom / WHITE_PANJABI_FE_ROM_DEG[level]
            params["rotational_stiffness_nm_per_rad"] = rounded(k, 3)
        if level in UPPER:
            params = dict(disc, translational_stiffness_n_per_m=UPPER_TRANSLATIONAL, rotational_stiffness_nm_per_rad=UPPER[level])
        if level in fit:
            k = list(params["rotational_stiffness_nm_per_rad"])
            k[0], k[2] = fit[level]
            params["rotational_stiffness_nm_per_rad"] = rounded(k, 3)
        lateral, axial = WHITE_PANJABI_ONE_SIDE_DEG[level]
        stop = cal["stop_stiffness_nm_per_rad"]
        params["rotation_limit_rad"] = [round(math.radians(lateral), 6), None, round(math.radians(axial), 6)]
        params["stop_stiffness_nm_per_rad"] = [stop, 0.0, stop]
        bushings.append({"name": level, "lower": lower, "upper": upper, "centre_m": rounded(level_centre[level]), **params})

    mean = json.loads(CURVES.read_text())["ligaments"]
    fs = cal["ligament_force_scale"]
    curves = {k: {"deflection_step_m": v["displacement_step_mm"] * 1e-3, "force_n": v["force_n"] if fs == 1.0 else rounded([f * fs for f in v["force_n"]]),
                  "source": "Mattucci & Cronin 2015 mean curve" + (f", force x {fs:g} (calibrated)" if fs != 1.0 else "")}
              for k, v in mean.items()}
    failure = {k: round(v["failure_force_n_mean"] * fs, 3) for k, v in mean.items()}
    stiffness = {k: v["linear_stiffness_n_per_mm"] * 1e3 * fs for k, v in mean.items()}
    for k, (kn, toe, fail) in TOE_LINEAR.items():
        curves[k] = dict(toe_linear_curve(kn * fs, toe, fail * fs), source="toe-linear, stiffness and toe ESTIMATE, failure force cited in studies/derive_model.py")
        failure[k], stiffness[k] = round(fail * fs, 3), kn * 1e3 * fs

    def ligament(name, kind, a, b, pa, pb, curve, slack):
        length = math.dist(pa, pb)
        return {"name": name, "kind": kind, "body_a": a, "body_b": b, "point_a_m": rounded(pa), "point_b_m": rounded(pb),
                "curve": curve, "slack_length_m": round(length + slack * cal["ligament_slack_scale"], 7),
                "damping_n_s_per_m": round(stiffness[curve] * cal["ligament_relaxation_s"], 3), "failure_force_n": failure[curve]}

    ligaments, facets = [], []
    for i in range(1, len(names)):
        lower, upper = names[i - 1], names[i]
        if upper in ("C1", "head"):
            continue
        level = f"{upper}_{lower}"
        c = level_centre[level]
        for kind, (up, lo) in LOWER_LIGAMENTS.items():
            sides = [("_L", up, lo), ("_R", mirror(up), mirror(lo))] if up[1] else [("", up, lo)]
            for suffix, u, lo_point in sides:
                ligaments.append(ligament(f"{kind}_{level}{suffix}", kind, upper, lower, add(c, u), add(c, lo_point), kind, LIGAMENT_SLACK_M[kind]))
        angle = math.radians(FACET_ANGLE_DEG[lower])
        normal = [-math.sin(angle), 0.0, math.cos(angle)]
        for suffix, y in (("_L", 0.021), ("_R", -0.021)):
            facets.append({"name": f"facet_{level}{suffix}", "lower": lower, "upper": upper, "centre_m": rounded(add(c, [-0.016, y, 0.0])),
                           "normal": rounded(normal, 9), "gap_m": FACET_GAP_M, "stiffness_n_per_m": FACET_STIFFNESS_N_PER_M,
                           "damping_n_s_per_m": FACET_DAMPING_N_S_PER_M})
    anchors = {"oc": level_centre["C0_C1"], "c12": level_centre["C1_C2"]}
    for name, kind, a, b, (ra, pa), (rb, pb), curve, mirrored in UPPER_LIGAMENTS:
        pa, pb = add(anchors[ra], pa), add(anchors[rb], pb)
        if mirrored:
            ligaments.append(ligament(f"{name}_L", kind, a, b, pa, pb, curve, UPPER_LIGAMENT_SLACK_M))
            ligaments.append(ligament(f"{name}_R", kind, a, b, mirror(pa), mirror(pb), curve, UPPER_LIGAMENT_SLACK_M))
        else:
            ligaments.append(ligament(name, kind, a, b, pa, pb, curve, UPPER_LIGAMENT_SLACK_M))

    model = {
        "name": "neckgym default head-neck (Mortensen 2018 geometry)",
        "provenance": [
            "generated by studies/derive_model.py; do not edit by hand",
            "joint centres, masses, centres of mass, head inertia: Mortensen, Vasavada & Merryweather 2018 OpenSim HYOID neck (neutral posture), axes converted to +x forward, +y left, +z up, origin at C7/T1",
            "vertebra inertias: uniform elliptic-cylinder neck slices, 0.12 m breadth and depth (ANSUR, Gordon et al. 1989)",
            "lower cervical ligament curves and static failure forces: Mattucci & Cronin 2015 mean curves",
            "transverse and alar failure forces: Dvorak et al. 1988; toe-linear stiffness and toe: estimates",
            "disc targets: Moroney et al. 1988; upper-cervical rotations: Panjabi et al. 1989; facet angles: PMC2219934",
            "lateral bending and axial rotation stiffness: fitted to Panjabi et al. 2001 at ±1.5 N·m (data/validation/invitro_3d_fit.json); end-of-range stops past the White & Panjabi 1990 ranges (lateral, axial), stiffness an estimate from articular contact",
            "facet contact stiffness and gap, ligament attachment offsets: estimates",
            "load cell: the Kang et al. 2018 mini-sled's section below the potted T1, from the SAFER HBM validation catalogue (data/scenarios/kang_load_cell.json, scripts/derive_kang_load_cell.py)",
            "calibrated within cited bounds against the NBDL 15 g mean corridor by studies/calibrate.py (data/validation/calibration_result.json): "
            + ", ".join(f"{k} {v}" for k, v in cal.items()),
            f"muscle Fmax of the muscles that cross C7/T1 scaled by role (flexors {MUSCLE_FORCE_SCALE['flexors']}, extensors "
            f"{MUSCLE_FORCE_SCALE['extensors']}) to the Happee & Thunnissen strength target, 100 N·m extension and 44 N·m flexion at T1, "
            "at sigma_max 1.0 MPa; every muscle then by the calibrated muscle_stress_scale (sigma_max / 1.0 MPa, muscle_force_scale)",
            f"C1-C7 masses x {neck_mass_scale(bodies):.3f}: head and neck {100 * HEAD_NECK_MASS_FRACTION:g} % of a {BODY_MASS_KG:g} kg male (de Leva 1996)",
            "muscles: Mortensen 2018 maximum isometric forces, optimal fibre and tendon slack lengths and path points (skull/jaw on the head; thorax, ribcage, scapulae, clavicles on T1); via points added on intermediate vertebrae where the neutral line of action crosses each vertebra's horizontal plane; left and right paths made exact mirrors (mean of each pair; Geniohyoid and Stylohyoid differ by up to 1.2 mm in the data)",
        ],
        "timestep_s": TIMESTEP_S,
        "integrator": INTEGRATOR,
        "matrix_refresh_steps": MATRIX_REFRESH_STEPS,
        "bodies": body_list,
        "landmarks": {"head_body": "head", "occipital_condyle_m": rounded(level_centre["C0_C1"]), "t1_origin_m": [0.0, 0.0, 0.0],
                      # the C7/T1 centre (the origin) stands for T1's superior endplate centre
                      "load_cell_m": json.loads(KANG_LOAD_CELL.read_text())["section_from_t1_endplate_m"]},
        "bushings": bushings,
        "ligament_curves": curves,
        "ligaments": ligaments,
        "facets": facets,
        "muscle_force_scale": {k: cal["muscle_stress_scale"] for k in MUSCLE_FORCE_SCALE},
        "muscles": muscles(src, origin, names, centre_below),
    }
    if cal["pe_rest_length_factor"] != MADYMO_PE_REST_LENGTH_FACTOR:
        # the rest of the Hill set stays the MADYMO one (the file's defaults)
        model["muscle_parameters"] = {"pe_rest_length_factor": cal["pe_rest_length_factor"]}
    return model


def flexibility_limits(model_path):
    """The model's own flexibility test (`neckgym flexibility`): each level's rotation (deg) under
    1.5 N·m on the head of its ligamentous spine, IV-NIC's physiological limits."""
    cli = REPO / "target" / "release" / "neckgym"
    if not cli.exists():
        sys.exit(f"{cli} is missing: cargo build --release --bin neckgym first")
    done = subprocess.run([str(cli), "flexibility", "--json", "--model", str(model_path)],
                          capture_output=True, text=True, check=True)
    return {level: {k: round(v, 3) for k, v in limits.items()}
            for level, limits in json.loads(done.stdout).items()}


def main():
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_IN
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else DEFAULT_OUT
    model = build_model(src)
    body_list, bushings, ligaments, facets = model["bodies"], model["bushings"], model["ligaments"], model["facets"]
    out.write_text(json.dumps(model, indent=1) + "\n")
    model["physiological_limits"] = flexibility_limits(out)
    out.write_text(json.dumps(model, indent=1) + "\n")
    via = sum(len(m["path"]) for m in model["muscles"]) - sum(1 for _ in csv.DictReader(open(src / "mortensen2018_muscle_pathpoints.csv")))
    print(f"wrote {out}: {len(body_list)} bodies, {len(bushings)} bushings, {len(ligaments)} ligaments, {len(facets)} facets, "
          f"{len(model['muscles'])} muscles with {via} added via points")


if __name__ == "__main__":
    main()
