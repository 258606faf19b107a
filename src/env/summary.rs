//! The episode's summary at its end: its ISO/TS 18571 rating and injury criteria, with how
//! the episode ran, as JSON.

use super::episode::EpisodeSpec;
use crate::rating::RunRating;

/// The rating (or why there is none), the control steps taken, the failure that ended the
/// episode if any, and the episode's spec, as one JSON object.
pub(super) fn episode_summary(
    rating: Result<RunRating, String>,
    steps: u64,
    failure: Option<&str>,
    spec: &EpisodeSpec,
) -> String {
    let mut value = match rating {
        Ok(r) => serde_json::to_value(&r).expect("rating serialises"),
        Err(e) => serde_json::json!({ "note": e }),
    };
    value["steps"] = steps.into();
    value["failure"] = failure.into();
    value["episode"] = serde_json::to_value(spec).expect("spec serialises");
    value.to_string()
}
