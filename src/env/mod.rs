//! The reinforcement-learning environment core: one [`Env`] per episode stream over a shared
//! immutable model, and [`batch::Batch`] stepping many of them in parallel.
//!
//! A control step sets every muscle's excitation from the action (or corrects a baseline
//! recipe's every 1 ms with it), then runs the samples of one control interval on the
//! [`crate::sample_clock::SampleClock`] that the CLI runs on too. Observation, reward and
//! termination are computed at the end of the interval; the responses are recorded every 1 ms
//! sample, and the episode's ISO/TS 18571 rating and injury criteria are computed when it ends.
//!
//! By concern: `setup` is what every env of a batch shares, `episode` draws an episode and
//! keeps what it needs, this file runs the physics loop, [`reward`] holds the reward's named
//! terms, `summary` writes the ended episode's JSON, [`observation`] and [`action`] translate the
//! senses and the actions, and [`batch`] steps many envs in parallel.

pub mod action;
pub mod batch;
pub mod config;
mod episode;
pub mod observation;
pub mod reward;
pub mod rollout;
mod setup;
mod summary;
#[cfg(test)]
mod tests;

pub use episode::{EpisodeSpec, ResetOptions, Snapshot};
pub use setup::{EnvSetup, SAMPLE_INTERVAL_S};

use crate::controller::{self, Controller};
use crate::data::Data;
use crate::motion::T1State;
use crate::rating::injury_index::{IndexTerms, InjuryIndex};
use crate::rating::rate_run;
use crate::responses::Recorder;
use crate::reuse::ResetFrom;
use crate::scenario::Scenario;
use config::Task;
use episode::{entropy_seed, recipe_input, track_targets, ActionLog, Episode, EpisodeLog};
use observation::DelayLine;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use setup::{check_scenario, check_tracked, gather};
use std::sync::Arc;

/// A step's reward terms: inline up to 16 (every registered id has at most 9), on the heap past
/// that (a user's corridor of many channels).
pub type Terms = smallvec::SmallVec<[f64; 16]>;

/// The result of one control step.
#[derive(Debug, Clone, Default)]
pub struct StepOutcome {
    pub reward: f64,
    /// Reward terms, in `EnvSetup::term_names` order; they sum to `reward`.
    pub terms: Terms,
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

pub struct Env {
    pub setup: Arc<EnvSetup>,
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
    /// Holds the muscles until the pulse has been sensed (`reaction_latency_ms`), and whether
    /// it held them in the latest sample.
    gate: Option<controller::ReactionGate>,
    gated: bool,
    /// The protect task's injury index so far, and how much of it the reward has paid.
    injury: InjuryIndex,
    injury_paid: IndexTerms,
    /// The run's effort so far (mean u² over muscles, summed over its samples / their number),
    /// and its budget so far under `baseline_effort_budget`.
    effort_spent: f64,
    effort_budget_so_far: f64,
    /// The scenario the next reset takes under `ScenarioOrder::Cycle`.
    next_scenario: usize,
}

impl Env {
    /// An env whose scenario cycle (if configured) starts at `first_scenario`.
    pub fn new(setup: Arc<EnvSetup>) -> Self {
        Env::with_first_scenario(setup, 0)
    }

    pub fn with_first_scenario(setup: Arc<EnvSetup>, first_scenario: usize) -> Self {
        let model = &setup.model;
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
            baseline: setup
                .config
                .baseline_recipe
                .as_deref()
                .map(|spec| controller::parse(spec).expect("validated with the config")),
            baseline_excitations: vec![0.0; model.muscles.len()],
            step_index: 0,
            done: true,
            gate: setup
                .config
                .reaction_latency_ms
                .map(controller::ReactionGate::new),
            gated: false,
            injury: InjuryIndex::new(0.0),
            injury_paid: IndexTerms::default(),
            effort_spent: 0.0,
            effort_budget_so_far: 0.0,
            next_scenario: first_scenario,
            setup,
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
        let spec = EpisodeSpec::draw(&self.setup, options, &mut self.rng, &mut self.next_scenario);
        self.start(spec, obs)
    }

