//! What every env of a batch shares: the model, the config and everything derived from it
//! once (the scenarios, the action map, the observation layout, the reward's term names and
//! the recorder columns it reads).

use super::action::ActionMap;
use super::config::{EnvConfig, Task};
use super::observation;
use super::reward::{self, TermSlots};
use crate::data::Data;
use crate::model::Model;
use crate::rating::injury_index::IndexColumns;
use crate::sample_clock::SampleClock;
use crate::scenario::Scenario;
use nalgebra::Vector3;
use std::sync::Arc;

/// What is shared by every env of a batch: the model and everything derived from the config.
#[derive(Debug)]
pub struct EnvSetup {
    pub model: Arc<Model>,
    pub config: EnvConfig,
    pub actions: ActionMap,
    /// The config's scenarios, loaded once.
    pub scenarios: Vec<Scenario>,
    pub term_names: Vec<String>,
    /// Where the effort, termination and rating terms sit among `term_names`.
    pub term_slots: TermSlots,
    pub observation_names: Vec<String>,
    /// Where each kept entry lies in the full observation (`observe_only`), or all of them.
    pub(super) observation_index: Option<Vec<usize>>,
    pub(super) full_observation_len: usize,
    /// Physics steps per response sample.
    pub(super) clock: SampleClock,
    /// Response samples per control step.
    pub(super) samples_per_step: u64,
    pub(super) columns: RewardColumns,
    /// A run's state at rest, before its first sample: what a reset copies into the env's own.
    pub(super) fresh_data: Data,
}

/// Responses are recorded, rewarded and rated every millisecond (the NBDL sample rate),
/// whatever the control interval.
pub const SAMPLE_INTERVAL_S: f64 = 1e-3;

/// Recorder columns the reward reads.
#[derive(Debug, Clone)]
pub(super) struct RewardColumns {
    /// The track task's channels ([`reward::tracked_channels`]) and their recorder columns.
    pub(super) tracked: Vec<(String, usize)>,
    /// What the protect task's injury index reads.
    pub(super) index: IndexColumns,
}

impl RewardColumns {
    fn new(model: &Model, tracked: &[String]) -> Result<Self, String> {
        let at = crate::responses::column_positions(model);
        Ok(RewardColumns {
            // a reference channel is a response column (both sled layouts and the PMHS tables)
            tracked: tracked.iter().map(|c| (c.clone(), at(c))).collect(),
            index: IndexColumns::new(model)?,
        })
    }
}

impl EnvSetup {
    pub fn new(model: Arc<Model>, config: EnvConfig) -> Result<Self, String> {
        config.validate()?;
        let clock = SampleClock::new(&model, SAMPLE_INTERVAL_S)?;
        // gravity is the model's setting, and the config's choice
        let model = if config.gravity == (model.gravity_m_per_s2 != Vector3::zeros()) {
            model
        } else {
            Arc::new(model.as_ref().clone().with_gravity(config.gravity))
        };
        // validated: a whole number of 1 ms samples
        let samples_per_step = config.control_interval_ms * 1e-3 / SAMPLE_INTERVAL_S;
        let scenarios = config
            .scenarios
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let scenario = Scenario::load(s).map_err(|e| format!("scenarios[{i}]: {e}"))?;
                check_scenario(&scenario, &config).map_err(|e| format!("scenarios[{i}]: {e}"))?;
                Ok(scenario)
            })
            .collect::<Result<Vec<_>, String>>()?;
        let actions = ActionMap::new(&model.muscles, config.action_groups, config.action_scale)?;
        let all_names = observation::names(&model, config.observe_time, config.observe_pulse);
        let observation_index = config
            .observe_only
            .as_ref()
            .map(|kept| kept_entries(&all_names, kept))
            .transpose()?;
        let observation_names = match &observation_index {
            Some(index) => index.iter().map(|&i| all_names[i].clone()).collect(),
            None => all_names.clone(),
        };
        let tracked = match config.task {
            Task::Track => reward::tracked_channels(&scenarios),
            Task::Protect => Vec::new(),
        };
        let term_names = reward::term_names(config.task, &tracked);
        let term_slots = TermSlots::of(&term_names);
        Ok(EnvSetup {
            term_names,
            term_slots,
            observation_names,
            observation_index,
            full_observation_len: all_names.len(),
            clock,
            samples_per_step: samples_per_step.round() as u64,
            columns: RewardColumns::new(&model, &tracked)?,
            fresh_data: Data::new(&model),
            model,
            config,
            actions,
            scenarios,
        })
    }

    pub fn observation_len(&self) -> usize {
        self.observation_names.len()
    }
}

/// A scenario must suit the task and be long enough for the configured episode.
pub(super) fn check_scenario(scenario: &Scenario, config: &EnvConfig) -> Result<(), String> {
    let trackable = scenario
        .reference
        .as_ref()
        .is_some_and(|r| !r.channels.is_empty());
    if config.task == Task::Track && !trackable {
        return Err(format!(
            "scenario {} has no reference response to track; use task \"protect\" for it",
            scenario.name
        ));
    }
    if let Some(d) = config.duration_ms {
        // to the µs, so a 299 ms record reads 299
        let limit_ms = (scenario.duration_s() * 1e9).round() / 1e6;
        if d > limit_ms + 1e-6 {
            return Err(format!(
                "duration_ms: must lie in (0, {limit_ms}] ms (the duration of scenario {}), got {d}",
                scenario.name
            ));
        }
    }
    Ok(())
}

/// A track scenario outside the config (a reset option) must share a channel with the env's
/// tracked ones: the reward's terms were fixed by the config's scenarios.
pub(super) fn check_tracked(scenario: &Scenario, columns: &RewardColumns) -> Result<(), String> {
    let Some(reference) = &scenario.reference else {
        return Ok(());
    };
    if columns
        .tracked
        .iter()
        .any(|(c, _)| reference.channel(c).is_some())
    {
        return Ok(());
    }
    let names: Vec<&str> = columns.tracked.iter().map(|(c, _)| c.as_str()).collect();
    Err(format!(
        "scenario {} has none of this env's tracked channels ({}) in its reference; name it in \
         the config's `scenarios` to track its own",
        scenario.name,
        names.join(", ")
    ))
}

pub(super) fn gather(full: &[f32], index: &[usize], out: &mut [f32]) {
    for (o, &i) in out.iter_mut().zip(index) {
        *o = full[i];
    }
}

/// Where each of the `kept` names lies among `all` (every name once).
pub(super) fn kept_entries(all: &[String], kept: &[String]) -> Result<Vec<usize>, String> {
    if kept.is_empty() {
        return Err("observe_only: must name at least one observation entry".into());
    }
    let mut index = Vec::with_capacity(kept.len());
    for (i, name) in kept.iter().enumerate() {
        let j = all.iter().position(|n| n == name).ok_or_else(|| {
            format!(
                "observe_only[{i}]: no observation entry \"{name}\" (with this config's options); known: {}…",
                all[..12].join(", ")
            )
        })?;
        if index.contains(&j) {
            return Err(format!("observe_only[{i}]: \"{name}\" is named twice"));
        }
        index.push(j);
    }
    Ok(index)
}
