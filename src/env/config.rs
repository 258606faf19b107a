//! Configuration of the RL environment, loaded with serde from JSON (Python keyword
//! arguments arrive as a JSON object). Unknown keys and values are rejected with the allowed
//! ones listed; numbers are checked with the field named.

use crate::controller::reaction::MAX_REACTION_LATENCY_MS;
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
    /// Scenarios drawn at each reset (names of `neckgym scenarios`, or sled-test CSV paths),
    /// 1 to 1000 of them.
    pub scenarios: Vec<String>,
    pub scenario_order: ScenarioOrder,
    /// Relative probability of each scenario under `Random` order, one weight per scenario,
    /// each in [0, 10⁶] with a positive sum (dimensionless); `None` draws them uniformly. E.g.
    /// 1/8 for each of eight 8 g runs and 1/5 for each of five 15 g runs makes every severity
    /// equally likely.
    pub scenario_weights: Option<Vec<f64>>,
    pub task: Task,
    /// Interval between actions (ms), a whole number of milliseconds in [1, 100]. 1 ms is the
    /// natural neural rate; longer intervals hold each excitation longer (fewer, coarser decisions).
    pub control_interval_ms: f64,
    pub action_scale: ActionScale,
    pub action_groups: ActionGroups,
    /// Delay of the vestibular, proprioceptive and trunk signals (ms) in [0, 200], a whole
    /// multiple of the control interval. 20 ms is the order of the vestibulocollic and
    /// stretch-reflex latency; 200 ms is a voluntary reaction.
    pub sensory_delay_ms: f64,
    /// The pulse (and its reference) starts later by a delay drawn uniformly from [0, this] (ms);
    /// this lies in [0, 100] ms.
    pub onset_jitter_ms: f64,
    /// The pulse amplitude is scaled by a factor drawn uniformly from [1 − this, 1 + this],
    /// this in [0, 0.5] (dimensionless); the reference response is kept (the volunteers' own
    /// pulses differ by about as much).
    pub amplitude_jitter: f64,
    /// Standard deviation of Gaussian noise on the normalised sensory observation (normalised
    /// units, O(1) signals) in [0, 1].
    pub sensor_noise: f64,
    /// Append the episode's elapsed fraction to the observation (off: the policy must sense the impact).
    pub observe_time: bool,
    /// Append a memory of the pulse built from the delayed T1 signal: the time since T1's
    /// specific force first changed by 0.5 g from rest (over 0.1 s; 0 before) and the largest
    /// change so far (over 10 g). What a feed-forward policy needs to know the severity and
    /// the phase of the impact after the pulse has passed.
    pub observe_pulse: bool,
    /// Keep only these observation entries, by name (`observation_names`, after the options
    /// above), in the order given; `None` keeps all. E.g. the head and T1 signals and the
    /// pulse memory for a small linear policy.
    pub observe_only: Option<Vec<String>>,
    /// Weight of the effort cost, mean(u²) over muscles, per 1 ms sample: small, a tie-breaker
    /// between equally good responses (all muscles fully on for 200 ms costs 2, a corridor
    /// channel fully outside its band for as long costs ~67). Every reward weight lies in
    /// [0, 10000] (reward units).
    pub effort_weight: f64,
    /// λ of the injury–effort trade in the "protect" task: each 1 ms sample also pays
    /// −injury_weight · λ · mean(u²) over the episode's samples, so an episode's protect return
    /// is −injury_weight × (injury index + λ × effort), effort the run's mean u² over muscles and
    /// samples as the rating reports it (`rating::effort`). 0: off; in [0, 100].
    pub effort_lambda: f64,
    /// The effort (mean u², in [0, 1]) that λ leaves free: λ prices only the run's effort above
    /// it, so the return is −injury_weight × (index + λ × max(0, effort − budget)): with λ
    /// large, a run's effort above the budget costs more than it protects (a point of the
    /// injury–effort front). 0: λ prices all of it.
    pub effort_budget: f64,
    /// The budget as a multiple (in (0, 10]) of the effort the baseline recipe sets in the same
    /// run, sample by sample, in place of `effort_budget`: a residual policy may then spend
    /// what its recipe spends on each pulse, whatever the pulse's length. Needs
    /// `baseline_recipe`. `None`: `effort_budget` holds.
    pub baseline_effort_budget: Option<f64>,
    /// Hold the run's effort within its budget rather than price it: whenever a sample's
    /// excitations would take the effort spent so far above the budget so far, all of them are
    /// scaled down by one factor to meet it, a projection onto the constraint (a safety layer,
    /// Dalal et al. 2018). Effort saved early may be spent later. Needs a budget
    /// (`effort_budget` > 0 or `baseline_effort_budget`); holds in either task.
    pub effort_cap: bool,
    /// Weight of each tracked channel's corridor term in the "track" task (one per reference
    /// channel of the scenarios; the six NBDL head channels for the NBDL runs), per 1 ms sample.
    pub channel_weight: f64,
    /// Weight of the episode's ISO/TS 18571 rating R (0–1, the measure the evaluation ranks by)
    /// in the "track" task: the final step adds −w·(1 − R), a terminated episode −w. 0: off,
    /// the corridor terms alone shape the reward.
    pub rating_weight: f64,
    /// Weight of the neck injury index in the "protect" task: each step pays the growth of the
    /// index's five terms, so an episode's protect terms sum to −w × its injury index (1 when
    /// every criterion is at its threshold; see `rating::injury_index`).
    pub injury_weight: f64,
    /// The episode terminates when any intervertebral rotation exceeds this (deg): far past
    /// every joint's range of motion (at most 40°, C1–C2 axial), where a real segment would
    /// have dislocated. The default 90° lets the passive model's 15 g run finish (its C7–T1
    /// reaches ~67°, a known shortfall: docs/validation.md). In (0, 180] deg.
    pub max_level_rotation_deg: f64,
    /// Simulate gravity (off in the reference impact studies).
    pub gravity: bool,
    /// Episode length (ms) in (0, 10000] and at most each scenario's duration (checked when the
    /// scenarios load); `None` runs each scenario to its end.
    pub duration_ms: Option<f64>,
    /// A fixed recipe spec (as `neckgym simulate --controller` reads it) the policy corrects:
    /// the recipe sets each muscle's excitation every 1 ms as the literature defines it, and
    /// the action a ∈ [−1, 1] adds `residual_scale`·a (held for the control interval), clipped
    /// to [0, 1]. The zero action reproduces the recipe. Needs `action_scale` "symmetric".
    pub baseline_recipe: Option<String>,
    /// Largest excitation change an action can make to the baseline recipe, in (0, 1]
    /// (excitation units).
    pub residual_scale: f64,
    /// An occupant unaware of the impact: every excitation, the policy's and a recipe's alike,
    /// is held at 0 until this long (ms, in [0, 200]) after T1 first exceeds 0.5 g (25: the
    /// MADYMO reflex delay). `None`: muscles may act from the start (an aware, braced occupant).
    pub reaction_latency_ms: Option<f64>,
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
            scenario_weights: None,
            task: Task::Track,
            control_interval_ms: 1.0,
            action_scale: ActionScale::Unit,
            action_groups: ActionGroups::Muscles,
            sensory_delay_ms: 20.0,
            onset_jitter_ms: 10.0,
            amplitude_jitter: 0.05,
            sensor_noise: 0.01,
            observe_time: false,
            observe_pulse: false,
            observe_only: None,
            effort_weight: 0.01,
            effort_lambda: 0.0,
            effort_budget: 0.0,
            baseline_effort_budget: None,
            effort_cap: false,
            channel_weight: 1.0 / 6.0,
            rating_weight: 0.0,
            injury_weight: 10.0,
            max_level_rotation_deg: 90.0,
            gravity: false,
            duration_ms: None,
            baseline_recipe: None,
            residual_scale: 0.5,
            reaction_latency_ms: None,
        }
    }
}

