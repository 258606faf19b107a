//! The RL environment core: a fixed recipe run through the env reproduces the plain
//! simulation and its rating exactly; same seed ⇒ same rollout, single or batched; reward
//! terms sum to the reward; the sensory delay is exactly the configured one; bad actions are
//! refused before anything moves; failures end the episode cleanly with finite observations,
//! and ending an episode early never pays; a snapshot restores the state bit for bit.

use neckgym::controller;
use neckgym::env::batch::{Autoreset, Batch};
use neckgym::env::config::{ActionGroups, ActionScale, EnvConfig, Task};
use neckgym::env::{Env, EnvSetup, ResetOptions, StepOutcome};
use neckgym::model::Model;
use neckgym::rating::rate_run;
use neckgym::reuse::ResetFrom;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};
use std::sync::Arc;

pub(crate) fn setup(config: EnvConfig) -> Arc<EnvSetup> {
    Arc::new(EnvSetup::new(Arc::new(Model::default_model()), config).unwrap())
}

pub(crate) fn nominal(scenario: &str) -> ResetOptions {
    ResetOptions {
        scenario: Some(scenario.into()),
        nominal: true,
        ..ResetOptions::default()
    }
}

/// Run one episode with `policy(env, obs) -> action`; returns observations and outcomes.
pub(crate) fn episode(
    env: &mut Env,
    options: &ResetOptions,
    seed: Option<u64>,
    mut policy: impl FnMut(&Env, &[f32]) -> Vec<f32>,
) -> (Vec<Vec<f32>>, Vec<StepOutcome>) {
    let mut obs = vec![0.0; env.setup.observation_len()];
    env.reset(seed, options, &mut obs).unwrap();
    let mut all_obs = vec![obs.clone()];
    let mut outcomes = Vec::new();
    loop {
        let action = policy(env, &obs);
        let out = env.step(&action, &mut obs).unwrap();
        all_obs.push(obs.clone());
        let done = out.terminated || out.truncated;
        outcomes.push(out);
        if done {
            return (all_obs, outcomes);
        }
    }
}

pub(crate) fn recipe_policy(spec: &str) -> impl FnMut(&Env, &[f32]) -> Vec<f32> {
    let mut c = controller::parse(spec).unwrap();
    move |env, _| env.recipe_action(c.as_mut()).unwrap()
}

pub(crate) fn summary(outcomes: &[StepOutcome]) -> serde_json::Value {
    serde_json::from_str(outcomes.last().unwrap().summary.as_ref().unwrap()).unwrap()
}

#[test]
fn a_recipe_through_the_env_reproduces_the_simulation_and_its_rating() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal-1637").unwrap();
    let mut c = controller::parse("reflex-step").unwrap();
    let run = simulate(&model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    let direct = rate_run(&model, &scenario, "reflex-step", &run.table).unwrap();

    let mut env = Env::new(setup(EnvConfig::default()));
    let (_, outcomes) = episode(
        &mut env,
        &nominal("nbdl-15g-frontal-1637"),
        Some(1),
        recipe_policy("reflex-step"),
    );
    let s = summary(&outcomes);
    assert_eq!(
        outcomes.len() + 1,
        run.table.len(),
        "one row per control step"
    );
    assert!(outcomes.last().unwrap().truncated);
    // same arithmetic in the same order: the ratings agree to the last bit
    assert_eq!(s["overall"].as_f64().unwrap(), direct.overall.unwrap());
    assert_eq!(s["injury"]["nij"].as_f64().unwrap(), direct.injury.nij);
}

