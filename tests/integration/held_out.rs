//! Validation held out of the calibration: the cases of data/validation/held_out.json (two NBDL
//! runs per severity and Stemper rear 1.8 m/s), which studies/calibrate.py never
//! rates, in its objective or its constraints. The bars were fixed before the calibration was
//! rerun without these cases, from the validation's targets, not from what the model reaches:
//! a calibration that overfits its own cases fails here first.

use neckgym::model::Model;
use serde::Deserialize;

use crate::validation_matrix::{rate, stemper_passive};

/// The severity-scheduled spec of every NBDL case (data/validation/).
const SEVERITY_RECIPE: &str = include_str!("../../data/validation/nbdl_severity_recipe.txt");
/// Per-run target of the NBDL validation: ISO/TS 18571 R ≥ 0.60 on each run's own pulse and
/// response, between "fair" (0.44) and "good" (0.65).
const NBDL_RUN_MIN_R: f64 = 0.60;
/// Stemper rear PMHS: head-to-T1 angle R ≥ 0.80, the bar of the lateral and rear validation.
const STEMPER_HEAD_MIN_R: f64 = 0.80;

#[derive(Deserialize)]
struct HeldOut {
    scenarios: Vec<String>,
}

fn held_out() -> Vec<String> {
    let file: HeldOut =
        serde_json::from_str(include_str!("../../data/validation/held_out.json")).unwrap();
    file.scenarios
}

fn nbdl_runs() -> Vec<String> {
    held_out()
        .into_iter()
        .filter(|s| s.starts_with("nbdl-"))
        .collect()
}

#[test]
fn the_family_holds_two_runs_of_every_nbdl_severity_and_one_stemper_case() {
    let runs = nbdl_runs();
    for g in [8, 12, 15] {
        let prefix = format!("nbdl-{g}g-frontal-");
        assert_eq!(
            runs.iter().filter(|s| s.starts_with(&prefix)).count(),
            2,
            "{g} g: {runs:?}"
        );
    }
    assert_eq!(held_out().len(), runs.len() + 1);
    assert!(held_out().contains(&"stemper-rear-1.8".to_string()));
}

#[test]
fn every_held_out_nbdl_run_rates_at_least_060_with_the_severity_recipe_and_passive_lower() {
    let model = Model::default_model();
    let runs = nbdl_runs();
    let jobs: Vec<(String, &str)> = runs
        .iter()
        .flat_map(|s| [(s.clone(), SEVERITY_RECIPE), (s.clone(), "passive")])
        .collect();
    let ratings = rate(&model, &jobs);
    let mut report = Vec::new();
    for pair in ratings.chunks(2) {
        let (active, passive) = (pair[0].overall.unwrap(), pair[1].overall.unwrap());
        report.push(format!(
            "{} {active:.3} (passive {passive:.3})",
            pair[0].scenario
        ));
        assert!(
            passive < active,
            "{}: passive {passive:.3} vs {active:.3}",
            pair[0].scenario
        );
        // the volunteers were not injured
        let (ligament, percent) = &pair[0].injury.ligament_worst;
        assert!(
            *percent < 100.0,
            "{}: {ligament} at {percent:.0} %",
            pair[0].scenario
        );
    }
    println!("held out: {report:?}");
    let below: Vec<&String> = report
        .iter()
        .zip(ratings.chunks(2))
        .filter(|(_, r)| r[0].overall.unwrap() < NBDL_RUN_MIN_R)
        .map(|(line, _)| line)
        .collect();
    assert!(
        below.is_empty(),
        "held-out runs below {NBDL_RUN_MIN_R}: {below:?}"
    );
}

#[test]
fn the_held_out_stemper_case_keeps_the_head_and_every_level_peak_in_its_corridor() {
    let model = Model::default_model();
    let (head, outside) = stemper_passive(&model, "stemper-rear-1.8");
    println!("stemper-rear-1.8: head-T1 R {head:.3}, level peaks outside: {outside:?}");
    assert!(head >= STEMPER_HEAD_MIN_R, "head-T1 R {head:.3}");
    assert!(
        outside.is_empty(),
        "level peaks outside their corridors: {outside:?}"
    );
    let ligament = rate(&model, &[("stemper-rear-1.8".to_string(), "passive")])
        .remove(0)
        .injury
        .ligament_worst;
    assert!(ligament.1 < 100.0, "{ligament:?}");
}
