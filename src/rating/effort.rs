//! Muscular effort, the cost the motor-control literature sets against the task: the sum of
//! squared activations (Crowninshield & Brand 1981), here of the neural excitations a
//! controller sets, over muscles and time.

use crate::model::Model;
use crate::responses::ResponseTable;
use serde::Serialize;

/// A run's effort: the mean of u² over muscles and samples, and its integral over time.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Effort {
    /// Mean over muscles and samples of the excitation squared (0 passive, 1 every muscle full).
    pub mean_u2: f64,
    /// Integral over the run of the muscles' mean u² (s).
    pub integral_u2_s: f64,
}

/// The effort of a recorded run (its `muscle_*_excitation` columns).
pub fn run_effort(model: &Model, table: &ResponseTable) -> Result<Effort, String> {
    let columns = model
        .muscles
        .iter()
        .map(|m| {
            let name = format!("muscle_{}_excitation", m.name);
            table
                .column_index(&name)
                .ok_or_else(|| format!("the responses lack {name}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let per_sample: Vec<f64> = table
        .rows()
        .map(|row| {
            columns.iter().map(|&c| row[c] * row[c]).sum::<f64>() / columns.len().max(1) as f64
        })
        .collect();
    let time = table
        .column("time_ms")
        .ok_or("the responses lack time_ms")?;
    let step_s = if time.len() > 1 {
        (time[1] - time[0]) * 1e-3
    } else {
        0.0
    };
    Ok(Effort {
        mean_u2: per_sample.iter().sum::<f64>() / per_sample.len().max(1) as f64,
        integral_u2_s: per_sample
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]) * step_s)
            .sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller;
    use crate::scenario::Scenario;
    use crate::simulate::{simulate, RunOptions};

    fn effort_of(spec: &str) -> Effort {
        let model = Model::default_model();
        let scenario = Scenario::load("nbdl-15g-frontal").unwrap();
        let mut c = controller::parse(spec).unwrap();
        let table = simulate(&model, &scenario, c.as_mut(), &RunOptions::default())
            .unwrap()
            .table;
        run_effort(&model, &table).unwrap()
    }

    /// Passive costs nothing; every muscle at full excitation from the start costs 1 per
    /// sample, so the integral is the run's duration; half excitation costs a quarter.
    #[test]
    fn effort_is_the_mean_square_excitation_and_its_time_integral() {
        assert_eq!(effort_of("passive").mean_u2, 0.0);
        let full = effort_of("fixed-onset:level=1,onset_ms=0");
        assert!((full.mean_u2 - 1.0).abs() < 1e-12, "{full:?}");
        let duration_s = Scenario::load("nbdl-15g-frontal").unwrap().duration_s();
        assert!((full.integral_u2_s - duration_s).abs() < 1e-9, "{full:?}");
        let half = effort_of("fixed-onset:level=0.5,onset_ms=0");
        assert!((half.mean_u2 - 0.25).abs() < 1e-12, "{half:?}");
    }
}
