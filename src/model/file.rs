//! The model file schema: what a JSON model file holds, before validation.
//!
//! Every point is given in the **lab frame at the neutral posture** (+x forward, +y left,
//! +z up, metres); [`crate::model::Model::compile`] turns them into body-local points.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub name: String,
    /// Where each part of the model comes from (free text, one entry per source).
    #[serde(default)]
    pub provenance: Vec<String>,
    /// Physics step of the integrator (s).
    pub timestep_s: f64,
    /// How the step is integrated; explicit when absent.
    #[serde(default)]
    pub integrator: Integrator,
    /// The implicit step keeps its matrix (the elements' Jacobians and its factor) for at most
    /// this many steps, and rebuilds it sooner whenever an element starts or stops carrying
    /// tension; 1 rebuilds it every step. A count of steps, not a time, so that the matrix's
    /// lag shrinks with the step and the step stays second order. In [1, 100]; 8 when absent
    /// (docs/integrator.md). The explicit integrator has no matrix.
    #[serde(default = "default_matrix_refresh_steps")]
    pub matrix_refresh_steps: u32,
    /// Conjugate-gradient iterations on the exact matrix after each implicit step's solve: they
    /// recover the muscles that couple non-adjacent vertebrae, which the factor only bounds. In
    /// [0, 8]; when absent, 1 at steps of 0.5 ms and below and 2 above, where the kept matrix
    /// lags further (docs/integrator.md). The explicit integrator has no matrix.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_refinements: Option<u32>,
    /// Rigid bodies; `bodies[0]` is the driven T1, the others are free.
    pub bodies: Vec<BodyFile>,
    /// Anatomical landmarks used by the responses.
    pub landmarks: LandmarksFile,
    /// 6-DOF linear viscoelastic bushings (intervertebral discs and upper-cervical articulations).
    pub bushings: Vec<BushingFile>,
    /// Tabulated ligament force-deflection curves, by name.
    pub ligament_curves: BTreeMap<String, ForceCurveFile>,
    pub ligaments: Vec<LigamentFile>,
    pub facets: Vec<FacetFile>,
    /// Hill muscle parameters shared by all muscles (the MADYMO set by default).
    #[serde(default)]
    pub muscle_parameters: HillParameters,
    /// Multipliers on the data's maximum isometric forces by sagittal role (a stress scaling).
    #[serde(default)]
    pub muscle_force_scale: MuscleForceScale,
    #[serde(default)]
    pub muscles: Vec<MuscleFile>,
    /// Each level's physiological rotation limits by name (e.g. "C7_T1"): the ligamentous
    /// spine's own rotation under the flexibility test's pure moment on the head (IV-NIC's
    /// denominator). Written by `neckgym flexibility --write`; computed by the rating when
    /// absent. Given, it names every level once.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub physiological_limits: BTreeMap<String, RotationLimits>,
}

/// One level's physiological rotation limits (deg, each > 0): its rotation from neutral, in
/// each of the six directions, under the flexibility test's moment (Panjabi et al. 2005:
/// 1.5 N·m on the head of the whole ligamentous cervical spine).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationLimits {
    pub flexion_deg: f64,
    pub extension_deg: f64,
    pub lateral_right_deg: f64,
    pub lateral_left_deg: f64,
    pub axial_left_deg: f64,
    pub axial_right_deg: f64,
}

/// The six directions of a level's rotation: (name, rotation-vector axis (0 x, 1 y, 2 z),
/// sign), in the order of [`RotationLimits::values`]. +y is flexion, +x bends the upper body
/// to the right, +z turns it to the left.
pub const ROTATION_DIRECTIONS: [(&str, usize, f64); 6] = [
    ("flexion", 1, 1.0),
    ("extension", 1, -1.0),
    ("lateral_right", 0, 1.0),
    ("lateral_left", 0, -1.0),
    ("axial_left", 2, 1.0),
    ("axial_right", 2, -1.0),
];

impl RotationLimits {
    /// The limits in the order of [`ROTATION_DIRECTIONS`] (deg).
    pub fn values(&self) -> [f64; 6] {
        [
            self.flexion_deg,
            self.extension_deg,
            self.lateral_right_deg,
            self.lateral_left_deg,
            self.axial_left_deg,
            self.axial_right_deg,
        ]
    }

