//! The protect task's reward, the neck injury index of impacts from any direction, and the
//! unaware occupant's reaction latency: the reward pays the index the summary reports, and the
//! gate holds the muscles alike through the env and the plain simulation.

use super::env::{episode, nominal, recipe_policy, setup, summary};
use neckgym::controller;
use neckgym::env::config::{ActionGroups, ActionScale, EnvConfig, Task};
use neckgym::env::Env;
use neckgym::model::Model;
use neckgym::rating::rate_run;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

/// The protect reward pays the injury index as it grows: over an episode from any direction
/// its index terms sum to −w × the index the episode's summary reports, term by term.
#[test]
fn the_protect_return_is_the_injury_index_of_the_summary() {
    let config = EnvConfig {
        scenarios: vec!["rear-6.5g@200deg".into(), "lateral-7g@300deg".into()],
        task: Task::Protect,
        control_interval_ms: 10.0,
        ..EnvConfig::default()
    };
    let w = config.injury_weight;
    let sh = setup(config);
    let names = sh.term_names.clone();
    for scenario in ["rear-6.5g@200deg", "lateral-7g@300deg"] {
        let mut env = Env::new(sh.clone());
        let (_, outcomes) = episode(
            &mut env,
            &nominal(scenario),
            Some(1),
            recipe_policy("reflex-step"),
        );
        let index = &summary(&outcomes)["injury"]["injury_index"];
        let mut total = 0.0;
        for (k, name) in names.iter().enumerate().take(5) {
            let paid: f64 = outcomes.iter().map(|o| o.terms[k]).sum();
            let term = index[name].as_f64().unwrap();
            assert!(
                (paid + w * term / 5.0).abs() < 1e-9,
                "{scenario} {name}: {paid} vs {term}"
            );
            total += paid;
        }
        let value = index["index"].as_f64().unwrap();
        assert!(
            (total + w * value).abs() < 1e-9,
            "{scenario}: {total} vs −{w}·{value}"
        );
        assert!(
            value > 0.05 && value < 5.0,
            "{scenario}: a real impact, index {value}"
        );
        // a rear impact off the axis counts NIC with its rearward share, a lateral one none
        let nic = index["nic"].as_f64().unwrap();
        assert_eq!(
            nic > 0.0,
            scenario.starts_with("rear"),
            "{scenario}: NIC term {nic}"
        );
    }
}

/// An unaware occupant: with a 25 ms reaction latency, a recipe that braces from the start
/// excites nothing until 25 ms after T1 passes 0.5 g, through the env and the plain simulation
/// alike (to the last bit), and then as it asks.
#[test]
fn the_reaction_gate_holds_the_muscles_until_the_pulse_is_sensed_in_both_paths() {
    let model = Model::default_model();
    let name = "lateral-7g@135deg";
    let scenario = Scenario::by_name(name).unwrap();
    let spec = "fixed-onset:level=1,onset_ms=0";
    let options = RunOptions {
        reaction_latency_ms: Some(25.0),
        ..RunOptions::default()
    };
    let mut c = controller::parse(spec).unwrap();
    let run = simulate(&model, &scenario, c.as_mut(), &options).unwrap();
    let direct = rate_run(&model, &scenario, spec, &run.table).unwrap();
    let excitation = run
        .table
        .column(&format!("muscle_{}_excitation", model.muscles[0].name))
        .unwrap();
    // the idealised pulse starts at 20 ms and passes 0.5 g at 22 ms (7 g half-sine of 90 ms)
    let accel = |i: usize| {
        ["t1_x_accel_g", "t1_y_accel_g"]
            .map(|c| run.table.column(c).unwrap()[i])
            .iter()
            .map(|a| a * a)
            .sum::<f64>()
            .sqrt()
    };
    let trigger = (0..excitation.len()).find(|&i| accel(i) > 0.5).unwrap();
    assert!((21..=23).contains(&trigger), "trigger at {trigger} ms");
    assert!(excitation[..trigger + 25].iter().all(|&u| u == 0.0));
    assert!(excitation[trigger + 25..].iter().all(|&u| u == 1.0));

    let mut env = Env::new(setup(EnvConfig {
        scenarios: vec![name.into()],
        task: Task::Protect,
        reaction_latency_ms: Some(25.0),
        ..EnvConfig::default()
    }));
    let (_, outcomes) = episode(&mut env, &nominal(name), Some(1), recipe_policy(spec));
    let s = summary(&outcomes);
    assert_eq!(
        s["injury"]["injury_index"]["index"].as_f64().unwrap(),
        direct.injury.injury_index.index
    );
    // effort is paid only for the samples the muscles could act in
    let effort: f64 = outcomes.iter().map(|o| o.terms[5]).sum();
    let acting = (excitation.len() - 1 - (trigger + 25)) as f64;
    assert!(
        (effort + 0.01 * acting).abs() < 1e-9,
        "{effort} for {acting} samples at u = 1"
    );
}

