//! Open-loop rollouts, as `mujoco.rollout` runs them: each env is reset to its scenario and
//! stepped through its whole row of actions inside one task, with no return to the caller
//! between steps. Each env is the same [`Env`] the step-by-step API drives, so a rollout is
//! bit-identical to resetting an env with the same seed and options and stepping it with the
//! same actions.

use super::{Env, EnvSetup, ResetOptions};
use crate::responses::ResponseTable;
use rayon::prelude::*;
use std::sync::Arc;

/// One env's rollout.
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    /// The sum of the rewards of the steps run, in order.
    pub episode_return: f64,
    /// Control steps run.
    pub steps: usize,
    /// The episode ended (truncated at the scenario's end, or terminated) within the actions.
    pub done: bool,
    /// Why it terminated early, if it did.
    pub failure: Option<String>,
    /// The episode's rating (the final step's summary JSON); None if it did not end.
    pub summary: Option<String>,
    /// Every 1 ms response sample, when asked for.
    pub responses: Option<ResponseTable>,
}

/// What every rollout of a call shares.
#[derive(Debug, Clone, Default)]
pub struct RolloutOptions {
    /// Reset options over each env's scenario (e.g. `nominal`).
    pub reset: ResetOptions,
    /// Keep each env's response table.
    pub record: bool,
}

/// Most rollouts in one call, as many as a batch holds envs.
pub const MAX_ROLLOUTS: usize = super::batch::MAX_ENVS;

/// Run env i from a reset to `scenarios[i]` with seed `seeds[i]` through its row of `actions`
/// (scenarios × `steps` × action length, row-major), to the episode's end or the last action, in
/// parallel. All actions are checked before any env moves.
pub fn rollout(
    setup: &Arc<EnvSetup>,
    scenarios: &[String],
    seeds: &[u64],
    actions: &[f32],
    steps: usize,
    options: &RolloutOptions,
) -> Result<Vec<Rollout>, String> {
    let n = scenarios.len();
    if !(1..=MAX_ROLLOUTS).contains(&n) {
        return Err(format!(
            "scenarios: must name 1 to {MAX_ROLLOUTS} rollouts, got {n}"
        ));
    }
    if seeds.len() != n {
        return Err(format!("seeds: one per rollout ({n}), got {}", seeds.len()));
    }
    let a = setup.actions.len();
    if steps == 0 || actions.len() != n * steps * a {
        return Err(format!(
            "actions have {} values; expected {n} rollouts × {steps} steps × {a} (steps ≥ 1)",
            actions.len()
        ));
    }
    for (k, row) in actions.chunks(a).enumerate() {
        setup
            .actions
            .check(row)
            .map_err(|e| format!("rollout {}, step {}: {e}", k / steps, k % steps))?;
    }
    scenarios
        .par_iter()
        .zip(seeds)
        .zip(actions.par_chunks(steps * a))
        .enumerate()
        .map(|(i, ((scenario, &seed), row))| {
            run_one(setup, scenario, seed, row, a, options).map_err(|e| format!("rollout {i}: {e}"))
        })
        .collect()
}

fn run_one(
    setup: &Arc<EnvSetup>,
    scenario: &str,
    seed: u64,
    actions: &[f32],
    action_len: usize,
    options: &RolloutOptions,
) -> Result<Rollout, String> {
    let mut env = Env::new(Arc::clone(setup));
    let mut obs = vec![0.0; setup.observation_len()];
    let reset = ResetOptions {
        scenario: Some(scenario.to_string()),
        ..options.reset.clone()
    };
    env.reset(Some(seed), &reset, &mut obs)?;
    let mut out = Rollout::default();
    for action in actions.chunks(action_len) {
        let step = env.step(action, &mut obs)?;
        out.episode_return += step.reward;
        out.steps += 1;
        if step.terminated || step.truncated {
            (out.done, out.failure, out.summary) = (true, step.failure, step.summary);
            break;
        }
    }
    if options.record {
        out.responses = Some(env.responses().clone());
    }
    Ok(out)
}