    fn start(&mut self, spec: EpisodeSpec, obs: &mut [f32]) -> Result<(), String> {
        // reset options are checked when parsed; a restored snapshot's spec is checked here
        spec.validate()?;
        let setup = Arc::clone(&self.setup);
        let loaded;
        let base = match setup.scenarios.iter().find(|s| s.name == spec.scenario) {
            Some(s) => s,
            None => {
                loaded = Scenario::load(&spec.scenario).map_err(|e| format!("scenario: {e}"))?;
                check_scenario(&loaded, &setup.config)
                    .and_then(|()| match setup.config.task {
                        Task::Track => check_tracked(&loaded, &setup.columns),
                        Task::Protect => Ok(()),
                    })
                    .map_err(|e| format!("scenario: {e}"))?;
                &loaded
            }
        };
        let scenario = base.perturbed(spec.onset_shift_ms * 1e-3, spec.amplitude_scale);
        let duration = setup
            .config
            .duration_ms
            .map_or(scenario.duration_s(), |d| d * 1e-3);
        let samples = (duration / SAMPLE_INTERVAL_S + 1e-9).floor() as u64;
        let steps = samples.div_ceil(setup.samples_per_step);
        let targets = match setup.config.task {
            Task::Track => track_targets(&scenario, &setup.columns, samples),
            Task::Protect => Vec::new(),
        };
        self.log = Some(EpisodeLog {
            rng_at_start: self.rng.clone(),
            spec: spec.clone(),
            actions: ActionLog::with_capacity(setup.actions.len(), steps as usize),
        });
        self.episode = Some(Episode {
            spec,
            scenario,
            targets,
            samples,
            steps,
        });
        // in place: the buffers of the last run are reused
        self.data.reset_from(&setup.fresh_data);
        self.recorder.reset();
        // every sample's row and every step's action fit: a step allocates nothing
        self.recorder.table.reserve_rows(samples as usize + 1);
        self.excitations.fill(0.0);
        if let Some(b) = self.baseline.as_mut() {
            b.reset();
        }
        if let Some(g) = self.gate.as_mut() {
            g.reset();
        }
        self.gated = false;
        self.step_index = 0;
        self.done = false;
        let scenario = &self.episode.as_ref().expect("an episode").scenario;
        self.injury = InjuryIndex::new(scenario.pdof_deg);
        self.injury_paid = IndexTerms::default();
        self.effort_spent = 0.0;
        self.effort_budget_so_far = match setup.config.baseline_effort_budget {
            Some(_) => 0.0,
            None => setup.config.effort_budget,
        };
        let motion = &scenario.motion;
        self.t1 = setup
            .clock
            .first_sample(&setup.model, motion, &mut self.data);
        self.record();
        self.sense();
        self.delay
            .fill(&self.sensed, setup.config.sensory_delay_steps());
        self.pulse.start(self.delay.oldest());
        self.write_observation(obs);
        Ok(())
    }

    fn record(&mut self) {
        self.recorder
            .record(&self.setup.model, &self.t1, &self.data);
        if self.setup.config.task == Task::Protect {
            let row = self.recorder.table.last_row().expect("a recorded row");
            self.injury.add(&self.setup.columns.index, row);
        }
    }

    /// The sensory signals now, into `self.sensed`.
    fn sense(&mut self) {
        let setup = &self.setup;
        observation::sense(
            &setup.model,
            &self.data,
            &self.t1,
            &setup.model.gravity_m_per_s2,
            &mut self.sensed,
        );
    }

    /// The observation now: all of it, or the entries `observe_only` keeps.
    fn write_observation(&mut self, obs: &mut [f32]) {
        let setup = Arc::clone(&self.setup);
        match &setup.observation_index {
            None => self.write_full_observation(obs),
            Some(index) => {
                let mut full = std::mem::take(&mut self.full_observation);
                full.resize(setup.full_observation_len, 0.0);
                self.write_full_observation(&mut full);
                gather(&full, index, obs);
                self.full_observation = full;
            }
        }
    }

