//! What an episode is drawn as, and what it keeps: the reset options and the drawn spec, the
//! perturbed scenario with its track targets, and the log of actions a snapshot replays.

use super::config::{self, Bounds, ScenarioOrder};
use super::setup::{EnvSetup, RewardColumns, SAMPLE_INTERVAL_S};
use crate::controller::{ControlInput, HeadSense};
use crate::data::Data;
use crate::model::Model;
use crate::motion::T1State;
use crate::rating::{on_run_times, rating_cfc};
use crate::scenario::Scenario;
use crate::signal::cfc_filter;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::hash::{BuildHasher, Hasher};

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
    /// The next episode: the reset options' settings, and the rest drawn from `rng` as the
    /// config says (the scenario by its order and weights, the onset shift, amplitude and
    /// noise from their jitter ranges).
    pub(super) fn draw(
        setup: &EnvSetup,
        options: &ResetOptions,
        rng: &mut ChaCha8Rng,
        next_scenario: &mut usize,
    ) -> EpisodeSpec {
        let c = &setup.config;
        let scenario = match &options.scenario {
            Some(s) => s.clone(),
            None => {
                let n = setup.scenarios.len();
                let i = match c.scenario_order {
                    ScenarioOrder::Random => match &c.scenario_weights {
                        None => rng.random_range(0..n),
                        Some(w) => weighted_index(w, rng.random::<f64>()),
                    },
                    ScenarioOrder::Cycle => {
                        // wrapping: a restored snapshot may hold any count
                        let i = *next_scenario % n;
                        *next_scenario = next_scenario.wrapping_add(1);
                        i
                    }
                };
                setup.scenarios[i].name.clone()
            }
        };
        let nominal = options.nominal;
        let mut draw = |given: Option<f64>, nominal_value: f64, lo: f64, hi: f64| {
            given.unwrap_or_else(|| {
                if nominal || hi <= lo {
                    nominal_value
                } else {
                    rng.random_range(lo..hi)
                }
            })
        };
        EpisodeSpec {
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
        }
    }

    /// The same ranges as the reset options that could have drawn it.
    pub(super) fn validate(&self) -> Result<(), String> {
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
pub(super) struct ChannelTarget {
    pub(super) column: usize,
    pub(super) values: Vec<f64>,
    pub(super) sd: Vec<f64>,
    /// max |reference| (the ISO/TS 18571 corridor scale).
    pub(super) scale: f64,
}

#[derive(Debug, Clone)]
pub(super) struct Episode {
    pub(super) spec: EpisodeSpec,
    pub(super) scenario: Scenario,
    /// Track task: one per rated channel, in reward-term order (`None` if the reference lacks it).
    pub(super) targets: Vec<Option<ChannelTarget>>,
    /// Response samples to the end.
    pub(super) samples: u64,
    /// Control steps to the end: the last one may be shorter than the control interval, so
    /// every control interval covers (and is rated over) the same whole episode.
    pub(super) steps: u64,
}

/// Everything needed to rebuild an env exactly: the RNG and the current episode's spec and
/// actions (the physics is deterministic, so replaying them restores the state bit for bit).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    pub(super) rng: ChaCha8Rng,
    pub(super) next_scenario: usize,
    pub(super) episode: Option<EpisodeLog>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct EpisodeLog {
    pub(super) rng_at_start: ChaCha8Rng,
    pub(super) spec: EpisodeSpec,
    /// Every action applied, as f32 bits.
    pub(super) actions: ActionLog,
}

/// Every action of an episode as f32 bits, flat: one action after another, so that logging a
/// step into reserved capacity allocates nothing. Saved as one list of bits per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct ActionLog {
    width: usize,
    bits: Vec<u32>,
}

impl ActionLog {
    /// A log with room for `steps` actions of `width` components.
    pub(super) fn with_capacity(width: usize, steps: usize) -> Self {
        ActionLog {
            width,
            bits: Vec::with_capacity(width * steps),
        }
    }

    pub(super) fn push(&mut self, action: &[f32]) {
        debug_assert_eq!(action.len(), self.width);
        self.bits.extend(action.iter().map(|a| a.to_bits()));
    }

    /// The actions in order, as bits.
    pub(super) fn steps(&self) -> std::slice::ChunksExact<'_, u32> {
        self.bits.chunks_exact(self.width.max(1))
    }
}

impl Serialize for ActionLog {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.steps())
    }
}

impl<'de> Deserialize<'de> for ActionLog {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let steps = Vec::<Vec<u32>>::deserialize(d)?;
        let width = steps.first().map_or(0, Vec::len);
        if steps.iter().any(|a| a.len() != width) {
            return Err(serde::de::Error::custom(
                "the logged actions differ in length",
            ));
        }
        Ok(ActionLog {
            width,
            bits: steps.concat(),
        })
    }
}

/// The index `u` ∈ [0, 1) falls on when [0, 1) is cut in proportion to `weights` (positive
/// sum); a zero weight is never drawn.
pub(super) fn weighted_index(weights: &[f64], u: f64) -> usize {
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
pub(super) fn entropy_seed() -> u64 {
    std::collections::hash_map::RandomState::new()
        .build_hasher()
        .finish()
}

/// What a fixed recipe senses now: the true T1 state and the time on the pulse's clock. A timed
/// recipe is set relative to the sled pulse, as the literature times it, and a jittered
/// episode's pulse starts `onset_shift_ms` late, so the recipe's clock starts late with it
/// (nominal: the record's time).
pub(super) fn recipe_input<'a>(
    model: &'a Model,
    episode: &Episode,
    data: &Data,
    t1: &'a T1State,
) -> ControlInput<'a> {
    ControlInput {
        time_s: data.time_s - episode.spec.onset_shift_ms * 1e-3,
        t1,
        pdof_deg: episode.scenario.pdof_deg,
        muscles: &model.muscles,
        head: HeadSense::of(model, data),
    }
}

/// The rated channels' reference and corridor SD at the `samples + 1` response sample times;
/// filtered as the rating filters them (`rating_cfc`).
pub(super) fn track_targets(
    scenario: &Scenario,
    columns: &RewardColumns,
    samples: u64,
) -> Vec<Option<ChannelTarget>> {
    let Some(reference) = &scenario.reference else {
        return Vec::new();
    };
    let times: Vec<f64> = (0..=samples)
        .map(|k| k as f64 * SAMPLE_INTERVAL_S)
        .collect();
    columns
        .tracked
        .iter()
        .map(|(name, column)| {
            let column = *column;
            let measured = reference.channel(name)?;
            let mut values = on_run_times(measured, reference.step_s, &times);
            let cfc = rating_cfc(name);
            if let Some(cfc) = cfc {
                values = cfc_filter(&values, SAMPLE_INTERVAL_S, cfc);
            }
            let sd = reference.sd(name).map_or(vec![0.0; values.len()], |sd| {
                on_run_times(sd, reference.step_s, &times)
            });
            // the scale of the whole record, as the rating takes it, whatever the episode length
            let whole = match cfc {
                Some(cfc) => cfc_filter(measured, reference.step_s, cfc),
                None => measured.to_vec(),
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