/// Largest relative scenario weight.
pub const MAX_SCENARIO_WEIGHT: f64 = 1e6;
/// Most scenarios a config may list.
pub const MAX_SCENARIOS: usize = 1000;
/// Longest control interval (ms): 10 decisions per 1 s, far coarser than any reflex.
pub const MAX_CONTROL_INTERVAL_MS: f64 = 100.0;
/// Longest sensory delay (ms): a voluntary reaction time.
pub const MAX_SENSORY_DELAY_MS: f64 = 200.0;
/// Largest onset jitter or shift (ms): about half an NBDL pulse.
pub const MAX_ONSET_MS: f64 = 100.0;
/// Largest sensor noise SD (normalised units): as large as the signals themselves.
pub const MAX_SENSOR_NOISE: f64 = 1.0;
/// Largest reward weight (reward units per sample or per episode).
pub const MAX_REWARD_WEIGHT: f64 = 1e4;
/// Longest episode (ms): the longest sled-test record a scenario may hold.
pub const MAX_DURATION_MS: f64 = crate::scenario::sled_csv::MAX_TIME_MS;

/// The interval of allowed values of one key, as error messages state it.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    pub lo: f64,
    pub hi: f64,
    /// The lower end is excluded: (lo, hi].
    pub lo_open: bool,
    pub unit: &'static str,
}

