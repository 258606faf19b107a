//! The one way a step fails: the state left the physically meaningful space.

use std::fmt;

/// The simulation left the physically meaningful state space.
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    pub time_s: f64,
    pub body: String,
    pub problem: String,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "simulation stopped at t = {:.2} ms: body {} {}",
            self.time_s * 1e3,
            self.body,
            self.problem
        )
    }
}

impl std::error::Error for SimError {}
