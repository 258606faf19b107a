//! The immutable model: bodies, landmarks and the parameters of every force element.
//!
//! A [`Model`] is compiled once from a [`ModelFile`] (validated, points turned body-local)
//! and then shared, read-only, by any number of simulations.

mod activation;
mod file;
mod force_curve;
mod validate;

pub use activation::ActivationRates;
pub use file::*;
pub use force_curve::ForceCurve;
pub use validate::{ModelError, MAX_MATRIX_REFRESH_STEPS};

use crate::units::G_M_PER_S2;
use nalgebra::{Point3, Vector3};
use std::ops::Range;

/// The default model, embedded so that nothing has to be found on disk.
pub const DEFAULT_MODEL_JSON: &str = include_str!("default_model.json");

/// Index of the driven T1 body in every per-body array.
pub const T1: usize = 0;

#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub mass_kg: f64,
    /// Principal inertia about the CoM in the body frame (kg·m²).
    pub inertia_kg_m2: Vector3<f64>,
    /// CoM at neutral, lab frame (m).
    pub neutral_com_m: Point3<f64>,
}

#[derive(Debug, Clone)]
pub struct Bushing {
    pub name: String,
    pub lower: usize,
    pub upper: usize,
    /// Centre relative to each body's CoM, body frame (m).
    pub local_lower_m: Vector3<f64>,
    pub local_upper_m: Vector3<f64>,
    pub translational_stiffness_n_per_m: Vector3<f64>,
    pub rotational_stiffness_nm_per_rad: Vector3<f64>,
    pub translational_damping_n_s_per_m: Vector3<f64>,
    pub rotational_damping_nm_s_per_rad: Vector3<f64>,
    /// Range of motion to each side about x, y, z (rad); infinite about an axis with no stop.
    pub rotation_limit_rad: Vector3<f64>,
    /// End-of-range stop stiffness past the limit (N·m/rad).
    pub stop_stiffness_nm_per_rad: Vector3<f64>,
}

#[derive(Debug, Clone)]
pub struct Ligament {
    pub name: String,
    pub kind: String,
    pub body_a: usize,
    pub body_b: usize,
    pub local_a_m: Vector3<f64>,
    pub local_b_m: Vector3<f64>,
    pub curve: usize,
    pub force_scale: f64,
    pub slack_length_m: f64,
    pub damping_n_s_per_m: f64,
    pub failure_force_n: f64,
}

#[derive(Debug, Clone)]
pub struct Facet {
    pub name: String,
    pub lower: usize,
    pub upper: usize,
    /// Articular surface point of the lower body, lower body frame (m).
    pub local_surface_m: Vector3<f64>,
    /// Surface normal, lower body frame (unit).
    pub local_normal: Vector3<f64>,
    /// Contact point of the upper body, upper body frame (m); it sits `gap_m` above the surface at neutral.
    pub local_contact_m: Vector3<f64>,
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
}

#[derive(Debug, Clone)]
pub struct Landmarks {
    pub head: usize,
    /// Occipital condyle relative to the head CoM, head frame (m).
    pub oc_local_m: Vector3<f64>,
    /// T1 origin relative to the T1 body origin, T1 frame (m).
    pub t1_origin_local_m: Vector3<f64>,
    /// The load cell under a potted T1 relative to the T1 body origin, T1 frame (m).
    pub load_cell_local_m: Vector3<f64>,
}

/// One point of a muscle path, on a body.
#[derive(Debug, Clone)]
pub struct MusclePoint {
    pub body: usize,
    /// Relative to the body's CoM, body frame (m).
    pub local_m: Vector3<f64>,
}

