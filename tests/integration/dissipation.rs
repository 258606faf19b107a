//! Dissipation: once the T1 pulse has ended, the mechanical energy of the free bodies
//! (kinetic plus elastic) never rises and decays; without damping the symplectic integrator
//! does not drift: its energy error stays bounded (an oscillation first order in the step).

use crate::common;
use neckgym::data::Data;
use neckgym::model::Model;
use neckgym::motion::{MotionSamples, PrescribedMotion};
use neckgym::step;

/// Energy after each millisecond from the end of the bump to `duration_s`.
fn energy_after_bump(model: &Model, amplitude_m: f64, duration_s: f64) -> Vec<f64> {
    energy_after(
        model,
        &common::t1_bump(amplitude_m, 0.05, duration_s),
        0.05,
        duration_s,
    )
    .energy_j
}

/// What a free swing after the motion did.
struct Swing {
    /// Mechanical energy after each millisecond from the end of the motion (J).
    energy_j: Vec<f64>,
    /// The largest rotation past an end-of-range stop about x, y, z, over every level (rad).
    overshoot_rad: [f64; 3],
    /// The most elastic energy the stops held at once (J).
    stop_energy_j: f64,
}

/// The swing from `width_s` (the end of the motion) to `duration_s`.
fn energy_after(model: &Model, motion: &PrescribedMotion, width_s: f64, duration_s: f64) -> Swing {
    let mut data = Data::new(model);
    let per_ms = (1e-3 / model.timestep_s).round() as usize;
    let mut swing = Swing {
        energy_j: Vec::new(),
        overshoot_rad: [0.0; 3],
        stop_energy_j: 0.0,
    };
    for n in 0..(duration_s / model.timestep_s) as usize {
        step::start_and_evaluate(model, motion, &mut data);
        if data.time_s > width_s {
            if n % per_ms == 0 {
                let energy = data.kinetic_energy(model) + common::tissue_energy(model, &data);
                swing.energy_j.push(energy);
            }
            let mut stop_energy = 0.0;
            for (b, state) in model.bushings.iter().zip(&data.bushings) {
                let o = state.overshoot_rad;
                stop_energy += 0.5 * b.stop_stiffness_nm_per_rad.component_mul(&o).dot(&o);
                for (most, x) in swing.overshoot_rad.iter_mut().zip(o.iter()) {
                    *most = most.max(x.abs());
                }
            }
            swing.stop_energy_j = swing.stop_energy_j.max(stop_energy);
        }
        step::advance(model, motion, &mut data).unwrap();
    }
    swing
}

#[test]
fn energy_decays_after_the_pulse() {
    energy_decays_after_the_pulse_with(&Model::default_model());
}

#[test]
fn energy_decays_after_the_pulse_with_the_implicit_step() {
    let mut file = common::default_model_file();
    file.integrator = neckgym::model::Integrator::Implicit;
    file.timestep_s = 1e-3;
    energy_decays_after_the_pulse_with(&Model::compile(&file).unwrap());
}

fn energy_decays_after_the_pulse_with(model: &Model) {
    let e = energy_after_bump(model, 0.03, 1.0);
    assert!(
        e[0] > 0.1,
        "the bump should put energy into the neck, got {} J",
        e[0]
    );
    // Property: with every element damped, the energy falls in every millisecond, never rises.
    // Measured: each ms loses at least 0.0215 % (default step) / 0.0198 % (implicit, 1 ms) of
    // its energy; the bar asks half that, so an integrator error that pumped energy into the
    // swing at a fraction of the measured dissipation would show.
    const LEAST_LOSS_PER_MS: f64 = 1e-4;
    for (i, w) in e.windows(2).enumerate() {
        assert!(
            w[1] <= w[0] * (1.0 - LEAST_LOSS_PER_MS),
            "energy fell by less than {:.2} % at {} ms after the pulse: {} -> {} J",
            100.0 * LEAST_LOSS_PER_MS,
            i + 1,
            w[0],
            w[1]
        );
    }
    // and over the whole run, where small gains would compound: 950 ms leave 0.085 % (default
    // step) / 0.090 % (implicit) of the energy, the bar twice that
    let last = *e.last().unwrap();
    assert!(
        last < 2e-3 * e[0],
        "energy should decay to 0.2 % in {} ms: {} J -> {} J",
        e.len() - 1,
        e[0],
        last
    );
}

