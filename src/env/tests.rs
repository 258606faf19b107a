//! Unit tests of the env core.

use super::config::{EnvConfig, ScenarioOrder};
use super::episode::weighted_index;
use super::*;
use crate::model::Model;

#[test]
fn observe_only_keeps_the_named_entries_of_the_full_observation() {
    let mut config = EnvConfig {
        observe_pulse: true,
        duration_ms: Some(120.0),
        control_interval_ms: 10.0,
        ..EnvConfig::default()
    };
    let full = setup(config.clone()).unwrap();
    let kept = [
        "pulse_peak_t1_specific_force",
        "head_angular_velocity_y",
        "t1_specific_force_x",
    ];
    config.observe_only = Some(kept.map(String::from).to_vec());
    let part = setup(config.clone()).unwrap();
    assert_eq!(part.observation_names, kept);
    let (mut a, mut b) = (Env::new(Arc::clone(&full)), Env::new(Arc::clone(&part)));
    let mut obs_a = vec![0.0; full.observation_len()];
    let mut obs_b = vec![0.0; part.observation_len()];
    a.reset(Some(1), &ResetOptions::default(), &mut obs_a)
        .unwrap();
    b.reset(Some(1), &ResetOptions::default(), &mut obs_b)
        .unwrap();
    let action = vec![0.5; full.actions.len()];
    for _ in 0..12 {
        a.step(&action, &mut obs_a).unwrap();
        b.step(&action, &mut obs_b).unwrap();
        for (k, name) in kept.iter().enumerate() {
            let i = full
                .observation_names
                .iter()
                .position(|n| n == name)
                .unwrap();
            assert_eq!(obs_b[k], obs_a[i], "{name}");
        }
    }
    assert!(
        obs_b[0] > 0.5,
        "the pulse memory saw a 15 g pulse: {}",
        obs_b[0]
    );
    config.observe_only = Some(vec!["pulse_time".into(), "pulse_time".into()]);
    assert!(setup(config.clone()).err().unwrap().contains("named twice"));
    config.observe_only = Some(vec!["head_angle".into()]);
    assert!(setup(config.clone())
        .err()
        .unwrap()
        .contains("observe_only[0]: no observation entry \"head_angle\""));
    config.observe_only = Some(vec![]);
    assert!(setup(config).err().unwrap().contains("at least one"));
}

#[test]
fn weighted_scenarios_are_drawn_in_proportion_and_zero_weights_never() {
    assert_eq!(weighted_index(&[1.0, 0.0, 3.0], 0.0), 0);
    assert_eq!(weighted_index(&[1.0, 0.0, 3.0], 0.2499), 0);
    assert_eq!(weighted_index(&[1.0, 0.0, 3.0], 0.25), 2);
    assert_eq!(weighted_index(&[1.0, 3.0, 0.0], 1.0 - 1e-17), 1);
    // 8 g runs at 1/8 and 15 g runs at 1/5: each severity about half the resets
    let mut config = EnvConfig {
        scenarios: [
            "nbdl-8g-frontal-1587",
            "nbdl-8g-frontal-1590",
            "nbdl-15g-frontal-1635",
        ]
        .map(String::from)
        .to_vec(),
        scenario_weights: Some(vec![0.25, 0.25, 0.5]),
        ..EnvConfig::default()
    };
    config.duration_ms = Some(10.0);
    let sh = setup(config).unwrap();
    let mut env = Env::new(Arc::clone(&sh));
    let mut obs = vec![0.0; sh.observation_len()];
    let mut at_15g = 0;
    env.reset(Some(3), &ResetOptions::default(), &mut obs)
        .unwrap();
    for _ in 0..2000 {
        env.reset(None, &ResetOptions::default(), &mut obs).unwrap();
        at_15g += env.episode_spec().unwrap().scenario.starts_with("nbdl-15g") as usize;
    }
    // binomial(2000, 0.5): SD 22 draws
    assert!((900..=1100).contains(&at_15g), "{at_15g} of 2000 at 15 g");
}

