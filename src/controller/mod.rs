//! Controllers set every muscle's neural excitation each control step. The fixed
//! activation recipes of the literature and the RL environment share this trait.
//!
//! Specs read `name` or `name:key=value,key=value`, e.g. `reflex-step:level=0.5,delay_ms=15`.
//! Recipes set the neural excitation u; the active state follows through the activation dynamics.

mod feedback;
pub mod reaction;
mod recipes;
pub mod scheduled;
mod sense;
mod spec;

pub use feedback::HeadPid;
pub use reaction::ReactionGate;
pub use recipes::{resisting, ControlInput, Controller, Passive, ReflexStep, Schedule};
pub use sense::HeadSense;
pub use spec::ControllerError;

use spec::{split_spec, Params};

/// The controller names `parse` accepts, with their parameters and defaults.
pub const CONTROLLERS: [&str; 8] = [
    "passive",
    "reflex-step (level=1, delay_ms=25, threshold_g=0.5, all=0)",
    "fixed-onset (level=1, onset_ms=75)",
    "trigger-reflex-curve (level=1, onset_ms=70, peak_ms=95, end_ms=250)",
    "onset-and-hold (level=1, onset_ms=74, hold_ms=100)",
    "severity-scheduled (window_ms=30, threshold_g=0.5, then |recipe|bound_g|recipe|...: the recipe for the early T1 peak)",
    "direction-scheduled (window_ms=20, threshold_g=0.5, then |deg|recipe|deg|recipe|...: the recipe for the early T1 push's direction)",
    "head-pid (kp=5, ki=0, kd=10, delay_ms=20, space=1, level=1: closed-loop PID on the head's angle in space, space=0 relative to T1; gains per rad, rad·s, rad/s)",
];

/// Build a controller from its spec.
pub fn parse(spec: &str) -> Result<Box<dyn Controller>, ControllerError> {
    if scheduled::is_scheduled(spec) {
        return scheduled::parse_scheduled(spec, parse);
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
        // defaults: best on the any-direction training pulses (neckgym.training.fronts); the
        // 20 ms neural delay is held, not tuned
        "head-pid" => Box::new(HeadPid::new(
            [
                p.take("kp", 5.0, 0.0..=100.0)?,
                p.take("ki", 0.0, 0.0..=1000.0)?,
                p.take("kd", 10.0, 0.0..=100.0)?,
            ],
            p.take("delay_ms", 20.0, 0.0..=200.0)?,
            p.take("space", 1.0, 0.0..=1.0)?,
            p.take("level", 1.0, 0.0..=1.0)?,
        )),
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
    use crate::motion::T1State;
    use crate::units::G_M_PER_S2;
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
                    pdof_deg: 0.0,
                    muscles: &model.muscles,
                    head: HeadSense::default(),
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
        assert_eq!(
            parse("head-pid:space=0").unwrap().spec(),
            "head-pid:kp=5,ki=0,kd=10,delay_ms=20,space=0,level=1"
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
        assert!(err("head-pid:delay_ms=500").contains("delay_ms = 500 must lie in [0, 200]"));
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
