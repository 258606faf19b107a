//! What a scenario is: a load direction, the prescribed T1 motion, and the reference response
//! it is rated against, with the one error every loader reports.

use crate::motion::{delay_samples, MotionSamples, PrescribedMotion};
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError(pub String);

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ScenarioError {}

/// Direction the sled accelerates the occupant's T1 (selects muscles for direction-aware recipes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadDirection {
    /// Frontal impact: T1 decelerates (−x), the head flexes.
    Frontal,
    /// Rear impact: T1 accelerates forward (+x), the head extends.
    Rear,
    /// Lateral impact: T1 accelerates to the left (+y), the head bends to the right.
    Lateral,
    /// Oblique impact at 45° between frontal and lateral: T1 decelerates (−x) and accelerates
    /// to the left (+y) equally; the head flexes and bends to the right.
    Oblique,
}

impl LoadDirection {
    /// The sector a principal direction of force falls in: frontal within 22.5° of 0°, oblique
    /// within 22.5° of ±45°, lateral from 67.5° to 135° off the front, rear beyond (within 45°
    /// of 180°). Either side of the sagittal plane falls in the same sector.
    pub fn of_pdof(pdof_deg: f64) -> LoadDirection {
        let off_front = wrap_deg(pdof_deg).abs();
        if off_front < 22.5 {
            LoadDirection::Frontal
        } else if off_front <= 67.5 {
            LoadDirection::Oblique
        } else if off_front <= 135.0 {
            LoadDirection::Lateral
        } else {
            LoadDirection::Rear
        }
    }

    /// The principal direction of force (deg) of this load's own cases: 0 frontal, 45 oblique,
    /// 90 lateral (T1 pushed to +y), 180 rear.
    pub fn nominal_pdof_deg(self) -> f64 {
        match self {
            LoadDirection::Frontal => 0.0,
            LoadDirection::Oblique => 45.0,
            LoadDirection::Lateral => 90.0,
            LoadDirection::Rear => 180.0,
        }
    }
}

/// An angle (deg) in (−180, 180].
pub fn wrap_deg(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w > 180.0 {
        w - 360.0
    } else {
        w
    }
}

/// The unit horizontal direction (lab x, y) in which T1 is pushed by an impact whose principal
/// direction of force is `pdof_deg`: measured clockwise from straight ahead seen from above
/// (SAE J224), so 0° decelerates T1 (−x), 90° pushes it to the left (+y, a struck right side)
/// and 180° forward (+x).
pub fn pdof_push_direction(pdof_deg: f64) -> [f64; 2] {
    let (s, c) = pdof_deg.to_radians().sin_cos();
    [-c, s]
}

/// The principal direction of force (deg, in [0, 360)) of a T1 push along lab (x, y).
pub fn pdof_of_push(x: f64, y: f64) -> f64 {
    y.atan2(-x).to_degrees().rem_euclid(360.0)
}

/// The part of the record each channel is rated on (ISO/TS 18571 leaves the interval to the
/// user of the standard).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RatingWindow {
    /// From 0 to the end of the record.
    #[default]
    WholeRecord,
    /// From 0 to this multiple of the time of the channel's peak magnitude in the reference:
    /// the SAFER HBM validation catalogue rates the Kang cases to 1.2 × that time.
    ToPeakTime(f64),
}

/// Measured head response, uniformly sampled from t = 0, channel names with units.
#[derive(Debug, Clone)]
pub struct ReferenceResponse {
    pub step_s: f64,
    pub channels: Vec<(String, Vec<f64>)>,
    /// Standard deviation across subjects per channel (the corridor is mean ± 1 SD); a single
    /// NBDL volunteer carries the SD of the five; empty where no group exists.
    pub corridor_sd: Vec<(String, Vec<f64>)>,
    /// The channels a record of this kind carries (the six NBDL head channels, or a PMHS
    /// case's own); those not in `channels` are the ones it lacks.
    pub expected: Vec<String>,
    /// The part of each channel that is rated.
    pub window: RatingWindow,
}

impl ReferenceResponse {
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The expected channels this reference lacks (left out of the record), in column order.
    pub fn lacking(&self) -> Vec<&str> {
        self.expected
            .iter()
            .map(String::as_str)
            .filter(|c| self.channel(c).is_none())
            .collect()
    }

    /// The end of the rated part of channel `name` (s), or None to rate it to the end.
    pub fn rated_until_s(&self, name: &str) -> Option<f64> {
        let RatingWindow::ToPeakTime(factor) = self.window else {
            return None;
        };
        let values = self.channel(name)?;
        let peak = (0..values.len()).fold(0, |best, i| {
            if values[i].abs() > values[best].abs() {
                i
            } else {
                best
            }
        });
        Some(factor * peak as f64 * self.step_s)
    }

    /// The corridor half-width (SD) of channel `name`, where the reference has one.
    pub fn sd(&self, name: &str) -> Option<&[f64]> {
        self.corridor_sd
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

impl ReferenceResponse {
    /// The response of a pulse that starts `delay_s` later (see [`MotionSamples::delayed`]).
    pub fn delayed(&self, delay_s: f64) -> Self {
        let d = |c: &[(String, Vec<f64>)]| {
            c.iter()
                .map(|(n, v)| (n.clone(), delay_samples(v, self.step_s, delay_s)))
                .collect()
        };
        ReferenceResponse {
            step_s: self.step_s,
            channels: d(&self.channels),
            corridor_sd: d(&self.corridor_sd),
            expected: self.expected.clone(),
            window: self.window,
        }
    }

    /// Every channel and its SD multiplied by `factor`: the linear scaling of a response with
    /// the pulse amplitude (a crude reference; real necks do not scale linearly).
    pub fn scaled(&self, factor: f64) -> Self {
        let s = |c: &[(String, Vec<f64>)]| {
            c.iter()
                .map(|(n, v)| (n.clone(), v.iter().map(|x| x * factor).collect()))
                .collect()
        };
        ReferenceResponse {
            step_s: self.step_s,
            channels: s(&self.channels),
            corridor_sd: s(&self.corridor_sd),
            expected: self.expected.clone(),
            window: self.window,
        }
    }
}

#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// The sector of `pdof_deg` (selects plots and names the case's kind).
    pub load: LoadDirection,
    /// Principal direction of force (deg, clockwise from ahead, see [`pdof_push_direction`]):
    /// direction-aware recipes recruit the muscles that resist it.
    pub pdof_deg: f64,
    /// The samples the motion was built from (kept to check that T1 follows them).
    pub samples: MotionSamples,
    pub motion: PrescribedMotion,
    pub reference: Option<ReferenceResponse>,
}