#[derive(Debug, Clone)]
pub struct Muscle {
    pub name: String,
    pub side: Side,
    /// Lowest and highest body on the path (indices from T1 up): the levels it spans.
    pub span: (usize, usize),
    /// Its points in `Model::muscle_points`, origin first.
    pub points: Range<usize>,
    /// Maximum isometric force (N), the data's value times `muscle_force_scale`.
    pub max_isometric_force_n: f64,
    pub tendon_slack_length_m: f64,
    /// CE optimum length (m).
    pub optimum_length_m: f64,
    /// Maximum shortening velocity (m/s).
    pub max_velocity_m_per_s: f64,
    /// Path length at neutral (m).
    pub neutral_length_m: f64,
    /// Moment of a unit tension at neutral on the bodies above the lowest one, about the joint
    /// centre above it, lab axes (m): + y flexes, + x tilts right, + z turns left.
    pub moment_arm_m: Vector3<f64>,
}

impl Muscle {
    /// CE length over its optimum for a path length (m); the tendon is rigid.
    #[inline]
    pub fn relative_length(&self, path_length_m: f64) -> f64 {
        (path_length_m - self.tendon_slack_length_m) / self.optimum_length_m
    }

    /// Flexes the levels it spans (else extends them).
    pub fn is_flexor(&self) -> bool {
        self.moment_arm_m.y > 0.0
    }
}

/// A joint level between two adjacent bodies, for intervertebral rotations.
#[derive(Debug, Clone)]
pub struct Level {
    /// e.g. "C0_C1", "C7_T1".
    pub name: String,
    pub lower: usize,
    pub upper: usize,
}

#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    pub provenance: Vec<String>,
    /// Physics step (s).
    pub timestep_s: f64,
    pub integrator: Integrator,
    /// Most steps the implicit step keeps one matrix ([`ModelFile::matrix_refresh_steps`]).
    pub matrix_refresh_steps: usize,
    /// Conjugate-gradient iterations after each implicit solve ([`ModelFile::solve_refinements`]).
    pub solve_refinements: usize,
    /// Gravity (m/s²), lab frame: zero unless a run turns it on ([`Model::with_gravity`]), as
    /// in the reference impact studies. A setting of the model, as MuJoCo keeps it in `m->opt`.
    pub gravity_m_per_s2: Vector3<f64>,
    pub bodies: Vec<Body>,
    pub landmarks: Landmarks,
    pub bushings: Vec<Bushing>,
    pub curves: Vec<ForceCurve>,
    pub curve_names: Vec<String>,
    pub ligaments: Vec<Ligament>,
    pub facets: Vec<Facet>,
    /// Adjacent body pairs from T1 upwards (body i-1 → i).
    pub levels: Vec<Level>,
    pub muscle_parameters: HillParameters,
    /// Per-step activation and velocity-filter gains for `timestep_s`.
    pub activation_rates: ActivationRates,
    pub muscles: Vec<Muscle>,
    /// The path points of all muscles, muscle after muscle.
    pub muscle_points: Vec<MusclePoint>,
    /// Per level, in the order of `levels`: its physiological rotation limits, if the file
    /// gives them ([`ModelFile::physiological_limits`]).
    pub physiological_limits: Option<Vec<RotationLimits>>,
}

impl Model {
    /// The embedded default model.
    pub fn default_model() -> Model {
        Model::from_json(DEFAULT_MODEL_JSON).expect("the embedded default model is valid")
    }

