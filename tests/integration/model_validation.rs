//! Invalid model files are rejected with an error that names the offending field and the problem.

use crate::common;

use neckgym::model::{Model, ModelError, DEFAULT_MODEL_JSON};
use serde_json::{json, Value};

/// The default model file as a JSON value, to corrupt.
fn default_value() -> Value {
    serde_json::to_value(common::default_model_file()).unwrap()
}

/// The error message of the default model after `edit`; panics if the edited model is accepted.
fn error_after(edit: impl FnOnce(&mut Value)) -> String {
    let mut v = default_value();
    edit(&mut v);
    match Model::from_json(&serde_json::to_string_pretty(&v).unwrap()) {
        Ok(_) => panic!("the corrupted model was accepted"),
        Err(e) => e.to_string(),
    }
}

/// Asserts that `edit` makes the model invalid at `field`, with `hints` in the problem.
fn rejects(field: &str, hints: &[&str], edit: impl FnOnce(&mut Value)) {
    let msg = error_after(edit);
    assert!(
        msg.starts_with(&format!("invalid model file: {field}: ")),
        "expected the field `{field}` in: {msg}"
    );
    for h in hints {
        assert!(msg.contains(h), "expected \"{h}\" in: {msg}");
    }
}

#[test]
fn the_default_model_compiles_and_survives_a_json_round_trip() {
    let file = common::default_model_file();
    let model = Model::compile(&file).expect("the default model file compiles");
    assert_eq!(model.n_bodies(), file.bodies.len());
    // the baseline every other test corrupts must itself be valid
    let text = serde_json::to_string(&default_value()).unwrap();
    let again = Model::from_json(&text).expect("the serialised default model is valid");
    assert_eq!(again.ligaments.len(), model.ligaments.len());
    assert!(Model::from_json(DEFAULT_MODEL_JSON).is_ok());
}

#[test]
fn body_mass_and_inertia_must_be_physical() {
    rejects("bodies[3].mass_kg", &["positive", "-1"], |v| {
        v["bodies"][3]["mass_kg"] = json!(-1.0)
    });
    rejects("bodies[3].inertia_kg_m2.y", &["positive"], |v| {
        v["bodies"][3]["inertia_kg_m2"][1] = json!(0.0)
    });
    rejects("bodies[3].inertia_kg_m2", &["triangle inequality"], |v| {
        v["bodies"][3]["inertia_kg_m2"] = json!([0.0004, 0.0004, 0.001])
    });
}

#[test]
fn references_to_bodies_must_exist_and_differ() {
    rejects(
        "ligaments[0].body_a",
        &["unknown body \"C9\"", "bodies are T1, C7", "head"],
        |v| v["ligaments"][0]["body_a"] = json!("C9"),
    );
    rejects(
        "bushings[0].upper",
        &["must differ from lower", "\"T1\""],
        |v| {
            let lower = v["bushings"][0]["lower"].clone();
            v["bushings"][0]["upper"] = lower;
        },
    );
}

#[test]
fn ligament_curves_must_start_at_zero_and_not_decrease() {
    rejects("ligament_curves.ALL.force_n[5]", &["non-decreasing"], |v| {
        let previous = v["ligament_curves"]["ALL"]["force_n"][4].as_f64().unwrap();
        v["ligament_curves"]["ALL"]["force_n"][5] = json!(previous - 1.0);
    });
    rejects(
        "ligament_curves.ALL.force_n[0]",
        &["must be 0", "got 1"],
        |v| v["ligament_curves"]["ALL"]["force_n"][0] = json!(1.0),
    );
    rejects(
        "ligaments[0].curve",
        &["unknown curve \"ALLL\"", "curves are ALL"],
        |v| v["ligaments"][0]["curve"] = json!("ALLL"),
    );
}

#[test]
fn the_head_must_be_a_free_body() {
    rejects("landmarks.head_body", &["free body", "\"T1\""], |v| {
        v["landmarks"]["head_body"] = json!("T1")
    });
}

