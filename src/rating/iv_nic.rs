//! IV-NIC, the intervertebral neck injury criterion (Panjabi, Ivancic and co-workers): a
//! level's dynamic rotation in one direction over its physiological limit in that direction,
//! the rotation the intact spine's flexibility test reaches at 1.5 N·m
//! ([`crate::flexibility`]). Its injury thresholds were found on whole cadaveric cervical
//! spines with muscle force replication on a bench-top sled, as subfailure laxity in a
//! flexibility test after the run: a value past threshold flags risk, it proves no fault.

use crate::flexibility;
use crate::model::{Model, RotationLimits, ROTATION_DIRECTIONS};
use crate::responses::ResponseTable;
use serde::Serialize;
use std::collections::BTreeMap;

/// The threshold of a level and direction without a published value (the criterion's
/// frontal mean, Ivancic et al. 2005).
pub const UNPUBLISHED_THRESHOLD: f64 = 2.0;

/// An IV-NIC injury threshold: mean and 95 % confidence bounds, with its source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Threshold {
    pub mean: f64,
    /// 95 % confidence bounds; `None` where no value is published.
    pub bounds: Option<(f64, f64)>,
    pub source: &'static str,
}

/// The published thresholds, mean (95 % CI), by direction of [`ROTATION_DIRECTIONS`] and
/// level. The abstracts give the ends of each paper's range of levels; the levels between
/// are in the papers' tables, which were not at hand, so they take [`UNPUBLISHED_THRESHOLD`].
const PUBLISHED: [(&str, &str, f64, f64, f64, &str); 6] = [
    ("flexion", "C4_C5", 2.0, 1.2, 2.8, FRONTAL),
    ("flexion", "C6_C7", 2.3, 1.6, 3.0, FRONTAL),
    ("extension", "C5_C6", 1.5, 1.1, 1.9, REAR),
    ("extension", "C7_T1", 3.4, 2.4, 4.4, REAR),
    ("lateral", "C3_C4", 1.5, 0.6, 2.4, SIDE),
    ("lateral", "C7_T1", 4.0, 2.4, 5.7, SIDE),
];
const FRONTAL: &str = "Ivancic et al. 2005, Traffic Inj Prev 6:175 (frontal, 4-10 g)";
const REAR: &str = "Panjabi et al. 2005, J Biomech 38:1694 (rear, 3.5-8 g)";
const SIDE: &str = "Panjabi et al. 2005, Traffic Inj Prev 6:387 (side, 3.5-8 g)";
const UNPUBLISHED: &str = "unpublished here: 2.0, the frontal mean (Ivancic et al. 2005)";

/// The threshold of `level` (e.g. "C7_T1") in `direction` (a name of [`ROTATION_DIRECTIONS`];
/// both lateral directions take the side-impact value).
pub fn threshold(direction: &str, level: &str) -> Threshold {
    PUBLISHED
        .iter()
        .find(|(d, l, ..)| direction.starts_with(d) && *l == level)
        .map(|&(_, _, mean, low, high, source)| Threshold {
            mean,
            bounds: Some((low, high)),
            source,
        })
        .unwrap_or(Threshold {
            mean: UNPUBLISHED_THRESHOLD,
            bounds: None,
            source: UNPUBLISHED,
        })
}

/// IV-NIC of one sample: each direction's rotation (deg, the level's rotation vector
/// `[x, y, z]`) over its limit, 0 when turned the other way; in the order of
/// [`ROTATION_DIRECTIONS`].
pub fn iv_nic(rotation_deg: [f64; 3], limits: &RotationLimits) -> [f64; 6] {
    let limits = limits.values();
    std::array::from_fn(|k| {
        let (_, axis, sign) = ROTATION_DIRECTIONS[k];
        (sign * rotation_deg[axis]).max(0.0) / limits[k]
    })
}

/// One level's peak IV-NIC in each direction.
pub type LevelIvNic = BTreeMap<&'static str, f64>;

/// A level and direction whose peak IV-NIC passed its threshold's mean.
#[derive(Debug, Clone, Serialize)]
pub struct PastThreshold {
    pub level: String,
    pub direction: &'static str,
    pub iv_nic: f64,
    pub threshold: Threshold,
    /// Past the upper 95 % bound too, where one is published.
    pub past_upper_bound: bool,
}

/// The model's physiological limits per level (in the order of `model.levels`): its file's,
/// else its own flexibility test, run once per distinct model in a process.
pub fn limits(model: &Model) -> Result<Vec<RotationLimits>, String> {
    flexibility::limits_of(model)
        .map_err(|e| format!("the flexibility test for IV-NIC's limits failed: {e}"))
}

/// A run's IV-NIC: per level, the peak in each direction, and every level and direction whose
/// peak passed its threshold's mean.
pub fn run_peaks(
    model: &Model,
    limits: &[RotationLimits],
    table: &ResponseTable,
) -> (BTreeMap<String, LevelIvNic>, Vec<PastThreshold>) {
    let mut peaks = BTreeMap::new();
    let mut past = Vec::new();
    for (level, limits) in model.levels.iter().zip(limits) {
        let [x, y, z] = ["x", "y", "z"].map(|a| {
            table
                .column(&format!("level_{}_{a}_rot_deg", level.name))
                .expect("the recorder has every level's rotation")
        });
        let mut peak = [0.0f64; 6];
        for i in 0..x.len() {
            for (p, v) in peak.iter_mut().zip(iv_nic([x[i], y[i], z[i]], limits)) {
                *p = p.max(v);
            }
        }
        for (&(direction, ..), &v) in ROTATION_DIRECTIONS.iter().zip(&peak) {
            let threshold = threshold(direction, &level.name);
            if v > threshold.mean {
                past.push(PastThreshold {
                    level: level.name.clone(),
                    direction,
                    iv_nic: v,
                    threshold,
                    past_upper_bound: threshold.bounds.is_some_and(|(_, high)| v > high),
                });
            }
        }
        let named = ROTATION_DIRECTIONS.iter().map(|d| d.0).zip(peak).collect();
        peaks.insert(level.name.clone(), named);
    }
    (peaks, past)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published means and bounds come back by level and direction; the others are 2.0
    /// with no bounds; both lateral directions read the side-impact table.
    #[test]
    fn thresholds_are_the_cited_ones() {
        let t = threshold("flexion", "C6_C7");
        assert_eq!((t.mean, t.bounds), (2.3, Some((1.6, 3.0))));
        assert_eq!(threshold("extension", "C7_T1").mean, 3.4);
        assert_eq!(threshold("lateral_left", "C3_C4").bounds, Some((0.6, 2.4)));
        assert_eq!(threshold("lateral_right", "C7_T1").mean, 4.0);
        let u = threshold("axial_left", "C7_T1");
        assert_eq!((u.mean, u.bounds), (UNPUBLISHED_THRESHOLD, None));
        assert_eq!(threshold("flexion", "C7_T1").bounds, None);
    }

    /// A level flexed by twice its limit and bent right by half its limit reads 2 and 0.5,
    /// and 0 in every direction it is not turned.
    #[test]
    fn iv_nic_is_rotation_over_the_limit_in_the_same_direction() {
        let limits = RotationLimits::from_values([4.0, 3.0, 2.0, 2.5, 1.0, 1.5]);
        let v = iv_nic([1.0, 8.0, -0.75], &limits);
        assert_eq!(v, [2.0, 0.0, 0.5, 0.0, 0.0, 0.5]);
    }
}
