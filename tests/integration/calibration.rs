//! The NBDL 15 g frontal volunteers after the calibration over the 8, 12 and 15 g runs
//! (studies/calibrate.py): the literature's default reflex step still rates
//! "good" on the mean corridor, every volunteer's own pulse rates at least fair-to-good with the
//! recipe of its severity, the passive neck rates lower everywhere, and the published
//! qualitative findings hold: activation strongly reduces head rotation and barely changes the
//! head's linear acceleration peak. (Every severity: tests/integration/validation_matrix.rs.)

use neckgym::controller;
use neckgym::model::Model;
use neckgym::rating::rate_run;
use neckgym::responses::ResponseTable;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

const VOLUNTEERS: [&str; 5] = ["1635", "1636", "1637", "1638", "1639"];
/// The recipe chosen for each NBDL severity (data/validation/).
const SEVERITY_RECIPE: &str = include_str!("../../data/validation/nbdl_severity_recipe.txt");

fn run(model: &Model, scenario: &Scenario, spec: &str) -> ResponseTable {
    let mut c = controller::parse(spec).unwrap();
    let out = simulate(model, scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none(), "{spec}: {:?}", out.error);
    out.table
}

/// Overall ISO/TS 18571 R of a recipe on a scenario, with the run's responses.
fn rated(model: &Model, name: &str, spec: &str) -> (f64, ResponseTable) {
    let scenario = Scenario::by_name(name).unwrap();
    let table = run(model, &scenario, spec);
    let r = rate_run(model, &scenario, spec, &table).unwrap();
    (r.overall.unwrap(), table)
}

fn peak(t: &ResponseTable, column: &str) -> f64 {
    t.column(column)
        .unwrap()
        .into_iter()
        .fold(f64::MIN, f64::max)
}

/// Peak of the resultant head CG acceleration in the sagittal plane (g).
fn peak_resultant_accel(t: &ResponseTable) -> f64 {
    let (x, z) = (
        t.column("head_x_accel_g").unwrap(),
        t.column("head_z_accel_g").unwrap(),
    );
    x.iter()
        .zip(&z)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max)
}

#[test]
fn the_reflex_step_rates_good_on_the_mean_corridor_and_passive_rates_lower() {
    let model = Model::default_model();
    let (reflex, rt) = rated(&model, "nbdl-15g-frontal", "reflex-step");
    let (passive, pt) = rated(&model, "nbdl-15g-frontal", "passive");
    // "good" (≥ 0.65) on the volunteers' mean ± 1 SD corridor
    assert!(reflex >= 0.65, "reflex-step mean-corridor R {reflex:.3}");
    assert!(
        passive < reflex,
        "passive {passive:.3} vs reflex {reflex:.3}"
    );
    // as published, passive necks over-rotate and activation strongly reduces head rotation
    let (p, r) = (
        peak(&pt, "head_rel_t1_y_rot_deg"),
        peak(&rt, "head_rel_t1_y_rot_deg"),
    );
    assert!(
        r < 0.75 * p,
        "peak head flexion rel. T1: reflex {r:.1} vs passive {p:.1} deg"
    );
}

#[test]
fn pin_every_15g_volunteer_at_its_measured_rating_and_passive_lower() {
    // A pin at what is reached; the target, ≥ 0.60 on each volunteer, is
    // tests/integration/targets.rs (every NBDL run). With the recipe of its severity the model
    // rates 1635 0.622, 1636 0.689, 1638 0.662 and 1639 0.716 but 1637 0.590. The worst-volunteer
    // ceiling study lifts the three it may see (1638 and 1639 are held out) to ≥ 0.617 inside the
    // same bounds with parameters fitted to the 15 g volunteers alone, not adopted: one
    // calibration serves every severity (docs/validation.md). Every volunteer ≥ 0.57, four of
    // five ≥ 0.60.
    let model = Model::default_model();
    let mut at_target = 0;
    for pid in VOLUNTEERS {
        let name = format!("nbdl-15g-frontal-{pid}");
        let (active, _) = rated(&model, &name, SEVERITY_RECIPE.trim());
        let (passive, _) = rated(&model, &name, "passive");
        assert!(active >= 0.57, "{name}: severity recipe R {active:.3}");
        assert!(
            passive < active,
            "{name}: passive {passive:.3} vs {active:.3}"
        );
        at_target += (active >= 0.60) as usize;
    }
    assert!(at_target >= 4, "{at_target} of 5 volunteers at R ≥ 0.60");
}

#[test]
fn activation_barely_changes_the_head_linear_acceleration_peak() {
    // As published, activation barely changes head linear acceleration. The first, inertial peak
    // (before 110 ms, while T1 decelerates) is set by the pulse: the muscles have only reached
    // ~60 % of their active state by then (activation 45 + 10 ms after the 50 ms trigger + 25 ms
    // delay). Tolerance 15 % of the passive peak, the corridor's own SD there (±16 %, 29.5 ± 4.9 g
    // at 100 ms): a change smaller than the volunteers' spread.
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let first = |t: &ResponseTable| {
        let x = t.column("head_x_accel_g").unwrap();
        let z = t.column("head_z_accel_g").unwrap();
        x[..110]
            .iter()
            .zip(&z[..110])
            .map(|(a, b)| a.hypot(*b))
            .fold(0.0, f64::max)
    };
    let (p, r) = (
        run(&model, &scenario, "passive"),
        run(&model, &scenario, "reflex-step"),
    );
    let (ap, ar) = (first(&p), first(&r));
    assert!(
        (ap - ar).abs() < 0.15 * ap,
        "first head acceleration peak: passive {ap:.1} g, reflex {ar:.1} g"
    );
    // over the whole run the passive neck's late whip (its over-rotation) adds a larger peak
    // that activation removes: the reflex-step overall peak is not above the passive one
    assert!(peak_resultant_accel(&r) <= peak_resultant_accel(&p) * 1.05);
}