    /// After a failure: the last finite (delayed) senses, zeros for the rest.
    fn write_last_observation(&mut self, obs: &mut [f32]) {
        let delayed = self.delay.oldest();
        match &self.setup.observation_index {
            None => {
                obs.fill(0.0);
                obs[..delayed.len()].copy_from_slice(delayed);
            }
            Some(index) => {
                let mut full = vec![0.0; self.setup.full_observation_len];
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
        let config = &self.setup.config;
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
                &mut obs[next..next + observation::PULSE_NAMES.len()],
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
        let targets = track_targets(&episode.scenario, &self.setup.columns, episode.samples);
        self.setup
            .columns
            .tracked
            .iter()
            .zip(targets)
            .filter_map(|((name, _), t)| t.map(|t| (name.clone(), t.values, t.sd)))
            .collect()
    }

    /// Apply one action and run one control interval.
    pub fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, String> {
        if self.done || self.episode.is_none() {
            return Err("the episode has ended (or never started): call reset() first".into());
        }
        let setup = Arc::clone(&self.setup);
        setup.actions.check(action)?;
        if let Some(log) = self.log.as_mut() {
            log.actions.push(action);
        }
        let clipped = setup.actions.out_of_bounds(action);
        if self.baseline.is_none() {
            setup.actions.excitations(action, &mut self.excitations);
            self.data.set_excitations(&self.excitations);
        }
        let mut failure = None;
        let mut terms: Terms = smallvec::smallvec![0.0; setup.term_names.len()];
        let episode = self.episode.as_ref().expect("an episode");
        let samples_done = self.step_index * setup.samples_per_step;
        let samples_now = setup
            .samples_per_step
            .min(episode.samples.saturating_sub(samples_done));
        'samples: for _ in 0..samples_now {
            if self.baseline.is_some() {
                self.correct_baseline(action);
            }
            self.hold_until_reaction();
            if setup.config.effort_cap && !self.gated {
                self.cap_effort();
            }
            let motion = &self.episode.as_ref().expect("an episode").scenario.motion;
            match setup
                .clock
                .next_sample(&setup.model, motion, &mut self.data)
            {
                Ok(t1) => self.t1 = t1,
                Err(e) => {
                    failure = Some(e.to_string());
                    break 'samples;
                }
            }
            self.record();
            // the sample that goes out of range is paid as it is: every recorded sample is
            // paid, and the unrun ones are charged below
            self.add_sample_terms(&mut terms);
            failure = self.joint_out_of_range();
            if failure.is_some() {
                break;
            }
        }
        self.step_index += 1;
        let episode = self.episode.as_ref().expect("an episode");
        let terminated = failure.is_some();
        let truncated = !terminated && self.step_index >= episode.steps;
        if terminated {
            let recorded = self.recorder.table.len() as u64 - 1;
            let remaining = episode.samples.saturating_sub(recorded) as f64;
            terms[setup.term_slots.termination] = reward::unrun_cost(
                &setup.config,
                setup.columns.tracked.len(),
                remaining,
                (episode.samples + 1) as f64,
                &self.injury.terms(),
            );
        }
        self.done = terminated || truncated;
        let rating = self.done.then(|| {
            rate_run(
                &setup.model,
                &episode.scenario,
                "policy",
                &self.recorder.table,
            )
        });
        if setup.config.task == Task::Track && self.done {
            let r = match (&rating, terminated) {
                (Some(Ok(r)), false) => r.overall.unwrap_or(0.0),
                _ => 0.0,
            };
            let rating_term = setup
                .term_slots
                .rating
                .expect("the track task's rating term");
            terms[rating_term] = -setup.config.rating_weight * (1.0 - r);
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
        let summary = rating.map(|r| {
            let spec = &self.episode.as_ref().expect("an episode").spec;
            let c = &self.setup.config;
            let over = (c.task == Task::Protect || c.has_effort_budget())
                .then(|| (self.effort_spent - self.effort_budget_so_far).max(0.0));
            summary::episode_summary(r, self.step_index, failure.as_deref(), spec, over)
        });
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
        let model = &self.setup.model;
        self.baseline
            .as_mut()
            .expect("a baseline recipe")
            .excitations(
                &recipe_input(model, episode, &self.data, &self.t1),
                &mut self.baseline_excitations,
            );
        self.setup.actions.corrected_excitations(
            action,
            &self.baseline_excitations,
            self.setup.config.residual_scale,
            &mut self.excitations,
        );
        self.data.set_excitations(&self.excitations);
    }

    /// Under `reaction_latency_ms`, excite nothing in the coming sample until the gate opens.
    fn hold_until_reaction(&mut self) {
        let Some(gate) = self.gate.as_mut() else {
            return;
        };
        let open = gate.open(self.data.time_s, self.t1.acceleration_m_per_s2.norm());
        if !open {
            self.data
                .muscles
                .iter_mut()
                .for_each(|m| m.excitation = 0.0);
        } else if self.gated {
            self.data.set_excitations(&self.excitations);
        }
        self.gated = !open;
    }

    /// A joint past `max_level_rotation_deg` ends the episode.
    fn joint_out_of_range(&self) -> Option<String> {
        let model = &self.setup.model;
        let limit = self.setup.config.max_level_rotation_deg;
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
    fn add_sample_terms(&mut self, terms: &mut [f64]) {
        let setup = &self.setup;
        let c = &setup.config;
        let row = self.recorder.table.last_row().expect("a recorded row");
        let k = self.recorder.table.len() - 1;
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
                let now = self.injury.terms();
                let paid = reward::protect_terms(&now, &self.injury_paid, c.injury_weight);
                for (t, p) in terms.iter_mut().zip(paid) {
                    *t += p;
                }
                self.injury_paid = now;
            }
        }
        if !self.gated {
            let u2 = reward::mean_square(&self.excitations);
            let mut cost = c.effort_weight * u2;
            // the run's effort against its budget, each sample's share of it spread over every
            // sample of the episode (gated samples cost nothing: their u is 0); protect pays λ
            // on the part above the budget
            let (share, budget_share) = self.effort_shares(u2);
            let over = reward::over_budget(
                self.effort_spent,
                share,
                self.effort_budget_so_far,
                budget_share,
            );
            self.effort_spent += share;
            self.effort_budget_so_far += budget_share;
            if c.task == Task::Protect {
                cost += c.injury_weight * c.effort_lambda * over;
            }
            terms[setup.term_slots.effort] -= cost;
        }
    }

    /// The latest sample's share of the run's effort (mean u² over the episode's samples) and
    /// the budget's growth in it: under `baseline_effort_budget`, k × the recipe's own share.
    /// `u2` is the sample's mean u² over the muscles.
    fn effort_shares(&self, u2: f64) -> (f64, f64) {
        let samples = (self.episode.as_ref().expect("an episode").samples + 1) as f64;
        let share = u2 / samples;
        let budget_share = self.setup.config.baseline_effort_budget.map_or(0.0, |k| {
            k * reward::mean_square(&self.baseline_excitations) / samples
        });
        (share, budget_share)
    }

    /// Under `effort_cap`, scale the coming sample's excitations down by one factor where they
    /// would take the run's effort above its budget so far. The comparison is of the two running
    /// sums as they will be, so a policy that spends exactly its recipe's effort is left as is.
    fn cap_effort(&mut self) {
        let (share, budget_share) = self.effort_shares(reward::mean_square(&self.excitations));
        let budget = self.effort_budget_so_far + budget_share;
        if self.effort_spent + share <= budget {
            return;
        }
        let scale = ((budget - self.effort_spent).max(0.0) / share).sqrt();
        self.excitations.iter_mut().for_each(|u| *u *= scale);
        self.data.set_excitations(&self.excitations);
    }

    /// The action a fixed recipe takes now, sensing the true T1 acceleration and the time since
    /// the pulse's start as in the literature, in this env's action format.
    pub fn recipe_action(&self, controller: &mut dyn Controller) -> Result<Vec<f32>, String> {
        let episode = self
            .episode
            .as_ref()
            .ok_or("call reset() before asking a recipe")?;
        if let Some(b) = &self.setup.config.baseline_recipe {
            return Err(format!(
                "this env's actions correct its baseline recipe {b}; ask recipes in an env without baseline_recipe"
            ));
        }
        let model = &self.setup.model;
        let mut u = vec![0.0; model.muscles.len()];
        controller.excitations(&recipe_input(model, episode, &self.data, &self.t1), &mut u);
        self.setup.actions.action_for(&u, &model.muscles)
    }

    /// One line of text: time, scenario, the head's main responses and muscle activity.
    pub fn describe(&self) -> String {
        let Some(episode) = self.episode.as_ref() else {
            return "no episode: call reset()".into();
        };
        let table = &self.recorder.table;
        let row = table.last_row().expect("a recorded row");
        let value = |n: &str| table.column_index(n).map_or(f64::NAN, |i| row[i]);
        let mean = |flexor: bool| {
            let (sum, n) = self
                .setup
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
                for bits in log.actions.steps() {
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
