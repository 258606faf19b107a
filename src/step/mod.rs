//! The physics step as named stages:
//! prescribed T1 motion → muscle paths → element forces → accelerations →
//! integrate (bodies, then activation dynamics) → finiteness check.
//!
//! Two integrators, chosen in the model file ([`Integrator`]):
//! - **explicit**, semi-implicit (symplectic) Euler: the reference. Its step is bounded by the
//!   stiffest mode (axial disc, ω·dt ≈ 0.23 at 0.1 ms), the summed damping on a vertebra
//!   (c·dt/m < 2) and, with active muscles, the filtered force-velocity element.
//! - **implicit** ([`implicit`]): a linearly implicit midpoint step that treats all of those
//!   implicitly: stable at 1 ms, and at 0.5 ms within the converged ratings and loads.
//!
//! `tests/integration/integrator.rs` and `tests/integration/implicit.rs` check that both converge to the same responses
//! and that an unstable or non-finite step ends the run cleanly.

pub mod implicit;
mod system;

pub use system::{Row, System};

use crate::data::Data;
use crate::elements::{bushing, facet, gravity, ligament, muscle_force, muscle_path, Wrench};
use crate::model::{Integrator, Model, T1};
use crate::motion::{PrescribedMotion, T1State};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::fmt;

/// Options of one simulation that are not part of the model.
#[derive(Debug, Clone, Copy)]
pub struct StepOptions {
    /// Gravity (m/s²), lab frame; zero by default, as in the reference impact studies.
    pub gravity_m_per_s2: Vector3<f64>,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            gravity_m_per_s2: Vector3::zeros(),
        }
    }
}

impl StepOptions {
    /// Standard gravity along −z.
    pub fn with_gravity() -> Self {
        StepOptions {
            gravity_m_per_s2: Vector3::new(0.0, 0.0, -crate::scenario::sled_csv::G_M_PER_S2),
        }
    }

    /// Standard gravity if `gravity`, else none (the reference studies' default).
    pub fn gravity(gravity: bool) -> Self {
        if gravity {
            StepOptions::with_gravity()
        } else {
            StepOptions::default()
        }
    }
}

/// The simulation left the physically meaningful state space.
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    pub time_s: f64,
    pub body: String,
    pub problem: String,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "simulation stopped at t = {:.2} ms: body {} {}",
            self.time_s * 1e3,
            self.body,
            self.problem
        )
    }
}

impl std::error::Error for SimError {}

/// Largest speeds a head-neck segment can reach in a survivable impact, with a wide margin.
const MAX_SPEED_M_PER_S: f64 = 100.0;
const MAX_ANGULAR_SPEED_RAD_PER_S: f64 = 2000.0;

/// Advance `data` by one timestep. The forces and accelerations it leaves are not those of the
/// new state: call [`forward`] before reading them.
pub fn step(
    model: &Model,
    motion: &PrescribedMotion,
    options: &StepOptions,
    data: &mut Data,
) -> Result<(), SimError> {
    prepare(model, motion, options, data);
    advance(model, data)
}

/// The second half of a step, after [`forward`]: integrate, then check the new state.
pub fn advance(model: &Model, data: &mut Data) -> Result<(), SimError> {
    match model.integrator {
        Integrator::Explicit => integrate(model, data),
        Integrator::Implicit => implicit::integrate(model, data)?,
    }
    check_state(model, data)
}

/// Everything that depends on the current state but does not advance it: T1 pose,
/// element forces and body accelerations at `data.time_s`.
pub fn forward(
    model: &Model,
    motion: &PrescribedMotion,
    options: &StepOptions,
    data: &mut Data,
) -> T1State {
    let t1 = prepare(model, motion, options, data);
    if model.integrator == Integrator::Implicit {
        evaluate(model, options, data);
    }
    t1
}

