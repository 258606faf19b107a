//! The residual env: a policy's correction on a baseline recipe. Its zero action is the recipe
//! bit for bit at any control interval; a correction adds residual_scale to the recipe's
//! excitation and is clipped; residual configs are checked; a snapshot restores the recipe state.

use crate::env::{episode, nominal, recipe_policy, setup, summary};
use neckgym::controller;
use neckgym::env::config::{ActionGroups, ActionScale, EnvConfig};
use neckgym::env::{Env, ResetOptions};
use std::sync::Arc;

fn residual_config(baseline: &str, control_interval_ms: f64) -> EnvConfig {
    EnvConfig {
        baseline_recipe: Some(baseline.into()),
        action_scale: ActionScale::Symmetric,
        action_groups: ActionGroups::SymmetricGroups,
        control_interval_ms,
        ..EnvConfig::default()
    }
}

#[test]
fn the_zero_correction_reproduces_the_baseline_recipe_at_any_control_interval() {
    // Property: a residual env's zero action is its baseline recipe, which still acts every
    // 1 ms as the literature defines it, so the responses and the rating equal the recipe's
    // bit for bit, even when the policy decides only every 10 ms.
    for spec in ["onset-and-hold", "reflex-step:delay_ms=15"] {
        let mut recipe_env = Env::new(setup(EnvConfig::default()));
        let (_, recipe) = episode(
            &mut recipe_env,
            &nominal("nbdl-15g-frontal-1637"),
            Some(1),
            recipe_policy(spec),
        );
        let mut env = Env::new(setup(residual_config(spec, 10.0)));
        let (_, residual) = episode(
            &mut env,
            &nominal("nbdl-15g-frontal-1637"),
            Some(1),
            |_, _| vec![0.0; 10],
        );
        assert_eq!(
            residual.len(),
            recipe.len().div_ceil(10),
            "{spec}: 10 ms decisions"
        );
        assert_eq!(
            env.responses().values(),
            recipe_env.responses().values(),
            "{spec}"
        );
        assert_eq!(
            summary(&residual)["overall"],
            summary(&recipe)["overall"],
            "{spec}"
        );
        assert!(residual.iter().all(|o| o.clipped == 0));
    }
}

#[test]
fn a_timed_baseline_starts_with_a_late_pulse_as_the_recipe_does() {
    // Property: a jittered pulse starting 7 ms late moves the onset-and-hold baseline (on 74 ms
    // after the pulse's start for 100 ms) 7 ms later, in a residual env and through
    // recipe_action alike; a recipe held to the record's clock would act 0–10 ms early in training.
    let switches = |shift_ms: f64| {
        let options = ResetOptions {
            onset_shift_ms: Some(shift_ms),
            ..nominal("nbdl-15g-frontal-1636")
        };
        let mut recipe_env = Env::new(setup(EnvConfig::default()));
        episode(
            &mut recipe_env,
            &options,
            Some(2),
            recipe_policy("onset-and-hold"),
        );
        let mut env = Env::new(setup(residual_config("onset-and-hold", 10.0)));
        episode(&mut env, &options, Some(2), |_, _| vec![0.0; 10]);
        assert_eq!(
            env.responses().values(),
            recipe_env.responses().values(),
            "shift {shift_ms} ms"
        );
        let responses = env.responses();
        let column = responses
            .columns
            .iter()
            .position(|c| c.ends_with("_excitation"))
            .expect("an excitation column");
        let u = |k: usize| responses.row(k)[column];
        // row k holds the excitation of the 1 ms sample ending at k ms
        (1..responses.len())
            .filter(|&k| u(k) != u(k - 1))
            .collect::<Vec<_>>()
    };
    assert_eq!(switches(0.0), vec![75, 175], "decided at 74 and 174 ms");
    assert_eq!(switches(7.0), vec![82, 182], "7 ms later");
}

