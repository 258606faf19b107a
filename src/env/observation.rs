//! What a nervous system could know: vestibular, proprioceptive and trunk signals (delayed),
//! and the muscles' own active states (an efference copy, current). Every entry is scaled to
//! O(1) by a constant named here.

use crate::data::Data;
use crate::model::{Model, T1};
use crate::motion::T1State;
use crate::units::G_M_PER_S2;
use nalgebra::Vector3;
use std::collections::VecDeque;

/// Head angular velocity scale (rad/s): NBDL 15 g heads peak near 25–30 rad/s.
pub const ANGULAR_VELOCITY_SCALE_RAD_PER_S: f64 = 20.0;
/// Specific-force scale for head and T1 (m/s²): 10 g.
pub const SPECIFIC_FORCE_SCALE_M_PER_S2: f64 = 10.0 * G_M_PER_S2;

/// Every observation entry is clipped to ±this (normalised units): far beyond any survivable
/// state (a head spinning at the divergence limit of 2000 rad/s reads 100), so only a
/// diverging simulation ever meets it, and the observation space can be bounded.
pub const OBSERVATION_LIMIT: f32 = 100.0;

/// Sensed entries before the per-muscle ones: head ω (3), head specific force (3), T1 specific force (3).
const BODY_SIGNALS: usize = 9;

/// Names of the observation entries, in order.
pub fn names(model: &Model, observe_time: bool, observe_pulse: bool) -> Vec<String> {
    let mut n: Vec<String> = Vec::new();
    for a in ["x", "y", "z"] {
        n.push(format!("head_angular_velocity_{a}"));
    }
    for a in ["x", "y", "z"] {
        n.push(format!("head_specific_force_{a}"));
    }
    for a in ["x", "y", "z"] {
        n.push(format!("t1_specific_force_{a}"));
    }
    for kind in ["length", "velocity", "force", "activation"] {
        n.extend(model.muscles.iter().map(|m| format!("{kind}_{}", m.name)));
    }
    if observe_time {
        n.push("time_fraction".into());
    }
    if observe_pulse {
        n.extend(PULSE_NAMES.map(String::from));
    }
    n
}

/// Length of the delayed (sensory) part of the observation.
pub fn sensory_len(model: &Model) -> usize {
    BODY_SIGNALS + 3 * model.muscles.len()
}

/// Index of T1's specific force (x, y, z) in the sensory vector.
const T1_SPECIFIC_FORCE: std::ops::Range<usize> = 6..9;

/// The pulse memory's entries.
pub const PULSE_NAMES: [&str; 4] = [
    "pulse_time",
    "pulse_peak_t1_specific_force",
    "pulse_direction_x",
    "pulse_direction_y",
];
/// Change of T1's specific force from rest that marks the pulse's start: 0.5 g, the recipes'
/// trigger (the MADYMO reflex step's).
const PULSE_THRESHOLD: f32 = (0.5 * G_M_PER_S2 / SPECIFIC_FORCE_SCALE_M_PER_S2) as f32;
/// Time scale of `pulse_time` (s): the 100 ms over which an NBDL pulse rises and falls.
pub const PULSE_TIME_SCALE_S: f64 = 0.1;

/// A sensory memory of the pulse, built from the delayed T1 signal the observation carries:
/// how long ago its specific force first changed by 0.5 g from rest, the largest change so far
/// (the severity), and the horizontal direction of that largest change in T1's axes (a unit
/// vector: (1, 0) pushed forward, a rear impact; (0, 1) pushed to the left; 0 before the
/// onset). A feed-forward policy cannot otherwise know these once the pulse has passed; a
/// recurrent one could learn them.
#[derive(Debug, Clone, Default)]
pub struct PulseMemory {
    rest: [f32; 3],
    onset_step: Option<u64>,
    peak: f32,
    direction: [f32; 2],
}

impl PulseMemory {
    /// Start from the resting signals (the first delayed sample of an episode).
    pub fn start(&mut self, delayed: &[f32]) {
        self.rest.copy_from_slice(&delayed[T1_SPECIFIC_FORCE]);
        self.onset_step = None;
        self.peak = 0.0;
        self.direction = [0.0; 2];
    }

    /// Take in the delayed signals of control step `step`; write the four entries, the time
    /// since the onset over `PULSE_TIME_SCALE_S` (0 before it), the peak change (over 10 g)
    /// and its horizontal direction.
    pub fn update(&mut self, delayed: &[f32], step: u64, control_interval_s: f64, out: &mut [f32]) {
        let t1 = &delayed[T1_SPECIFIC_FORCE];
        let d: [f32; 3] = std::array::from_fn(|i| t1[i] - self.rest[i]);
        let change = d.iter().map(|x| x * x).sum::<f32>().sqrt();
        if self.onset_step.is_none() && change > PULSE_THRESHOLD {
            self.onset_step = Some(step);
        }
        if change > self.peak {
            self.peak = change;
            let horizontal = d[0].hypot(d[1]);
            if self.onset_step.is_some() && horizontal > 0.0 {
                self.direction = [d[0] / horizontal, d[1] / horizontal];
            }
        }
        let since = self
            .onset_step
            .map_or(0.0, |s| (step - s) as f64 * control_interval_s);
        out[0] = ((since / PULSE_TIME_SCALE_S) as f32).min(OBSERVATION_LIMIT);
        out[1] = self.peak.min(OBSERVATION_LIMIT);
        out[2..4].copy_from_slice(&self.direction);
    }
}

