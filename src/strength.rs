//! Neck strength: the maximum isometric moment at T1 with all bodies held in the neutral
//! posture and the muscles that act in one direction fully active.

use crate::data::Data;
use crate::model::{Model, Muscle, T1};
use crate::motion::{MotionSamples, PrescribedMotion};
use crate::step;
use nalgebra::Vector3;
use serde::Serialize;

/// Maximum isometric moments at T1 (N·m), each positive in its own direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Strength {
    pub flexion_nm: f64,
    pub extension_nm: f64,
    pub lateral_left_nm: f64,
    pub lateral_right_nm: f64,
    pub axial_left_nm: f64,
    pub axial_right_nm: f64,
}

/// Moment (N·m, lab) that the selected muscles, fully active, exert about the T1 origin on
/// the bodies above T1, all held at neutral.
pub fn moment_at_t1(model: &Model, select: impl Fn(&Muscle) -> bool) -> Vector3<f64> {
    let mut data = Data::new(model);
    data.held.iter_mut().for_each(|h| *h = true);
    for (state, muscle) in data.muscles.iter_mut().zip(&model.muscles) {
        state.activation = if select(muscle) { 1.0 } else { 0.0 };
    }
    let still = PrescribedMotion::new(&MotionSamples::still(1e-3, 2));
    step::start_and_evaluate(model, &still, &mut data);
    // the muscles' load on T1, reversed, is what they exert on the neck above it
    let on_t1 = data.forces.muscle.wrenches[T1];
    let origin = data.kin.point(T1, &model.landmarks.t1_origin_local_m);
    -(on_t1.torque_nm + (data.kin.com(T1) - origin).cross(&on_t1.force_n))
}

/// Strength in every direction; the muscles selected are those whose moment arm at neutral
/// points that way (+y flexion, +x right lateral bending, +z left axial rotation).
pub fn strength(model: &Model) -> Strength {
    let axis =
        |k: usize, sign: f64| sign * moment_at_t1(model, |m| sign * m.moment_arm_m[k] > 0.0)[k];
    Strength {
        flexion_nm: axis(1, 1.0),
        extension_nm: axis(1, -1.0),
        lateral_left_nm: axis(0, -1.0),
        lateral_right_nm: axis(0, 1.0),
        axial_left_nm: axis(2, 1.0),
        axial_right_nm: axis(2, -1.0),
    }
}
