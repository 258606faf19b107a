//! A severity-scheduled recipe: a hand-made feedback controller that senses how hard the
//! pulse is early on and then applies the fixed recipe tuned for that severity. It is the
//! strongest non-learned baseline a learned controller has to beat: the best fixed activation
//! depends on the severity (lower severities need lower or later activation), and a single
//! recipe cannot know it.
//!
//! Spec: `severity-scheduled:window_ms=30,threshold_g=0.5|<recipe>|<bound g>|<recipe>|…`,
//! the recipes in ascending severity, each bound the early peak (g) above which the next one
//! applies. E.g. `severity-scheduled|reflex-step:level=0.5|7.4|trigger-reflex-curve|15.3|onset-and-hold`.

use super::recipes::{ControlInput, Controller, TIME_TOLERANCE_S};
use super::spec::{split_spec, ControllerError, Params};
use crate::scenario::Scenario;
use crate::units::G_M_PER_S2;

pub const NAME: &str = "severity-scheduled";
/// Separates the head and the recipes and bounds of a spec.
pub const SEPARATOR: char = '|';

/// The peak T1 acceleration (g) over the first `window_ms` after it first exceeds
/// `threshold_g`: what the trunk's receptors tell of the pulse's severity before the neck has
/// moved much (the NBDL pulses reach 3–7 g in their first 30 ms at 8 g, 8–13 g at 12 g and
/// 17–28 g at 15 g).
#[derive(Debug, Clone)]
pub struct EarlyPeak {
    pub window_ms: f64,
    pub threshold_g: f64,
    triggered_s: Option<f64>,
    peak_g: f64,
}

impl EarlyPeak {
    pub fn new(window_ms: f64, threshold_g: f64) -> Self {
        EarlyPeak {
            window_ms,
            threshold_g,
            triggered_s: None,
            peak_g: 0.0,
        }
    }

    /// Sense the T1 acceleration magnitude (g) at `time_s`.
    pub fn observe(&mut self, time_s: f64, acceleration_g: f64) {
        if self.triggered_s.is_none() && acceleration_g > self.threshold_g {
            self.triggered_s = Some(time_s);
        }
        if !self.closed(time_s) && self.triggered_s.is_some() {
            self.peak_g = self.peak_g.max(acceleration_g);
        }
    }

    /// The largest acceleration (g) sensed in the window so far.
    pub fn peak_g(&self) -> f64 {
        self.peak_g
    }

    /// Whether the window ended before `time_s`.
    pub fn closed(&self, time_s: f64) -> bool {
        self.triggered_s
            .is_some_and(|t| time_s > t + self.window_ms * 1e-3 + TIME_TOLERANCE_S)
    }

    pub fn reset(&mut self) {
        self.triggered_s = None;
        self.peak_g = 0.0;
    }
}

/// The early peak (g) of a scenario's T1 pulse, sampled every 1 ms as controllers are.
pub fn early_peak_g(scenario: &Scenario, window_ms: f64, threshold_g: f64) -> f64 {
    let mut sensor = EarlyPeak::new(window_ms, threshold_g);
    let samples = (scenario.duration_s() * 1e3).round() as usize;
    for ms in 0..=samples {
        let t = ms as f64 * 1e-3;
        if sensor.closed(t) {
            break;
        }
        let a = scenario.motion.eval(t).acceleration_m_per_s2.norm() / G_M_PER_S2;
        sensor.observe(t, a);
    }
    sensor.peak_g()
}

pub struct SeverityScheduled {
    sensor: EarlyPeak,
    /// Ascending early-peak bounds (g), one fewer than the recipes.
    bounds_g: Vec<f64>,
    recipes: Vec<Box<dyn Controller>>,
    chosen: Option<usize>,
    scratch: Vec<f64>,
}

impl SeverityScheduled {
    /// The recipe for an early peak of `peak_g`.
    fn class(&self, peak_g: f64) -> usize {
        self.bounds_g.iter().take_while(|&&b| peak_g > b).count()
    }
}

impl Controller for SeverityScheduled {
    fn spec(&self) -> String {
        let mut s = format!(
            "{NAME}:window_ms={},threshold_g={}",
            self.sensor.window_ms, self.sensor.threshold_g
        );
        for (i, r) in self.recipes.iter().enumerate() {
            if i > 0 {
                s.push_str(&format!("{SEPARATOR}{}", self.bounds_g[i - 1]));
            }
            s.push_str(&format!("{SEPARATOR}{}", r.spec()));
        }
        s
    }

