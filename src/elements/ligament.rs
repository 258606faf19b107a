//! Tension-only nonlinear viscoelastic ligaments: a tabulated force-deflection curve
//! (toe region included) plus viscous damping while taut.

use super::WrenchBuffer;
use crate::chain_system::{ChainSystem, JacobianRow};
use crate::kinematics::Kinematics;
use crate::model::Model;

/// Per-ligament result of the last force evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct LigamentState {
    /// Length minus slack length (m); negative when slack.
    pub deflection_m: f64,
    /// Tension (N), never negative.
    pub force_n: f64,
}

pub fn compute(
    model: &Model,
    kin: &Kinematics,
    out: &mut [LigamentState],
    buffer: &mut WrenchBuffer,
) {
    buffer.clear();
    for (lig, state) in model.ligaments.iter().zip(out.iter_mut()) {
        let pa = kin.point(lig.body_a, &lig.local_a_m);
        let pb = kin.point(lig.body_b, &lig.local_b_m);
        let span = pb - pa;
        let length = span.norm();
        let deflection = length - lig.slack_length_m;
        state.deflection_m = deflection;
        if deflection <= 0.0 {
            state.force_n = 0.0;
            continue;
        }
        let dir = span / length;
        let lengthening_m_per_s =
            (kin.point_velocity(lig.body_b, &pb) - kin.point_velocity(lig.body_a, &pa)).dot(&dir);
        let elastic = lig.force_scale * model.curves[lig.curve].force(deflection);
        let tension = (elastic + lig.damping_n_s_per_m * lengthening_m_per_s).max(0.0);
        state.force_n = tension;
        let f = dir * tension;
        buffer.add_force_at(lig.body_a, kin.com(lig.body_a), &pa, &f);
        buffer.add_force_at(lig.body_b, kin.com(lig.body_b), &pb, &(-f));
    }
}

/// Add every taut ligament's stiffness and damping to the implicit step's system.
pub fn linearize(
    model: &Model,
    kin: &Kinematics,
    states: &[LigamentState],
    system: &mut ChainSystem,
) {
    for (lig, state) in model.ligaments.iter().zip(states) {
        if state.force_n <= 0.0 {
            continue;
        }
        let pa = kin.point(lig.body_a, &lig.local_a_m);
        let pb = kin.point(lig.body_b, &lig.local_b_m);
        let dir = (pb - pa).normalize();
        let rows = [
            JacobianRow::point(lig.body_b, &(pb - kin.com(lig.body_b)), &dir),
            JacobianRow::point(lig.body_a, &(pa - kin.com(lig.body_a)), &(-dir)),
        ];
        let stiffness = lig.force_scale * model.curves[lig.curve].slope(state.deflection_m);
        system.add_scalar(&rows, lig.damping_n_s_per_m, stiffness, 0.0);
    }
}

/// Elastic energy stored in all ligaments (J).
pub fn potential_energy(model: &Model, states: &[LigamentState]) -> f64 {
    model
        .ligaments
        .iter()
        .zip(states)
        .map(|(l, s)| l.force_scale * model.curves[l.curve].energy(s.deflection_m))
        .sum()
}
