//! The validation matrix of docs/validation.md, as calibration conformance (the calibration saw
//! these cases; the held-out ones are tests/integration/held_out.rs): the recipe chosen for each
//! NBDL severity (data/validation/nbdl_severity_recipe.txt) rates "good" on every severity's
//! mean corridor and at least 0.60 on nearly every run, the passive neck rates lower; no
//! ligament reaches its failure force in any NBDL run; the passive neck keeps the Stemper
//! rear-impact head and level rotations in their corridors; and the mechanism that keeps C7–T1
//! beyond its range of motion at 15 g is what docs/physiology.md says.

use neckgym::controller;
use neckgym::model::Model;
use neckgym::rating::{rate_all, rate_run, RatingJob, RunRating};
use neckgym::scenario::{Scenario, NBDL_SEVERITIES};
use neckgym::simulate::{simulate, RunOptions};

/// The severity-scheduled spec of every NBDL case (tuned by python/neckgym/training/baselines.py on the 21 runs).
const SEVERITY_RECIPE: &str = include_str!("../../data/validation/nbdl_severity_recipe.txt");

pub(crate) fn rate(model: &Model, jobs: &[(String, &str)]) -> Vec<RunRating> {
    let jobs: Vec<RatingJob> = jobs
        .iter()
        .map(|(s, c)| RatingJob {
            scenario: s.clone(),
            controller: c.trim().to_string(),
        })
        .collect();
    rate_all(model, &jobs, &RunOptions::default())
        .unwrap()
        .into_iter()
        .zip(&jobs)
        .map(|(r, j)| r.unwrap_or_else(|e| panic!("{}: {e}", j.scenario)))
        .collect()
}

/// Every NBDL run (not the means) rated with the severity recipe.
pub(crate) fn nbdl_runs(model: &Model) -> Vec<RunRating> {
    let jobs: Vec<(String, &str)> = NBDL_SEVERITIES
        .iter()
        .flat_map(|s| {
            s.runs
                .iter()
                .map(move |(id, _)| (format!("{}-{id}", s.name()), SEVERITY_RECIPE))
        })
        .collect();
    rate(model, &jobs)
}

#[test]
fn the_severity_recipe_rates_good_on_every_mean_corridor_and_passive_rates_lower() {
    // ≥ 0.65 ("good" in ISO/TS 18571) on the 8, 12 and 15 g mean ± 1 SD corridors, passive
    // lower at each. docs/validation.md measured 0.721 / 0.745 / 0.722 against 0.503 / 0.522 / 0.486.
    let model = Model::default_model();
    for s in &NBDL_SEVERITIES {
        let r = rate(
            &model,
            &[(s.name(), SEVERITY_RECIPE), (s.name(), "passive")],
        );
        let (active, passive) = (r[0].overall.unwrap(), r[1].overall.unwrap());
        assert!(
            active >= 0.65,
            "{}: severity recipe R {active:.3}",
            s.name()
        );
        assert!(
            passive < active - 0.1,
            "{}: passive {passive:.3} vs {active:.3}",
            s.name()
        );
    }
}

#[test]
fn pin_the_severity_recipe_rates_at_least_060_on_20_of_the_21_runs() {
    // A pin at what is reached (the target, all 21: tests/integration/targets.rs): the one run
    // below is volunteer 1637 at 15 g, 0.590, whose head follows T1 soonest: a stiffer or braced neck
    let ratings = nbdl_runs(&Model::default_model());
    assert_eq!(ratings.len(), 21);
    let below: Vec<String> = ratings
        .iter()
        .filter(|r| r.overall.unwrap() < 0.60)
        .map(|r| format!("{} {:.3}", r.scenario, r.overall.unwrap()))
        .collect();
    assert!(below.len() <= 1, "runs below 0.60: {below:?}");
}

#[test]
fn no_ligament_reaches_its_failure_force_in_any_nbdl_run() {
    // The calibration's physiological constraint, its ligament half: the volunteers were not injured.
    // The calibration keeps 10 % in reserve (studies/calibrate.py); measured worst: ISL C7–T1
    // at 90 % of its dynamic failure force (2.7 × static) in volunteer 1635. The range-of-motion
    // half is not met (docs/physiology.md).
    let model = Model::default_model();
    let jobs: Vec<(String, &str)> = NBDL_SEVERITIES
        .iter()
        .flat_map(|s| {
            std::iter::once(s.name())
                .chain(
                    s.runs
                        .iter()
                        .map(move |(id, _)| format!("{}-{id}", s.name())),
                )
                .map(|name| (name, SEVERITY_RECIPE))
        })
        .collect();
    assert_eq!(jobs.len(), 24);
    for r in rate(&model, &jobs) {
        let (ligament, percent) = &r.injury.ligament_worst;
        assert!(
            *percent < 100.0,
            "{}: {ligament} at {percent:.0} % of failure",
            r.scenario
        );
    }
}

/// Value of largest magnitude, with its sign.
fn signed_peak(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter()
        .fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m })
}

