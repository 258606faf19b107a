//! The flexibility test of the in-vitro literature, on the model: the ligamentous spine
//! (muscles removed, no gravity, T1 fixed) under a pure moment on the head, relaxed to rest,
//! and each level's rotation read off. At 1.5 N·m in each of six directions it gives the
//! physiological rotation limits that IV-NIC divides by (Panjabi et al. 2005; Ivancic et al.
//! 2005).

use crate::data::Data;
use crate::model::{Model, RotationLimits, ROTATION_DIRECTIONS};
use crate::motion::{MotionSamples, PrescribedMotion};
use crate::step::{self, SimError};
use nalgebra::Vector3;
use std::hash::{Hash, Hasher};
use std::sync::Mutex;

/// The flexibility test's pure moment on the head (N·m) that sets the physiological limits
/// (Panjabi et al. 2005, Ivancic et al. 2005: 1.5 N·m, whole cervical spine).
pub const FLEXIBILITY_TEST_MOMENT_NM: f64 = 1.5;

/// Velocity kept per 0.1 ms while relaxing: a drag of ~2·ω of the softest mode (~6 rad/s,
/// head on the neutral-zone stiffness), so it is near critically damped.
const RELAXATION_KEPT_PER_TENTH_MS: f64 = 0.9994;

/// Longest a relaxation runs (s of model time) before it is taken as at rest.
const MAX_RELAXATION_S: f64 = 10.0;

/// Every body slower than this (m/s and rad/s) is at rest.
const AT_REST_SPEED: f64 = 1e-7;

/// The model as the in-vitro tests load it: no muscles, no gravity.
pub fn ligamentous(model: &Model) -> Model {
    let mut m = model.clone().with_gravity(false);
    m.muscles.clear();
    m.muscle_points.clear();
    m
}

/// Static equilibrium by dynamic relaxation: T1 still, a pure moment (N·m, lab) on the
/// head, velocities bled off every step until every body is at rest (or 10 s have passed).
pub fn equilibrium_under_head_moment(
    model: &Model,
    moment_nm: Vector3<f64>,
) -> Result<Data, SimError> {
    let sample_s = 1e-3;
    let motion = PrescribedMotion::new(&MotionSamples::still(
        sample_s,
        (MAX_RELAXATION_S / sample_s) as usize + 1,
    ));
    let mut data = Data::new(model);
    let head = model.landmarks.head;
    let at_rest = |d: &Data| {
        d.kin
            .velocity_m_per_s
            .iter()
            .chain(&d.kin.angular_velocity_rad_per_s)
            .all(|v| v.norm() < AT_REST_SPEED)
    };
    let kept_per_step = RELAXATION_KEPT_PER_TENTH_MS.powf(model.timestep_s / 1e-4);
    while data.time_s < MAX_RELAXATION_S {
        data.forces.external.clear();
        data.forces.external.add_torque(head, &moment_nm);
        step::step(model, &motion, &mut data)?;
        for v in data
            .kin
            .velocity_m_per_s
            .iter_mut()
            .chain(data.kin.angular_velocity_rad_per_s.iter_mut())
        {
            *v *= kept_per_step;
        }
        if data.steps.is_multiple_of(100) && data.time_s > 0.5 && at_rest(&data) {
            break;
        }
    }
    Ok(data)
}

/// Rotation of each level about `axis` (0 x, 1 y, 2 z; deg), in the order of `model.levels`
/// (C7_T1 first).
pub fn level_rotations_deg(model: &Model, data: &Data, axis: usize) -> Vec<f64> {
    model
        .levels
        .iter()
        .map(|l| {
            let q = data.kin.orientation(l.lower).inverse() * data.kin.orientation(l.upper);
            q.scaled_axis()[axis].to_degrees()
        })
        .collect()
}

/// Each level's physiological limits, in the order of `model.levels`: its rotation in each
/// direction of [`ROTATION_DIRECTIONS`] under [`FLEXIBILITY_TEST_MOMENT_NM`] on the head of
/// the ligamentous spine. A level that does not turn the way it is loaded (a coupled level
/// driven backwards) gets the smallest positive limit of its direction's column instead of a
/// sign it cannot have; none of the embedded model's does.
pub fn physiological_limits(model: &Model) -> Result<Vec<RotationLimits>, SimError> {
    let spine = ligamentous(model);
    let mut columns = Vec::with_capacity(ROTATION_DIRECTIONS.len());
    for &(_, axis, sign) in &ROTATION_DIRECTIONS {
        let mut moment = Vector3::zeros();
        moment[axis] = sign * FLEXIBILITY_TEST_MOMENT_NM;
        let data = equilibrium_under_head_moment(&spine, moment)?;
        let turned: Vec<f64> = level_rotations_deg(&spine, &data, axis)
            .into_iter()
            .map(|deg| sign * deg)
            .collect();
        let floor = turned
            .iter()
            .copied()
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min);
        columns.push(
            turned
                .into_iter()
                .map(|d| if d > 0.0 { d } else { floor })
                .collect::<Vec<_>>(),
        );
    }
    Ok((0..model.levels.len())
        .map(|i| RotationLimits::from_values(std::array::from_fn(|k| columns[k][i])))
        .collect())
}

/// The model's physiological limits: those its file gives, else its own flexibility test,
/// run once per distinct ligamentous spine in a process (a calibration rates many runs of
/// each candidate model).
pub fn limits_of(model: &Model) -> Result<Vec<RotationLimits>, SimError> {
    if let Some(limits) = &model.physiological_limits {
        return Ok(limits.clone());
    }
    static MEASURED: Mutex<Vec<(u64, Vec<RotationLimits>)>> = Mutex::new(Vec::new());
    let key = passive_fingerprint(model);
    let found = |cache: &Vec<(u64, Vec<RotationLimits>)>| {
        cache
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, l)| l.clone())
    };
    if let Some(limits) = found(&MEASURED.lock().unwrap_or_else(|e| e.into_inner())) {
        return Ok(limits);
    }
    let limits = physiological_limits(model)?;
    let mut cache = MEASURED.lock().unwrap_or_else(|e| e.into_inner());
    if cache.len() >= MEASURED_KEPT {
        cache.remove(0);
    }
    cache.push((key, limits.clone()));
    Ok(limits)
}

/// Most distinct models whose measured limits a process keeps.
const MEASURED_KEPT: usize = 64;

/// A hash of everything the flexibility test reads: the bodies, landmarks, passive elements
/// and step (`Debug` prints every float exactly).
fn passive_fingerprint(model: &Model) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!(
        "{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{}",
        model.bodies,
        model.landmarks,
        model.bushings,
        model.curves,
        model.ligaments,
        model.facets,
        model.timestep_s,
        model.integrator,
        model.matrix_refresh_steps
    )
    .hash(&mut h);
    h.finish()
}