#[test]
fn reset_options_out_of_range_are_refused_with_the_key_and_the_range() {
    let cases = [
        (
            r#"{"onset_shift_ms": 1e9}"#,
            "onset_shift_ms: must lie in [0, 100] ms",
        ),
        (
            r#"{"onset_shift_ms": -1}"#,
            "onset_shift_ms: must lie in [0, 100] ms",
        ),
        (
            r#"{"amplitude_scale": 1e9}"#,
            "amplitude_scale: must lie in (0, 3]",
        ),
        (
            r#"{"amplitude_scale": 0}"#,
            "amplitude_scale: must lie in (0, 3]",
        ),
        (
            r#"{"sensor_noise": 1.5}"#,
            "sensor_noise: must lie in [0, 1]",
        ),
    ];
    for (json, expected) in cases {
        let e = ResetOptions::from_json(json).unwrap_err();
        assert!(e.contains(expected), "{json}: {e}");
    }
    let e = ResetOptions::from_json(r#"{"nominal": 1}"#).unwrap_err();
    assert!(e.contains("nominal: invalid type"), "{e}");
    let ok = ResetOptions::from_json(
        r#"{"onset_shift_ms": 100, "amplitude_scale": 3, "sensor_noise": 1}"#,
    );
    assert!(ok.is_ok(), "{ok:?}");
}

fn setup(config: EnvConfig) -> Result<Arc<EnvSetup>, String> {
    EnvSetup::new(Arc::new(Model::default_model()), config).map(Arc::new)
}

#[test]
fn options_built_in_code_and_restored_specs_are_checked_too() {
    let sh = setup(EnvConfig::default()).unwrap();
    let mut env = Env::new(Arc::clone(&sh));
    let mut obs = vec![0.0; sh.observation_len()];
    let options = ResetOptions {
        amplitude_scale: Some(1e9),
        ..ResetOptions::default()
    };
    let e = env.reset(Some(0), &options, &mut obs).unwrap_err();
    assert!(e.contains("amplitude_scale: must lie in (0, 3]"), "{e}");
    let options = ResetOptions {
        scenario: Some("moon-landing".into()),
        ..ResetOptions::default()
    };
    let e = env.reset(Some(0), &options, &mut obs).unwrap_err();
    assert!(e.starts_with("scenario: unknown scenario"), "{e}");
    env.reset(Some(0), &ResetOptions::default(), &mut obs)
        .unwrap();
    let mut state = serde_json::to_value(env.snapshot()).unwrap();
    state["episode"]["spec"]["onset_shift_ms"] = 1e9.into();
    let snapshot: Snapshot = serde_json::from_value(state).unwrap();
    let e = env.restore(&snapshot, &mut obs).unwrap_err();
    assert!(e.contains("onset_shift_ms: must lie in [0, 100] ms"), "{e}");
}

#[test]
fn any_cycle_position_of_a_restored_snapshot_is_safe() {
    let sh = setup(EnvConfig {
        scenario_order: ScenarioOrder::Cycle,
        ..EnvConfig::default()
    })
    .unwrap();
    let mut env = Env::new(Arc::clone(&sh));
    let mut obs = vec![0.0; sh.observation_len()];
    let mut state = serde_json::to_value(env.snapshot()).unwrap();
    state["next_scenario"] = usize::MAX.into();
    env.restore(&serde_json::from_value(state).unwrap(), &mut obs)
        .unwrap();
    for _ in 0..2 {
        env.reset(Some(0), &ResetOptions::default(), &mut obs)
            .unwrap();
    }
}

#[test]
fn a_duration_longer_than_a_scenario_names_the_key_and_the_scenarios_duration() {
    let e = setup(EnvConfig {
        duration_ms: Some(5000.0),
        ..EnvConfig::default()
    })
    .unwrap_err();
    assert!(
        e.contains("duration_ms: must lie in (0, 299] ms (the duration of scenario nbdl-15g-frontal-1635), got 5000"),
        "{e}"
    );
}

#[test]
fn a_batch_size_out_of_range_is_refused_before_anything_is_allocated() {
    let sh = setup(EnvConfig::default()).unwrap();
    for n in [0, batch::MAX_ENVS + 1, usize::MAX] {
        let e = batch::Batch::new(Arc::clone(&sh), n).err().unwrap();
        assert!(e.contains("num_envs: must lie in [1, 4096]"), "{e}");
    }
}