/// Property: a reset reuses the env's state in place (`Data::reset_from`, `Recorder::reset`),
/// and a run after it is a fresh env's run to the last bit: the observations, the rewards and
/// every recorded response. The first episode leaves contact, wrapping and rotation history
/// behind (a lateral pulse under full excitation), which a missed field would carry over.
#[test]
fn an_env_reset_after_an_episode_runs_as_a_fresh_one_bit_for_bit() {
    let sh = setup(EnvConfig {
        scenarios: vec!["lateral-7g@300deg".into(), "nbdl-15g-frontal-1637".into()],
        task: Task::Protect,
        ..EnvConfig::default()
    });
    let full = |_: &Env, _: &[f32]| vec![1.0f32; 72];
    let wobble = |_: &Env, obs: &[f32]| -> Vec<f32> {
        (0..72)
            .map(|i| (0.5 + 0.5 * (obs[i % obs.len()] * 3.0).sin()).clamp(0.0, 1.0))
            .collect()
    };
    let mut reused = Env::new(Arc::clone(&sh));
    episode(&mut reused, &nominal("lateral-7g@300deg"), Some(3), full);
    let (obs_a, out_a) = episode(
        &mut reused,
        &nominal("nbdl-15g-frontal-1637"),
        Some(5),
        wobble,
    );
    let mut fresh = Env::new(Arc::clone(&sh));
    let (obs_b, out_b) = episode(
        &mut fresh,
        &nominal("nbdl-15g-frontal-1637"),
        Some(5),
        wobble,
    );
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(obs_a, obs_b);
    let rewards = |o: &[StepOutcome]| o.iter().map(|s| s.reward.to_bits()).collect::<Vec<_>>();
    assert_eq!(rewards(&out_a), rewards(&out_b));
    assert_eq!(
        bits(reused.responses().values()),
        bits(fresh.responses().values())
    );
    // the state reset in place is a new run's state, field for field
    let mut data = reused.data().clone();
    data.reset_from(&neckgym::data::Data::new(&sh.model));
    assert_eq!(
        format!("{data:?}"),
        format!("{:?}", neckgym::data::Data::new(&sh.model))
    );
}

#[test]
fn same_seed_same_rollout_single_and_batched() {
    let config = EnvConfig::default(); // jitter and sensor noise on
    let sh = setup(config);
    let wobble = |_: &Env, obs: &[f32]| -> Vec<f32> {
        // a deterministic feedback policy, so observations feed back into actions
        (0..72)
            .map(|i| (0.5 + 0.5 * (obs[i % obs.len()] * 3.0).sin()).clamp(0.0, 1.0))
            .collect()
    };
    let single = |seed| {
        let mut env = Env::new(Arc::clone(&sh));
        episode(&mut env, &ResetOptions::default(), Some(seed), wobble)
    };
    let (obs_a, out_a) = single(7);
    let (obs_b, out_b) = single(7);
    assert_eq!(obs_a, obs_b);
    let rewards = |o: &[StepOutcome]| o.iter().map(|s| s.reward.to_bits()).collect::<Vec<_>>();
    assert_eq!(rewards(&out_a), rewards(&out_b));
    let (obs_c, _) = single(8);
    assert_ne!(obs_a, obs_c, "another seed draws another episode");

    // a batch of 3 seeded 6, 7, 8 (stepped in parallel): env 1 equals the single run
    let mut batch = Batch::new(Arc::clone(&sh), 3).unwrap();
    let d = sh.observation_len();
    let mut obs = vec![0.0; 3 * d];
    batch
        .reset(
            &[Some(Some(6)), Some(Some(7)), Some(Some(8))],
            &ResetOptions::default(),
            &mut obs,
        )
        .unwrap();
    assert_eq!(&obs[d..2 * d], obs_a[0].as_slice());
    for (k, expected) in out_a.iter().enumerate() {
        let actions: Vec<f32> = (0..3)
            .flat_map(|i| wobble(&batch.envs[i], &obs[i * d..(i + 1) * d]))
            .collect();
        let out = batch.step(&actions, &mut obs, Autoreset::Disabled);
        let out = match out {
            Ok(o) => o,
            Err(e) => {
                // another env ended earlier (a shorter jittered episode is not possible: all
                // NBDL runs have the same length), so this must not happen
                panic!("step {k}: {e}")
            }
        };
        assert_eq!(&obs[d..2 * d], obs_a[k + 1].as_slice(), "step {k}");
        assert_eq!(out[1].step.reward.to_bits(), expected.reward.to_bits());
    }
}

