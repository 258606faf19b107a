//! The reinforcement-learning environment core: one [`Env`] per episode stream over a shared
//! immutable model, and [`batch::Batch`] stepping many of them in parallel.
//!
//! A control step sets every muscle's excitation from the action (or corrects a baseline
//! recipe's every 1 ms with it), then runs the physics
//! substeps of one control interval. Observation, reward and termination are computed at
//! the end of the interval; the responses are recorded every 1 ms sample, and the episode's
//! ISO/TS 18571 rating and injury criteria are computed when it ends.

pub mod action;
pub mod batch;
pub mod config;
pub mod observation;
pub mod reward;

use crate::controller::{self, ControlInput, Controller};
use crate::data::Data;
use crate::model::Model;
use crate::motion::T1State;
use crate::rating::{on_run_times, rate_run, RunRating, RATING_CFC};
use crate::responses::Recorder;
use crate::sample_clock::SampleClock;
use crate::scenario::Scenario;
use crate::signal::cfc_filter;
use action::ActionMap;
use config::{Bounds, EnvConfig, ScenarioOrder, Task};
use nalgebra::Vector3;
use observation::DelayLine;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use reward::InjurySample;
use serde::{Deserialize, Serialize};
use std::hash::{BuildHasher, Hasher};
use std::sync::Arc;

/// What is shared by every env of a batch: the model and everything derived from the config.
#[derive(Debug)]
pub struct Shared {
    pub model: Arc<Model>,
    pub config: EnvConfig,
    pub actions: ActionMap,
    /// The config's scenarios, loaded once.
    pub scenarios: Vec<Scenario>,
    pub term_names: Vec<String>,
    pub observation_names: Vec<String>,
    /// Where each kept entry lies in the full observation (`observe_only`), or all of them.
    observation_index: Option<Vec<usize>>,
    full_observation_len: usize,
    /// Physics steps per response sample.
    clock: SampleClock,
    /// Response samples per control step.
    samples_per_step: u64,
    columns: Columns,
}

/// Responses are recorded, rewarded and rated every millisecond (the NBDL sample rate),
/// whatever the control interval.
pub const SAMPLE_INTERVAL_S: f64 = 1e-3;

/// Recorder columns the reward reads.
#[derive(Debug, Clone)]
struct Columns {
    rated: Vec<usize>,
    head_rel_t1_rot: [usize; 3],
    head_disp: [usize; 3],
    head_rot_accel: [usize; 3],
    upper_neck_fz: usize,
    upper_neck_my: usize,
}

impl Columns {
    fn new(model: &Model) -> Self {
        let names = crate::responses::columns(model);
        let at = |n: &str| {
            names
                .iter()
                .position(|c| c == n)
                .unwrap_or_else(|| panic!("responses lack {n}"))
        };
        let xyz = |f: &dyn Fn(&str) -> String| ["x", "y", "z"].map(|a| at(&f(a)));
        Columns {
            rated: reward::rated_channels().map(at).collect(),
            head_rel_t1_rot: xyz(&|a| format!("head_rel_t1_{a}_rot_deg")),
            head_disp: xyz(&|a| format!("head_{a}_disp_mm")),
            head_rot_accel: xyz(&|a| format!("head_{a}_rot_accel_rad_s2")),
            upper_neck_fz: at("upper_neck_fz_n"),
            upper_neck_my: at("upper_neck_my_nm"),
        }
    }
}

fn norm3(row: &[f64], c: [usize; 3]) -> f64 {
    c.iter().map(|&i| row[i] * row[i]).sum::<f64>().sqrt()
}

