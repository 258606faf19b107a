//! The occupant who does not see the impact coming: no muscle can be excited before the
//! trunk has sensed the pulse and a reflex has had time to answer. The gate opens when T1's
//! acceleration first exceeds the literature's 0.5 g trigger, plus a reaction latency (the
//! MADYMO reflex step's 25 ms); until then every excitation is held at 0. Without the
//! gate a controller may brace before the pulse, which an aware occupant can do.

use super::recipes::TIME_TOLERANCE_S;
use crate::units::G_M_PER_S2;

/// T1 acceleration at which the pulse is sensed (g): the MADYMO reflex step's trigger.
pub const REACTION_TRIGGER_G: f64 = 0.5;
/// Longest reaction latency (ms): a voluntary reaction.
pub const MAX_REACTION_LATENCY_MS: f64 = 200.0;

#[derive(Debug, Clone)]
pub struct ReactionGate {
    latency_s: f64,
    triggered_s: Option<f64>,
}

impl ReactionGate {
    /// A gate opening `latency_ms` (in [0, 200]) after the trigger.
    pub fn new(latency_ms: f64) -> Self {
        ReactionGate {
            latency_s: latency_ms * 1e-3,
            triggered_s: None,
        }
    }

    /// Whether the muscles may be excited at `time_s`, T1's acceleration (m/s²) sensed then.
    pub fn open(&mut self, time_s: f64, t1_acceleration_m_per_s2: f64) -> bool {
        if self.triggered_s.is_none() && t1_acceleration_m_per_s2 > REACTION_TRIGGER_G * G_M_PER_S2
        {
            self.triggered_s = Some(time_s);
        }
        self.triggered_s
            .is_some_and(|t| time_s + TIME_TOLERANCE_S >= t + self.latency_s)
    }

    pub fn reset(&mut self) {
        self.triggered_s = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed until 25 ms after T1 first passes 0.5 g, then open for good.
    #[test]
    fn the_gate_opens_a_latency_after_the_trigger_and_stays_open() {
        let mut g = ReactionGate::new(25.0);
        let a = |g_: f64| g_ * G_M_PER_S2;
        let open: Vec<bool> = (0..60)
            .map(|ms| {
                let accel = if (10..20).contains(&ms) {
                    a(2.0)
                } else {
                    a(0.1)
                };
                g.open(ms as f64 * 1e-3, accel)
            })
            .collect();
        assert!(open[..35].iter().all(|&o| !o), "closed until 35 ms");
        assert!(
            open[35..].iter().all(|&o| o),
            "open from 35 ms, after the pulse too"
        );
        g.reset();
        assert!(!g.open(0.05, a(0.1)));
        assert!(
            ReactionGate::new(0.0).open(0.0, a(1.0)),
            "no latency: open at the trigger"
        );
    }
}