    /// Every recipe runs from the start, so each keeps its own triggers and clock; until the
    /// severity is known each muscle gets the least any recipe asks (nothing is committed
    /// early), then the chosen recipe's excitation. The choice is made when the window ends,
    /// or as soon as the peak passes the top bound (it can only rise).
    fn excitations(&mut self, input: &ControlInput, excitations: &mut [f64]) {
        let a = input.t1.acceleration_m_per_s2.norm() / G_M_PER_S2;
        self.sensor.observe(input.time_s, a);
        if self.chosen.is_none() {
            let peak = self.sensor.peak_g();
            let top = self.recipes.len() - 1;
            if self.sensor.closed(input.time_s) || self.class(peak) == top {
                self.chosen = Some(self.class(peak));
            }
        }
        self.scratch.resize(excitations.len(), 0.0);
        excitations.fill(f64::INFINITY);
        for (i, recipe) in self.recipes.iter_mut().enumerate() {
            recipe.excitations(input, &mut self.scratch);
            match self.chosen {
                Some(c) if c == i => excitations.copy_from_slice(&self.scratch),
                Some(_) => {}
                None => {
                    for (u, &v) in excitations.iter_mut().zip(&self.scratch) {
                        *u = u.min(v);
                    }
                }
            }
        }
    }

    fn reset(&mut self) {
        self.sensor.reset();
        self.chosen = None;
        self.recipes.iter_mut().for_each(|r| r.reset());
    }
}

/// Builds a controller from its spec: `controller::parse`, handed down so that a schedule's
/// recipes are parsed as any other.
pub type RecipeParser = fn(&str) -> Result<Box<dyn Controller>, ControllerError>;

