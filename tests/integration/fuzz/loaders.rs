//! One property per text loader: the sled-test CSV (each layout), the model, env config and reset
//! options JSON, and the controller specs.

use super::*;

/// Tokens of both sled-test layouts: column names, separators, numbers and non-numbers.
const CSV_TOKENS: &[&str] = &[
    "time_ms",
    "t1_x_accel_g",
    "head_y_rot_deg",
    "t1_y_accel_g",
    "t1_z_accel_g",
    "t1_x_rot_deg",
    "t1_y_rot_rate_deg_s",
    "head_local_x_accel_g",
    "lower_neck_fz_n",
    "_sd",
    ",",
    ",",
    "\n",
    "\n",
    "#",
    "0",
    "1",
    "-1",
    "0.5",
    "1e9",
    "NaN",
    "inf",
    " ",
    "x",
];

/// What a sled-test CSV loader must do with any text: accept a finite record of at most
/// 10 s, or refuse it naming the file and a row or line.
fn sled_csv_verdict(text: &str) -> Result<Verdict, String> {
    match Scenario::from_csv_text(text, "fuzz.csv") {
        Ok(s) => {
            let finite = s
                .samples
                .translation_m
                .iter()
                .chain(&s.samples.rotation_rad)
                .flatten()
                .all(|v| v.is_finite());
            if !(s.duration_s() > 0.0 && s.duration_s() <= 10.0 + 1e-9 && finite) {
                return Err(format!(
                    "accepted a record of {} s with non-finite samples or past 10 s: {}",
                    s.duration_s(),
                    excerpt(text, 300)
                ));
            }
            Ok(Verdict::Accepted)
        }
        Err(e) => {
            let e = e.0;
            let named = e.starts_with("fuzz.csv: ")
                && (e.contains("data row")
                    || e.contains("header row")
                    || e.contains("data rows")
                    || e.contains("line "));
            if named {
                Ok(Verdict::Refused(e))
            } else {
                Err(format!("the refusal names no row or line: {e}"))
            }
        }
    }
}

#[test]
fn fuzz_sled_test_csv() {
    let mut header = neckgym::scenario::sled_csv::COLUMNS.join(",");
    let small = {
        for t in 0..5 {
            header.push_str(&format!("\n{t},1,-0.5,0.2,0,0,2,0,30,1,0.5,-0.5"));
        }
        header
    };
    let seeds = vec![
        small,
        include_str!("../../../data/scenarios/nbdl_15g_frontal_1635.csv").to_string(),
        include_str!("../../../data/scenarios/nbdl_15g_frontal_mean.csv").to_string(),
    ];
    fuzz(
        "sled-test CSV",
        "proptest-regressions/fuzz_csv.txt",
        inputs(seeds.len(), false, CSV_TOKENS),
        |input| sled_csv_verdict(&render(input, &seeds)),
    );
}

#[test]
fn fuzz_sled_test_csv_3d() {
    // angles with an empty channel, rates with corridors, and a whole shipped PMHS test
    let mut angles = "time_ms,t1_x_accel_g,t1_y_accel_g,t1_z_accel_g,t1_x_rot_deg,t1_y_rot_deg,t1_z_rot_deg,head_x_accel_g,lower_neck_fz_n,head_y_rot_deg_sd,head_y_rot_deg".to_string();
    let mut rates = "time_ms,t1_z_rot_rate_deg_s,head_local_y_accel_g_sd,t1_x_accel_g,t1_y_rot_rate_deg_s,head_local_y_accel_g,t1_y_accel_g,t1_x_rot_rate_deg_s,t1_z_accel_g,upper_neck_mx_nm,upper_neck_mx_nm_sd".to_string();
    for t in 0..5 {
        angles.push_str(&format!("\n{t},-1,0.5,0.2,1,-2,3,2,,0.5,1"));
        rates.push_str(&format!(
            "\n{},40,0.1,-2,-30,1.5,3,20,0,2.5,0.3",
            t as f64 * 0.5
        ));
    }
    let seeds = vec![
        angles,
        rates,
        crate::sled_csv_3d::kang_3d_csv(
            include_str!("../../../data/scenarios/pmhs_kang_oblique_t1.csv"),
            include_str!("../../../data/scenarios/pmhs_kang_oblique_reference.csv"),
        ),
    ];
    for seed in &seeds {
        assert!(
            matches!(sled_csv_verdict(seed), Ok(Verdict::Accepted)),
            "a seed is refused: {:?}",
            Scenario::from_csv_text(seed, "seed.csv").err()
        );
    }
    fuzz(
        "sled-test CSV, 3D layout",
        "proptest-regressions/fuzz_csv_3d.txt",
        inputs(seeds.len(), false, CSV_TOKENS),
        |input| sled_csv_verdict(&render(input, &seeds)),
    );
}

