//! T1 kinematics are reproduced exactly: the driven body follows the prescribed samples
//! (absolute x and z from the double-integrated accelerations, the y rotation as measured),
//! and its acceleration is the record's.

use neckgym::controller::Passive;
use neckgym::model::Model;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

/// The rows of volunteer 1637's record, in `sled_csv::COLUMNS` order.
fn record_1637() -> Vec<Vec<f64>> {
    include_str!("../../data/scenarios/nbdl_15g_frontal_1637.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("time"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn t1_follows_the_prescribed_samples_exactly() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal-1637").unwrap();
    let out = simulate(&model, &scenario, &mut Passive, &RunOptions::default()).unwrap();
    let t = &out.table;
    let samples = &scenario.samples;
    assert_eq!(samples.step_s, 1e-3);
    let x = t.column("t1_x_disp_mm").unwrap();
    let z = t.column("t1_z_disp_mm").unwrap();
    let pitch = t.column("t1_y_rot_deg").unwrap();
    for ms in 0..t.len() {
        assert!(
            (x[ms] - samples.translation_m[0][ms] * 1e3).abs() < 1e-9,
            "x at {ms} ms"
        );
        assert!(
            (z[ms] - samples.translation_m[2][ms] * 1e3).abs() < 1e-9,
            "z at {ms} ms"
        );
        assert!(
            (pitch[ms] - samples.rotation_rad[1][ms].to_degrees()).abs() < 1e-9,
            "rotation at {ms} ms"
        );
    }
}

#[test]
fn t1_accelerations_match_the_measured_record() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal-1637").unwrap();
    let out = simulate(&model, &scenario, &mut Passive, &RunOptions::default()).unwrap();
    let x_peak = record_1637().iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
    assert!(
        x_peak > 20.0,
        "a 15 g sled run peaks near 30 g at T1, got {x_peak}"
    );
    for (column, index) in [("t1_x_accel_g", 1), ("t1_z_accel_g", 2)] {
        let simulated = out.table.column(column).unwrap();
        let measured: Vec<f64> = record_1637().iter().map(|r| r[index]).collect();
        let rms = (simulated
            .iter()
            .zip(&measured)
            .map(|(s, m)| (s - m).powi(2))
            .sum::<f64>()
            / measured.len() as f64)
            .sqrt();
        // the spline's acceleration reproduces the record to within 2 % of the x peak (RMS)
        assert!(rms < 0.02 * x_peak, "{column}: RMS difference {rms:.3} g");
    }
}
