//! Semi-implicit (symplectic) Euler, the reference step: velocities first from the forces of
//! the step's start, then poses with the new velocities. Its step is bounded by the stiffest
//! mode (axial disc, ω·dt ≈ 0.23 at 0.1 ms), the summed damping on a vertebra (c·dt/m < 2)
//! and, with active muscles, the filtered force-velocity element.

use super::stages::{advance_activations, move_poses};
use crate::data::Data;
use crate::model::{Model, T1};
use nalgebra::Vector3;

/// One step from the state whose forces and accelerations `data` holds.
pub(super) fn integrate(model: &Model, data: &mut Data) {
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