#[test]
fn reward_terms_sum_to_the_reward_and_activation_tracks_better_than_passive() {
    let sh = setup(EnvConfig::default());
    let mut returns = Vec::new();
    for spec in ["passive", "reflex-step"] {
        let mut env = Env::new(Arc::clone(&sh));
        let (_, outcomes) = episode(
            &mut env,
            &nominal("nbdl-15g-frontal"),
            Some(0),
            recipe_policy(spec),
        );
        for o in &outcomes {
            assert_eq!(o.terms.len(), sh.term_names.len());
            // Python's sum() over the info terms gives the reward exactly
            assert_eq!(o.terms.iter().fold(0.0, |s, t| s + t), o.reward);
            assert!(o.terms.iter().all(|t| *t <= 0.0), "every term is a cost");
        }
        returns.push(outcomes.iter().map(|o| o.reward).sum::<f64>());
    }
    // the ISO rating says reflex-step beats passive; the per-step corridor reward must agree
    assert!(
        returns[1] > returns[0],
        "returns passive {} reflex-step {}",
        returns[0],
        returns[1]
    );
}

#[test]
fn the_sensory_delay_is_exactly_the_configured_one() {
    let run = |delay_ms: f64| {
        let sh = setup(EnvConfig {
            sensory_delay_ms: delay_ms,
            ..EnvConfig::default()
        });
        let n_sensory = 9 + 3 * 72;
        let mut env = Env::new(sh);
        let (obs, _) = episode(
            &mut env,
            &nominal("nbdl-15g-frontal"),
            Some(0),
            recipe_policy("reflex-step"),
        );
        obs.into_iter()
            .map(|o| o[..n_sensory].to_vec())
            .collect::<Vec<_>>()
    };
    let (now, late) = (run(0.0), run(20.0));
    for early in &late[..20] {
        assert_eq!(
            early, &now[0],
            "before 20 ms the delayed signals are the resting ones"
        );
    }
    for k in 20..now.len() {
        assert_eq!(late[k], now[k - 20], "step {k}");
    }
    // and the pulse does reach the senses: the head's angular velocity moves
    assert!(now.iter().any(|o| o[1].abs() > 0.5));
}

#[test]
fn bad_actions_are_refused_before_anything_moves_and_out_of_range_is_clipped() {
    let sh = setup(EnvConfig::default());
    let mut batch = Batch::new(Arc::clone(&sh), 2).unwrap();
    let d = sh.observation_len();
    let mut obs = vec![0.0; 2 * d];
    batch
        .reset(
            &[Some(Some(1)), Some(Some(2))],
            &nominal("nbdl-15g-frontal"),
            &mut obs,
        )
        .unwrap();
    let before = obs.clone();
    let mut actions = vec![0.5f32; 2 * 72];
    actions[72 + 5] = f32::NAN;
    let e = batch
        .step(&actions, &mut obs, Autoreset::Disabled)
        .unwrap_err();
    assert!(
        e.contains("env 1") && e.contains("component 5") && e.contains("NaN"),
        "{e}"
    );
    assert_eq!(obs, before);
    assert_eq!(batch.envs[0].time_s(), 0.0, "env 0 did not move either");
    let e = batch
        .step(&actions[..100], &mut obs, Autoreset::Disabled)
        .unwrap_err();
    assert!(e.contains("100 values") && e.contains("2 envs × 72"), "{e}");
    actions[72 + 5] = 1.7;
    actions[3] = -0.2;
    let out = batch.step(&actions, &mut obs, Autoreset::Disabled).unwrap();
    assert_eq!((out[0].step.clipped, out[1].step.clipped), (1, 1));
    assert_eq!(batch.envs[1].data().muscles[5].excitation, 1.0);
    assert_eq!(batch.envs[0].data().muscles[3].excitation, 0.0);
}