/// With λ, the protect return is −w × (injury index + λ × max(0, effort − budget)): over an
/// episode the effort terms sum to −w·λ times the run's mean u² above the budget as the summary
/// rates it (effort_weight 0 here); a passive episode, or one within its budget, costs nothing.
#[test]
fn the_effort_lambda_charges_the_rated_effort_above_the_budget() {
    let config = EnvConfig {
        scenarios: vec!["lateral-7g@300deg".into()],
        task: Task::Protect,
        control_interval_ms: 10.0,
        effort_weight: 0.0,
        effort_lambda: 2.0,
        ..EnvConfig::default()
    };
    let w = config.injury_weight;
    let run = |spec: &str, budget: f64| {
        let sh = setup(EnvConfig {
            effort_budget: budget,
            ..config.clone()
        });
        let effort_slot = sh.term_names.iter().position(|n| n == "effort").unwrap();
        let mut env = Env::new(sh);
        let (_, outcomes) = episode(
            &mut env,
            &nominal("lateral-7g@300deg"),
            Some(1),
            recipe_policy(spec),
        );
        let paid: f64 = outcomes.iter().map(|o| o.terms[effort_slot]).sum();
        (
            paid,
            summary(&outcomes)["effort"]["mean_u2"].as_f64().unwrap(),
        )
    };
    let (paid, effort) = run("passive", 0.0);
    assert_eq!((paid, effort), (0.0, 0.0));
    let (paid, effort) = run("reflex-step", 0.0);
    assert!(effort > 0.05, "reflex-step: effort {effort}");
    assert!(
        (paid + w * 2.0 * effort).abs() < 1e-9,
        "paid {paid}, −w·λ·effort {}",
        -w * 2.0 * effort
    );
    let (over, _) = run("reflex-step", 0.5 * effort);
    assert!(
        (over + w * 2.0 * 0.5 * effort).abs() < 1e-9,
        "half the effort over the budget: paid {over}, want {}",
        -w * effort
    );
    assert_eq!(
        run("reflex-step", effort + 1e-6).0,
        0.0,
        "within the budget"
    );
}

/// Under `baseline_effort_budget` the budget is the residual policy's own recipe's effort in the
/// same run: its zero action (the recipe) pays nothing and reports nothing over, and a
/// correction that excites more pays −w·λ × (its effort − the recipe's), the excess the
/// summary reports; at twice the recipe's effort a correction within it pays nothing.
/// A protect env of one lateral pulse whose actions correct a half-level hold, its budget the
/// recipe's own effort, λ = 2 and effort_weight 0 (so the effort terms are λ's alone).
fn budgeted_residual(groups: ActionGroups) -> EnvConfig {
    EnvConfig {
        scenarios: vec!["lateral-7g@300deg".into()],
        task: Task::Protect,
        control_interval_ms: 10.0,
        effort_weight: 0.0,
        effort_lambda: 2.0,
        baseline_recipe: Some("onset-and-hold:level=0.5,onset_ms=0,hold_ms=60".into()),
        baseline_effort_budget: Some(1.0),
        action_scale: ActionScale::Symmetric,
        action_groups: groups,
        ..EnvConfig::default()
    }
}

