//! Reward terms, pure functions of one response sample (1 ms). A control step's term is the
//! sum over the samples it spans, so returns do not depend on the control interval. Every
//! term is ≤ 0; the reward is their sum, taken left to right in the order of [`term_names`].

use super::config::{EnvConfig, Task};
use crate::rating::injury::{nij, NijIntercepts};
use crate::scenario::sled_csv::{COLUMNS, HEAD_CHANNELS};

/// A normalised term is clipped here, so one wild sample cannot swamp an episode.
pub const TERM_CLIP: f64 = 2.0;

/// Protect-task scales: head rotation relative to T1 (deg), head CG excursion relative to T1
/// (mm), head angular acceleration (rad/s², the AIS 2 threshold of brief §7).
pub const PROTECT_ROTATION_SCALE_DEG: f64 = 90.0;
pub const PROTECT_EXCURSION_SCALE_MM: f64 = 200.0;
pub const PROTECT_ANGULAR_ACCEL_SCALE_RAD_S2: f64 = 1700.0;

const PROTECT_TERMS: [&str; 4] = [
    "head_rotation",
    "head_excursion",
    "head_angular_accel",
    "nij",
];

/// The six rated NBDL head channels (brief §5), the track task's terms.
pub fn rated_channels() -> impl Iterator<Item = &'static str> {
    HEAD_CHANNELS.map(|c| COLUMNS[c])
}

/// Names of the reward terms, in summation order.
pub fn term_names(task: Task) -> Vec<String> {
    let mut names: Vec<String> = match task {
        Task::Track => rated_channels()
            .map(String::from)
            .chain(["rating".to_string()])
            .collect(),
        Task::Protect => PROTECT_TERMS.map(String::from).to_vec(),
    };
    names.push("effort".into());
    names.push("termination".into());
    names
}

/// Where the terms that every task has sit among [`term_names`], found by name: the step
/// writes them there, never at a position counted from the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TermSlots {
    /// The track task's episode rating, paid once at its end (`None` for protect).
    pub rating: Option<usize>,
    pub effort: usize,
    /// The cost of the samples a terminated episode did not reach.
    pub termination: usize,
}

impl TermSlots {
    pub fn of(names: &[String]) -> TermSlots {
        let at = |n: &str| names.iter().position(|t| t == n);
        TermSlots {
            rating: at("rating"),
            effort: at("effort").expect("every task has an effort term"),
            termination: at("termination").expect("every task has a termination term"),
        }
    }
}

/// Distance of a value outside the band `reference ± sd`, over `scale`, clipped.
#[inline]
pub fn outside_band(value: f64, reference: f64, sd: f64, scale: f64) -> f64 {
    (((value - reference).abs() - sd).max(0.0) / scale).min(TERM_CLIP)
}

/// Effort cost term: −w · mean(u²).
pub fn effort(excitations: &[f64], weight: f64) -> f64 {
    if excitations.is_empty() {
        return 0.0;
    }
    -weight * excitations.iter().map(|u| u * u).sum::<f64>() / excitations.len() as f64
}

/// What the protect task reads from a response sample.
#[derive(Debug, Clone, Copy)]
pub struct InjurySample {
    pub head_rel_t1_rotation_deg: f64,
    pub head_excursion_mm: f64,
    pub head_angular_accel_rad_s2: f64,
    pub upper_neck_fz_n: f64,
    pub upper_neck_my_nm: f64,
}

/// Protect-task terms (without effort and termination), in [`term_names`] order.
pub fn protect_terms(s: &InjurySample, weight: f64) -> [f64; 4] {
    let n = nij(
        &[s.upper_neck_fz_n],
        &[s.upper_neck_my_nm],
        &NijIntercepts::default(),
    )
    .value;
    [
        s.head_rel_t1_rotation_deg / PROTECT_ROTATION_SCALE_DEG,
        s.head_excursion_mm / PROTECT_EXCURSION_SCALE_MM,
        s.head_angular_accel_rad_s2 / PROTECT_ANGULAR_ACCEL_SCALE_RAD_S2,
        n,
    ]
    .map(|x| -weight * x.abs().min(TERM_CLIP))
}

/// The most negative reward one response sample (1 ms) can give: a terminated episode is
/// charged this for every sample it did not run, so ending early never pays.
pub fn worst_sample(config: &EnvConfig) -> f64 {
    let terms = match config.task {
        Task::Track => rated_channels().count() as f64 * config.channel_weight,
        Task::Protect => PROTECT_TERMS.len() as f64 * config.injury_weight,
    };
    -(terms * TERM_CLIP + config.effort_weight)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_the_band_costs_nothing_and_outside_grows_linearly() {
        assert_eq!(outside_band(1.5, 1.0, 0.5, 2.0), 0.0);
        assert!((outside_band(2.5, 1.0, 0.5, 2.0) - 0.5).abs() < 1e-12);
        assert!((outside_band(-0.5, 1.0, 0.5, 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(outside_band(100.0, 1.0, 0.5, 2.0), TERM_CLIP);
    }

    #[test]
    fn effort_is_mean_square_excitation() {
        assert!((effort(&[1.0, 0.0, 0.5, 0.5], 0.1) + 0.1 * 1.5 / 4.0).abs() < 1e-15);
    }

    #[test]
    fn worst_sample_bounds_every_sample() {
        let c = EnvConfig::default();
        let worst_terms = -(6.0 * c.channel_weight * TERM_CLIP);
        assert!((worst_sample(&c) - (worst_terms - c.effort_weight)).abs() < 1e-12);
    }
}