    /// Limits from values in the order of [`ROTATION_DIRECTIONS`] (deg).
    pub fn from_values(v: [f64; 6]) -> Self {
        RotationLimits {
            flexion_deg: v[0],
            extension_deg: v[1],
            lateral_right_deg: v[2],
            lateral_left_deg: v[3],
            axial_left_deg: v[4],
            axial_right_deg: v[5],
        }
    }
}

fn default_matrix_refresh_steps() -> u32 {
    8
}

impl ModelFile {
    /// The implicit step's refinements: the file's, or the default for its step.
    pub fn solve_refinements(&self) -> u32 {
        self.solve_refinements
            .unwrap_or(if self.timestep_s <= 0.5e-3 { 1 } else { 2 })
    }
}

/// The time integrator of the physics step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: the converged reference at small steps; a model file
    /// that names no integrator gets it.
    #[default]
    Explicit,
    /// Linearly implicit midpoint on the stiff and damped elements (`step::implicit`):
    /// stable at 1 ms, accurate at the embedded model's 0.5 ms (docs/integrator.md).
    Implicit,
}

impl Integrator {
    /// The step (s) `neckgym model --integrator` and `neckgym.write_model` give the embedded
    /// model with this integrator: explicit 0.05 ms (its 0.17–0.24 kg vertebrae on the stiff
    /// discs diverge at 0.1 ms), implicit 0.5 ms (1 ms is faster but misses the converged
    /// ratings by up to 0.012 and the peak head rotation by up to 1.5°, and its facet and
    /// ligament peaks by up to 46 %: docs/integrator.md).
    pub fn default_timestep_s(self) -> f64 {
        match self {
            Integrator::Explicit => 5e-5,
            Integrator::Implicit => 5e-4,
        }
    }
}

/// Multipliers on Fmax for the muscles that flex and that extend the levels they span.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleForceScale {
    pub flexors: f64,
    pub extensors: f64,
}