/// What [`advance`] needs of the current state, and no more: T1 now (and for the implicit
/// step T1 half a step ahead), and the forces only if the integrator takes them from the start
/// of the step (the implicit step evaluates its own at the midpoint). Cheaper than [`forward`]
/// on steps whose forces nobody reads.
pub fn prepare(
    model: &Model,
    motion: &PrescribedMotion,
    options: &StepOptions,
    data: &mut Data,
) -> T1State {
    let t1 = prescribe_t1(model, motion, data);
    match model.integrator {
        Integrator::Explicit => evaluate(model, options, data),
        Integrator::Implicit => {
            data.implicit.t1_midpoint = Some(motion.eval(data.time_s + 0.5 * model.timestep_s));
            data.implicit.options = *options;
        }
    }
    t1
}

/// Muscle paths, element forces and accelerations at the current state.
fn evaluate(model: &Model, options: &StepOptions, data: &mut Data) {
    muscle_path::update(model, &data.kin, &mut data.muscles, &mut data.muscle_paths);
    compute_forces(model, options, data);
    compute_accelerations(model, data);
}

/// Place the driven T1 on its prescribed trajectory; held bodies stay where they are.
fn prescribe_t1(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> T1State {
    let t1 = motion.eval(data.time_s);
    place_t1(model, &t1, data);
    t1
}

/// Put the driven T1 in a prescribed state.
fn place_t1(model: &Model, t1: &T1State, data: &mut Data) {
    let rot = t1.orientation.to_rotation_matrix().into_inner();
    let origin_neutral = model.bodies[T1].neutral_com_m + model.landmarks.t1_origin_local_m;
    let arm = rot * (-model.landmarks.t1_origin_local_m);
    let kin = &mut data.kin;
    kin.com_m[T1] = origin_neutral + t1.displacement_m + arm;
    kin.orientation[T1] = t1.orientation;
    kin.rotation[T1] = rot;
    kin.velocity_m_per_s[T1] = t1.velocity_m_per_s + t1.angular_velocity_rad_per_s.cross(&arm);
    kin.angular_velocity_rad_per_s[T1] = t1.angular_velocity_rad_per_s;
    let w = t1.angular_velocity_rad_per_s;
    data.acceleration_m_per_s2[T1] = t1.acceleration_m_per_s2
        + t1.angular_acceleration_rad_per_s2.cross(&arm)
        + w.cross(&w.cross(&arm));
    data.angular_acceleration_rad_per_s2[T1] = t1.angular_acceleration_rad_per_s2;
}

/// Each element kind fills its own buffer.
fn compute_forces(model: &Model, options: &StepOptions, data: &mut Data) {
    let f = &mut data.forces;
    bushing::compute(model, &data.kin, &mut data.bushings, &mut f.bushing);
    ligament::compute(model, &data.kin, &mut data.ligaments, &mut f.ligament);
    facet::compute(model, &data.kin, &mut data.facets, &mut f.facet);
    muscle_force::update(model, &mut data.muscles);
    muscle_path::apply_tension(model, &data.muscles, &data.muscle_paths, &mut f.muscle);
    gravity::compute(model, &options.gravity_m_per_s2, &mut f.gravity);
}

/// Total wrench on a body from a set of buffers.
pub fn total_wrench<'a>(
    buffers: impl IntoIterator<Item = &'a crate::elements::WrenchBuffer>,
    body: usize,
) -> Wrench {
    buffers
        .into_iter()
        .fold(Wrench::default(), |acc, b| Wrench {
            force_n: acc.force_n + b.wrenches[body].force_n,
            torque_nm: acc.torque_nm + b.wrenches[body].torque_nm,
        })
}

/// Newton–Euler for every free body: a = F/m, I·ω̇ = τ − ω × I·ω (body frame).
fn compute_accelerations(model: &Model, data: &mut Data) {
    for i in (T1 + 1)..model.n_bodies() {
        if data.held[i] {
            data.acceleration_m_per_s2[i] = Vector3::zeros();
            data.angular_acceleration_rad_per_s2[i] = Vector3::zeros();
            continue;
        }
        let body = &model.bodies[i];
        let w = total_wrench(data.forces.all(), i);
        let r = data.kin.rotation(i);
        let omega_body = r.transpose() * data.kin.angular_velocity(i);
        let torque_body = r.transpose() * w.torque_nm;
        let inertia = &body.inertia_kg_m2;
        let alpha_body = (torque_body - omega_body.cross(&inertia.component_mul(&omega_body)))
            .component_div(inertia);
        data.acceleration_m_per_s2[i] = w.force_n / body.mass_kg;
        data.angular_acceleration_rad_per_s2[i] = r * alpha_body;
    }
}