const JSON_TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ":",
    ",",
    "\"",
    "\"name\"",
    "\"timestep_s\"",
    "\"bodies\"",
    "\"scenarios\"",
    "\"sensory_delay_ms\"",
    "\"onset_shift_ms\"",
    "\"nominal\"",
    "0",
    "1e9",
    "-1",
    "true",
    "null",
    " ",
    "\n",
];

#[test]
fn fuzz_model_json() {
    let seeds = vec![DEFAULT_MODEL_JSON.to_string()];
    let file: ModelFile =
        serde_json::from_str(DEFAULT_MODEL_JSON).expect("the default model parses");
    let keys = keys_of(&serde_json::to_value(&file).expect("a model file serialises"));
    fuzz(
        "model JSON",
        "proptest-regressions/fuzz_model.txt",
        inputs(seeds.len(), true, JSON_TOKENS),
        |input| {
            let text = render(input, &seeds);
            match Model::from_json(&text) {
                Ok(m) => {
                    if !(1e-6..=1e-3).contains(&m.timestep_s) || m.n_bodies() > 64 {
                        return Err(format!(
                            "accepted a model with timestep {} s and {} bodies",
                            m.timestep_s,
                            m.n_bodies()
                        ));
                    }
                    Ok(Verdict::Accepted)
                }
                Err(ModelError::Invalid { field, problem }) => {
                    let root = field.split(['.', '[']).next().unwrap_or("");
                    if keys.iter().any(|k| k == root) && !problem.is_empty() {
                        Ok(Verdict::Refused(format!("{field}: {problem}")))
                    } else {
                        Err(format!(
                            "the refusal names no known field: {field}: {problem}"
                        ))
                    }
                }
                Err(e @ ModelError::Parse(_)) => {
                    json_refusal_names_its_key(&e.to_string(), "invalid model file: ", &keys, &text)
                }
                Err(e @ ModelError::Io(_)) => Err(format!("a text input gave an I/O error: {e}")),
            }
        },
    );
}

#[test]
fn fuzz_env_config_json() {
    let seeds: Vec<String> = [
        EnvConfig::default().to_json(),
        "{}".into(),
        r#"{"action_scale": "symmetric", "action_groups": "symmetric-groups", "control_interval_ms": 10}"#.into(),
        r#"{"action_scale": "symmetric", "action_groups": "symmetric-groups", "control_interval_ms": 10,
            "onset_jitter_ms": 20, "amplitude_jitter": 0.15, "duration_ms": 60,
            "scenarios": ["nbdl-15g-frontal-1636", "nbdl-15g-frontal@8g"]}"#
            .into(),
        r#"{"action_scale": "symmetric", "control_interval_ms": 10, "baseline_recipe": "onset-and-hold:level=0.5",
            "residual_scale": 0.5, "channel_weight": 0.005, "effort_weight": 0.0003, "rating_weight": 1}"#
            .into(),
        r#"{"scenarios": ["nbdl-8g-frontal-1587", "nbdl-15g-frontal-1635"], "scenario_weights": [0.5, 1],
            "observe_pulse": true, "observe_only": ["pulse_time", "head_angular_velocity_y"], "duration_ms": 40}"#
            .into(),
        r#"{"task": "protect", "scenarios": ["rear-4.5g", "lateral-7g"], "gravity": true, "observe_time": true,
            "scenario_order": "cycle", "sensory_delay_ms": 30, "max_level_rotation_deg": 45}"#
            .into(),
    ]
    .into();
    let keys = keys_of(&serde_json::to_value(EnvConfig::default()).expect("a config serialises"));
    let model = Arc::new(Model::default_model());
    fuzz(
        "env config JSON",
        "proptest-regressions/fuzz_config.txt",
        inputs(seeds.len(), true, JSON_TOKENS),
        |input| {
            let text = render(input, &seeds);
            match EnvConfig::from_json(&text) {
                // the env checks what needs the model and the scenarios: its refusals name the key too
                Ok(config) => match EnvSetup::new(Arc::clone(&model), config) {
                    Ok(_) => Ok(Verdict::Accepted),
                    Err(e) if keys.iter().any(|k| e.starts_with(k.as_str())) => {
                        Ok(Verdict::Refused(e))
                    }
                    Err(e) => Err(format!("the env's refusal names no key: {e}")),
                },
                Err(e) => json_refusal_names_its_key(&e, "invalid env config: ", &keys, &text),
            }
        },
    );
}