impl Default for MuscleForceScale {
    fn default() -> Self {
        MuscleForceScale {
            flexors: 1.0,
            extensors: 1.0,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    pub name: String,
    /// Mass (kg); unused for the driven body.
    pub mass_kg: f64,
    /// Principal moments of inertia about the centre of mass, along the lab axes at neutral (kg·m²).
    pub inertia_kg_m2: [f64; 3],
    /// Centre of mass at neutral, lab frame (m); the body frame's origin.
    pub com_m: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarksFile {
    /// Body carrying the occipital condyles (the head).
    pub head_body: String,
    /// Occipital condyle (C0/C1 joint centre) at neutral, lab frame (m).
    pub occipital_condyle_m: [f64; 3],
    /// T1 reference point (C7/T1 joint centre) at neutral, lab frame (m): origin of the T1 frame.
    pub t1_origin_m: [f64; 3],
    /// The section a load cell under a potted T1 reads, at neutral, lab frame (m): the
    /// `load_cell_*` responses are taken about it (the Kang et al. 2018 mini-sled's, derived by
    /// scripts/derive_kang_load_cell.py).
    pub load_cell_m: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BushingFile {
    pub name: String,
    /// Lower body (the bushing frame moves with it).
    pub lower: String,
    pub upper: String,
    /// Bushing centre at neutral, lab frame (m).
    pub centre_m: [f64; 3],
    /// Translational stiffness along the lower body's x, y, z (N/m).
    pub translational_stiffness_n_per_m: [f64; 3],
    /// Rotational stiffness about x (lateral bending), y (flexion), z (axial) (N·m/rad).
    pub rotational_stiffness_nm_per_rad: [f64; 3],
    /// Translational damping (N·s/m).
    pub translational_damping_n_s_per_m: [f64; 3],
    /// Rotational damping (N·m·s/rad).
    pub rotational_damping_nm_s_per_rad: [f64; 3],
    /// Range of motion about x, y, z to each side (rad): past it the rotation meets the
    /// joint's end-of-range stop. `null` (or absent): no stop about that axis.
    #[serde(default)]
    pub rotation_limit_rad: [Option<f64>; 3],
    /// Stiffness of the end-of-range stop about x, y, z (N·m/rad), past the limit.
    #[serde(default)]
    pub stop_stiffness_nm_per_rad: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceCurveFile {
    /// Deflection between table entries (m).
    pub deflection_step_m: f64,
    /// Force at deflection `i * deflection_step_m` (N); starts at 0, non-decreasing.
    pub force_n: Vec<f64>,
    /// Where the curve comes from.
    #[serde(default)]
    pub source: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LigamentFile {
    pub name: String,
    /// Ligament type, e.g. "ALL", "CL", "alar" (used for grouping in reports).
    pub kind: String,
    pub body_a: String,
    pub body_b: String,
    /// Attachment on `body_a` at neutral, lab frame (m).
    pub point_a_m: [f64; 3],
    pub point_b_m: [f64; 3],
    /// Name of an entry of `ligament_curves`.
    pub curve: String,
    /// Multiplier on the curve's force (dimensionless).
    #[serde(default = "one")]
    pub force_scale: f64,
    /// Slack length (m); defaults to the neutral length (taut but unloaded at neutral).
    #[serde(default)]
    pub slack_length_m: Option<f64>,
    /// Viscous damping while taut (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Static (quasi-static) failure force (N); injury reports use 2.7 × this as the dynamic failure force.
    pub failure_force_n: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FacetFile {
    pub name: String,
    pub lower: String,
    pub upper: String,
    /// Mid-point of the joint space at neutral, lab frame (m).
    pub centre_m: [f64; 3],
    /// Normal of the lower body's articular surface, pointing towards the upper body (unit, lab frame at neutral).
    pub normal: [f64; 3],
    /// Cartilage gap at neutral (m): contact starts when it closes.
    pub gap_m: f64,
    /// Penalty stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Contact damping (N·s/m), active only in contact.
    pub damping_n_s_per_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPointFile {
    pub body: String,
    /// Point at neutral, lab frame (m).
    pub point_m: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleFile {
    pub name: String,
    pub side: Side,
    /// Maximum isometric force Fmax (N).
    pub max_isometric_force_n: f64,
    /// Optimal fibre length of the source model (m); the CE optimum follows `muscle_parameters`.
    pub optimal_fiber_length_m: f64,
    /// Tendon slack length (m); the tendon is rigid, so CE length = path length − this.
    pub tendon_slack_length_m: f64,
    /// Origin, via points and insertion, in order: the muscle slides freely through the via points.
    pub path: Vec<PathPointFile>,
}

/// Hill-type CE + PE parameters (MADYMO set) and activation dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HillParameters {
    /// CE optimum length as a multiple of the neutral CE length.
    pub optimum_length_factor: f64,
    /// PE rest length as a multiple of the neutral CE length: the MADYMO set puts it at the CE
    /// optimum (1.2); 1.0 stretches the passive tissue from the neutral posture on.
    pub pe_rest_length_factor: f64,
    /// Maximum shortening velocity (optimum lengths per second).
    pub max_shortening_velocity_lopt_per_s: f64,
    /// Force-velocity shape while shortening (dimensionless).
    pub shortening_shape: f64,
    /// Force-velocity shape while lengthening (dimensionless).
    pub lengthening_shape: f64,
    /// Force limit while lengthening, relative to Fmax.
    pub max_lengthening_force: f64,
    /// Width of the Gaussian force-length relation (relative length).
    pub force_length_width: f64,
    /// PE strain at which the PE force equals Fmax.
    pub pe_strain_at_fmax: f64,
    /// Exponential shape of the PE.
    pub pe_shape: f64,
    /// Neural excitation → excitation state time constant (s).
    pub neural_time_constant_s: f64,
    /// Excitation state → active state time constant while rising (s).
    pub activation_time_constant_s: f64,
    /// Excitation state → active state time constant while falling (s).
    pub deactivation_time_constant_s: f64,
    /// Low-pass time constant on the lengthening velocity seen by the force-velocity relation (s):
    /// stands in for series (tendon) compliance and keeps the explicit step stable.
    pub velocity_filter_time_constant_s: f64,
}

impl HillParameters {
    /// The MADYMO curved-muscle set.
    pub const MADYMO: HillParameters = HillParameters {
        optimum_length_factor: 1.2,
        pe_rest_length_factor: 1.2,
        max_shortening_velocity_lopt_per_s: 5.0,
        shortening_shape: 0.5,
        lengthening_shape: 0.05,
        max_lengthening_force: 1.5,
        force_length_width: 0.54,
        pe_strain_at_fmax: 0.8,
        pe_shape: 10.0,
        neural_time_constant_s: 0.045,
        activation_time_constant_s: 0.010,
        deactivation_time_constant_s: 0.040,
        velocity_filter_time_constant_s: 0.002,
    };
}

impl Default for HillParameters {
    fn default() -> Self {
        HillParameters::MADYMO
    }
}

fn one() -> f64 {
    1.0
}
