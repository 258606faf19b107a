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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn a_clock_whose_interval_the_timestep_does_not_divide_is_refused_by_name() {
        let model = Model::default_model(); // 0.5 ms
        assert_eq!(SampleClock::new(&model, 1e-3).unwrap().steps_per_sample, 2);
        for interval_s in [0.75e-3, 0.25e-3, 0.0] {
            let e = SampleClock::new(&model, interval_s).unwrap_err();
            assert!(e.contains("must divide"), "{interval_s}: {e}");
        }
    }

    #[test]
    fn a_sample_is_its_whole_steps_then_the_evaluated_state_bit_for_bit() {
        // the clock is the step's own sequence: advance, start, advance, evaluate
        let model = Model::default_model();
        let motion = &Scenario::by_name("nbdl-15g-frontal").unwrap().motion;
        let clock = SampleClock::new(&model, 1e-3).unwrap();
        let (mut by_clock, mut by_hand) = (Data::new(&model), Data::new(&model));
        clock.first_sample(&model, motion, &mut by_clock);
        step::start_and_evaluate(&model, motion, &mut by_hand);
        for sample in 1..=120 {
            let t1 = clock.next_sample(&model, motion, &mut by_clock).unwrap();
            step::advance(&model, motion, &mut by_hand).unwrap();
            step::start(&model, motion, &mut by_hand);
            step::advance(&model, motion, &mut by_hand).unwrap();
            let t1_by_hand = step::start_and_evaluate(&model, motion, &mut by_hand);
            assert_eq!(by_clock.time_s, sample as f64 * 1e-3);
            assert_eq!(t1.displacement_m, t1_by_hand.displacement_m);
            assert_eq!(by_clock.kin.com_m, by_hand.kin.com_m, "at sample {sample}");
            assert_eq!(
                by_clock.forces.muscle.wrenches,
                by_hand.forces.muscle.wrenches
            );
        }
    }
}
