//! Run a whole load case: step the physics, let the controller act every control
//! interval and record the responses every output sample.

use crate::controller::{ControlInput, Controller};
use crate::data::Data;
use crate::model::Model;
use crate::responses::{Recorder, ResponseTable};
use crate::scenario::Scenario;
use crate::step::{self, SimError, StepOptions};

#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Simulated duration (s); `None` runs the whole scenario.
    pub duration_s: Option<f64>,
    /// Interval between response samples and controller decisions (s).
    pub sample_interval_s: f64,
    pub step: StepOptions,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            duration_s: None,
            sample_interval_s: 1e-3,
            step: StepOptions::default(),
        }
    }
}

/// Responses recorded up to the end, or up to the step where the simulation failed.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub table: ResponseTable,
    pub error: Option<SimError>,
}

/// Check the options against the model and scenario; returns (steps per sample, samples).
fn plan(model: &Model, scenario: &Scenario, options: &RunOptions) -> Result<(u64, u64), String> {
    let dt = model.timestep_s;
    let per_sample = (options.sample_interval_s / dt).round();
    if per_sample < 1.0 || (per_sample * dt - options.sample_interval_s).abs() > 1e-9 {
        return Err(format!(
            "the sample interval {} ms must be a whole multiple of the model timestep {} ms",
            options.sample_interval_s * 1e3,
            dt * 1e3
        ));
    }
    let available = scenario.duration_s();
    let duration = options.duration_s.unwrap_or(available);
    if !(duration > 0.0 && duration <= available + 1e-9) {
        return Err(format!(
            "duration {:.1} ms must be positive and at most the scenario's {:.1} ms",
            duration * 1e3,
            available * 1e3
        ));
    }
    Ok((
        per_sample as u64,
        (duration / options.sample_interval_s + 1e-9).floor() as u64,
    ))
}

pub fn simulate(
    model: &Model,
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &RunOptions,
) -> Result<RunOutcome, String> {
    let (per_sample, samples) = plan(model, scenario, options)?;
    let mut data = Data::new(model);
    let mut recorder = Recorder::new(model);
    let mut excitations = vec![0.0; model.muscles.len()];
    controller.reset();
    for n in 0..=samples * per_sample {
        let sample = n % per_sample == 0;
        let t1 = if sample {
            step::forward(model, &scenario.motion, &options.step, &mut data)
        } else {
            step::prepare(model, &scenario.motion, &options.step, &mut data)
        };
        if sample {
            let input = ControlInput {
                time_s: data.time_s,
                t1: &t1,
                load: scenario.load,
                muscles: &model.muscles,
            };
            controller.excitations(&input, &mut excitations);
            data.set_excitations(&excitations);
            recorder.record(model, &t1, &data);
        }
        if n == samples * per_sample {
            break;
        }
        if let Err(e) = step::advance(model, &mut data) {
            return Ok(RunOutcome {
                table: recorder.table,
                error: Some(e),
            });
        }
    }
    Ok(RunOutcome {
        table: recorder.table,
        error: None,
    })
}
