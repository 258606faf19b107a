//! Frictionless facet-joint contact: a penalty spring-damper along the lower body's
//! articular surface normal, active once the cartilage gap has closed.

use super::WrenchBuffer;
use crate::chain_system::{ChainSystem, JacobianRow};
use crate::kinematics::Kinematics;
use crate::model::Model;

/// Per-facet result of the last force evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct FacetState {
    /// Penetration depth (m); negative while the gap is open.
    pub penetration_m: f64,
    /// Contact force (N), never negative.
    pub force_n: f64,
}

pub fn compute(model: &Model, kin: &Kinematics, out: &mut [FacetState], buffer: &mut WrenchBuffer) {
    buffer.clear();
    for (f, state) in model.facets.iter().zip(out.iter_mut()) {
        let (lo, up) = (f.lower, f.upper);
        let normal = kin.rotation(lo) * f.local_normal;
        let surface = kin.point(lo, &f.local_surface_m);
        let contact = kin.point(up, &f.local_contact_m);
        let penetration = -normal.dot(&(contact - surface));
        state.penetration_m = penetration;
        if penetration <= 0.0 {
            state.force_n = 0.0;
            continue;
        }
        // approach speed of the two bodies' material points at the contact
        let approach =
            -normal.dot(&(kin.point_velocity(up, &contact) - kin.point_velocity(lo, &contact)));
        let force = (f.stiffness_n_per_m * penetration + f.damping_n_s_per_m * approach).max(0.0);
        state.force_n = force;
        let fv = normal * force;
        buffer.add_force_at(up, kin.com(up), &contact, &fv);
        buffer.add_force_at(lo, kin.com(lo), &contact, &(-fv));
    }
}

/// Add every closed contact's stiffness and damping to the implicit step's system.
pub fn linearize(model: &Model, kin: &Kinematics, states: &[FacetState], system: &mut ChainSystem) {
    for (f, state) in model.facets.iter().zip(states) {
        if state.force_n <= 0.0 {
            continue;
        }
        let (lo, up) = (f.lower, f.upper);
        let normal = kin.rotation(lo) * f.local_normal;
        let contact = kin.point(up, &f.local_contact_m);
        // the rate of penetration: −n·(ṗ_up − ṗ_lo) at the contact point
        let rows = [
            JacobianRow::point(up, &(contact - kin.com(up)), &(-normal)),
            JacobianRow::point(lo, &(contact - kin.com(lo)), &normal),
        ];
        system.add_scalar(&rows, f.damping_n_s_per_m, f.stiffness_n_per_m, 0.0);
    }
}

/// Elastic energy stored in all facet contacts (J).
pub fn potential_energy(model: &Model, states: &[FacetState]) -> f64 {
    model
        .facets
        .iter()
        .zip(states)
        .map(|(f, s)| {
            if s.penetration_m > 0.0 {
                0.5 * f.stiffness_n_per_m * s.penetration_m.powi(2)
            } else {
                0.0
            }
        })
        .sum()
}
