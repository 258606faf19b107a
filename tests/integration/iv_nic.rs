//! IV-NIC: each level's dynamic rotation over its physiological limit, the rotation the
//! model's own ligamentous spine reaches under 1.5 N·m on the head (Panjabi et al. 2005).
//! The limits the model file stores are its own flexibility test's; a file without them gets
//! the same ones measured; a file with bad ones is refused; the report, the episode summary
//! and the injury index read the same values.

use crate::common;
use neckgym::controller;
use neckgym::flexibility::{physiological_limits, FLEXIBILITY_TEST_MOMENT_NM};
use neckgym::model::{Model, ROTATION_DIRECTIONS};
use neckgym::rating::{iv_nic, rate_run, RunRating};
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

fn rate(model: &Model, scenario: &str, spec: &str) -> RunRating {
    let scenario = Scenario::by_name(scenario).unwrap();
    let mut c = controller::parse(spec).unwrap();
    let out = simulate(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none());
    rate_run(model, &scenario, spec, &out.table).unwrap()
}

/// The stored limits are the embedded model's own flexibility test, to the file's 0.001°
/// rounding; and every level turns the way it is loaded (no limit is a stand-in).
#[test]
fn the_stored_limits_are_the_models_own_flexibility_test() {
    let model = Model::default_model();
    let stored = model
        .physiological_limits
        .clone()
        .expect("the embedded model stores them");
    let mut file = common::default_model_file();
    file.physiological_limits.clear();
    let bare = Model::compile(&file).unwrap();
    assert!(bare.physiological_limits.is_none());
    let measured = physiological_limits(&bare).unwrap();
    assert_eq!(FLEXIBILITY_TEST_MOMENT_NM, 1.5);
    for ((level, s), m) in model.levels.iter().zip(&stored).zip(&measured) {
        for (((direction, ..), s), m) in ROTATION_DIRECTIONS.iter().zip(s.values()).zip(m.values())
        {
            assert!(
                (s - m).abs() <= 6e-4,
                "{} {direction}: stored {s}°, measured {m}°",
                level.name
            );
        }
    }
}

/// A file without limits is rated on its own flexibility test: the same IV-NIC as the file
/// that stores them, to the rounding (0.1 % of a limit).
#[test]
fn a_model_without_stored_limits_is_rated_on_its_own_test() {
    let model = Model::default_model();
    let mut file = common::default_model_file();
    file.physiological_limits.clear();
    let bare = Model::compile(&file).unwrap();
    let with = rate(&model, "nbdl-8g-frontal", "reflex-step").injury;
    let without = rate(&bare, "nbdl-8g-frontal", "reflex-step").injury;
    for (level, by_direction) in &with.iv_nic {
        for (direction, v) in by_direction {
            let w = without.iv_nic[level][direction];
            assert!(
                (v - w).abs() <= 1e-3 * v.max(1.0),
                "{level} {direction}: {v} vs {w}"
            );
        }
    }
    assert!((with.injury_index.iv_nic - without.injury_index.iv_nic).abs() < 1e-3);
}

/// Bad limits are refused with the field named: a level missing or unknown, a limit of zero,
/// negative, past 90° or not a number.
#[test]
fn bad_limits_are_refused() {
    let refused = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = serde_json::to_value(common::default_model_file()).unwrap();
        edit(&mut v);
        Model::from_json(&v.to_string()).unwrap_err().to_string()
    };
    let e = refused(&|v| {
        v["physiological_limits"]
            .as_object_mut()
            .unwrap()
            .remove("C3_C4");
    });
    assert!(
        e.contains("physiological_limits") && e.contains("lacks level C3_C4"),
        "{e}"
    );
    let e = refused(&|v| {
        v["physiological_limits"]["C9_C10"] = v["physiological_limits"]["C3_C4"].clone()
    });
    assert!(e.contains("names no level") && e.contains("C9_C10"), "{e}");
    for bad in [0.0, -1.0, 91.0] {
        let e = refused(&|v| v["physiological_limits"]["C7_T1"]["axial_left_deg"] = bad.into());
        assert!(
            e.contains("physiological_limits.C7_T1.axial_left_deg") && e.contains("(0, 90]"),
            "{e}"
        );
    }
    let e = refused(&|v| v["physiological_limits"]["C7_T1"]["flexion_deg"] = "stiff".into());
    assert!(
        e.contains("flexion_deg") || e.contains("invalid type"),
        "{e}"
    );
}

/// Physics of the criterion on a symmetric frontal run: the lower neck flexes past the cited
/// frontal threshold at C6–C7 (2.3, Ivancic et al. 2005: injury from 8 g T1 in vitro; the 15 g
/// volunteers flex further), no level bends sideways or twists, and the index's term is the
/// report's largest IV-NIC over its threshold.
#[test]
fn a_frontal_run_flexes_the_lower_neck_past_threshold_and_bends_no_level_sideways() {
    let model = Model::default_model();
    let r = rate(&model, "nbdl-15g-frontal", "reflex-step").injury;
    assert_eq!(r.iv_nic.len(), model.levels.len());
    let c6_c7 = r.iv_nic["C6_C7"]["flexion"];
    assert!(c6_c7 > 2.3, "C6–C7 flexion IV-NIC {c6_c7}");
    for (level, by_direction) in &r.iv_nic {
        for d in ["lateral_right", "lateral_left", "axial_left", "axial_right"] {
            assert!(by_direction[d] < 1e-6, "{level} {d} {}", by_direction[d]);
        }
    }
    let flagged = r
        .iv_nic_past_threshold
        .iter()
        .find(|p| p.level == "C6_C7" && p.direction == "flexion")
        .expect("C6–C7 flexion is flagged");
    assert_eq!(flagged.threshold.bounds, Some((1.6, 3.0)));
    let largest = r
        .iv_nic
        .iter()
        .flat_map(|(level, by)| {
            by.iter()
                .map(move |(d, v)| v / iv_nic::threshold(d, level).mean)
        })
        .fold(0.0, f64::max)
        .min(neckgym::rating::injury_index::TERM_CAP);
    assert!((r.injury_index.iv_nic - largest).abs() < 1e-12);
}

/// A struck right side (Kang side: T1 pushed to the left, +y) leaves the head behind, so the
/// lower neck (C4–T1) bends to the right: there its rightward IV-NIC passes 2 and is over ten
/// times its leftward.
#[test]
fn a_side_impact_bends_the_lower_neck_toward_the_struck_side() {
    let model = Model::default_model();
    let side = rate(&model, "kang-side", "passive").injury;
    for level in ["C4_C5", "C5_C6", "C6_C7", "C7_T1"] {
        let (right, left) = (
            side.iv_nic[level]["lateral_right"],
            side.iv_nic[level]["lateral_left"],
        );
        assert!(
            right > 2.0 && right > 10.0 * left,
            "{level}: right {right}, left {left}"
        );
    }
}
