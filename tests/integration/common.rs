//! EnvSetup helpers for the physics tests.
#![allow(dead_code)]

use nalgebra::Vector3;
use neckgym::data::Data;
use neckgym::flexibility;
use neckgym::model::Model;
use neckgym::motion::{MotionSamples, PrescribedMotion};

/// T1 held still for `duration_s`.
pub fn still_t1(duration_s: f64) -> PrescribedMotion {
    let step = 1e-3;
    PrescribedMotion::new(&MotionSamples::still(
        step,
        (duration_s / step) as usize + 1,
    ))
}

/// Static equilibrium under a pure head moment (N·m, lab), T1 still ([`flexibility`]).
pub fn equilibrium_under_head_moment(model: &Model, moment_nm: Vector3<f64>) -> Data {
    flexibility::equilibrium_under_head_moment(model, moment_nm).expect("relaxation stays finite")
}

/// Rotation of each level about `axis` (0 x, 1 y, 2 z; deg), from C0_C1 down to C7_T1.
pub fn level_rotations_deg(model: &Model, data: &Data, axis: usize) -> Vec<(String, f64)> {
    let names = model.levels.iter().map(|l| l.name.clone());
    let degs = flexibility::level_rotations_deg(model, data, axis);
    names.zip(degs).rev().collect()
}

/// The default model file, to modify in tests.
pub fn default_model_file() -> neckgym::model::ModelFile {
    serde_json::from_str(neckgym::model::DEFAULT_MODEL_JSON).unwrap()
}

/// The default model without its muscles: the ligamentous spine that in-vitro tests load.
pub fn ligamentous_model() -> Model {
    flexibility::ligamentous(&Model::default_model())
}

/// Elastic energy stored in every tissue element, muscles' passive elements included (J), from the last force evaluation.
pub fn tissue_energy(model: &Model, data: &Data) -> f64 {
    use neckgym::elements::{bushing, facet, ligament, muscle_force};
    bushing::potential_energy(model, &data.bushings)
        + ligament::potential_energy(model, &data.ligaments)
        + facet::potential_energy(model, &data.facets)
        + muscle_force::potential_energy(model, &data.muscles)
}

/// A T1 bump that starts and ends at rest: x(t) = A(1 − cos 2πt/T)/2 for t < T, then still.
pub fn t1_bump(amplitude_m: f64, width_s: f64, duration_s: f64) -> PrescribedMotion {
    let step = 1e-4;
    let n = (duration_s / step) as usize + 1;
    let mut s = MotionSamples::still(step, n);
    for i in 0..n {
        let t = i as f64 * step;
        if t < width_s {
            s.translation_m[0][i] =
                amplitude_m * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / width_s).cos());
        }
    }
    PrescribedMotion::new(&s)
}

/// A half-sine T1 acceleration pulse of `peak_g` along the unit lab direction `direction`.
pub fn half_sine_pulse(
    peak_g: f64,
    direction: [f64; 3],
    width_s: f64,
    duration_s: f64,
) -> PrescribedMotion {
    let step = 1e-4;
    let n = (duration_s / step) as usize + 1;
    let mut s = MotionSamples::still(step, n);
    let w = std::f64::consts::PI / width_s;
    let a = peak_g * 9.80665;
    for i in 0..n {
        let t = (i as f64 * step).min(width_s);
        // ∬ a·sin(w t): displacement a/w·t − a/w²·sin(w t), then constant velocity
        let x = a / w * t - a / (w * w) * (w * t).sin() + a / w * 2.0 * (i as f64 * step - t);
        for (channel, d) in s.translation_m.iter_mut().zip(direction) {
            channel[i] = x * d;
        }
    }
    PrescribedMotion::new(&s)
}