#[test]
fn action_groups_and_the_symmetric_scale_map_to_the_same_excitations() {
    for (groups, n) in [
        (ActionGroups::Muscles, 72),
        (ActionGroups::Pairs, 36),
        (ActionGroups::Groups, 20),
        (ActionGroups::SymmetricGroups, 10),
    ] {
        let sh = setup(EnvConfig {
            action_groups: groups,
            action_scale: ActionScale::Symmetric,
            ..EnvConfig::default()
        });
        assert_eq!(sh.actions.len(), n, "{groups:?}");
        // the frontal reflex step is left-right symmetric, so every grouping can express it
        let mut env = Env::new(Arc::clone(&sh));
        let mut obs = vec![0.0; sh.observation_len()];
        env.reset(Some(0), &nominal("nbdl-15g-frontal"), &mut obs)
            .unwrap();
        let mut c = controller::parse("fixed-onset:onset_ms=0,level=0.8").unwrap();
        let a = env.recipe_action(c.as_mut()).unwrap();
        assert!(
            a.iter().all(|&x| (x - 0.6).abs() < 1e-6),
            "u 0.8 is a = 0.6 on [-1, 1]"
        );
        env.step(&a, &mut obs).unwrap();
        assert!(env
            .data()
            .muscles
            .iter()
            .all(|m| (m.excitation - 0.8).abs() < 1e-6));
    }
    // a lateral recipe drives one side only: pairs cannot express it, and say so
    let sh = setup(EnvConfig {
        scenarios: vec!["lateral-7g".into()],
        task: Task::Protect,
        action_groups: ActionGroups::Pairs,
        ..EnvConfig::default()
    });
    let mut env = Env::new(sh.clone());
    let mut obs = vec![0.0; sh.observation_len()];
    env.reset(
        Some(0),
        &ResetOptions {
            nominal: true,
            ..Default::default()
        },
        &mut obs,
    )
    .unwrap();
    let mut c = controller::parse("reflex-step:delay_ms=0,threshold_g=0").unwrap();
    let mut o = vec![0.0; sh.observation_len()];
    env.step(&[0.0; 36], &mut o).unwrap();
    let e = env.recipe_action(c.as_mut()).unwrap_err();
    assert!(e.contains("finer action_groups"), "{e}");
}

/// The passive run of the frontal 15 g mean pulse in `task`, its joints limited to `limit_deg`:
/// the observations, the outcomes and the return.
fn passive_run(task: Task, limit_deg: f64) -> (Vec<Vec<f32>>, Vec<StepOutcome>, f64) {
    let mut env = Env::new(setup(EnvConfig {
        task,
        max_level_rotation_deg: limit_deg,
        ..EnvConfig::default()
    }));
    let (obs, outcomes) = episode(
        &mut env,
        &nominal("nbdl-15g-frontal"),
        Some(0),
        recipe_policy("passive"),
    );
    let total = outcomes.iter().map(|o| o.reward).sum();
    (obs, outcomes, total)
}

#[test]
fn a_joint_out_of_range_terminates_cleanly_and_ending_early_never_pays() {
    // Property: a policy cannot gain by ending its episode. The same episode (scenario, seed,
    // actions) run to its end and stopped early by a tight joint limit: the stopped run's
    // return (the samples it ran, then the unrun cost) is below the whole run's, in each task
    // and wherever it stops. The passive 15 g run scores badly to its end (outside the
    // corridors, a large injury index), so the charge must outweigh a costly remainder.
    // Measured (the whole runs −52.7 track, −20.1 protect; stopped at steps 84, 98, 151, 165 of
    // 299): stopped at 5° the runs charged −432 (track) and −50.6 (protect) for remainders that
    // cost the whole runs −51.9 and −18.7, so an unrun cost below 12 % (track) or 37 % (protect)
    // of today's fails here.
    for task in [Task::Track, Task::Protect] {
        let (_, whole, whole_return) =
            passive_run(task, EnvConfig::default().max_level_rotation_deg);
        assert!(
            whole.last().unwrap().truncated,
            "{task:?}: the default limit lets it finish"
        );
        for limit_deg in [5.0, 15.0, 30.0, 50.0] {
            let (obs, outcomes, early_return) = passive_run(task, limit_deg);
            let last = outcomes.last().unwrap();
            assert!(last.terminated && !last.truncated, "{task:?} {limit_deg}°");
            let why = last.failure.as_ref().unwrap();
            assert!(
                why.contains(&format!("beyond max_level_rotation_deg {limit_deg}")),
                "{why}"
            );
            assert!(obs.iter().flatten().all(|v| v.is_finite()));
            assert!(summary(&outcomes)["failure"]
                .as_str()
                .unwrap()
                .contains("max_level_rotation_deg"));
            // the same actions gave the same rewards up to the stop
            let ran = outcomes.len() - 1;
            for (a, b) in outcomes[..ran].iter().zip(&whole) {
                assert_eq!(a.reward.to_bits(), b.reward.to_bits());
            }
            assert!(
                early_return < whole_return,
                "{task:?}: stopped at {limit_deg}° ({} of {} steps), return {early_return} beats the whole run's {whole_return}",
                outcomes.len(),
                whole.len()
            );
        }
    }
}