/// Build a severity-scheduled recipe from its spec, its recipes with `parse`.
pub fn parse_scheduled(
    spec: &str,
    parse: RecipeParser,
) -> Result<Box<dyn Controller>, ControllerError> {
    let err = |m: String| ControllerError(format!("controller {NAME}: {m}"));
    let mut parts = spec.split(SEPARATOR).map(str::trim);
    let head = parts.next().unwrap_or_default();
    let (name, values) = split_spec(head)?;
    if name != NAME {
        return Err(ControllerError(format!(
            "controller \"{name}\": only {NAME} lists recipes after '{SEPARATOR}'"
        )));
    }
    let mut p = Params { name: NAME, values };
    let window_ms = p.take("window_ms", 30.0, 1.0..=200.0)?;
    let threshold_g = p.take("threshold_g", 0.5, 0.0..=100.0)?;
    p.finish()?;
    let rest: Vec<&str> = parts.collect();
    if rest.len() < 3 || rest.len().is_multiple_of(2) {
        return Err(err(format!(
            "needs recipes and bounds alternating, as `{NAME}|<recipe>|<g>|<recipe>`, got {} part(s) after the name",
            rest.len()
        )));
    }
    let mut recipes = Vec::new();
    let mut bounds_g: Vec<f64> = Vec::new();
    for (i, part) in rest.iter().enumerate() {
        if i % 2 == 0 {
            if part.starts_with(NAME) {
                return Err(err(
                    "a recipe cannot be another severity-scheduled one".into()
                ));
            }
            recipes.push(parse(part).map_err(|e| err(format!("recipe {}: {e}", i / 2 + 1)))?);
        } else {
            let b: f64 = part
                .parse()
                .map_err(|_| err(format!("bound \"{part}\" is not a number of g")))?;
            if !(b > 0.0 && b <= 100.0) {
                return Err(err(format!("bound {b} g must lie in (0, 100] g")));
            }
            if bounds_g.last().is_some_and(|&last| b <= last) {
                return Err(err(format!(
                    "bounds must rise, got {b} g after {} g",
                    bounds_g.last().unwrap()
                )));
            }
            bounds_g.push(b);
        }
    }
    Ok(Box::new(SeverityScheduled {
        sensor: EarlyPeak::new(window_ms, threshold_g),
        bounds_g,
        recipes,
        chosen: None,
        scratch: Vec::new(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::parse;
    use crate::model::Model;
    use crate::motion::T1State;
    use crate::scenario::LoadDirection;
    use nalgebra::{UnitQuaternion, Vector3};

    const SPEC: &str = "severity-scheduled|reflex-step:level=0.5,delay_ms=0|7.5|fixed-onset:level=0.75,onset_ms=0|15|onset-and-hold:onset_ms=0";

    /// The first muscle's excitation and whether any muscle differs, every 1 ms, for a T1
    /// acceleration history (g, along −x).
    fn run(spec: &str, accel_g: impl Fn(f64) -> f64, until_ms: usize) -> Vec<Vec<f64>> {
        let model = Model::default_model();
        let mut c = parse(spec).unwrap();
        let mut u = vec![0.0; model.muscles.len()];
        (0..=until_ms)
            .map(|ms| {
                let t1 = T1State {
                    displacement_m: Vector3::zeros(),
                    velocity_m_per_s: Vector3::zeros(),
                    acceleration_m_per_s2: Vector3::new(-accel_g(ms as f64) * G_M_PER_S2, 0.0, 0.0),
                    orientation: UnitQuaternion::identity(),
                    angular_velocity_rad_per_s: Vector3::zeros(),
                    angular_acceleration_rad_per_s2: Vector3::zeros(),
                };
                let input = ControlInput {
                    time_s: ms as f64 * 1e-3,
                    t1: &t1,
                    load: LoadDirection::Frontal,
                    muscles: &model.muscles,
                };
                c.excitations(&input, &mut u);
                u.clone()
            })
            .collect()
    }

    /// A pulse rising linearly from 0 at 10 ms at `slope_g_per_ms`.
    fn ramp(slope_g_per_ms: f64) -> impl Fn(f64) -> f64 {
        move |ms| (ms - 10.0).max(0.0) * slope_g_per_ms
    }

    #[test]
    fn the_recipe_follows_the_early_peak_and_nothing_is_committed_before() {
        let extensor = Model::default_model()
            .muscles
            .iter()
            .position(|m| !m.is_flexor())
            .unwrap();
        let flexor = Model::default_model()
            .muscles
            .iter()
            .position(|m| m.is_flexor())
            .unwrap();
        // 0.1 g/ms: the trigger (0.5 g) at 16 ms, 3.6 g when the window ends (46 ms): the low recipe
        let low = run(SPEC, ramp(0.1), 80);
        for (ms, u) in low.iter().enumerate() {
            // before the choice the least any recipe asks (reflex-step spares the flexors), after it reflex-step
            assert_eq!(u[flexor], 0.0, "{ms} ms");
        }
        assert_eq!(low[80][extensor], 0.5, "reflex-step's level");
        // 0.4 g/ms: triggered at 12 ms, 12.8 g when the window ends at 42 ms: the middle recipe
        let mid = run(SPEC, ramp(0.4), 80);
        assert_eq!(mid[42][flexor], 0.0, "not chosen yet");
        assert!(mid[43].iter().all(|&u| u == 0.75), "fixed-onset from 43 ms");
        // 1 g/ms passes 15 g at 26 ms, before the window ends: chosen at once
        let high = run(SPEC, ramp(1.0), 80);
        assert_eq!(high[24][flexor], 0.0, "14 g: not yet");
        assert!(
            high[26].iter().all(|&u| u == 1.0),
            "committed when the top bound is passed"
        );
        // a new run forgets the choice
        let mut c = parse(SPEC).unwrap();
        c.reset();
        assert_eq!(c.spec(), parse(&c.spec()).unwrap().spec());
    }

    #[test]
    fn specs_read_back_and_bad_ones_are_explained() {
        assert_eq!(
            parse(SPEC).unwrap().spec(),
            "severity-scheduled:window_ms=30,threshold_g=0.5|reflex-step:level=0.5,delay_ms=0,threshold_g=0.5,all=0|7.5|fixed-onset:level=0.75,onset_ms=0|15|onset-and-hold:level=1,onset_ms=0,hold_ms=100"
        );
        let err = |s: &str| parse(s).err().unwrap().0;
        assert!(err("severity-scheduled").contains("needs recipes and bounds alternating"));
        assert!(err("severity-scheduled|passive|5").contains("needs recipes and bounds"));
        assert!(err("severity-scheduled|passive|x|passive").contains("bound \"x\" is not a number"));
        assert!(err("severity-scheduled|passive|9|passive|8|passive").contains("bounds must rise"));
        assert!(err("severity-scheduled|passive|0|passive").contains("(0, 100] g"));
        assert!(err("severity-scheduled|passive|5|reflex-step:level=3").contains("recipe 2:"));
        assert!(err("severity-scheduled:window_ms=0|passive|5|passive")
            .contains("window_ms = 0 must lie in [1, 200]"));
        assert!(
            err("severity-scheduled:depth=1|passive|5|passive").contains("no parameter \"depth\"")
        );
        assert!(
            err("severity-scheduled|passive|5|severity-scheduled|6|passive")
                .contains("cannot be another")
        );
    }

    /// The early peak sorts the shared NBDL runs by their sled severity: in the first 30 ms
    /// after 0.5 g, every 8 g run stays below every 12 g run, and every 12 g run below every
    /// 15 g run (the sled pulses rise at ~0.3, ~0.4 and ~0.7 g/ms; Ewing & Thomas 1972).
    #[test]
    fn the_early_peak_separates_the_nbdl_severities() {
        let peaks = |g: u32| -> Vec<f64> {
            let sev = crate::scenario::NBDL_SEVERITIES
                .iter()
                .find(|s| s.nominal_g == g)
                .unwrap();
            sev.runs
                .iter()
                .map(|(id, _)| {
                    let s = Scenario::by_name(&format!("{}-{id}", sev.name())).unwrap();
                    early_peak_g(&s, 30.0, 0.5)
                })
                .collect()
        };
        let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::MAX, f64::min);
        let (p8, p12, p15) = (peaks(8), peaks(12), peaks(15));
        assert!(max(&p8) < min(&p12), "8 g {p8:?} against 12 g {p12:?}");
        assert!(max(&p12) < min(&p15), "12 g {p12:?} against 15 g {p15:?}");
        assert!(min(&p8) > 1.0, "a real pulse: {p8:?}");
    }
}