impl Bounds {
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Bounds {
            lo,
            hi,
            lo_open: false,
            unit,
        }
    }

    pub const fn above(lo: f64, hi: f64, unit: &'static str) -> Self {
        Bounds {
            lo,
            hi,
            lo_open: true,
            unit,
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        (if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        }) && v <= self.hi
    }

    /// `key: must lie in [lo, hi] unit, got v` unless `v` is inside.
    pub fn check(&self, key: &str, v: f64) -> Result<(), String> {
        if self.contains(v) {
            return Ok(());
        }
        Err(format!("{key}: must lie in {self}, got {v}"))
    }
}

impl std::fmt::Display for Bounds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(f, "{open}{}, {}]", self.lo, self.hi)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

fn check(ok: bool, field: &str, problem: String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{field}: {problem}"))
    }
}

/// Within 1e-9 of a whole number.
fn is_whole(x: f64) -> bool {
    (x - x.round()).abs() < 1e-9
}

impl EnvConfig {
    /// Parse a JSON object; missing keys take their defaults.
    pub fn from_json(text: &str) -> Result<Self, String> {
        crate::json::from_str_checked(text, "env config", Self::validate)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("config serialises")
    }

    /// Check every number against its documented range (the model timestep and each
    /// scenario's duration are checked by the env, which knows them).
    pub fn validate(&self) -> Result<(), String> {
        check(
            (1..=MAX_SCENARIOS).contains(&self.scenarios.len()),
            "scenarios",
            format!(
                "must name 1 to {MAX_SCENARIOS} scenarios, got {}",
                self.scenarios.len()
            ),
        )?;
        if let Some(w) = &self.scenario_weights {
            check(
                w.len() == self.scenarios.len(),
                "scenario_weights",
                format!(
                    "needs one weight per scenario ({}), got {}",
                    self.scenarios.len(),
                    w.len()
                ),
            )?;
            let bounds = Bounds::closed(0.0, MAX_SCENARIO_WEIGHT, "");
            for (i, &x) in w.iter().enumerate() {
                bounds.check(&format!("scenario_weights[{i}]"), x)?;
            }
            check(
                w.iter().sum::<f64>() > 0.0,
                "scenario_weights",
                "must not all be 0".into(),
            )?;
        }
        let interval = self.control_interval_ms;
        Bounds::closed(1.0, MAX_CONTROL_INTERVAL_MS, "ms")
            .check("control_interval_ms", interval)?;
        check(
            is_whole(interval),
            "control_interval_ms",
            format!("must be a whole number of milliseconds (responses are sampled every 1 ms), got {interval}"),
        )?;
        Bounds::closed(0.0, MAX_SENSORY_DELAY_MS, "ms")
            .check("sensory_delay_ms", self.sensory_delay_ms)?;
        check(
            is_whole(self.sensory_delay_ms / interval),
            "sensory_delay_ms",
            format!(
                "must be a whole multiple of control_interval_ms ({interval} ms), got {}",
                self.sensory_delay_ms
            ),
        )?;
        Bounds::closed(0.0, MAX_ONSET_MS, "ms").check("onset_jitter_ms", self.onset_jitter_ms)?;
        Bounds::closed(0.0, 0.5, "").check("amplitude_jitter", self.amplitude_jitter)?;
        Bounds::closed(0.0, MAX_SENSOR_NOISE, "(normalised units)")
            .check("sensor_noise", self.sensor_noise)?;
        let weight = Bounds::closed(0.0, MAX_REWARD_WEIGHT, "");
        weight.check("effort_weight", self.effort_weight)?;
        Bounds::closed(0.0, 100.0, "").check("effort_lambda", self.effort_lambda)?;
        Bounds::closed(0.0, 1.0, "(mean u²)").check("effort_budget", self.effort_budget)?;
        weight.check("channel_weight", self.channel_weight)?;
        weight.check("injury_weight", self.injury_weight)?;
        weight.check("rating_weight", self.rating_weight)?;
        Bounds::above(0.0, 180.0, "deg")
            .check("max_level_rotation_deg", self.max_level_rotation_deg)?;
        Bounds::above(0.0, 1.0, "").check("residual_scale", self.residual_scale)?;
        if let Some(spec) = &self.baseline_recipe {
            crate::controller::parse(spec).map_err(|e| format!("baseline_recipe: {e}"))?;
            check(
                self.action_scale == ActionScale::Symmetric,
                "baseline_recipe",
                "a residual action is a signed correction: set action_scale \"symmetric\"".into(),
            )?;
        }
        if let Some(k) = self.baseline_effort_budget {
            Bounds::above(0.0, 10.0, "(× the baseline recipe's effort)")
                .check("baseline_effort_budget", k)?;
            check(
                self.baseline_recipe.is_some(),
                "baseline_effort_budget",
                "is a multiple of the baseline recipe's effort: set baseline_recipe".into(),
            )?;
            check(
                self.effort_budget == 0.0,
                "baseline_effort_budget",
                "replaces effort_budget: set one of them".into(),
            )?;
        }
        if self.effort_cap {
            check(
                self.has_effort_budget(),
                "effort_cap",
                "holds the run's effort within its budget: set effort_budget > 0 or baseline_effort_budget".into(),
            )?;
        }
        if let Some(d) = self.duration_ms {
            Bounds::above(0.0, MAX_DURATION_MS, "ms").check("duration_ms", d)?;
        }
        if let Some(l) = self.reaction_latency_ms {
            Bounds::closed(0.0, MAX_REACTION_LATENCY_MS, "ms").check("reaction_latency_ms", l)?;
        }
        Ok(())
    }

