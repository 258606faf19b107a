//! Reward terms, pure functions of one response sample (1 ms): the track task's distance of
//! each rated channel outside its corridor, or the protect task's growth of each term of the
//! neck injury index ([`crate::rating::injury_index`]). A control step's term is the sum over
//! the samples it spans, so returns do not depend on the control interval. Every term is ≤ 0;
//! the reward is their sum, taken left to right in the order of [`term_names`].

use super::config::{EnvConfig, Task};
use crate::rating::injury_index::{IndexTerms, TERM_CAP, TERM_NAMES};
use crate::scenario::Scenario;

/// A normalised term is clipped here, so one wild sample cannot swamp an episode.
pub const TERM_CLIP: f64 = 2.0;

/// The track task's channels: every reference channel of `scenarios`, in the order first met
/// (the six NBDL head channels for the NBDL runs; a user's corridor channels for theirs).
pub fn tracked_channels(scenarios: &[Scenario]) -> Vec<String> {
    let mut tracked: Vec<String> = Vec::new();
    for (name, _) in scenarios
        .iter()
        .filter_map(|s| s.reference.as_ref())
        .flat_map(|r| &r.channels)
    {
        if !tracked.contains(name) {
            tracked.push(name.clone());
        }
    }
    tracked
}

/// Names of the reward terms, in summation order: for track, one per `tracked` channel.
pub fn term_names(task: Task, tracked: &[String]) -> Vec<String> {
    let mut names: Vec<String> = match task {
        Task::Track => tracked
            .iter()
            .cloned()
            .chain(["rating".to_string()])
            .collect(),
        Task::Protect => TERM_NAMES.map(String::from).to_vec(),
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

/// A sample's effort, mean(u²) over the muscles (0 for none); the effort term pays −w times it.
pub fn mean_square(excitations: &[f64]) -> f64 {
    if excitations.is_empty() {
        return 0.0;
    }
    excitations.iter().map(|u| u * u).sum::<f64>() / excitations.len() as f64
}

/// The growth of the run's effort above its budget in one sample: `spent` and `budget` so far
/// (mean u² shares), `share` the sample's effort and `budget_share` the budget's growth. Summed
/// over a run it telescopes to max(0, effort − budget); with a fixed budget (`budget_share` 0)
/// it is the part of `share` above `budget`.
pub fn over_budget(spent: f64, share: f64, budget: f64, budget_share: f64) -> f64 {
    (spent + share - budget - budget_share).max(0.0) - (spent - budget).max(0.0)
}

/// Protect-task terms (without effort and termination), in [`term_names`] order: each term's
/// growth since `paid`, weighted so that an episode's protect terms sum to −w × its injury index.
pub fn protect_terms(now: &IndexTerms, paid: &IndexTerms, weight: f64) -> [f64; 5] {
    let (now, paid) = (now.values(), paid.values());
    std::array::from_fn(|k| -weight * (now[k] - paid[k]) / TERM_NAMES.len() as f64)
}

/// The most negative reward the samples (1 ms each) an episode did not run could have given,
/// of `episode_samples` in all, `index` its injury index so far: a terminated episode is
/// charged this, so ending early never pays. Tracking costs at most each of the `tracked`
/// channels clipped each sample; protecting at most every index term grown to its cap and every
/// muscle full.
pub fn unrun_cost(
    config: &EnvConfig,
    tracked: usize,
    samples: f64,
    episode_samples: f64,
    index: &IndexTerms,
) -> f64 {
    let terms = match config.task {
        Task::Track => samples * tracked as f64 * config.channel_weight * TERM_CLIP,
        Task::Protect => {
            config.injury_weight
                * (TERM_CAP - index.index + config.effort_lambda * samples / episode_samples)
        }
    };
    -(terms + samples * config.effort_weight)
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
        assert!((mean_square(&[1.0, 0.0, 0.5, 0.5]) - 1.5 / 4.0).abs() < 1e-15);
        assert_eq!(mean_square(&[]), 0.0);
    }

    #[test]
    fn only_the_effort_above_the_budget_is_over_it() {
        assert_eq!(over_budget(0.0, 0.25, 0.0, 0.0), 0.25);
        assert_eq!(over_budget(0.0, 0.25, 0.5, 0.0), 0.0);
        assert_eq!(over_budget(0.375, 0.25, 0.5, 0.0), 0.125);
        assert_eq!(over_budget(0.75, 0.25, 0.5, 0.0), 0.25);
        // summed over a run: max(0, effort − budget)
        let run: f64 = (0..10)
            .map(|k| over_budget(0.1 * k as f64, 0.1, 0.45, 0.0))
            .sum();
        assert!((run - 0.55).abs() < 1e-12, "{run}");
    }

    /// A budget that grows with the run (the baseline recipe's own effort): a sample above it
    /// pays, one back below it is paid back, and the run pays max(0, effort − budget).
    #[test]
    fn a_growing_budget_prices_the_run_s_effort_above_its_total() {
        assert_eq!(over_budget(0.0, 0.25, 0.0, 0.25), 0.0);
        assert_eq!(over_budget(0.0, 0.5, 0.0, 0.25), 0.25);
        assert_eq!(over_budget(0.5, 0.0, 0.25, 0.25), -0.25);
        // the policy spends 0.2, 0, 0.2, 0 against a budget of 0.1 a sample: nothing over
        let (spent, budget) = ([0.2, 0.0, 0.2, 0.0], [0.1; 4]);
        let run = |spent: &[f64], budget: &[f64]| {
            let (mut s, mut b, mut over) = (0.0, 0.0, 0.0);
            for (x, y) in spent.iter().zip(budget) {
                over += over_budget(s, *x, b, *y);
                (s, b) = (s + x, b + y);
            }
            over
        };
        assert!(run(&spent, &budget).abs() < 1e-12);
        assert!((run(&[0.2, 0.1, 0.2, 0.1], &budget) - 0.2).abs() < 1e-12);
        assert!((run(&[0.0, 0.0, 0.0, 0.5], &budget) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn the_unrun_cost_bounds_what_the_samples_could_cost() {
        let c = EnvConfig::default();
        let worst_terms = -(6.0 * c.channel_weight * TERM_CLIP);
        let none = IndexTerms::default();
        assert!(
            (unrun_cost(&c, 6, 1.0, 100.0, &none) - (worst_terms - c.effort_weight)).abs() < 1e-12
        );
        let p = EnvConfig {
            task: Task::Protect,
            ..c
        };
        let half = IndexTerms { index: 0.5, ..none };
        let want = -(p.injury_weight * (TERM_CAP - 0.5) + 10.0 * p.effort_weight);
        assert!((unrun_cost(&p, 0, 10.0, 100.0, &half) - want).abs() < 1e-12);
        // with λ, the unrun samples at full effort: λ × their share of the episode
        let l = EnvConfig {
            effort_lambda: 2.0,
            ..p.clone()
        };
        let want = want - l.injury_weight * 2.0 * 10.0 / 100.0;
        assert!((unrun_cost(&l, 0, 10.0, 100.0, &half) - want).abs() < 1e-12);
    }

    /// The protect terms pay each index term's growth, a fifth of w each: summed over an
    /// episode they give −w × the index.
    #[test]
    fn protect_terms_pay_the_growth_of_the_index() {
        let paid = IndexTerms {
            nij: 0.2,
            ..IndexTerms::default()
        };
        let now = IndexTerms {
            nij: 0.5,
            ligament: 0.25,
            ..IndexTerms::default()
        };
        let t = protect_terms(&now, &paid, 2.0);
        assert!((t[0] + 2.0 * 0.3 / 5.0).abs() < 1e-12 && (t[3] + 2.0 * 0.25 / 5.0).abs() < 1e-12);
        assert_eq!([t[1], t[2], t[4]], [0.0; 3]);
    }
}
