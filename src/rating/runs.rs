//! Simulate-and-rate runs: one (the `neckgym rate` command) or many in parallel (sweeps).

use std::collections::HashMap;

use rayon::prelude::*;

use super::report::{rate_run, RunRating};
use crate::controller::{self, Controller};
use crate::model::Model;
use crate::scenario::{RatingWindow, Scenario};
use crate::simulate::{simulate, RunOptions};

/// Simulate `controller` on `scenario` and rate the run; a run that fails (goes non-finite)
/// is an error naming the failure.
pub fn simulate_and_rate(
    model: &Model,
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &RunOptions,
) -> Result<RunRating, String> {
    let outcome = simulate(model, scenario, controller, options)?;
    if let Some(e) = outcome.error {
        return Err(format!("{e}: nothing rated"));
    }
    if options.whole_record {
        let mut whole = scenario.clone();
        if let Some(reference) = whole.reference.as_mut() {
            reference.window = RatingWindow::WholeRecord;
        }
        return rate_run(model, &whole, &controller.spec(), &outcome.table);
    }
    rate_run(model, scenario, &controller.spec(), &outcome.table)
}

/// One run to rate: a scenario (name or CSV path) and a controller spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RatingJob {
    pub scenario: String,
    pub controller: String,
}

/// Rate every job, in parallel on rayon's current pool, results in job order. Every spec is
/// checked before anything runs (an unknown scenario or bad controller is an `Err` naming the
/// job); a run that fails is its own `Err` and does not stop the others. Runs share nothing,
/// so the ratings do not depend on the thread count.
pub fn rate_all(
    model: &Model,
    jobs: &[RatingJob],
    options: &RunOptions,
) -> Result<Vec<Result<RunRating, String>>, String> {
    let mut scenarios: HashMap<&str, Scenario> = HashMap::new();
    for (i, job) in jobs.iter().enumerate() {
        if !scenarios.contains_key(job.scenario.as_str()) {
            let s = Scenario::load(&job.scenario).map_err(|e| format!("job {i}: {e}"))?;
            scenarios.insert(&job.scenario, s);
        }
        controller::parse(&job.controller).map_err(|e| format!("job {i}: {e}"))?;
        let available_s = scenarios[job.scenario.as_str()].duration_s();
        if let Some(d) = options.duration_s.filter(|&d| d > available_s + 1e-9) {
            return Err(format!(
                "job {i}: duration_ms {} is longer than scenario {}'s {:.1} ms",
                d * 1e3,
                job.scenario,
                available_s * 1e3
            ));
        }
    }
    Ok(jobs
        .par_iter()
        .map(|job| {
            let mut controller = controller::parse(&job.controller).map_err(|e| e.to_string())?;
            simulate_and_rate(
                model,
                &scenarios[job.scenario.as_str()],
                controller.as_mut(),
                options,
            )
        })
        .collect())
}