/// The sensory signals now, normalised: head ω and specific force in the head frame, T1
/// specific force in the T1 frame (what otoliths and trunk receptors feel: a − g), muscle
/// CE length over its optimum minus 1, lengthening velocity over the maximum, force over Fmax.
pub fn sense(
    model: &Model,
    data: &Data,
    t1: &T1State,
    gravity_m_per_s2: &Vector3<f64>,
    out: &mut Vec<f32>,
) {
    out.clear();
    let head = model.landmarks.head;
    let r_head_t = data.kin.rotation(head).transpose();
    let omega = r_head_t * data.kin.angular_velocity(head) / ANGULAR_VELOCITY_SCALE_RAD_PER_S;
    let head_f = r_head_t * (data.acceleration_m_per_s2[head] - gravity_m_per_s2)
        / SPECIFIC_FORCE_SCALE_M_PER_S2;
    let t1_f = data.kin.rotation(T1).transpose() * (t1.acceleration_m_per_s2 - gravity_m_per_s2)
        / SPECIFIC_FORCE_SCALE_M_PER_S2;
    let clip = |x: f64| (x as f32).clamp(-OBSERVATION_LIMIT, OBSERVATION_LIMIT);
    for v in [omega, head_f, t1_f] {
        out.extend(v.iter().map(|&x| clip(x)));
    }
    let pairs = || model.muscles.iter().zip(&data.muscles);
    out.extend(pairs().map(|(m, s)| clip(m.relative_length(s.length_m) - 1.0)));
    out.extend(pairs().map(|(m, s)| clip(s.lengthening_velocity_m_per_s / m.max_velocity_m_per_s)));
    out.extend(pairs().map(|(m, s)| clip(s.force_n / m.max_isometric_force_n)));
}

/// A fixed-delay line of sensory vectors at the control rate.
#[derive(Debug, Clone, Default)]
pub struct DelayLine {
    samples: VecDeque<Vec<f32>>,
}

impl DelayLine {
    /// Fill with `delay_steps + 1` copies of the current signals (the body was at rest before).
    pub fn fill(&mut self, current: &[f32], delay_steps: usize) {
        self.samples.clear();
        self.samples
            .extend(std::iter::repeat_n(current.to_vec(), delay_steps + 1));
    }

    /// Push the newest signals; returns the ones sensed `delay_steps` control steps ago.
    pub fn push(&mut self, current: &[f32]) -> &[f32] {
        let mut oldest = self.samples.pop_front().expect("filled delay line");
        oldest.clear();
        oldest.extend_from_slice(current);
        self.samples.push_back(oldest);
        self.samples.front().expect("filled delay line")
    }

    pub fn oldest(&self) -> &[f32] {
        self.samples.front().expect("filled delay line")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sensory vector at rest (1 g along z, as with gravity) plus `change_g` along x.
    fn delayed(change_g: f32) -> Vec<f32> {
        let g = (G_M_PER_S2 / SPECIFIC_FORCE_SCALE_M_PER_S2) as f32;
        let mut v = vec![0.0; BODY_SIGNALS];
        v[8] = g;
        v[6] = change_g * g;
        v
    }

    #[test]
    fn the_pulse_memory_times_the_onset_from_rest_and_keeps_the_peak() {
        let mut memory = PulseMemory::default();
        let mut out = [0.0; 4];
        memory.start(&delayed(0.0));
        // resting 1 g (gravity) is not a pulse; 0.4 g is below the trigger
        for (step, change) in [(0, 0.0), (1, 0.4)] {
            memory.update(&delayed(change), step, 0.01, &mut out);
            assert_eq!(out[0], 0.0, "step {step}");
        }
        memory.update(&delayed(0.6), 2, 0.01, &mut out);
        assert_eq!(out[0], 0.0, "the onset step itself");
        memory.update(&delayed(12.0), 7, 0.01, &mut out);
        assert!(
            (out[0] - 0.5).abs() < 1e-6,
            "50 ms after the onset over 0.1 s: {}",
            out[0]
        );
        assert!((out[1] - 1.2).abs() < 1e-6, "12 g over 10 g: {}", out[1]);
        assert_eq!(out[2..], [1.0, 0.0], "pushed along +x");
        let mut side = delayed(3.0);
        side[7] = -20.0;
        memory.update(&side, 8, 0.01, &mut out);
        assert!(out[1] > 1.2, "a new peak: {}", out[1]);
        assert!(
            out[3] < -0.99 && out[2] > 0.0,
            "the new peak points to −y: {:?}",
            &out[2..]
        );
        memory.update(&delayed(3.0), 9, 0.01, &mut out);
        assert!(out[3] < -0.99, "the peak's direction is kept");
        memory.start(&delayed(0.0));
        memory.update(&delayed(0.0), 0, 0.01, &mut out);
        assert_eq!(out, [0.0; 4], "a new episode forgets");
    }
}