impl Shared {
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
        Ok(Shared {
            term_names: reward::term_names(config.task),
            observation_names,
            observation_index,
            full_observation_len: all_names.len(),
            clock,
            samples_per_step: samples_per_step.round() as u64,
            columns: Columns::new(&model),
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
fn check_scenario(scenario: &Scenario, config: &EnvConfig) -> Result<(), String> {
    // a PMHS reference rates other channels than the track task's six NBDL head channels
    let trackable = scenario
        .reference
        .as_ref()
        .is_some_and(|r| reward::rated_channels().any(|c| r.channel(c).is_some()));
    if config.task == Task::Track && !trackable {
        return Err(format!(
            "scenario {} has no reference response of the tracked head channels; use task \"protect\" for it",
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

/// Episode settings fixed through reset options; absent ones are drawn.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResetOptions {
    /// A scenario name or CSV path (need not be one of the config's); checked when it loads.
    pub scenario: Option<String>,
    /// Delay of the pulse onset (ms) in [0, 100].
    pub onset_shift_ms: Option<f64>,
    /// Amplitude factor of the pulse (dimensionless) in (0, 3].
    pub amplitude_scale: Option<f64>,
    /// Sensor noise standard deviation (normalised units) in [0, 1].
    pub sensor_noise: Option<f64>,
    /// Fix every option not given to its nominal value: no shift, amplitude 1, no noise.
    #[serde(default)]
    pub nominal: bool,
}

/// Allowed onset shifts (ms).
const ONSET_SHIFT: Bounds = Bounds::closed(0.0, config::MAX_ONSET_MS, "ms");
/// Allowed amplitude factors: up to a 45 g pulse from a 15 g record.
const AMPLITUDE_SCALE: Bounds = Bounds::above(0.0, 3.0, "");
const SENSOR_NOISE: Bounds = Bounds::closed(0.0, config::MAX_SENSOR_NOISE, "(normalised units)");

impl ResetOptions {
    pub fn from_json(text: &str) -> Result<Self, String> {
        crate::json::from_str_checked(text, "reset options", Self::validate)
    }

    /// Check every given number against its range.
    pub fn validate(&self) -> Result<(), String> {
        let given = |key: &str, v: Option<f64>, bounds: Bounds| match v {
            Some(v) => bounds.check(key, v),
            None => Ok(()),
        };
        given("onset_shift_ms", self.onset_shift_ms, ONSET_SHIFT)?;
        given("amplitude_scale", self.amplitude_scale, AMPLITUDE_SCALE)?;
        given("sensor_noise", self.sensor_noise, SENSOR_NOISE)
    }
}

/// What one episode was drawn as (ranges as in [`ResetOptions`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSpec {
    pub scenario: String,
    /// Delay of the pulse onset (ms).
    pub onset_shift_ms: f64,
    /// Amplitude factor of the pulse (dimensionless).
    pub amplitude_scale: f64,
    /// Sensor noise standard deviation (normalised units).
    pub sensor_noise: f64,
}

impl EpisodeSpec {
    /// The same ranges as the reset options that could have drawn it.
    fn validate(&self) -> Result<(), String> {
        ResetOptions {
            onset_shift_ms: Some(self.onset_shift_ms),
            amplitude_scale: Some(self.amplitude_scale),
            sensor_noise: Some(self.sensor_noise),
            ..ResetOptions::default()
        }
        .validate()
    }
}

/// A rated channel's reference at the 1 ms response sample times.
#[derive(Debug, Clone)]
struct ChannelTarget {
    column: usize,
    values: Vec<f64>,
    sd: Vec<f64>,
    /// max |reference| (the ISO/TS 18571 corridor scale).
    scale: f64,
}

#[derive(Debug, Clone)]
struct Episode {
    spec: EpisodeSpec,
    scenario: Scenario,
    /// Track task: one per rated channel, in reward-term order (`None` if the reference lacks it).
    targets: Vec<Option<ChannelTarget>>,
    /// Response samples to the end.
    samples: u64,
    /// Control steps to the end: the last one may be shorter than the control interval, so
    /// every control interval covers (and is rated over) the same whole episode.
    steps: u64,
}

/// The result of one control step.
#[derive(Debug, Clone, Default)]
pub struct StepOutcome {
    pub reward: f64,
    /// Reward terms, in `Shared::term_names` order; they sum to `reward`.
    pub terms: Vec<f64>,
    pub terminated: bool,
    pub truncated: bool,
    /// Action components outside the bounds (clipped).
    pub clipped: u32,
    /// Why the episode terminated: a non-finite simulation or a joint out of range.
    pub failure: Option<String>,
    /// At the episode's end: JSON with the ISO/TS 18571 rating and injury criteria.
    pub summary: Option<String>,
    /// Simulated time after the step (s).
    pub time_s: f64,
    /// T1 acceleration after the step (m/s², lab).
    pub t1_accel_m_per_s2: [f64; 3],
}

/// Everything needed to rebuild an env exactly: the RNG and the current episode's spec and
/// actions (the physics is deterministic, so replaying them restores the state bit for bit).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    rng: ChaCha8Rng,
    next_scenario: usize,
    episode: Option<EpisodeLog>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct EpisodeLog {
    rng_at_start: ChaCha8Rng,
    spec: EpisodeSpec,
    /// Every action applied, as f32 bits.
    actions: Vec<Vec<u32>>,
}

fn gather(full: &[f32], index: &[usize], out: &mut [f32]) {
    for (o, &i) in out.iter_mut().zip(index) {
        *o = full[i];
    }
}

/// Where each of the `kept` names lies among `all` (every name once).
fn kept_entries(all: &[String], kept: &[String]) -> Result<Vec<usize>, String> {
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

/// The index `u` ∈ [0, 1) falls on when [0, 1) is cut in proportion to `weights` (positive
/// sum); a zero weight is never drawn.
fn weighted_index(weights: &[f64], u: f64) -> usize {
    let mut left = u * weights.iter().sum::<f64>();
    for (i, &w) in weights.iter().enumerate() {
        if left < w {
            return i;
        }
        left -= w;
    }
    // rounding left a sliver past the end: the last scenario that can be drawn
    weights
        .iter()
        .rposition(|&w| w > 0.0)
        .expect("a positive weight")
}

/// A seed from the process's random hasher keys, for envs reset without one.
fn entropy_seed() -> u64 {
    std::collections::hash_map::RandomState::new()
        .build_hasher()
        .finish()
}

pub struct Env {
    pub shared: Arc<Shared>,
    rng: ChaCha8Rng,
    episode: Option<Episode>,
    log: Option<EpisodeLog>,
    data: Data,
    recorder: Recorder,
    t1: T1State,
    delay: DelayLine,
    sensed: Vec<f32>,
    pulse: observation::PulseMemory,
    /// Scratch for the full observation when `observe_only` keeps part of it.
    full_observation: Vec<f32>,
    excitations: Vec<f64>,
    /// The config's baseline recipe (a residual policy corrects it), with its excitations now.
    baseline: Option<Box<dyn Controller>>,
    baseline_excitations: Vec<f64>,
    step_index: u64,
    done: bool,
    /// The scenario the next reset takes under `ScenarioOrder::Cycle`.
    next_scenario: usize,
}

impl Env {
    /// An env whose scenario cycle (if configured) starts at `first_scenario`.
    pub fn new(shared: Arc<Shared>) -> Self {
        Env::with_first_scenario(shared, 0)
    }

    pub fn with_first_scenario(shared: Arc<Shared>, first_scenario: usize) -> Self {
        let model = &shared.model;
        Env {
            rng: ChaCha8Rng::seed_from_u64(entropy_seed()),
            episode: None,
            log: None,
            data: Data::new(model),
            recorder: Recorder::new(model),
            t1: T1State::at_rest(),
            delay: DelayLine::default(),
            sensed: Vec::new(),
            pulse: observation::PulseMemory::default(),
            full_observation: Vec::new(),
            excitations: vec![0.0; model.muscles.len()],
            baseline: shared
                .config
                .baseline_recipe
                .as_deref()
                .map(|spec| controller::parse(spec).expect("validated with the config")),
            baseline_excitations: vec![0.0; model.muscles.len()],
            step_index: 0,
            done: true,
            next_scenario: first_scenario,
            shared,
        }
    }

    /// Start an episode; `seed` reseeds the env's generator (else it continues).
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        options: &ResetOptions,
        obs: &mut [f32],
    ) -> Result<(), String> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        let c = &self.shared.config;
        let scenario = match &options.scenario {
            Some(s) => s.clone(),
            None => {
                let n = self.shared.scenarios.len();
                let i = match c.scenario_order {
                    ScenarioOrder::Random => match &c.scenario_weights {
                        None => self.rng.random_range(0..n),
                        Some(w) => weighted_index(w, self.rng.random::<f64>()),
                    },
                    ScenarioOrder::Cycle => {
                        // wrapping: a restored snapshot may hold any count
                        let i = self.next_scenario % n;
                        self.next_scenario = self.next_scenario.wrapping_add(1);
                        i
                    }
                };
                self.shared.scenarios[i].name.clone()
            }
        };
        let nominal = options.nominal;
        let mut draw = |given: Option<f64>, nominal_value: f64, lo: f64, hi: f64| {
            given.unwrap_or_else(|| {
                if nominal || hi <= lo {
                    nominal_value
                } else {
                    self.rng.random_range(lo..hi)
                }
            })
        };
        let spec = EpisodeSpec {
            scenario,
            onset_shift_ms: draw(options.onset_shift_ms, 0.0, 0.0, c.onset_jitter_ms),
            amplitude_scale: draw(
                options.amplitude_scale,
                1.0,
                1.0 - c.amplitude_jitter,
                1.0 + c.amplitude_jitter,
            ),
            sensor_noise: if nominal && options.sensor_noise.is_none() {
                0.0
            } else {
                options.sensor_noise.unwrap_or(c.sensor_noise)
            },
        };
        self.start(spec, obs)
    }

    fn start(&mut self, spec: EpisodeSpec, obs: &mut [f32]) -> Result<(), String> {
        // reset options are checked when parsed; a restored snapshot's spec is checked here
        spec.validate()?;
        let shared = Arc::clone(&self.shared);
        let loaded;
        let base = match shared.scenarios.iter().find(|s| s.name == spec.scenario) {
            Some(s) => s,
            None => {
                loaded = Scenario::load(&spec.scenario).map_err(|e| format!("scenario: {e}"))?;
                check_scenario(&loaded, &shared.config).map_err(|e| format!("scenario: {e}"))?;
                &loaded
            }
        };
        let scenario = base.perturbed(spec.onset_shift_ms * 1e-3, spec.amplitude_scale);
        let duration = shared
            .config
            .duration_ms
            .map_or(scenario.duration_s(), |d| d * 1e-3);
        let samples = (duration / SAMPLE_INTERVAL_S + 1e-9).floor() as u64;
        let steps = samples.div_ceil(shared.samples_per_step);
        let targets = match shared.config.task {
            Task::Track => track_targets(&scenario, &shared.columns, samples),
            Task::Protect => Vec::new(),
        };
        self.log = Some(EpisodeLog {
            rng_at_start: self.rng.clone(),
            spec: spec.clone(),
            actions: Vec::new(),
        });
        self.episode = Some(Episode {
            spec,
            scenario,
            targets,
            samples,
            steps,
        });
        let model = &shared.model;
        self.data = Data::new(model);
        self.recorder = Recorder::new(model);
        self.excitations.fill(0.0);
        if let Some(b) = self.baseline.as_mut() {
            b.reset();
        }
        self.step_index = 0;
        self.done = false;
        let motion = &self.episode.as_ref().expect("an episode").scenario.motion;
        self.t1 = shared
            .clock
            .first_sample(&shared.model, motion, &mut self.data);
        self.record();
        self.sense();
        self.delay
            .fill(&self.sensed, shared.config.sensory_delay_steps());
        self.pulse.start(self.delay.oldest());
        self.write_observation(obs);
        Ok(())
    }

    fn record(&mut self) {
        self.recorder
            .record(&self.shared.model, &self.t1, &self.data);
    }

    /// The sensory signals now, into `self.sensed`.
    fn sense(&mut self) {
        let shared = &self.shared;
        observation::sense(
            &shared.model,
            &self.data,
            &self.t1,
            &shared.model.gravity_m_per_s2,
            &mut self.sensed,
        );
    }

    /// The observation now: all of it, or the entries `observe_only` keeps.
    fn write_observation(&mut self, obs: &mut [f32]) {
        let shared = Arc::clone(&self.shared);
        match &shared.observation_index {
            None => self.write_full_observation(obs),
            Some(index) => {
                let mut full = std::mem::take(&mut self.full_observation);
                full.resize(shared.full_observation_len, 0.0);
                self.write_full_observation(&mut full);
                gather(&full, index, obs);
                self.full_observation = full;
            }
        }
    }

    /// After a failure: the last finite (delayed) senses, zeros for the rest.
    fn write_last_observation(&mut self, obs: &mut [f32]) {
        let delayed = self.delay.oldest();
        match &self.shared.observation_index {
            None => {
                obs.fill(0.0);
                obs[..delayed.len()].copy_from_slice(delayed);
            }
            Some(index) => {
                let mut full = vec![0.0; self.shared.full_observation_len];
                full[..delayed.len()].copy_from_slice(delayed);
                gather(&full, index, obs);
            }
        }
    }

    /// The delayed sensory signals with noise, the current activations, and optionally the
    /// time and the pulse memory.
    fn write_full_observation(&mut self, obs: &mut [f32]) {
        let episode = self.episode.as_ref().expect("an episode");
        let delayed = self.delay.oldest();
        let noise = episode.spec.sensor_noise;
        for (o, &s) in obs.iter_mut().zip(delayed) {
            *o = if noise > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                ((s as f64 + noise * n) as f32).clamp(
                    -observation::OBSERVATION_LIMIT,
                    observation::OBSERVATION_LIMIT,
                )
            } else {
                s
            };
        }
        let k = delayed.len();
        let m = self.data.muscles.len();
        for (o, s) in obs[k..k + m].iter_mut().zip(&self.data.muscles) {
            *o = s.activation as f32;
        }
        let mut next = k + m;
        let config = &self.shared.config;
        if config.observe_time {
            obs[next] = (self.step_index as f64 / episode.steps.max(1) as f64) as f32;
            next += 1;
        }
        if config.observe_pulse {
            let interval_s = config.control_interval_ms * 1e-3;
            self.pulse.update(
                delayed,
                self.step_index,
                interval_s,
                &mut obs[next..next + 2],
            );
        }
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.data.time_s
    }

    /// T1 acceleration now (m/s², lab), the signal the fixed recipes trigger on.
    pub fn t1_acceleration_m_per_s2(&self) -> [f64; 3] {
        self.t1.acceleration_m_per_s2.into()
    }

    pub fn episode_spec(&self) -> Option<&EpisodeSpec> {
        self.episode.as_ref().map(|e| &e.spec)
    }

    pub fn data(&self) -> &Data {
        &self.data
    }

    /// Responses recorded every 1 ms of the current episode (columns with units).
    pub fn responses(&self) -> &crate::responses::ResponseTable {
        &self.recorder.table
    }

    /// The current episode's reference at the 1 ms sample times: (channel, values, corridor SD)
    /// for every rated channel the scenario has, as the track reward uses them.
    pub fn reference(&self) -> Vec<(String, Vec<f64>, Vec<f64>)> {
        let Some(episode) = self.episode.as_ref() else {
            return Vec::new();
        };
        let targets = track_targets(&episode.scenario, &self.shared.columns, episode.samples);
        reward::rated_channels()
            .zip(targets)
            .filter_map(|(name, t)| t.map(|t| (name.to_string(), t.values, t.sd)))
            .collect()
    }

    /// Apply one action and run one control interval.
    pub fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, String> {
        if self.done || self.episode.is_none() {
            return Err("the episode has ended (or never started): call reset() first".into());
        }
        let shared = Arc::clone(&self.shared);
        shared.actions.check(action)?;
        if let Some(log) = self.log.as_mut() {
            log.actions
                .push(action.iter().map(|a| a.to_bits()).collect());
        }
        let clipped = shared.actions.out_of_bounds(action);
        if self.baseline.is_none() {
            shared.actions.excitations(action, &mut self.excitations);
            self.data.set_excitations(&self.excitations);
        }
        let mut failure = None;
        let mut terms = vec![0.0; shared.term_names.len()];
        let episode = self.episode.as_ref().expect("an episode");
        let samples_done = self.step_index * shared.samples_per_step;
        let samples_now = shared
            .samples_per_step
            .min(episode.samples.saturating_sub(samples_done));
        'samples: for _ in 0..samples_now {
            if self.baseline.is_some() {
                self.correct_baseline(action);
            }
            let motion = &self.episode.as_ref().expect("an episode").scenario.motion;
            match shared
                .clock
                .next_sample(&shared.model, motion, &mut self.data)
            {
                Ok(t1) => self.t1 = t1,
                Err(e) => {
                    failure = Some(e.to_string());
                    break 'samples;
                }
            }
            self.record();
            failure = self.joint_out_of_range();
            if failure.is_some() {
                break;
            }
            self.add_sample_terms(&mut terms);
        }
        self.step_index += 1;
        let episode = self.episode.as_ref().expect("an episode");
        let terminated = failure.is_some();
        let truncated = !terminated && self.step_index >= episode.steps;
        if terminated {
            let recorded = self.recorder.table.rows.len() as u64 - 1;
            let remaining = episode.samples.saturating_sub(recorded) as f64;
            *terms.last_mut().expect("termination term") =
                remaining * reward::worst_sample(&shared.config);
        }
        self.done = terminated || truncated;
        let rating = self.done.then(|| self.rate());
        if shared.config.task == Task::Track && self.done {
            let r = match (&rating, terminated) {
                (Some(Ok(r)), false) => r.overall.unwrap_or(0.0),
                _ => 0.0,
            };
            let rating_term = terms.len() - 3;
            terms[rating_term] = -shared.config.rating_weight * (1.0 - r);
        }
        // the summed reward is the left-to-right sum of its terms, as Python's sum() takes it
        let reward = terms.iter().fold(0.0, |s, t| s + t);
        if terminated {
            // keep the last finite observation (the state may hold NaN)
            self.write_last_observation(obs);
        } else {
            self.sense();
            self.delay.push(&self.sensed);
            self.write_observation(obs);
        }
        let summary = rating.map(|r| self.summary(r, failure.as_deref()));
        Ok(StepOutcome {
            reward,
            terms,
            terminated,
            truncated,
            clipped,
            failure,
            summary,
            time_s: self.data.time_s,
            t1_accel_m_per_s2: self.t1_acceleration_m_per_s2(),
        })
    }

    /// Set the excitations to the baseline recipe's now, corrected by `action`.
    fn correct_baseline(&mut self, action: &[f32]) {
        let episode = self.episode.as_ref().expect("an episode");
        let model = &self.shared.model;
        self.baseline
            .as_mut()
            .expect("a baseline recipe")
            .excitations(
                &recipe_input(model, episode, &self.data, &self.t1),
                &mut self.baseline_excitations,
            );
        self.shared.actions.corrected_excitations(
            action,
            &self.baseline_excitations,
            self.shared.config.residual_scale,
            &mut self.excitations,
        );
        self.data.set_excitations(&self.excitations);
    }

    /// A joint past `max_level_rotation_deg` ends the episode.
    fn joint_out_of_range(&self) -> Option<String> {
        let model = &self.shared.model;
        let limit = self.shared.config.max_level_rotation_deg;
        let kin = &self.data.kin;
        model.levels.iter().find_map(|l| {
            let angle = (kin.orientation(l.lower).inverse() * kin.orientation(l.upper))
                .angle()
                .to_degrees();
            (angle > limit).then(|| {
                format!(
                    "joint {} rotated {angle:.1}° at {:.1} ms, beyond max_level_rotation_deg {limit}°",
                    l.name,
                    self.data.time_s * 1e3
                )
            })
        })
    }

    /// Add the reward terms of the latest response sample.
    fn add_sample_terms(&self, terms: &mut [f64]) {
        let shared = &self.shared;
        let c = &shared.config;
        let row = self.recorder.table.rows.last().expect("a recorded row");
        let k = self.recorder.table.rows.len() - 1;
        match c.task {
            Task::Track => {
                let episode = self.episode.as_ref().expect("an episode");
                for (term, target) in terms.iter_mut().zip(&episode.targets) {
                    if let Some(t) = target.as_ref().filter(|t| k < t.values.len()) {
                        *term -= c.channel_weight
                            * reward::outside_band(row[t.column], t.values[k], t.sd[k], t.scale);
                    }
                }
            }
            Task::Protect => {
                let cols = &shared.columns;
                let sample = InjurySample {
                    head_rel_t1_rotation_deg: norm3(row, cols.head_rel_t1_rot),
                    head_excursion_mm: norm3(row, cols.head_disp),
                    head_angular_accel_rad_s2: norm3(row, cols.head_rot_accel),
                    upper_neck_fz_n: row[cols.upper_neck_fz],
                    upper_neck_my_nm: row[cols.upper_neck_my],
                };
                for (t, p) in terms
                    .iter_mut()
                    .zip(reward::protect_terms(&sample, c.injury_weight))
                {
                    *t += p;
                }
            }
        }
        let effort_index = terms.len() - 2;
        terms[effort_index] += reward::effort(&self.excitations, c.effort_weight);
    }

    /// The episode's ISO/TS 18571 rating and injury criteria.
    fn rate(&self) -> Result<RunRating, String> {
        let episode = self.episode.as_ref().expect("an episode");
        rate_run(
            &self.shared.model,
            &episode.scenario,
            "policy",
            &self.recorder.table,
        )
    }

    /// The episode's rating and injury criteria as JSON.
    fn summary(&self, rating: Result<RunRating, String>, failure: Option<&str>) -> String {
        let episode = self.episode.as_ref().expect("an episode");
        let mut value = match rating {
            Ok(r) => serde_json::to_value(&r).expect("rating serialises"),
            Err(e) => serde_json::json!({ "note": e }),
        };
        value["steps"] = self.step_index.into();
        value["failure"] = failure.into();
        value["episode"] = serde_json::to_value(&episode.spec).expect("spec serialises");
        value.to_string()
    }

    /// The action a fixed recipe takes now, sensing the true T1 acceleration and the time since
    /// the pulse's start as in the literature, in this env's action format.
    pub fn recipe_action(&self, controller: &mut dyn Controller) -> Result<Vec<f32>, String> {
        let episode = self
            .episode
            .as_ref()
            .ok_or("call reset() before asking a recipe")?;
        if let Some(b) = &self.shared.config.baseline_recipe {
            return Err(format!(
                "this env's actions correct its baseline recipe {b}; ask recipes in an env without baseline_recipe"
            ));
        }
        let model = &self.shared.model;
        let mut u = vec![0.0; model.muscles.len()];
        controller.excitations(&recipe_input(model, episode, &self.data, &self.t1), &mut u);
        self.shared.actions.action_for(&u, &model.muscles)
    }

    /// One line of text: time, scenario, the head's main responses and muscle activity.
    pub fn describe(&self) -> String {
        let Some(episode) = self.episode.as_ref() else {
            return "no episode: call reset()".into();
        };
        let table = &self.recorder.table;
        let row = table.rows.last().expect("a recorded row");
        let value = |n: &str| table.column_index(n).map_or(f64::NAN, |i| row[i]);
        let mean = |flexor: bool| {
            let (sum, n) = self
                .shared
                .model
                .muscles
                .iter()
                .zip(&self.data.muscles)
                .filter(|(m, _)| m.is_flexor() == flexor)
                .fold((0.0, 0), |(s, n), (_, st)| (s + st.activation, n + 1));
            sum / n.max(1) as f64
        };
        format!(
            "t {:6.1} ms | {} | head flexion rel T1 {:6.1} deg | neck {:6.1} deg | head x accel {:6.1} g | activation extensors {:.2} flexors {:.2}{}",
            self.data.time_s * 1e3,
            episode.spec.scenario,
            value("head_rel_t1_y_rot_deg"),
            value("neck_y_rot_deg"),
            value("head_x_accel_g"),
            mean(false),
            mean(true),
            if self.done { " | ended" } else { "" }
        )
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            rng: self.rng.clone(),
            next_scenario: self.next_scenario,
            episode: self.log.clone(),
        }
    }

    /// Rebuild the state of `snapshot` by replaying its episode; `obs` receives the
    /// observation the original env returned last.
    pub fn restore(&mut self, snapshot: &Snapshot, obs: &mut [f32]) -> Result<(), String> {
        match &snapshot.episode {
            None => {
                self.episode = None;
                self.log = None;
                self.done = true;
            }
            Some(log) => {
                self.rng = log.rng_at_start.clone();
                self.start(log.spec.clone(), obs)?;
                for bits in &log.actions {
                    let action: Vec<f32> = bits.iter().map(|b| f32::from_bits(*b)).collect();
                    self.step(&action, obs)?;
                }
            }
        }
        self.rng = snapshot.rng.clone();
        self.next_scenario = snapshot.next_scenario;
        Ok(())
    }
}

/// What a fixed recipe senses now: the true T1 state and the time on the pulse's clock. A timed
/// recipe is set relative to the sled pulse (brief §4), and a jittered episode's pulse starts
/// `onset_shift_ms` late, so the recipe's clock starts late with it (nominal: the record's time).
fn recipe_input<'a>(
    model: &'a Model,
    episode: &Episode,
    data: &Data,
    t1: &'a T1State,
) -> ControlInput<'a> {
    ControlInput {
        time_s: data.time_s - episode.spec.onset_shift_ms * 1e-3,
        t1,
        load: episode.scenario.load,
        muscles: &model.muscles,
    }
}

