//! The stages that both integrators share: place the driven T1, evaluate the forces and
//! accelerations of the current state, move the poses, advance the activations and the clock,
//! and check the new state (MuJoCo's `mj_fwdPosition` … `mj_checkAcc`, as `mj_Euler` and
//! `mj_implicit` share them).

use super::error::SimError;
use crate::data::Data;
use crate::elements::{bushing, facet, gravity, ligament, muscle_force, muscle_path, total_wrench};
use crate::kinematics::Kinematics;
use crate::model::{Model, T1};
use crate::motion::{PrescribedMotion, T1State};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Largest speeds a head-neck segment can reach in a survivable impact, with a wide margin.
const MAX_SPEED_M_PER_S: f64 = 100.0;
const MAX_ANGULAR_SPEED_RAD_PER_S: f64 = 2000.0;

/// Muscle paths, element forces and accelerations at the current state.
pub(super) fn evaluate(model: &Model, data: &mut Data) {
    muscle_path::update(model, &data.kin, &mut data.muscles, &mut data.muscle_paths);
    compute_forces(model, data);
    compute_accelerations(model, data);
}

/// Place the driven T1 on its prescribed trajectory; held bodies stay where they are.
pub(super) fn prescribe_t1(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> T1State {
    let t1 = motion.eval(data.time_s);
    place_t1(model, &t1, data);
    t1
}

/// Put the driven T1 in a prescribed state.
pub(super) fn place_t1(model: &Model, t1: &T1State, data: &mut Data) {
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
fn compute_forces(model: &Model, data: &mut Data) {
    let f = &mut data.forces;
    bushing::compute(model, &data.kin, &mut data.bushings, &mut f.bushing);
    ligament::compute(model, &data.kin, &mut data.ligaments, &mut f.ligament);
    facet::compute(model, &data.kin, &mut data.facets, &mut f.facet);
    muscle_force::update(model, &mut data.muscles);
    muscle_path::apply_tension(model, &data.muscles, &data.muscle_paths, &mut f.muscle);
    gravity::compute(model, &model.gravity_m_per_s2, &mut f.gravity);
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

/// Move the free bodies for `dt` (s) with their velocities.
pub(super) fn move_poses(model: &Model, kin: &mut Kinematics, held: &[bool], dt: f64) {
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
pub(super) fn advance_activations(model: &Model, data: &mut Data) {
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
pub(super) fn check_state(model: &Model, data: &Data) -> Result<(), SimError> {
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