/// A Stemper rear case run passive, as the specimens: its head-to-T1 angle's ISO/TS 18571 R, and
/// each intervertebral angle whose peak lies outside its corridor (the model's peak extension
/// must lie between the corridor's lower and upper bounds at their extremes).
pub(crate) fn stemper_passive(model: &Model, case: &str) -> (f64, Vec<String>) {
    let scenario = Scenario::load(case).unwrap();
    let mut c = controller::parse("passive").unwrap();
    let out = simulate(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none(), "{case}: {:?}", out.error);
    let r = rate_run(model, &scenario, "passive", &out.table).unwrap();
    let reference = scenario.reference.as_ref().unwrap();
    let mut outside = Vec::new();
    for ((channel, mean), (_, sd)) in reference.channels.iter().zip(&reference.corridor_sd) {
        if !channel.starts_with("level_") {
            continue;
        }
        // both bounds' extremes in the direction the midline peaks (extension, negative)
        let dir = signed_peak(mean.iter().copied()).signum();
        let bound = |k: f64| {
            dir * mean
                .iter()
                .zip(sd)
                .map(|(m, s)| dir * (m + k * s))
                .fold(f64::MIN, f64::max)
        };
        let (a, b) = (bound(1.0).min(bound(-1.0)), bound(1.0).max(bound(-1.0)));
        let model_peak = signed_peak(out.table.column(channel).unwrap()[..mean.len()].to_vec());
        if !(a..=b).contains(&model_peak) {
            outside.push(format!(
                "{case} {channel}: {model_peak:.1} not in {a:.1}..{b:.1}"
            ));
        }
    }
    (r.channels["head_rel_t1_y_rot_deg"].r, outside)
}

#[test]
fn pin_stemper_head_rotation_rates_060_and_11_of_the_12_level_peaks_lie_in_their_corridors() {
    // ISO ≥ 0.60 on the head-to-T1 angle at 1.8 and 2.6 m/s, and each intervertebral angle's
    // peak inside its corridor. Measured: head 0.850 / 0.890; 11 of the 12 level peaks inside.
    // C4–C5 at 2.6 m/s peaks at −8.6° against −9.3…−13.9° (0.6° short, the level the in-vitro
    // disc stiffness sets); the test allows that one and no other.
    let model = Model::default_model();
    let mut outside = Vec::new();
    for case in ["stemper-rear-1.8", "stemper-rear-2.6"] {
        let (head, out) = stemper_passive(&model, case);
        assert!(head >= 0.60, "{case}: head-T1 R {head:.3}");
        outside.extend(out);
    }
    assert!(
        outside.len() <= 1 && outside.iter().all(|o| o.contains("2.6 level_C4_C5")),
        "level peaks outside their corridors: {outside:?}"
    );
}

#[test]
fn c7_t1_passes_its_range_of_motion_in_the_head_lag_phase_whatever_the_muscles_do() {
    // docs/physiology.md: why no recipe keeps C7–T1 within 150 % of its 9° range at 15 g. In
    // the head-lag phase the head stays level while T1 decelerates, and the lower neck flexes
    // to carry the head's forward translation: by 100 ms C7–T1 is past its 9° range (measured
    // 9.5° passive, 10.1–11.1° with the recipes) whether the muscles are off, step on 25 ms after
    // the 0.5 g trigger (activation ~20 % by then: τ 45 ms excitation, 10 ms rise) or are held at 20 % tone throughout.
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    for spec in [
        "passive",
        "reflex-step",
        SEVERITY_RECIPE.trim(),
        "fixed-onset:level=0.2,onset_ms=0",
    ] {
        let mut c = controller::parse(spec).unwrap();
        let out = simulate(&model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
        let c7 = out.table.column("level_C7_T1_y_rot_deg").unwrap();
        assert!(c7[100] > 9.0, "{spec}: C7–T1 {:.1}° at 100 ms", c7[100]);
        // the head has hardly turned relative to T1 yet: the flexion is the neck's, not the head's
        let head = out.table.column("head_rel_t1_y_rot_deg").unwrap()[100];
        assert!(
            head.abs() < 5.0,
            "{spec}: head {head:.1}° rel. T1 at 100 ms"
        );
    }
}

#[test]
fn pin_kang_side_and_oblique_and_the_lateral_7g_range_at_their_measured_values() {
    // A pin, not validation: the targets (the SAFER HBM's ratings, 150 % of each range) are
    // tests/integration/targets.rs. Measured on the shipped model (docs/validation.md), rated as
    // the SAFER catalogue rates its model (to 1.2 × each channel's peak time), the loads at the
    // test's load cell: side roll 0.671, overall 0.507; oblique roll 0.673, overall 0.547;
    // lateral-7g C7–T1 at 166 % of its range.
    // The pins are those values less 0.02 (ratings) and plus 10 % (the range).
    let model = Model::default_model();
    let jobs = [
        ("kang-side".to_string(), "passive"),
        ("kang-oblique".to_string(), "passive"),
        ("lateral-7g".to_string(), "reflex-step"),
    ];
    let [side, oblique, lateral] = <[RunRating; 3]>::try_from(rate(&model, &jobs)).unwrap();
    let roll = |r: &RunRating| r.channels["head_rel_t1_x_rot_deg"].r;
    assert!(
        roll(&side) >= 0.651 && side.overall.unwrap() >= 0.487,
        "side: roll {:.3}, overall {:.3}",
        roll(&side),
        side.overall.unwrap()
    );
    assert!(
        roll(&oblique) >= 0.653 && oblique.overall.unwrap() >= 0.527,
        "oblique: roll {:.3}, overall {:.3}",
        roll(&oblique),
        oblique.overall.unwrap()
    );
    let worst = lateral
        .injury
        .rotation_percent_of_rom
        .values()
        .flat_map(|r| [r.lateral_bending, r.axial_rotation])
        .fold(0.0, f64::max);
    assert!(
        worst <= 183.0,
        "lateral-7g: a level at {worst:.0} % of its lateral or axial range"
    );
    for r in [&side, &oblique, &lateral] {
        assert!(
            r.injury.ligament_worst.1 < 100.0,
            "{}: {:?}",
            r.scenario,
            r.injury.ligament_worst
        );
    }
}