#[test]
fn a_diverging_simulation_ends_the_episode_with_finite_observations() {
    // 1 ms steps are far past the explicit integrator's stability limit (< 0.1 ms)
    let mut file: serde_json::Value =
        serde_json::from_str(include_str!("../../src/model/default_model.json")).unwrap();
    file["integrator"] = "explicit".into();
    file["timestep_s"] = 1e-3.into();
    let model = Model::from_json(&file.to_string()).unwrap();
    let config = EnvConfig {
        ..EnvConfig::default()
    };
    let mut env = Env::new(Arc::new(EnvSetup::new(Arc::new(model), config).unwrap()));
    let (obs, outcomes) = episode(
        &mut env,
        &nominal("nbdl-15g-frontal"),
        Some(0),
        recipe_policy("reflex-step"),
    );
    let last = outcomes.last().unwrap();
    assert!(last.terminated, "{:?}", last.failure);
    assert!(
        last.failure.as_ref().unwrap().contains("simulation"),
        "{:?}",
        last.failure
    );
    assert!(obs.iter().flatten().all(|v| v.is_finite()));
    assert!(last.reward.is_finite());
    assert!(env
        .step(&vec![0.0; 72], &mut vec![0.0; obs[0].len()])
        .unwrap_err()
        .contains("reset()"));
}

#[test]
fn a_snapshot_restores_the_state_bit_for_bit() {
    let sh = setup(EnvConfig::default());
    let mut env = Env::new(Arc::clone(&sh));
    let d = sh.observation_len();
    let mut obs = vec![0.0; d];
    env.reset(Some(3), &ResetOptions::default(), &mut obs)
        .unwrap();
    for k in 0..90 {
        env.step(&vec![(k % 7) as f32 / 7.0; 72], &mut obs).unwrap();
    }
    let snapshot = serde_json::to_string(&env.snapshot()).unwrap();
    let mut copy = Env::new(Arc::clone(&sh));
    let mut obs_copy = vec![0.0; d];
    copy.restore(&serde_json::from_str(&snapshot).unwrap(), &mut obs_copy)
        .unwrap();
    assert_eq!(obs, obs_copy, "the last observation is rebuilt too");
    for _ in 0..60 {
        let a = vec![0.3f32; 72];
        let x = env.step(&a, &mut obs).unwrap();
        let y = copy.step(&a, &mut obs_copy).unwrap();
        assert_eq!(obs, obs_copy);
        assert_eq!(x.reward.to_bits(), y.reward.to_bits());
    }
}

