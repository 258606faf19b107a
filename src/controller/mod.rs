//! Controllers set every muscle's neural excitation each control step. The fixed
//! activation recipes of the literature (brief §4) and the RL environment share this trait.
//!
//! Specs read `name` or `name:key=value,key=value`, e.g. `reflex-step:level=0.5,delay_ms=15`.
//! Recipes set the neural excitation u; the active state follows through the activation dynamics.

use crate::model::Muscle;
use crate::motion::T1State;
use crate::scenario::LoadDirection;
use crate::units::G_M_PER_S2;
use std::collections::BTreeMap;
use std::fmt;

pub mod scheduled;

/// What a controller may sense when it decides (the RL observation is built separately).
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    pub time_s: f64,
    pub t1: &'a T1State,
    pub load: LoadDirection,
    pub muscles: &'a [Muscle],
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
const TIME_TOLERANCE_S: f64 = 1e-9;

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

/// The muscles that resist the head's motion for a load direction: extensors in a frontal
/// impact, flexors in a rear impact, and in a lateral impact (T1 to the left, the head tilting
/// right) the muscles that bend to the left.
pub fn resisting(muscle: &Muscle, load: LoadDirection) -> bool {
    match load {
        LoadDirection::Frontal => !muscle.is_flexor(),
        LoadDirection::Rear => muscle.is_flexor(),
        LoadDirection::Lateral => muscle.moment_arm_m.x < 0.0,
    }
}