    /// Whether the run's effort has a budget (`effort_budget` > 0 or `baseline_effort_budget`).
    pub fn has_effort_budget(&self) -> bool {
        self.effort_budget > 0.0 || self.baseline_effort_budget.is_some()
    }

    pub fn sensory_delay_steps(&self) -> usize {
        (self.sensory_delay_ms / self.control_interval_ms).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error of the default config with `key` set to `value` (JSON).
    fn refusal(key: &str, value: &str) -> String {
        EnvConfig::from_json(&format!("{{\"{key}\": {value}}}"))
            .expect_err("the config was accepted")
    }

    #[test]
    fn every_number_out_of_its_range_is_refused_with_the_key_and_the_range() {
        let cases = [
            ("sensory_delay_ms", "1e9", "[0, 200] ms"),
            ("sensory_delay_ms", "-1", "[0, 200] ms"),
            ("onset_jitter_ms", "101", "[0, 100] ms"),
            ("control_interval_ms", "0.5", "[1, 100] ms"),
            ("control_interval_ms", "1000", "[1, 100] ms"),
            ("amplitude_jitter", "0.6", "[0, 0.5]"),
            ("sensor_noise", "2", "[0, 1]"),
            ("effort_weight", "1e5", "[0, 10000]"),
            ("effort_lambda", "101", "[0, 100]"),
            ("effort_budget", "1.5", "[0, 1]"),
            ("baseline_effort_budget", "0", "(0, 10]"),
            ("baseline_effort_budget", "11", "(0, 10]"),
            ("channel_weight", "-0.1", "[0, 10000]"),
            ("injury_weight", "1e300", "[0, 10000]"),
            ("rating_weight", "10001", "[0, 10000]"),
            ("max_level_rotation_deg", "0", "(0, 180] deg"),
            ("max_level_rotation_deg", "181", "(0, 180] deg"),
            ("residual_scale", "1.5", "(0, 1]"),
            ("duration_ms", "0", "(0, 10000] ms"),
            ("duration_ms", "1e9", "(0, 10000] ms"),
            ("reaction_latency_ms", "201", "[0, 200] ms"),
            ("reaction_latency_ms", "-1", "[0, 200] ms"),
        ];
        for (key, value, range) in cases {
            let e = refusal(key, value);
            assert!(
                e.contains(&format!("{key}: must lie in {range}")),
                "{key} = {value}: {e}"
            );
        }
    }

    #[test]
    fn a_budget_setting_without_what_it_needs_is_refused() {
        let e = refusal("baseline_effort_budget", "1");
        assert!(e.contains("set baseline_recipe"), "{e}");
        let e = refusal("effort_cap", "true");
        assert!(e.contains("effort_cap: holds the run's effort"), "{e}");
        let e = EnvConfig::from_json(r#"{"effort_budget": 0.1, "effort_cap": true}"#);
        assert!(e.is_ok(), "{e:?}");
    }

    #[test]
    fn whole_numbers_and_scenario_counts_are_refused_with_the_key() {
        let e = refusal("control_interval_ms", "2.5");
        assert!(
            e.contains("control_interval_ms: must be a whole number"),
            "{e}"
        );
        let e = refusal("scenarios", "[]");
        assert!(e.contains("scenarios: must name 1 to 1000"), "{e}");
        let many = vec!["\"rear-4.5g\""; 1001].join(",");
        let e = refusal("scenarios", &format!("[{many}]"));
        assert!(
            e.contains("scenarios: must name 1 to 1000 scenarios, got 1001"),
            "{e}"
        );
        let two = r#""scenarios": ["rear-4.5g", "rear-8.5g"]"#;
        let weights =
            |w: &str| EnvConfig::from_json(&format!("{{{two}, \"scenario_weights\": {w}}}")).err();
        assert!(weights("[1, 3]").is_none());
        assert!(weights("[1]")
            .unwrap()
            .contains("needs one weight per scenario (2), got 1"));
        assert!(weights("[1, -1]")
            .unwrap()
            .contains("scenario_weights[1]: must lie in [0, 1000000]"));
        assert!(weights("[0, 0]").unwrap().contains("must not all be 0"));
        let e = refusal("sensory_delay_ms", "\"20\"");
        assert!(
            e.starts_with("invalid env config: sensory_delay_ms: invalid type"),
            "{e}"
        );
    }

    #[test]
    fn the_range_ends_themselves_are_accepted() {
        let config = EnvConfig::from_json(
            r#"{"sensory_delay_ms": 200, "onset_jitter_ms": 100, "control_interval_ms": 100,
                "amplitude_jitter": 0.5, "sensor_noise": 1, "effort_weight": 1e4,
                "max_level_rotation_deg": 180, "residual_scale": 1, "duration_ms": 10000}"#,
        );
        assert!(config.is_ok(), "{config:?}");
    }
}