#[test]
fn configs_and_options_are_checked_with_the_allowed_values() {
    let e = EnvConfig::from_json(r#"{"task": "win"}"#).unwrap_err();
    assert!(e.contains("track") && e.contains("protect"), "{e}");
    let e = EnvConfig::from_json(r#"{"sensory_dealy_ms": 10}"#).unwrap_err();
    assert!(
        e.contains("sensory_dealy_ms") && e.contains("sensory_delay_ms"),
        "{e}"
    );
    let e = EnvConfig::from_json(r#"{"sensory_delay_ms": 2.5}"#).unwrap_err();
    assert!(
        e.contains("sensory_delay_ms") && e.contains("whole multiple"),
        "{e}"
    );
    let e = EnvConfig::from_json(r#"{"control_interval_ms": 0.25}"#)
        .and_then(|c| EnvSetup::new(Arc::new(Model::default_model()), c).map(|_| ()))
        .unwrap_err();
    assert!(e.contains("control_interval_ms"), "{e}");
    let e = EnvSetup::new(
        Arc::new(Model::default_model()),
        EnvConfig {
            scenarios: vec!["frontal-6g".into()],
            ..EnvConfig::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("scenarios[0]") && e.contains("protect"), "{e}");
    let e = ResetOptions::from_json(r#"{"onset": 3}"#).unwrap_err();
    assert!(e.contains("onset_shift_ms"), "{e}");
}

#[test]
fn the_cycle_order_visits_every_scenario_in_turn() {
    let sh = setup(EnvConfig {
        scenario_order: neckgym::env::config::ScenarioOrder::Cycle,
        ..EnvConfig::default()
    });
    let mut batch = Batch::new(Arc::clone(&sh), 3).unwrap();
    let mut obs = vec![0.0; 3 * sh.observation_len()];
    let mut seen = Vec::new();
    for _ in 0..2 {
        batch
            .reset(
                &[Some(None), Some(None), Some(None)],
                &ResetOptions::default(),
                &mut obs,
            )
            .unwrap();
        seen.extend(
            batch
                .envs
                .iter()
                .map(|e| e.episode_spec().unwrap().scenario.clone()),
        );
    }
    let name = |i: usize| sh.config.scenarios[i].clone();
    assert_eq!(seen, [0, 1, 2, 1, 2, 3].map(name));
}

#[test]
fn the_control_interval_changes_the_decisions_not_the_physics_or_the_reward_scale() {
    // a constant action: 1 ms and 10 ms control must give the same 1 ms responses and return
    let run = |interval_ms: f64| {
        let sh = setup(EnvConfig {
            control_interval_ms: interval_ms,
            sensory_delay_ms: 20.0,
            ..EnvConfig::default()
        });
        let terms = sh.term_names.len();
        let mut env = Env::new(sh);
        let (_, outcomes) = episode(&mut env, &nominal("nbdl-15g-frontal"), Some(0), |_, _| {
            vec![0.3; 72]
        });
        let total: f64 = outcomes.iter().map(|o| o.reward).sum();
        (env.responses().clone(), total, outcomes.len(), terms)
    };
    let (fine, fine_return, fine_steps, terms) = run(1.0);
    let (coarse, coarse_return, coarse_steps, _) = run(10.0);
    // the last 10 ms step covers the rest of the record, so both rate the same whole episode
    assert_eq!(coarse_steps, fine_steps.div_ceil(10));
    assert_eq!(
        coarse, fine,
        "identical samples every 1 ms, to the record's end"
    );
    // Property: both returns sum the same per-sample terms (the samples are identical, as just
    // asserted), grouped differently: 1 ms steps add each sample's terms, then the rewards;
    // 10 ms steps add each term over 10 samples first. Only rounding may differ, and with every
    // term ≤ 0 recursive summation's bound holds (Higham 2002, §4.2): each order of n terms is
    // within (n − 1)·u·|return| of the exact sum (u = ε/2), so the two within n·ε·|return|, 6e-13
    // of it here. Measured: 7.1e-15 of −43.5 (1.6e-16, one ulp). One sample's reward lost, its
    // effort alone −0.01·0.3² = −9e-4, is 2e-5 of the return.
    let samples = fine.len() - 1;
    let bound = (samples * terms) as f64 * f64::EPSILON * fine_return.abs();
    let diff = (fine_return - coarse_return).abs();
    assert!(
        diff <= bound,
        "returns {fine_return} (1 ms) and {coarse_return} (10 ms) over {samples} samples differ by {diff:.3e}, rounding allows {bound:.3e}"
    );
}

#[test]
fn the_rating_term_pays_the_episodes_iso_rating_once_at_its_end() {
    // Property: with rating_weight w the final step carries −w·(1 − R), R the episode's own
    // ISO/TS 18571 rating, and every other step carries 0; w = 0 leaves the reward unchanged.
    let run = |rating_weight: f64| {
        let mut env = Env::new(setup(EnvConfig {
            rating_weight,
            control_interval_ms: 10.0,
            ..EnvConfig::default()
        }));
        let index = env.setup.term_names.iter().position(|n| n == "rating");
        let (_, outcomes) = episode(
            &mut env,
            &nominal("nbdl-15g-frontal-1638"),
            Some(0),
            |_, _| vec![0.4; 72],
        );
        (index.expect("a rating term"), outcomes)
    };
    let (i, rated) = run(10.0);
    let (_, unrated) = run(0.0);
    let r = summary(&rated)["overall"].as_f64().unwrap();
    let (last, earlier) = rated.split_last().unwrap();
    assert!(
        (last.terms[i] + 10.0 * (1.0 - r)).abs() < 1e-12,
        "{} vs R {r}",
        last.terms[i]
    );
    assert!(earlier.iter().all(|o| o.terms[i] == 0.0));
    for (a, b) in earlier.iter().zip(&unrated) {
        assert_eq!(a.reward.to_bits(), b.reward.to_bits());
    }
    let e = EnvConfig::from_json(r#"{"rating_weight": -1}"#).unwrap_err();
    assert!(e.contains("rating_weight"), "{e}");
}