/// Semi-implicit Euler: velocities first, then poses with the new velocities.
fn integrate(model: &Model, data: &mut Data) {
    let dt = model.timestep_s;
    let kin = &mut data.kin;
    for i in (T1 + 1)..model.n_bodies() {
        if data.held[i] {
            kin.velocity_m_per_s[i] = Vector3::zeros();
            kin.angular_velocity_rad_per_s[i] = Vector3::zeros();
            continue;
        }
        kin.velocity_m_per_s[i] += data.acceleration_m_per_s2[i] * dt;
        kin.angular_velocity_rad_per_s[i] += data.angular_acceleration_rad_per_s2[i] * dt;
    }
    move_poses(model, &mut data.kin, &data.held, dt);
    for m in data.muscles.iter_mut() {
        model.activation_rates.filter_velocity(
            m.lengthening_velocity_m_per_s,
            &mut m.filtered_velocity_m_per_s,
        );
    }
    advance_activations(model, data);
}

/// Move the free bodies for `dt` (s) with their velocities.
fn move_poses(model: &Model, kin: &mut crate::data::Kinematics, held: &[bool], dt: f64) {
    for i in ((T1 + 1)..model.n_bodies()).filter(|&i| !held[i]) {
        kin.com_m[i] += kin.velocity_m_per_s[i] * dt;
        // q̇ = ½ ω ⊗ q, then renormalise: error O((ω·dt)³) with ω·dt ~ 1e-3, and no sin/cos
        let q = kin.orientation[i].into_inner();
        let omega = Quaternion::from_imag(kin.angular_velocity_rad_per_s[i] * (0.5 * dt));
        kin.orientation[i] = UnitQuaternion::new_normalize(q + omega * q);
    }
    kin.refresh_rotations();
}

/// Activation dynamics (exact over any step) and the clock.
fn advance_activations(model: &Model, data: &mut Data) {
    let dt = model.timestep_s;
    for m in data.muscles.iter_mut() {
        model
            .activation_rates
            .advance(m.excitation, &mut m.excitation_state, &mut m.activation);
    }
    data.steps += 1;
    data.time_s = data.steps as f64 * dt;
}

/// Stop on a non-finite or runaway state instead of carrying NaN forward.
fn check_state(model: &Model, data: &Data) -> Result<(), SimError> {
    let kin = &data.kin;
    for i in (T1 + 1)..model.n_bodies() {
        let speed = kin.velocity_m_per_s[i].norm();
        let angular_speed = kin.angular_velocity_rad_per_s[i].norm();
        // a NaN anywhere in the pose or the velocities makes these norms NaN, which fails the checks
        let problem = if !(kin.com_m[i].coords.iter().all(|x| x.is_finite())
            && kin.orientation[i].coords.iter().all(|x| x.is_finite()))
        {
            Some("has a non-finite pose".to_string())
        } else if speed.is_nan() || speed > MAX_SPEED_M_PER_S {
            Some(format!(
                "exceeds {MAX_SPEED_M_PER_S} m/s (speed {speed:.3e} m/s): the simulation diverged"
            ))
        } else if angular_speed.is_nan() || angular_speed > MAX_ANGULAR_SPEED_RAD_PER_S {
            Some(format!("exceeds {MAX_ANGULAR_SPEED_RAD_PER_S} rad/s (angular speed {angular_speed:.3e} rad/s): the simulation diverged"))
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(SimError {
                time_s: data.time_s,
                body: model.bodies[i].name.clone(),
                problem,
            });
        }
    }
    Ok(())
}