    /// This model with standard gravity along −z if `on`, else with none.
    pub fn with_gravity(mut self, on: bool) -> Model {
        self.gravity_m_per_s2 = if on {
            Vector3::new(0.0, 0.0, -G_M_PER_S2)
        } else {
            Vector3::zeros()
        };
        self
    }

    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        let file: ModelFile = crate::json::from_str(text).map_err(ModelError::Parse)?;
        Model::compile(&file)
    }

    pub fn from_path(path: &std::path::Path) -> Result<Model, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Io(format!("{}: {e}", path.display())))?;
        Model::from_json(&text)
    }

    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Index of the muscle with this name.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Validate a model file and turn its lab-frame points into body-local ones.
    pub fn compile(file: &ModelFile) -> Result<Model, ModelError> {
        validate::validate(file)?;
        let bodies: Vec<Body> = file
            .bodies
            .iter()
            .map(|b| Body {
                name: b.name.clone(),
                mass_kg: b.mass_kg,
                inertia_kg_m2: Vector3::from(b.inertia_kg_m2),
                neutral_com_m: Point3::from(b.com_m),
            })
            .collect();
        let index = |name: &str| validated_index(&bodies, name);
        let local = |body: usize, p: &[f64; 3]| Point3::from(*p) - bodies[body].neutral_com_m;

        let bushings: Vec<Bushing> = file
            .bushings
            .iter()
            .map(|b| {
                let (lower, upper) = (index(&b.lower), index(&b.upper));
                Bushing {
                    name: b.name.clone(),
                    lower,
                    upper,
                    local_lower_m: local(lower, &b.centre_m),
                    local_upper_m: local(upper, &b.centre_m),
                    translational_stiffness_n_per_m: b.translational_stiffness_n_per_m.into(),
                    rotational_stiffness_nm_per_rad: b.rotational_stiffness_nm_per_rad.into(),
                    translational_damping_n_s_per_m: b.translational_damping_n_s_per_m.into(),
                    rotational_damping_nm_s_per_rad: b.rotational_damping_nm_s_per_rad.into(),
                    rotation_limit_rad: b
                        .rotation_limit_rad
                        .map(|l| l.unwrap_or(f64::INFINITY))
                        .into(),
                    stop_stiffness_nm_per_rad: b.stop_stiffness_nm_per_rad.into(),
                }
            })
            .collect();

        let curve_names: Vec<String> = file.ligament_curves.keys().cloned().collect();
        let curves = file
            .ligament_curves
            .values()
            .map(|c| ForceCurve::new(c.deflection_step_m, c.force_n.clone()))
            .collect();
        let ligaments = file
            .ligaments
            .iter()
            .map(|l| {
                let (a, b) = (index(&l.body_a), index(&l.body_b));
                let neutral_length = (Point3::from(l.point_b_m) - Point3::from(l.point_a_m)).norm();
                Ligament {
                    name: l.name.clone(),
                    kind: l.kind.clone(),
                    body_a: a,
                    body_b: b,
                    local_a_m: local(a, &l.point_a_m),
                    local_b_m: local(b, &l.point_b_m),
                    curve: curve_names
                        .iter()
                        .position(|n| *n == l.curve)
                        .expect("validated curve"),
                    force_scale: l.force_scale,
                    slack_length_m: l.slack_length_m.unwrap_or(neutral_length),
                    damping_n_s_per_m: l.damping_n_s_per_m,
                    failure_force_n: l.failure_force_n,
                }
            })
            .collect();

        let facets = file
            .facets
            .iter()
            .map(|f| {
                let (lower, upper) = (index(&f.lower), index(&f.upper));
                let normal = Vector3::from(f.normal).normalize();
                let centre = Point3::from(f.centre_m);
                Facet {
                    name: f.name.clone(),
                    lower,
                    upper,
                    local_surface_m: (centre - normal * (0.5 * f.gap_m))
                        - bodies[lower].neutral_com_m,
                    local_normal: normal,
                    local_contact_m: (centre + normal * (0.5 * f.gap_m))
                        - bodies[upper].neutral_com_m,
                    stiffness_n_per_m: f.stiffness_n_per_m,
                    damping_n_s_per_m: f.damping_n_s_per_m,
                }
            })
            .collect();

        let head = index(&file.landmarks.head_body);
        let landmarks = Landmarks {
            head,
            oc_local_m: local(head, &file.landmarks.occipital_condyle_m),
            t1_origin_local_m: local(crate::model::T1, &file.landmarks.t1_origin_m),
            load_cell_local_m: local(crate::model::T1, &file.landmarks.load_cell_m),
        };
        // the head is C0 in level names, as in the anatomical convention (C0_C1)
        let label = |i: usize| {
            if i == head {
                "C0".to_string()
            } else {
                bodies[i].name.clone()
            }
        };
        let levels: Vec<Level> = (1..bodies.len())
            .map(|i| Level {
                name: format!("{}_{}", label(i), label(i - 1)),
                lower: i - 1,
                upper: i,
            })
            .collect();

        let names: Vec<&str> = levels.iter().map(|l| l.name.as_str()).collect();
        let physiological_limits = validate::physiological_limits(file, &names)?;
        let (muscles, muscle_points) = compile_muscles(file, &bodies, &bushings);
        Ok(Model {
            physiological_limits,
            muscle_parameters: file.muscle_parameters,
            activation_rates: ActivationRates::new(&file.muscle_parameters, file.timestep_s),
            muscles,
            muscle_points,
            name: file.name.clone(),
            provenance: file.provenance.clone(),
            timestep_s: file.timestep_s,
            integrator: file.integrator,
            matrix_refresh_steps: file.matrix_refresh_steps as usize,
            solve_refinements: file.solve_refinements() as usize,
            gravity_m_per_s2: Vector3::zeros(),
            bodies,
            landmarks,
            bushings,
            curves,
            curve_names,
            ligaments,
            facets,
            levels,
        })
    }
}