#[test]
fn facets_need_a_unit_normal_and_a_non_negative_gap() {
    rejects("facets[0].normal", &["unit vector", "2.000"], |v| {
        v["facets"][0]["normal"] = json!([0.0, 0.0, 2.0])
    });
    rejects("facets[0].normal", &["unit vector"], |v| {
        v["facets"][0]["normal"] = json!([0.0, 0.0, 0.0])
    });
    rejects("facets[0].normal", &["unit vector", "1.400"], |v| {
        v["facets"][0]["normal"] = json!([0.0, 0.0, 1.4])
    });
    rejects("facets[0].gap_m", &["non-negative", "-0.001"], |v| {
        v["facets"][0]["gap_m"] = json!(-0.001)
    });
}

#[test]
fn the_timestep_must_lie_in_range() {
    // below 1 µs a run would take over 1000 steps per 1 ms sample
    for bad in [0.0, -1e-4, 0.01, 1e-7] {
        rejects("timestep_s", &["[0.000001, 0.001] s"], |v| {
            v["timestep_s"] = json!(bad)
        });
    }
    rejects("timestep_s", &["must divide 1 ms", "0.0003"], |v| {
        v["timestep_s"] = json!(3e-4)
    });
}

#[test]
fn the_matrix_refresh_must_lie_in_range() {
    for bad in [0, 101] {
        rejects("matrix_refresh_steps", &["[1, 100] steps"], |v| {
            v["matrix_refresh_steps"] = json!(bad)
        });
    }
    // a fraction or a negative count is a type error that names the key
    for bad in [json!(-3), json!(2.5)] {
        let msg = error_after(|v| v["matrix_refresh_steps"] = bad);
        assert!(msg.contains("matrix_refresh_steps"), "{msg}");
    }
    // absent, it is the default the accuracy table was measured with
    let mut v = default_value();
    v.as_object_mut().unwrap().remove("matrix_refresh_steps");
    let model = Model::from_json(&v.to_string()).unwrap();
    assert_eq!(model.matrix_refresh_steps, 8);
}

#[test]
fn the_solve_refinements_lie_in_range_and_default_by_the_step() {
    rejects("solve_refinements", &["[0, 8] iterations", "got 9"], |v| {
        v["solve_refinements"] = json!(9)
    });
    for bad in [json!(-1), json!(1.5)] {
        let msg = error_after(|v| v["solve_refinements"] = bad);
        assert!(msg.contains("solve_refinements"), "{msg}");
    }
    // absent: one at the embedded 0.5 ms step, two at 1 ms, where the kept matrix lags twice as
    // far (the accuracy table of docs/integrator.md was measured so); a file's own count wins
    let refinements = |edit: &dyn Fn(&mut Value)| {
        let mut v = default_value();
        v.as_object_mut().unwrap().remove("solve_refinements");
        edit(&mut v);
        Model::from_json(&v.to_string()).unwrap().solve_refinements
    };
    assert_eq!(refinements(&|_| {}), 1);
    assert_eq!(refinements(&|v| v["timestep_s"] = json!(1e-3)), 2);
    assert_eq!(refinements(&|v| v["solve_refinements"] = json!(0)), 0);
}

#[test]
fn lists_longer_than_any_neck_model_are_refused() {
    rejects("bodies", &["at most 64 entries, got 65"], |v| {
        let body = v["bodies"][1].clone();
        v["bodies"] = json!(vec![body; 65]);
    });
    rejects("ligaments", &["at most 1000 entries, got 1001"], |v| {
        let ligament = v["ligaments"][0].clone();
        v["ligaments"] = json!(vec![ligament; 1001]);
    });
    rejects("muscles[0].path", &["at most 64 entries, got 65"], |v| {
        let point = v["muscles"][0]["path"][0].clone();
        v["muscles"][0]["path"] = json!(vec![point; 65]);
    });
}