#[test]
fn fuzz_reset_options_json() {
    let seeds: Vec<String> = [
        "{}",
        r#"{"nominal": true}"#,
        r#"{"scenario": "nbdl-15g-frontal-1636", "onset_shift_ms": 5, "amplitude_scale": 1.1, "sensor_noise": 0.02, "nominal": false}"#,
    ]
    .map(String::from)
    .into();
    let keys = keys_of(&serde_json::to_value(ResetOptions::default()).expect("options serialise"));
    assert_eq!(keys.len(), 5, "every option is a key: {keys:?}");
    fuzz(
        "reset options JSON",
        "proptest-regressions/fuzz_reset.txt",
        inputs(seeds.len(), true, JSON_TOKENS),
        |input| {
            let text = render(input, &seeds);
            match ResetOptions::from_json(&text) {
                Ok(o) => {
                    let within =
                        |v: Option<f64>, lo: f64, hi: f64| v.is_none_or(|v| v >= lo && v <= hi);
                    if !(within(o.onset_shift_ms, 0.0, 100.0)
                        && o.amplitude_scale.is_none_or(|v| v > 0.0 && v <= 3.0)
                        && within(o.sensor_noise, 0.0, 1.0))
                    {
                        return Err(format!("accepted out-of-range options {o:?}"));
                    }
                    Ok(Verdict::Accepted)
                }
                Err(e) => json_refusal_names_its_key(&e, "invalid reset options: ", &keys, &text),
            }
        },
    );
}

const SPEC_TOKENS: &[&str] = &[
    "passive",
    "reflex-step",
    "fixed-onset",
    "onset-and-hold",
    "trigger-reflex-curve",
    "severity-scheduled",
    "|",
    "window_ms",
    ":",
    ",",
    "=",
    "level",
    "delay_ms",
    "onset_ms",
    "hold_ms",
    "0",
    "1",
    "0.5",
    "-1",
    "1e9",
    "nan",
    "inf",
    " ",
];

/// Every parameter name of every controller.
const PARAMETERS: [&str; 9] = [
    "window_ms",
    "level",
    "delay_ms",
    "threshold_g",
    "all",
    "onset_ms",
    "peak_ms",
    "end_ms",
    "hold_ms",
];

#[test]
fn fuzz_controller_spec() {
    let seeds: Vec<String> = [
        "passive",
        "reflex-step:level=0.5,delay_ms=15,threshold_g=0.5,all=1",
        "fixed-onset:level=0.5,onset_ms=75",
        "trigger-reflex-curve:level=1,onset_ms=70,peak_ms=95,end_ms=250",
        "onset-and-hold:level=1,onset_ms=74,hold_ms=100",
        "severity-scheduled:window_ms=30|reflex-step:level=0.5|7.2|onset-and-hold|14.8|trigger-reflex-curve",
    ]
    .map(String::from)
    .into();
    let names: Vec<&str> = CONTROLLERS
        .iter()
        .map(|c| c.split(' ').next().expect("a name"))
        .collect();
    fuzz(
        "controller spec",
        "proptest-regressions/fuzz_controller.txt",
        inputs(seeds.len(), false, SPEC_TOKENS),
        |input| {
            let text = render(input, &seeds);
            match controller::parse(&text) {
                // the spec with its defaults filled in must read back as itself
                Ok(c) => match controller::parse(&c.spec()) {
                    Ok(again) if again.spec() == c.spec() => Ok(Verdict::Accepted),
                    _ => Err(format!(
                        "{text:?} parsed, but its spec {:?} does not read back",
                        c.spec()
                    )),
                },
                Err(e) => {
                    let e = e.0;
                    let named = e.contains("controller")
                        && (e.contains("parameter")
                            || e.contains("controller severity-scheduled: ")
                            || e.contains("list recipes after")
                            || e.contains("unknown controller")
                            || PARAMETERS.iter().any(|p| e.contains(&format!(": {p} = ")))
                            || names
                                .iter()
                                .any(|n| e.contains(&format!("controller {n}: needs"))));
                    if named {
                        Ok(Verdict::Refused(e))
                    } else {
                        Err(format!("the refusal names no parameter: {e}"))
                    }
                }
            }
        },
    );
}
