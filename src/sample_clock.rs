//! The clock of every run, the CLI's and the env's alike: responses are sampled, and
//! controllers act, every sample interval; between two samples the physics takes a whole number
//! of steps, and only the sample's own state is evaluated for reading.

use crate::data::Data;
use crate::model::Model;
use crate::motion::{PrescribedMotion, T1State};
use crate::step::{self, SimError};

/// Physics steps per response sample, checked once against the model's timestep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleClock {
    steps_per_sample: u64,
}

impl SampleClock {
    /// A clock that samples every `sample_interval_s` (s); refused unless the model's timestep
    /// divides it.
    pub fn new(model: &Model, sample_interval_s: f64) -> Result<Self, String> {
        let dt = model.timestep_s;
        let per_sample = (sample_interval_s / dt).round();
        if per_sample < 1.0 || (per_sample * dt - sample_interval_s).abs() > 1e-9 {
            return Err(format!(
                "the model timestep ({} ms) must divide the {} ms response sample interval",
                dt * 1e3,
                sample_interval_s * 1e3
            ));
        }
        Ok(SampleClock {
            steps_per_sample: per_sample as u64,
        })
    }

    /// The first sample: the state at `data.time_s` evaluated, T1 placed.
    pub fn first_sample(
        &self,
        model: &Model,
        motion: &PrescribedMotion,
        data: &mut Data,
    ) -> T1State {
        step::start_and_evaluate(model, motion, data)
    }

    /// From one sample to the next: every physics step between them, and the new sample's
    /// state evaluated. Stops at the first step that fails.
    pub fn next_sample(
        &self,
        model: &Model,
        motion: &PrescribedMotion,
        data: &mut Data,
    ) -> Result<T1State, SimError> {
        for _ in 1..self.steps_per_sample {
            step::advance(model, motion, data)?;
            step::start(model, motion, data);
        }
        step::advance(model, motion, data)?;
        Ok(step::start_and_evaluate(model, motion, data))
    }
}
