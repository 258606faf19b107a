//! Configuration of the RL environment, loaded with serde from JSON (Python keyword
//! arguments arrive as a JSON object). Unknown keys and values are rejected with the allowed
//! ones listed; numbers are checked with the field named.

use serde::{Deserialize, Serialize};

/// What the reward asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    /// Track the scenario's volunteer response band (needs a reference response).
    Track,
    /// Minimise injury criteria and head excursion (any scenario).
    Protect,
}

/// How actions map to excitations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionScale {
    /// a ∈ [0, 1] is the excitation u.
    Unit,
    /// a ∈ [−1, 1], u = (a + 1)/2 (stable-baselines3's recommended action range).
    Symmetric,
}

/// Which muscles share one action component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionGroups {
    /// One action per muscle (72).
    Muscles,
    /// One per left-right pair (36).
    Pairs,
    /// One per functional group and side (20): hyoids, sternocleidomastoid, scalenes, longus,
    /// trapezius, splenius, semispinalis, levator scapulae, erector (longissimus and
    /// iliocostalis), suboccipitals.
    Groups,
    /// One per functional group, both sides together (10).
    SymmetricGroups,
}

/// How a reset picks its scenario when the options do not name one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScenarioOrder {
    /// Uniformly at random.
    Random,
    /// In turn: env i of a batch starts at scenario i, then takes the next one each reset
    /// (evaluation over every scenario).
    Cycle,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Scenarios drawn at each reset (names of `neckgym scenarios`, or sled-test CSV paths).
    pub scenarios: Vec<String>,
    pub scenario_order: ScenarioOrder,
    pub task: Task,
    /// Interval between actions (ms), a whole number of milliseconds. 1 ms is the natural
    /// neural rate; longer intervals hold each excitation longer (fewer, coarser decisions).
    pub control_interval_ms: f64,
    pub action_scale: ActionScale,
    pub action_groups: ActionGroups,
    /// Delay of the vestibular, proprioceptive and trunk signals (ms), a whole multiple of the
    /// control interval. 20 ms is the order of the vestibulocollic and stretch-reflex latency.
    pub sensory_delay_ms: f64,
    /// The pulse (and its reference) starts later by a delay drawn uniformly from [0, this] (ms).
    pub onset_jitter_ms: f64,
    /// The pulse amplitude is scaled by a factor drawn uniformly from [1 − this, 1 + this];
    /// the reference response is kept (the volunteers' own pulses differ by about as much).
    pub amplitude_jitter: f64,
    /// Standard deviation of Gaussian noise on the normalised sensory observation.
    pub sensor_noise: f64,
    /// Append the episode's elapsed fraction to the observation (off: the policy must sense the impact).
    pub observe_time: bool,
    /// Weight of the effort cost, mean(u²) over muscles, per 1 ms sample: small, a tie-breaker
    /// between equally good responses (all muscles fully on for 200 ms costs 2, a corridor
    /// channel fully outside its band for as long costs ~67).
    pub effort_weight: f64,
    /// Weight of each rated channel's corridor term in the "track" task (6 channels), per 1 ms sample.
    pub channel_weight: f64,
    /// Weight of the episode's ISO/TS 18571 rating R (0–1, the measure the evaluation ranks by)
    /// in the "track" task: the final step adds −w·(1 − R), a terminated episode −w. 0: off,
    /// the corridor terms alone shape the reward.
    pub rating_weight: f64,
    /// Weight of each injury term in the "protect" task (4 terms).
    pub injury_weight: f64,
    /// The episode terminates when any intervertebral rotation exceeds this (deg): far past
    /// every joint's range of motion (at most 40°, C1–C2 axial), where a real segment would
    /// have dislocated. The default 90° lets the passive model's 15 g run finish (its C7–T1
    /// reaches ~67°, a known shortfall: docs/validation.md).
    pub max_level_rotation_deg: f64,
    /// Simulate gravity (off in the reference impact studies).
    pub gravity: bool,
    /// Episode length (ms); `None` runs each scenario to its end.
    pub duration_ms: Option<f64>,
    /// A fixed recipe spec (as `neckgym simulate --controller` reads it) the policy corrects:
    /// the recipe sets each muscle's excitation every 1 ms as the literature defines it, and
    /// the action a ∈ [−1, 1] adds `residual_scale`·a (held for the control interval), clipped
    /// to [0, 1]. The zero action reproduces the recipe. Needs `action_scale` "symmetric".
    pub baseline_recipe: Option<String>,
    /// Largest excitation change an action can make to the baseline recipe, in (0, 1].
    pub residual_scale: f64,
}