/// The rated channels' reference and corridor SD at the `samples + 1` response sample times;
/// accelerations are CFC 180 filtered as the rating filters them.
fn track_targets(
    scenario: &Scenario,
    columns: &Columns,
    samples: u64,
) -> Vec<Option<ChannelTarget>> {
    let Some(reference) = &scenario.reference else {
        return Vec::new();
    };
    let times: Vec<f64> = (0..=samples)
        .map(|k| k as f64 * SAMPLE_INTERVAL_S)
        .collect();
    reward::rated_channels()
        .zip(&columns.rated)
        .map(|(name, &column)| {
            let measured = reference.channel(name)?;
            let mut values = on_run_times(measured, reference.step_s, &times);
            if name.contains("accel") {
                values = cfc_filter(&values, SAMPLE_INTERVAL_S, RATING_CFC);
            }
            let sd = reference.sd(name).map_or(vec![0.0; values.len()], |sd| {
                on_run_times(sd, reference.step_s, &times)
            });
            // the scale of the whole record, as the rating takes it, whatever the episode length
            let whole = if name.contains("accel") {
                cfc_filter(measured, reference.step_s, RATING_CFC)
            } else {
                measured.to_vec()
            };
            let scale = whole.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-9);
            Some(ChannelTarget {
                column,
                values,
                sd,
                scale,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observe_only_keeps_the_named_entries_of_the_full_observation() {
        let mut config = EnvConfig {
            observe_pulse: true,
            duration_ms: Some(120.0),
            control_interval_ms: 10.0,
            ..EnvConfig::default()
        };
        let full = shared(config.clone()).unwrap();
        let kept = [
            "pulse_peak_t1_specific_force",
            "head_angular_velocity_y",
            "t1_specific_force_x",
        ];
        config.observe_only = Some(kept.map(String::from).to_vec());
        let part = shared(config.clone()).unwrap();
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
        assert!(shared(config.clone())
            .err()
            .unwrap()
            .contains("named twice"));
        config.observe_only = Some(vec!["head_angle".into()]);
        assert!(shared(config.clone())
            .err()
            .unwrap()
            .contains("observe_only[0]: no observation entry \"head_angle\""));
        config.observe_only = Some(vec![]);
        assert!(shared(config).err().unwrap().contains("at least one"));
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
        let sh = shared(config).unwrap();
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

    fn shared(config: EnvConfig) -> Result<Arc<Shared>, String> {
        Shared::new(Arc::new(Model::default_model()), config).map(Arc::new)
    }

    #[test]
    fn options_built_in_code_and_restored_specs_are_checked_too() {
        let sh = shared(EnvConfig::default()).unwrap();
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
        let sh = shared(EnvConfig {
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
        let e = shared(EnvConfig {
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
        let sh = shared(EnvConfig::default()).unwrap();
        for n in [0, batch::MAX_ENVS + 1, usize::MAX] {
            let e = batch::Batch::new(Arc::clone(&sh), n).err().unwrap();
            assert!(e.contains("num_envs: must lie in [1, 4096]"), "{e}");
        }
    }
}
