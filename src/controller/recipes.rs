//! The fixed activation recipes of the literature and the trait they share with
//! every controller.

use super::sense::HeadSense;
use crate::model::Muscle;
use crate::motion::T1State;
use crate::scenario::pdof_push_direction;
use crate::units::G_M_PER_S2;

/// What a controller may sense when it decides (the RL observation is built separately).
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    pub time_s: f64,
    pub t1: &'a T1State,
    /// The impact's principal direction of force (deg, see [`pdof_push_direction`]).
    pub pdof_deg: f64,
    pub muscles: &'a [Muscle],
    /// The head's true rotation and rate, for the closed-loop controllers.
    pub head: HeadSense,
}

pub trait Controller: Send + Sync {
    /// The spec this controller was built from, with defaults filled in.
    fn spec(&self) -> String;
    /// Write one neural excitation in [0, 1] per muscle into `excitations`.
    fn excitations(&mut self, input: &ControlInput, excitations: &mut [f64]);
    /// Forget everything sensed so far (a new run starts).
    fn reset(&mut self) {}
}

/// Times are sums of steps: a switch due at t fires at t even if rounding puts "now" a hair early.
pub(super) const TIME_TOLERANCE_S: f64 = 1e-9;

/// No muscle activity: the passive neck (muscles still carry their passive force).
#[derive(Debug, Clone, Default)]
pub struct Passive;

impl Controller for Passive {
    fn spec(&self) -> String {
        "passive".into()
    }

    fn excitations(&mut self, _input: &ControlInput, excitations: &mut [f64]) {
        excitations.fill(0.0);
    }
}

/// Below this share of the push along an axis, that axis's muscles are not recruited:
/// sin 22.5°, so a push within 22.5° of the front recruits the extensors alone, as a frontal
/// case's does (the sectors of [`crate::scenario::LoadDirection::of_pdof`]).
const RECRUITING_SHARE: f64 = 0.382_683_432_365_089_8;

/// The muscles that resist the head's motion for an impact from principal direction of force
/// `pdof_deg`: the extensors when T1 is pushed back (frontal), the flexors when it is pushed
/// forward (rear), and the muscles that bend the head toward the side T1 is pushed to
/// (lateral); in an oblique impact those of either component.
pub fn resisting(muscle: &Muscle, pdof_deg: f64) -> bool {
    let [forward, left] = pdof_push_direction(pdof_deg);
    let arm = &muscle.moment_arm_m;
    // T1 pushed back, the head flexes: the extensors (arm.y < 0) resist; and so on
    (forward < -RECRUITING_SHARE && arm.y < 0.0)
        || (forward > RECRUITING_SHARE && arm.y > 0.0)
        || (left > RECRUITING_SHARE && arm.x < 0.0)
        || (left < -RECRUITING_SHARE && arm.x > 0.0)
}

/// Reflex step (MADYMO curved-muscle study): once the T1 acceleration exceeds `threshold_g`,
/// after `delay_ms` the resisting muscles (all of them with `all=1`) step to `level`.
#[derive(Debug, Clone)]
pub struct ReflexStep {
    pub level: f64,
    pub delay_ms: f64,
    pub threshold_g: f64,
    pub all: bool,
    pub(super) triggered_s: Option<f64>,
}

impl Controller for ReflexStep {
    fn spec(&self) -> String {
        format!(
            "reflex-step:level={},delay_ms={},threshold_g={},all={}",
            self.level, self.delay_ms, self.threshold_g, self.all as u8
        )
    }

    fn excitations(&mut self, input: &ControlInput, excitations: &mut [f64]) {
        if self.triggered_s.is_none()
            && input.t1.acceleration_m_per_s2.norm() > self.threshold_g * G_M_PER_S2
        {
            self.triggered_s = Some(input.time_s);
        }
        let on = self
            .triggered_s
            .is_some_and(|t| input.time_s + TIME_TOLERANCE_S >= t + self.delay_ms * 1e-3);
        for (u, m) in excitations.iter_mut().zip(input.muscles) {
            *u = if on && (self.all || resisting(m, input.pdof_deg)) {
                self.level
            } else {
                0.0
            };
        }
    }

    fn reset(&mut self) {
        self.triggered_s = None;
    }
}

/// A time course of u for all muscles: 0 before `onset_ms`, ramping linearly to `level` at
/// `peak_ms`, held until `end_ms`, then 0.
#[derive(Debug, Clone)]
pub struct Schedule {
    pub(super) name: &'static str,
    pub level: f64,
    pub onset_ms: f64,
    pub peak_ms: f64,
    pub end_ms: f64,
}

impl Schedule {
    fn at(&self, t_ms: f64) -> f64 {
        if t_ms < self.onset_ms || t_ms >= self.end_ms {
            0.0
        } else if t_ms < self.peak_ms {
            self.level * (t_ms - self.onset_ms) / (self.peak_ms - self.onset_ms)
        } else {
            self.level
        }
    }
}

impl Controller for Schedule {
    fn spec(&self) -> String {
        match self.name {
            "fixed-onset" => format!(
                "fixed-onset:level={},onset_ms={}",
                self.level, self.onset_ms
            ),
            "onset-and-hold" => format!(
                "onset-and-hold:level={},onset_ms={},hold_ms={}",
                self.level,
                self.onset_ms,
                self.end_ms - self.onset_ms
            ),
            _ => format!(
                "{}:level={},onset_ms={},peak_ms={},end_ms={}",
                self.name, self.level, self.onset_ms, self.peak_ms, self.end_ms
            ),
        }
    }

    fn excitations(&mut self, input: &ControlInput, excitations: &mut [f64]) {
        excitations.fill(self.at((input.time_s + TIME_TOLERANCE_S) * 1e3));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    /// At the four sectors' own directions the recruited muscles are those of the frontal,
    /// oblique, lateral and rear cases (extensors; extensors or left benders; left benders;
    /// flexors), and a push to the right (270°) recruits the mirror image of a push to the left.
    #[test]
    fn each_direction_recruits_the_muscles_that_resist_it() {
        let model = Model::default_model();
        let set =
            |pdof: f64| -> Vec<bool> { model.muscles.iter().map(|m| resisting(m, pdof)).collect() };
        let by =
            |f: &dyn Fn(&Muscle) -> bool| -> Vec<bool> { model.muscles.iter().map(f).collect() };
        assert_eq!(set(0.0), by(&|m| !m.is_flexor()));
        assert_eq!(set(180.0), by(&|m| m.is_flexor()));
        assert_eq!(set(90.0), by(&|m| m.moment_arm_m.x < 0.0));
        assert_eq!(set(45.0), by(&|m| !m.is_flexor() || m.moment_arm_m.x < 0.0));
        assert_eq!(set(20.0), set(0.0), "within 22.5° of the front: frontal");
        for (i, m) in model.muscles.iter().enumerate() {
            // its mirror: the other side's muscle with the arm mirrored in the sagittal plane
            let twin = model
                .muscles
                .iter()
                .position(|t| {
                    t.side != m.side
                        && (t.moment_arm_m.x + m.moment_arm_m.x).abs() < 1e-9
                        && (t.moment_arm_m.y - m.moment_arm_m.y).abs() < 1e-9
                })
                .unwrap_or_else(|| panic!("{} has no mirror twin", m.name));
            assert_eq!(set(270.0)[i], set(90.0)[twin], "{}", m.name);
            assert_eq!(set(315.0)[i], set(45.0)[twin], "{}", m.name);
        }
        assert!(set(90.0).iter().filter(|&&r| r).count() > 10);
    }
}