/// Index of a body whose name validation has already checked.
fn validated_index(bodies: &[Body], name: &str) -> usize {
    bodies
        .iter()
        .position(|b| b.name == name)
        .expect("validated body name")
}

/// Muscles with body-local points, spans and neutral moment arms (validated file).
fn compile_muscles(
    file: &ModelFile,
    bodies: &[Body],
    bushings: &[Bushing],
) -> (Vec<Muscle>, Vec<MusclePoint>) {
    let index = |name: &str| validated_index(bodies, name);
    let hill = &file.muscle_parameters;
    let mut points = Vec::new();
    let mut muscles = Vec::new();
    for m in &file.muscles {
        let start = points.len();
        let path: Vec<(usize, Point3<f64>)> = m
            .path
            .iter()
            .map(|p| (index(&p.body), Point3::from(p.point_m)))
            .collect();
        points.extend(path.iter().map(|(b, p)| MusclePoint {
            body: *b,
            local_m: p - bodies[*b].neutral_com_m,
        }));
        let lowest = path.iter().map(|(b, _)| *b).min().expect("validated path");
        let highest = path.iter().map(|(b, _)| *b).max().expect("validated path");
        // the joint centre above the lowest body: where a bushing has it as the lower body
        let joint = bushings
            .iter()
            .find(|b| b.lower == lowest)
            .map(|b| bodies[lowest].neutral_com_m + b.local_lower_m)
            .unwrap_or(bodies[lowest].neutral_com_m);
        let mut moment_arm = Vector3::zeros();
        let mut length = 0.0;
        for w in path.windows(2) {
            let ((ba, pa), (bb, pb)) = (w[0], w[1]);
            let dir = (pb - pa).normalize();
            length += (pb - pa).norm();
            // unit tension pulls a towards b and b towards a; sum the moments on bodies above the lowest
            if ba != lowest {
                moment_arm += (pa - joint).cross(&dir);
            }
            if bb != lowest {
                moment_arm += (pb - joint).cross(&(-dir));
            }
        }
        let optimum = hill.optimum_length_factor * (length - m.tendon_slack_length_m);
        let scale = if moment_arm.y > 0.0 {
            file.muscle_force_scale.flexors
        } else {
            file.muscle_force_scale.extensors
        };
        muscles.push(Muscle {
            name: m.name.clone(),
            side: m.side,
            span: (lowest, highest),
            points: start..points.len(),
            max_isometric_force_n: m.max_isometric_force_n * scale,
            tendon_slack_length_m: m.tendon_slack_length_m,
            optimum_length_m: optimum,
            max_velocity_m_per_s: hill.max_shortening_velocity_lopt_per_s * optimum,
            neutral_length_m: length,
            moment_arm_m: moment_arm,
        });
    }
    (muscles, points)
}