/// The default model with every damper removed.
fn undamped() -> neckgym::model::ModelFile {
    let mut file = common::default_model_file();
    for b in &mut file.bushings {
        b.translational_damping_n_s_per_m = [0.0; 3];
        b.rotational_damping_nm_s_per_rad = [0.0; 3];
    }
    file.ligaments
        .iter_mut()
        .for_each(|l| l.damping_n_s_per_m = 0.0);
    file.facets
        .iter_mut()
        .for_each(|f| f.damping_n_s_per_m = 0.0);
    // a fine step: the property is of the integrator and the elements, not of the default step
    file.timestep_s = 5e-5;
    file
}

#[test]
fn without_damping_the_integrator_conserves_energy() {
    let model = Model::compile(&undamped()).unwrap();
    let e = energy_after_bump(&model, 0.01, 0.5);
    // bounded oscillation: 5.5 / 2.4 / 1.2 % of the energy at 100 / 50 / 25 µs steps
    let (lo, hi) = e
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(
        (hi - lo) < 0.04 * e[0],
        "energy oscillates by {:.2} % of {} J",
        100.0 * (hi - lo) / e[0],
        e[0]
    );
    // no secular drift: the mean over the last 100 ms equals that over the first 100 ms
    // (measured 0.008 % and 0.086 % on two calibrations of the model: a 100 ms window's mean of
    // the 2.4 % oscillation depends on its period; the bar 0.2 %, where a pump of 0.2 %/ms
    // drifts by 145 %)
    let mean = |w: &[f64]| w.iter().sum::<f64>() / w.len() as f64;
    let (first, last) = (mean(&e[..100]), mean(&e[e.len() - 100..]));
    assert!(
        (last - first).abs() < 2e-3 * first,
        "energy drifted from {first} J to {last} J"
    );
}

#[test]
fn without_damping_a_three_dimensional_swing_past_the_stops_conserves_energy() {
    // T1 bumped 30 mm to the left and 18 mm back: the levels bend, turn and flex together by up
    // to ~35°, past their lateral and axial stops. The discs' anisotropic elastic moment is mapped
    // through the rotation's Jacobian (bushing::elastic_moment): applied as −K·θ on the rotation
    // vector, this swing gained 9 % of its energy in 450 ms (0.24 % with the map, on the explicit
    // step at 0.05 ms).
    let mut file = undamped();
    file.integrator = neckgym::model::Integrator::Explicit;
    let model = Model::compile(&file).unwrap();
    let (width, duration, step) = (0.05, 0.5, 1e-4);
    let n = (duration / step) as usize + 1;
    let mut samples = MotionSamples::still(step, n);
    for i in 0..n {
        let t = i as f64 * step;
        if t < width {
            let s = 0.03 * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / width).cos());
            samples.translation_m[1][i] = s;
            samples.translation_m[0][i] = -0.6 * s;
        }
    }
    let swing = energy_after(&model, &PrescribedMotion::new(&samples), width, duration);
    let e = &swing.energy_j;
    // the swing does reach the stops: the lateral (x) and axial (z) rotations pass their
    // range by 0.040 and 0.035 rad at the most, and the stops hold up to 0.90 J of the 11.5 J
    // (7.9 %); the bars ask half of each
    let [lateral, _, axial] = swing.overshoot_rad;
    assert!(
        lateral > 0.02 && axial > 0.0175,
        "past the stops by {lateral:.4} rad lateral, {axial:.4} rad axial"
    );
    assert!(
        swing.stop_energy_j > 0.04 * e[0],
        "the stops held at most {:.3} J of {:.3} J",
        swing.stop_energy_j,
        e[0]
    );
    // Property: without damping the swing's energy has no secular drift, stops and all: the
    // mean over the last 100 ms equals that over the first (measured 0.24 %, the bar 0.5 %)
    let mean = |w: &[f64]| w.iter().sum::<f64>() / w.len() as f64;
    let (first, last) = (mean(&e[..100]), mean(&e[e.len() - 100..]));
    assert!(
        (last - first).abs() < 5e-3 * first,
        "energy drifted from {first:.4} J to {last:.4} J"
    );
}