#[test]
fn a_budget_of_the_baseline_s_effort_prices_only_the_excess_over_the_recipe() {
    let config = budgeted_residual(ActionGroups::SymmetricGroups);
    let w = config.injury_weight;
    let run = |k: f64, correction: f32| {
        let sh = setup(EnvConfig {
            baseline_effort_budget: Some(k),
            ..config.clone()
        });
        let effort_slot = sh.term_names.iter().position(|n| n == "effort").unwrap();
        let n = sh.actions.len();
        let mut env = Env::new(sh);
        let (_, outcomes) = episode(&mut env, &nominal("lateral-7g@300deg"), Some(1), |_, _| {
            vec![correction; n]
        });
        let paid: f64 = outcomes.iter().map(|o| o.terms[effort_slot]).sum();
        let s = summary(&outcomes);
        let over = s["effort"]["over_budget"].as_f64().unwrap();
        (paid, s["effort"]["mean_u2"].as_f64().unwrap(), over)
    };
    let (paid, base, over) = run(1.0, 0.0);
    assert!(base > 0.02, "the recipe spends: {base}");
    assert!(
        paid.abs() < 1e-12 && over.abs() < 1e-12,
        "the recipe itself: paid {paid}, over {over}"
    );
    let (paid, effort, over) = run(1.0, 0.6);
    assert!(
        effort > 1.5 * base,
        "the correction excites more: {effort} against {base}"
    );
    assert!(
        (over - (effort - base)).abs() < 1e-9,
        "over {over}, excess {}",
        effort - base
    );
    assert!(
        (paid + w * 2.0 * over).abs() < 1e-9,
        "paid {paid}, −w·λ·over {}",
        -w * 2.0 * over
    );
    // a correction that cuts the recipe's excitations spends less and pays nothing
    let (paid, effort, _) = run(1.0, -0.6);
    assert!(
        effort < base && paid.abs() < 1e-12,
        "{effort} against {base}: paid {paid}"
    );
    let (paid, effort, _) = run(10.0, 0.2);
    assert!(effort < 10.0 * base, "{effort}");
    assert!(
        paid.abs() < 1e-12,
        "within ten times the recipe's effort: paid {paid}"
    );
}

/// `effort_cap` holds the run within its budget rather than pricing it: a correction that would
/// excite more than the recipe spends no more than the recipe on the run (and pays nothing),
/// yet still moves the responses; the zero action is the recipe, bit for bit, capped or not.
#[test]
fn the_effort_cap_holds_a_residual_within_its_recipe_s_effort() {
    let config = budgeted_residual(ActionGroups::Groups);
    let run = |cap: bool, correction: &dyn Fn(usize) -> f32| {
        let sh = setup(EnvConfig {
            effort_cap: cap,
            ..config.clone()
        });
        let n = sh.actions.len();
        let mut env = Env::new(sh);
        let (_, outcomes) = episode(&mut env, &nominal("lateral-7g@300deg"), Some(1), |_, _| {
            (0..n).map(correction).collect()
        });
        let s = summary(&outcomes);
        let paid: f64 = outcomes.iter().map(|o| o.terms.iter().sum::<f64>()).sum();
        (env.responses().clone(), s, paid)
    };
    let (free, recipe, _) = run(false, &|_| 0.0);
    let (capped, recipe_capped, _) = run(true, &|_| 0.0);
    assert_eq!(free, capped, "the zero action under the cap");
    assert_eq!(recipe["effort"], recipe_capped["effort"]);
    let base = recipe["effort"]["mean_u2"].as_f64().unwrap();
    // one side's groups up, the other's down: a lopsided recruitment the recipe never makes
    let lopsided = |g: usize| if g.is_multiple_of(2) { 0.5 } else { -0.2 };
    let (_, over, _) = run(false, &lopsided);
    let (rows, held, paid) = run(true, &lopsided);
    let spent = |s: &serde_json::Value| s["effort"]["mean_u2"].as_f64().unwrap();
    assert!(
        spent(&over) > 1.2 * base,
        "uncapped it overspends: {} against {base}",
        spent(&over)
    );
    assert!(
        spent(&held) <= base + 1e-12 && spent(&held) > 0.9 * base,
        "capped it spends its recipe's effort: {} against {base}",
        spent(&held)
    );
    assert!(held["effort"]["over_budget"].as_f64().unwrap() < 1e-12);
    let index = |s: &serde_json::Value| s["injury"]["injury_index"]["index"].as_f64().unwrap();
    assert!(
        (paid + config.injury_weight * index(&held)).abs() < 1e-9,
        "nothing but the index is paid"
    );
    assert_ne!(rows, free, "the capped correction still acts");
}