/// Reflex step (MADYMO curved-muscle study): once the T1 acceleration exceeds `threshold_g`,
/// after `delay_ms` the resisting muscles (all of them with `all=1`) step to `level`.
#[derive(Debug, Clone)]
pub struct ReflexStep {
    pub level: f64,
    pub delay_ms: f64,
    pub threshold_g: f64,
    pub all: bool,
    triggered_s: Option<f64>,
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
            *u = if on && (self.all || resisting(m, input.load)) {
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
    name: &'static str,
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

#[derive(Debug, Clone, PartialEq)]
pub struct ControllerError(pub String);

impl fmt::Display for ControllerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ControllerError {}

/// The controller names `parse` accepts, with their parameters and defaults.
pub const CONTROLLERS: [&str; 6] = [
    "passive",
    "reflex-step (level=1, delay_ms=25, threshold_g=0.5, all=0)",
    "fixed-onset (level=1, onset_ms=75)",
    "trigger-reflex-curve (level=1, onset_ms=70, peak_ms=95, end_ms=250)",
    "onset-and-hold (level=1, onset_ms=74, hold_ms=100)",
    "severity-scheduled (window_ms=30, threshold_g=0.5, then |recipe|bound_g|recipe|...: the recipe for the early T1 peak)",
];

/// Split `name:key=value,...` into the name and its parameters.
fn split_spec(spec: &str) -> Result<(&str, BTreeMap<String, f64>), ControllerError> {
    let (name, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let mut params = BTreeMap::new();
    for pair in rest.split(',').filter(|p| !p.trim().is_empty()) {
        let (k, v) = pair.split_once('=').ok_or_else(|| {
            ControllerError(format!(
                "controller \"{spec}\": parameter \"{pair}\" must read key=value"
            ))
        })?;
        let value: f64 = v.trim().parse().map_err(|_| {
            ControllerError(format!(
                "controller \"{spec}\": parameter {k} = \"{v}\" is not a number"
            ))
        })?;
        if !value.is_finite() {
            return Err(ControllerError(format!(
                "controller \"{spec}\": parameter {k} must be finite"
            )));
        }
        params.insert(k.trim().to_string(), value);
    }
    Ok((name.trim(), params))
}

/// Parameters of one controller: take each by name with its default, then reject leftovers.
struct Params<'a> {
    name: &'a str,
    values: BTreeMap<String, f64>,
}

impl Params<'_> {
    fn take(
        &mut self,
        key: &str,
        default: f64,
        range: std::ops::RangeInclusive<f64>,
    ) -> Result<f64, ControllerError> {
        let v = self.values.remove(key).unwrap_or(default);
        if range.contains(&v) {
            Ok(v)
        } else {
            Err(ControllerError(format!(
                "controller {}: {key} = {v} must lie in [{}, {}]",
                self.name,
                range.start(),
                range.end()
            )))
        }
    }

    fn finish(self) -> Result<(), ControllerError> {
        match self.values.keys().next() {
            None => Ok(()),
            Some(k) => Err(ControllerError(format!(
                "controller {} has no parameter \"{k}\"; see `neckgym simulate --help`",
                self.name
            ))),
        }
    }
}

/// Build a controller from its spec.
pub fn parse(spec: &str) -> Result<Box<dyn Controller>, ControllerError> {
    if spec.contains(scheduled::SEPARATOR) || spec.trim_start().starts_with(scheduled::NAME) {
        return scheduled::parse_scheduled(spec);
    }
    let (name, values) = split_spec(spec)?;
    let mut p = Params { name, values };
    const TIME_MS: std::ops::RangeInclusive<f64> = 0.0..=10_000.0;
    let controller: Box<dyn Controller> = match name {
        "passive" => Box::new(Passive),
        "reflex-step" => Box::new(ReflexStep {
            level: p.take("level", 1.0, 0.0..=1.0)?,
            delay_ms: p.take("delay_ms", 25.0, TIME_MS)?,
            threshold_g: p.take("threshold_g", 0.5, 0.0..=100.0)?,
            all: p.take("all", 0.0, 0.0..=1.0)? >= 0.5,
            triggered_s: None,
        }),
        "fixed-onset" => {
            let (level, onset_ms) = (
                p.take("level", 1.0, 0.0..=1.0)?,
                p.take("onset_ms", 75.0, TIME_MS)?,
            );
            Box::new(Schedule {
                name: "fixed-onset",
                level,
                onset_ms,
                peak_ms: onset_ms,
                end_ms: f64::INFINITY,
            })
        }
        "trigger-reflex-curve" => {
            let level = p.take("level", 1.0, 0.0..=1.0)?;
            let onset_ms = p.take("onset_ms", 70.0, TIME_MS)?;
            let peak_ms = p.take("peak_ms", 95.0, TIME_MS)?;
            let end_ms = p.take("end_ms", 250.0, TIME_MS)?;
            if !(onset_ms <= peak_ms && peak_ms <= end_ms) {
                return Err(ControllerError(format!("controller {name}: needs onset_ms ≤ peak_ms ≤ end_ms, got {onset_ms}, {peak_ms}, {end_ms}")));
            }
            Box::new(Schedule {
                name: "trigger-reflex-curve",
                level,
                onset_ms,
                peak_ms,
                end_ms,
            })
        }
        "onset-and-hold" => {
            let (level, onset_ms) = (
                p.take("level", 1.0, 0.0..=1.0)?,
                p.take("onset_ms", 74.0, TIME_MS)?,
            );
            let hold_ms = p.take("hold_ms", 100.0, TIME_MS)?;
            Box::new(Schedule {
                name: "onset-and-hold",
                level,
                onset_ms,
                peak_ms: onset_ms,
                end_ms: onset_ms + hold_ms,
            })
        }
        _ => {
            return Err(ControllerError(format!(
                "unknown controller \"{name}\"; known: {}",
                CONTROLLERS.join("; ")
            )))
        }
    };
    p.finish()?;
    Ok(controller)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    fn t1(accel_g: f64) -> T1State {
        T1State {
            displacement_m: Vector3::zeros(),
            velocity_m_per_s: Vector3::zeros(),
            acceleration_m_per_s2: Vector3::new(-accel_g * G_M_PER_S2, 0.0, 0.0),
            orientation: UnitQuaternion::identity(),
            angular_velocity_rad_per_s: Vector3::zeros(),
            angular_acceleration_rad_per_s2: Vector3::zeros(),
        }
    }

    /// u of the first muscle of the default model over time, for a T1 acceleration history.
    fn run(spec: &str, accel_g: impl Fn(f64) -> f64, until_ms: usize) -> Vec<Vec<f64>> {
        let model = crate::model::Model::default_model();
        let mut c = parse(spec).unwrap();
        let mut u = vec![0.0; model.muscles.len()];
        (0..=until_ms)
            .map(|ms| {
                let state = t1(accel_g(ms as f64));
                let input = ControlInput {
                    time_s: ms as f64 * 1e-3,
                    t1: &state,
                    load: LoadDirection::Frontal,
                    muscles: &model.muscles,
                };
                c.excitations(&input, &mut u);
                u.clone()
            })
            .collect()
    }

    #[test]
    fn specs_parse_with_defaults_and_bad_ones_are_explained() {
        assert_eq!(parse("passive").unwrap().spec(), "passive");
        assert_eq!(
            parse("reflex-step").unwrap().spec(),
            "reflex-step:level=1,delay_ms=25,threshold_g=0.5,all=0"
        );
        assert_eq!(
            parse("reflex-step:level=0.5,delay_ms=15").unwrap().spec(),
            "reflex-step:level=0.5,delay_ms=15,threshold_g=0.5,all=0"
        );
        assert_eq!(
            parse("onset-and-hold").unwrap().spec(),
            "onset-and-hold:level=1,onset_ms=74,hold_ms=100"
        );
        let err = |s: &str| parse(s).err().unwrap().0;
        assert!(err("reflex").contains("known: passive"));
        assert!(err("passive:level=1").contains("no parameter \"level\""));
        assert!(err("reflex-step:level=2").contains("level = 2 must lie in [0, 1]"));
        assert!(err("reflex-step:lvl=1").contains("no parameter \"lvl\""));
        assert!(err("trigger-reflex-curve:peak_ms=300").contains("onset_ms ≤ peak_ms ≤ end_ms"));
        assert!(err("x:level").contains("key=value"));
        assert!(err("fixed-onset:level=abc").contains("not a number"));
        assert!(err("fixed-onset:level=nan").contains("finite"));
    }

    #[test]
    fn schedules_follow_their_time_courses() {
        let hold = run("onset-and-hold", |_| 0.0, 300);
        assert!(hold[73].iter().all(|&u| u == 0.0) && hold[74].iter().all(|&u| u == 1.0));
        assert!(hold[173][0] == 1.0 && hold[174][0] == 0.0);
        let curve = run("trigger-reflex-curve", |_| 0.0, 300);
        assert_eq!(curve[69][0], 0.0);
        assert!(
            (curve[82][0] - 12.0 / 25.0).abs() < 1e-6,
            "linear rise from 70 to 95 ms"
        );
        assert!(curve[95][0] == 1.0 && curve[249][0] == 1.0 && curve[250][0] == 0.0);
        let onset = run("fixed-onset:level=0.5", |_| 0.0, 300);
        assert!(onset[74][0] == 0.0 && onset[75][0] == 0.5 && onset[300][0] == 0.5);
    }

    #[test]
    fn reflex_step_fires_after_the_threshold_and_delay_on_the_resisting_muscles() {
        // T1 acceleration crosses 0.5 g at 50 ms
        let u = run("reflex-step", |ms| if ms >= 50.0 { 2.0 } else { 0.1 }, 120);
        let model = crate::model::Model::default_model();
        assert!(u[74].iter().all(|&x| x == 0.0), "still off at 74 ms");
        for (m, &x) in model.muscles.iter().zip(&u[75]) {
            // a frontal impact flexes the head: the extensors resist it
            assert_eq!(x, if m.is_flexor() { 0.0 } else { 1.0 }, "{}", m.name);
        }
        assert!(u[75].contains(&1.0) && u[75].contains(&0.0));
        let all = run(
            "reflex-step:all=1,delay_ms=0",
            |ms| if ms >= 50.0 { 2.0 } else { 0.1 },
            60,
        );
        assert!(all[49].iter().all(|&x| x == 0.0) && all[50].iter().all(|&x| x == 1.0));
    }
}
