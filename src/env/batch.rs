//! N environments over one shared model, stepped in parallel with rayon. Each env owns its
//! generator and state, so a batched rollout is bit-identical to N single ones.

use super::{Env, EnvSetup, ResetOptions, StepOutcome};
use rayon::prelude::*;
use std::sync::Arc;

/// What happens to an env whose episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autoreset {
    /// Stepping an ended env is an error.
    Disabled,
    /// gymnasium's NEXT_STEP: the next step call resets it instead of stepping (its action is
    /// ignored) and returns the first observation with zero reward.
    NextStep,
    /// stable-baselines3's: reset right after the final step; the final observation is kept
    /// aside and the first one of the new episode is returned.
    SameStep,
}

impl std::str::FromStr for Autoreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "disabled" => Ok(Autoreset::Disabled),
            "next-step" => Ok(Autoreset::NextStep),
            "same-step" => Ok(Autoreset::SameStep),
            _ => Err(format!(
                "autoreset must be one of disabled, next-step, same-step; got {s:?}"
            )),
        }
    }
}

/// One env's step in a batch.
#[derive(Debug, Clone, Default)]
pub struct BatchOutcome {
    pub step: StepOutcome,
    /// The env was reset during this call (NEXT_STEP: instead of stepping; SAME_STEP: after it).
    pub reset: bool,
    /// SAME_STEP: the episode's final observation.
    pub final_observation: Option<Vec<f32>>,
}

/// Run `f` over every env with its slices, in parallel when there are several.
fn each<T: Send>(
    envs: &mut [Env],
    obs: &mut [f32],
    obs_len: usize,
    f: impl Fn(usize, &mut Env, &mut [f32]) -> T + Sync + Send,
) -> Vec<T> {
    if envs.len() == 1 {
        return vec![f(0, &mut envs[0], obs)];
    }
    envs.par_iter_mut()
        .zip(obs.par_chunks_mut(obs_len))
        .enumerate()
        .map(|(i, (env, o))| f(i, env, o))
        .collect()
}

/// Most envs in one batch: each holds its episode's responses (~1 MB for 300 ms).
pub const MAX_ENVS: usize = 4096;

pub struct Batch {
    pub setup: Arc<EnvSetup>,
    pub envs: Vec<Env>,
}

impl Batch {
    pub fn new(setup: Arc<EnvSetup>, n: usize) -> Result<Self, String> {
        if !(1..=MAX_ENVS).contains(&n) {
            return Err(format!("num_envs: must lie in [1, {MAX_ENVS}], got {n}"));
        }
        let envs = (0..n)
            .map(|i| Env::with_first_scenario(Arc::clone(&setup), i))
            .collect();
        Ok(Batch { setup, envs })
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Reset the envs selected by `seeds` (one entry per env: `None` = leave it, `Some(seed)`
    /// = reset, with `Some(None)` continuing its generator), writing their observations.
    pub fn reset(
        &mut self,
        seeds: &[Option<Option<u64>>],
        options: &ResetOptions,
        obs: &mut [f32],
    ) -> Result<(), String> {
        if seeds.len() != self.len() {
            return Err(format!("{} seeds for {} envs", seeds.len(), self.len()));
        }
        let d = self.setup.observation_len();
        let results = each(&mut self.envs, obs, d, |i, env, o| match seeds[i] {
            Some(seed) => env.reset(seed, options, o),
            None => Ok(()),
        });
        results.into_iter().collect()
    }

    /// Step every env with its row of `actions` (N × action length), writing observations.
    /// All actions are checked before any env moves, so a bad one loses nothing.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        autoreset: Autoreset,
    ) -> Result<Vec<BatchOutcome>, String> {
        let a = self.setup.actions.len();
        let d = self.setup.observation_len();
        if actions.len() != self.len() * a {
            return Err(format!(
                "actions have {} values; expected {} envs × {a}",
                actions.len(),
                self.len()
            ));
        }
        for (i, (row, env)) in actions.chunks(a).zip(&self.envs).enumerate() {
            self.setup
                .actions
                .check(row)
                .map_err(|e| format!("env {i}: {e}"))?;
            if autoreset == Autoreset::Disabled && env.is_done() {
                return Err(format!(
                    "env {i}: the episode has ended: call reset() first"
                ));
            }
        }
        let none = ResetOptions::default();
        let results = each(&mut self.envs, obs, d, |i, env, o| {
            let action = &actions[i * a..(i + 1) * a];
            if autoreset == Autoreset::NextStep && env.is_done() {
                env.reset(None, &none, o)?;
                return Ok(BatchOutcome {
                    step: StepOutcome {
                        terms: smallvec::smallvec![0.0; env.setup.term_names.len()],
                        time_s: env.time_s(),
                        t1_accel_m_per_s2: env.t1_acceleration_m_per_s2(),
                        ..StepOutcome::default()
                    },
                    reset: true,
                    final_observation: None,
                });
            }
            let step = env.step(action, o)?;
            if autoreset == Autoreset::SameStep && (step.terminated || step.truncated) {
                let final_observation = Some(o.to_vec());
                env.reset(None, &none, o)?;
                return Ok(BatchOutcome {
                    step,
                    reset: true,
                    final_observation,
                });
            }
            Ok(BatchOutcome {
                step,
                reset: false,
                final_observation: None,
            })
        });
        results.into_iter().collect()
    }
}