#[test]
fn a_correction_adds_residual_scale_to_the_recipe_and_is_clipped_to_the_excitation_range() {
    // Property: u = clip(u_recipe + residual_scale·a, 0, 1) for every muscle, every sample.
    let config = EnvConfig {
        residual_scale: 0.3,
        ..residual_config("onset-and-hold", 1.0)
    };
    let mut env = Env::new(setup(config));
    let n = env.setup.model.muscles.len();
    let mut obs = vec![0.0; env.setup.observation_len()];
    env.reset(Some(0), &nominal("nbdl-15g-frontal-1635"), &mut obs)
        .unwrap();
    let excitation_at = |env: &Env| {
        env.data()
            .muscles
            .iter()
            .map(|m| m.excitation)
            .collect::<Vec<_>>()
    };
    // before the 74 ms onset the recipe is off: +0.5 gives 0.15, −1 gives 0 (clipped)
    env.step(&[0.5; 10], &mut obs).unwrap();
    assert!(excitation_at(&env).iter().all(|&u| (u - 0.15).abs() < 1e-7));
    let out = env.step(&[-1.0; 10], &mut obs).unwrap();
    assert!(excitation_at(&env).iter().all(|&u| u == 0.0));
    assert_eq!(
        out.clipped, 0,
        "u clipped at 0 is not an action out of bounds"
    );
    while env.time_s() < 0.080 {
        env.step(&[0.0; 10], &mut obs).unwrap();
    }
    // during the hold the recipe is on: −0.5 gives 0.85, +2 (out of bounds, clipped to 1) gives 1
    env.step(&[-0.5; 10], &mut obs).unwrap();
    assert!(excitation_at(&env).iter().all(|&u| (u - 0.85).abs() < 1e-7));
    let out = env.step(&[2.0; 10], &mut obs).unwrap();
    assert_eq!(out.clipped, 10);
    assert_eq!(excitation_at(&env), vec![1.0; n]);
}

#[test]
fn residual_configs_are_checked_and_a_residual_env_refuses_to_act_out_recipes() {
    let e =
        EnvConfig::from_json(r#"{"baseline_recipe": "reflex-stop", "action_scale": "symmetric"}"#)
            .unwrap_err();
    assert!(
        e.contains("baseline_recipe") && e.contains("reflex-step"),
        "{e}"
    );
    let e = EnvConfig::from_json(r#"{"baseline_recipe": "onset-and-hold"}"#).unwrap_err();
    assert!(
        e.contains("baseline_recipe") && e.contains("symmetric"),
        "{e}"
    );
    let e = EnvConfig::from_json(r#"{"residual_scale": 1.5}"#).unwrap_err();
    assert!(e.contains("residual_scale"), "{e}");
    let mut env = Env::new(setup(residual_config("onset-and-hold", 1.0)));
    let mut obs = vec![0.0; env.setup.observation_len()];
    env.reset(Some(0), &ResetOptions::default(), &mut obs)
        .unwrap();
    let mut c = controller::parse("passive").unwrap();
    let e = env.recipe_action(c.as_mut()).unwrap_err();
    assert!(e.contains("baseline_recipe"), "{e}");
}

#[test]
fn a_residual_snapshot_restores_the_recipe_state_bit_for_bit() {
    // The reflex-step baseline remembers when it triggered; a restore must rebuild that too.
    let sh = setup(residual_config("reflex-step", 10.0));
    let mut env = Env::new(Arc::clone(&sh));
    let mut obs = vec![0.0; sh.observation_len()];
    env.reset(Some(3), &ResetOptions::default(), &mut obs)
        .unwrap();
    for k in 0..6 {
        env.step(&[(k % 3) as f32 / 3.0 - 0.3; 10], &mut obs)
            .unwrap();
    }
    let snapshot = serde_json::to_string(&env.snapshot()).unwrap();
    let mut copy = Env::new(Arc::clone(&sh));
    let mut obs_copy = vec![0.0; sh.observation_len()];
    copy.restore(&serde_json::from_str(&snapshot).unwrap(), &mut obs_copy)
        .unwrap();
    for _ in 0..10 {
        let x = env.step(&[0.1; 10], &mut obs).unwrap();
        let y = copy.step(&[0.1; 10], &mut obs_copy).unwrap();
        assert_eq!(obs, obs_copy);
        assert_eq!(x.reward.to_bits(), y.reward.to_bits());
    }
}