#[test]
fn a_type_error_names_its_key_path() {
    let msg = error_after(|v| v["bodies"][3]["mass_kg"] = json!("heavy"));
    assert!(
        msg.starts_with("invalid model file: bodies[3].mass_kg: invalid type"),
        "{msg}"
    );
}

#[test]
fn names_must_be_unique() {
    rejects(
        "ligaments[1].name",
        &["duplicate name \"ALL_C7_T1\""],
        |v| {
            let first = v["ligaments"][0]["name"].clone();
            v["ligaments"][1]["name"] = first;
        },
    );
}

#[test]
fn schema_errors_name_the_field() {
    let msg = error_after(|v| v["bodies"][2]["colour"] = json!("red"));
    assert!(msg.contains("unknown field `colour`"), "{msg}");
    let msg = error_after(|v| v["stiffness_scale"] = json!(2.0));
    assert!(msg.contains("unknown field `stiffness_scale`"), "{msg}");
    let msg = error_after(|v| {
        v.as_object_mut().unwrap().remove("timestep_s");
    });
    assert!(msg.contains("missing field `timestep_s`"), "{msg}");
    let msg = error_after(|v| v["bodies"][3]["mass_kg"] = json!("heavy"));
    assert!(
        msg.contains("invalid type") && msg.contains("heavy"),
        "{msg}"
    );
}

#[test]
fn malformed_json_reports_line_and_column() {
    let err = Model::from_json("{\n  \"name\": \"x\",\n  oops\n}").unwrap_err();
    assert!(matches!(err, ModelError::Parse(_)), "{err:?}");
    assert!(err.to_string().contains("line 3 column 3"), "{err}");
    // a truncated default model
    let err = Model::from_json(&DEFAULT_MODEL_JSON[..DEFAULT_MODEL_JSON.len() / 2]).unwrap_err();
    assert!(
        matches!(err, ModelError::Parse(_)) && err.to_string().contains("line "),
        "{err}"
    );
}

#[test]
fn a_missing_file_gives_an_io_error_naming_the_path() {
    let path =
        std::env::temp_dir().join(format!("neckgym_no_such_model_{}.json", std::process::id()));
    let err = Model::from_path(&path).unwrap_err();
    assert!(matches!(err, ModelError::Io(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.starts_with("cannot read model file: ") && msg.contains(&path.display().to_string()),
        "{msg}"
    );
}

#[test]
fn an_end_of_range_stop_needs_a_positive_range_and_a_non_negative_stiffness() {
    rejects("bushings[2].rotation_limit_rad.x", &["positive"], |v| {
        v["bushings"][2]["rotation_limit_rad"][0] = json!(0.0)
    });
    rejects(
        "bushings[2].rotation_limit_rad.z",
        &["positive", "-0.1"],
        |v| v["bushings"][2]["rotation_limit_rad"][2] = json!(-0.1),
    );
    rejects(
        "bushings[2].stop_stiffness_nm_per_rad.z",
        &["non-negative"],
        |v| v["bushings"][2]["stop_stiffness_nm_per_rad"][2] = json!(-5.0),
    );
    // no limit about an axis (null) and no stop fields at all are both a bushing without stops
    let mut v = default_value();
    v["bushings"][2]["rotation_limit_rad"] = json!([null, null, null]);
    v["bushings"][3]
        .as_object_mut()
        .unwrap()
        .remove("stop_stiffness_nm_per_rad");
    v["bushings"][3]
        .as_object_mut()
        .unwrap()
        .remove("rotation_limit_rad");
    let model = Model::from_json(&v.to_string()).expect("a bushing without stops is valid");
    assert!(model.bushings[2]
        .rotation_limit_rad
        .iter()
        .all(|l| l.is_infinite()));
    assert_eq!(
        model.bushings[3].stop_stiffness_nm_per_rad,
        nalgebra::Vector3::zeros()
    );
}
