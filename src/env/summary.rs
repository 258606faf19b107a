//! The episode's summary at its end: its ISO/TS 18571 rating and injury criteria, with how
//! the episode ran, as JSON.

use super::episode::EpisodeSpec;
use crate::rating::RunRating;

/// The rating (or why there is none), the control steps taken, the failure that ended the
/// episode if any and the episode's spec, as one JSON object; in the protect task or under a
/// budget, the effort also gives `over_budget`, the run's effort above its budget (mean u²).
pub(super) fn episode_summary(
    rating: Result<RunRating, String>,
    steps: u64,
    failure: Option<&str>,
    spec: &EpisodeSpec,
    effort_over_budget: Option<f64>,
) -> String {
    let mut value = match rating {
        Ok(r) => serde_json::to_value(&r).expect("rating serialises"),
        Err(e) => serde_json::json!({ "note": e }),
    };
    value["steps"] = steps.into();
    value["failure"] = failure.into();
    value["episode"] = serde_json::to_value(spec).expect("spec serialises");
    if let Some(over) = effort_over_budget {
        value["effort"]["over_budget"] = over.into();
    }
    value.to_string()
}