/// The NBDL 15 g volunteer runs, the default training scenarios.
pub const NBDL_VOLUNTEER_SCENARIOS: [&str; 5] = [
    "nbdl-15g-frontal-1635",
    "nbdl-15g-frontal-1636",
    "nbdl-15g-frontal-1637",
    "nbdl-15g-frontal-1638",
    "nbdl-15g-frontal-1639",
];

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            scenarios: NBDL_VOLUNTEER_SCENARIOS.map(String::from).to_vec(),
            scenario_order: ScenarioOrder::Random,
            task: Task::Track,
            control_interval_ms: 1.0,
            action_scale: ActionScale::Unit,
            action_groups: ActionGroups::Muscles,
            sensory_delay_ms: 20.0,
            onset_jitter_ms: 10.0,
            amplitude_jitter: 0.05,
            sensor_noise: 0.01,
            observe_time: false,
            effort_weight: 0.01,
            channel_weight: 1.0 / 6.0,
            rating_weight: 0.0,
            injury_weight: 0.25,
            max_level_rotation_deg: 90.0,
            gravity: false,
            duration_ms: None,
            baseline_recipe: None,
            residual_scale: 0.5,
        }
    }
}

fn check(ok: bool, field: &str, problem: String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{field}: {problem}"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), String> {
    check(
        v.is_finite() && v >= 0.0,
        field,
        format!("must be a finite number ≥ 0, got {v}"),
    )
}

impl EnvConfig {
    /// Parse a JSON object; missing keys take their defaults.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let config: EnvConfig =
            serde_json::from_str(text).map_err(|e| format!("invalid env config: {e}"))?;
        config
            .validate()
            .map_err(|e| format!("invalid env config: {e}"))?;
        Ok(config)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("config serialises")
    }

    /// Check every number against its meaning (the model timestep is checked by the env).
    pub fn validate(&self) -> Result<(), String> {
        check(
            !self.scenarios.is_empty(),
            "scenarios",
            "must name at least one scenario".into(),
        )?;
        check(
            self.control_interval_ms.is_finite() && self.control_interval_ms > 0.0,
            "control_interval_ms",
            format!("must be positive, got {}", self.control_interval_ms),
        )?;
        non_negative("sensory_delay_ms", self.sensory_delay_ms)?;
        let ratio = self.sensory_delay_ms / self.control_interval_ms;
        check(
            (ratio - ratio.round()).abs() < 1e-9,
            "sensory_delay_ms",
            format!(
                "must be a whole multiple of control_interval_ms ({} ms), got {}",
                self.control_interval_ms, self.sensory_delay_ms
            ),
        )?;
        non_negative("onset_jitter_ms", self.onset_jitter_ms)?;
        check(
            self.amplitude_jitter.is_finite() && (0.0..1.0).contains(&self.amplitude_jitter),
            "amplitude_jitter",
            format!("must be in [0, 1), got {}", self.amplitude_jitter),
        )?;
        non_negative("sensor_noise", self.sensor_noise)?;
        non_negative("effort_weight", self.effort_weight)?;
        non_negative("channel_weight", self.channel_weight)?;
        non_negative("injury_weight", self.injury_weight)?;
        non_negative("rating_weight", self.rating_weight)?;
        check(
            self.max_level_rotation_deg.is_finite() && self.max_level_rotation_deg > 0.0,
            "max_level_rotation_deg",
            format!("must be positive, got {}", self.max_level_rotation_deg),
        )?;
        check(
            self.residual_scale.is_finite()
                && self.residual_scale > 0.0
                && self.residual_scale <= 1.0,
            "residual_scale",
            format!("must be in (0, 1], got {}", self.residual_scale),
        )?;
        if let Some(spec) = &self.baseline_recipe {
            crate::controller::parse(spec).map_err(|e| format!("baseline_recipe: {e}"))?;
            check(
                self.action_scale == ActionScale::Symmetric,
                "baseline_recipe",
                "a residual action is a signed correction: set action_scale \"symmetric\"".into(),
            )?;
        }
        if let Some(d) = self.duration_ms {
            check(
                d.is_finite() && d > 0.0,
                "duration_ms",
                format!("must be positive, got {d}"),
            )?;
        }
        Ok(())
    }

    pub fn sensory_delay_steps(&self) -> usize {
        (self.sensory_delay_ms / self.control_interval_ms).round() as usize
    }
}
