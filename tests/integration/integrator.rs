//! The explicit integrator: the responses converge as the step shrinks, so its 0.05 ms step
//! resolves the impact; a step far too large is caught as divergence, not NaN.

use crate::common;
use neckgym::controller::Passive;
use neckgym::model::{Integrator, Model};
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

fn peak_rotation(timestep_s: f64) -> f64 {
    let mut file = common::default_model_file();
    file.integrator = Integrator::Explicit;
    file.timestep_s = timestep_s;
    let model = Model::compile(&file).unwrap();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let options = RunOptions {
        duration_s: Some(0.15),
        ..RunOptions::default()
    };
    let out = simulate(&model, &scenario, &mut Passive, &options).unwrap();
    assert!(out.error.is_none());
    out.table
        .column("head_rel_t1_y_rot_deg")
        .unwrap()
        .iter()
        .fold(f64::MIN, |m, v| m.max(*v))
}

#[test]
fn head_rotation_converges_with_the_timestep() {
    let default = Integrator::Explicit.default_timestep_s();
    let coarse = peak_rotation(default);
    let fine = peak_rotation(default / 4.0);
    assert!(fine > 30.0);
    assert!(
        (coarse - fine).abs() < 0.01 * fine,
        "peak head rotation {coarse:.2} deg at the default step, {fine:.2} deg at a quarter of it"
    );
}

#[test]
fn an_unstable_timestep_stops_the_run_with_a_clear_error_and_finite_responses() {
    let mut file = common::default_model_file();
    file.integrator = Integrator::Explicit;
    file.timestep_s = 1e-3; // 20x its step, past the explicit stability limit
    let model = Model::compile(&file).unwrap();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let out = simulate(&model, &scenario, &mut Passive, &RunOptions::default()).unwrap();
    let error = out.error.expect("the run must stop");
    let message = error.to_string();
    assert!(
        message.contains("diverged") || message.contains("non-finite"),
        "{message}"
    );
    assert!(
        out.table.rows().all(|r| r.iter().all(|v| v.is_finite())),
        "responses must stay finite"
    );
    assert!(out.table.len() < 300, "the run must stop early");
}
