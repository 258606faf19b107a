//! Load cases: the prescribed T1 motion and, where measured, the reference head response.

mod describe;
mod direction;
mod load_case;
pub mod pmhs;
pub mod sled_csv;

pub use describe::{describe, ReferenceChannel, ScenarioSummary};
pub use load_case::{
    pdof_of_push, pdof_push_direction, wrap_deg, LoadDirection, RatingWindow, ReferenceResponse,
    Scenario, ScenarioError,
};

use crate::motion::{MotionSamples, PrescribedMotion};
use crate::signal::integrate_trapezoid;
use crate::units::G_M_PER_S2;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock, PoisonError};

/// `<scenario>@<k>x` scales a scenario's T1 input by k, at most this much.
pub const AMPLITUDE_SUFFIX: &str = "x";
pub const MAX_AMPLITUDE_FACTOR: f64 = 3.0;

/// The `<channel>_sd` columns of the shipped corridor table.
fn corridor_sd(text: &str) -> Vec<(String, Vec<f64>)> {
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header = lines.next().expect("corridor header");
    // (column, name, values) of the SD columns: only those are read, on every CLI run
    let mut sd: Vec<(usize, String, Vec<f64>)> = header
        .split(',')
        .enumerate()
        .filter_map(|(i, h)| {
            h.strip_suffix("_sd")
                .map(|name| (i, name.to_string(), Vec::new()))
        })
        .collect();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        for (column, _, values) in &mut sd {
            let cell = cells
                .get(*column)
                .expect("corridor row as wide as its header");
            values.push(cell.trim().parse().expect("corridor number"));
        }
    }
    sd.into_iter()
        .map(|(_, name, values)| (name, values))
        .collect()
}

/// One severity of the NBDL frontal volunteer sled runs shipped with the crate (derived by
/// scripts/derive_nbdl_scenarios.py): each run's record, their mean and its corridor.
pub struct NbdlSeverity {
    /// Nominal sled severity (g), as the programme names it; T1 peaks higher (−13 to −38 g).
    pub nominal_g: u32,
    /// What a run id names: a volunteer (15 g) or one sled run (8 and 12 g).
    pub id_label: &'static str,
    /// (run id, record) per run.
    pub runs: &'static [(&'static str, &'static str)],
    mean: &'static str,
    corridor: &'static str,
}

macro_rules! nbdl_runs {
    ($g:literal: $($id:literal),+) => {
        &[$(($id, include_str!(concat!("../../data/scenarios/nbdl_", $g, "g_frontal_", $id, ".csv")))),+]
    };
}

macro_rules! nbdl_table {
    ($g:literal, $kind:literal) => {
        include_str!(concat!(
            "../../data/scenarios/nbdl_",
            $g,
            "g_frontal_",
            $kind,
            ".csv"
        ))
    };
}

/// The NBDL frontal severities, 15 g first (the base of `@<N>g` scaling), then 8 and 12 g.
pub static NBDL_SEVERITIES: [NbdlSeverity; 3] = [
    NbdlSeverity {
        nominal_g: 15,
        id_label: "volunteer",
        runs: nbdl_runs!("15": "1635", "1636", "1637", "1638", "1639"),
        mean: nbdl_table!("15", "mean"),
        corridor: nbdl_table!("15", "corridor"),
    },
    NbdlSeverity {
        nominal_g: 8,
        id_label: "run",
        runs: nbdl_runs!("8": "1587", "1590", "1592", "1593", "1594", "1595", "1597", "1649"),
        mean: nbdl_table!("8", "mean"),
        corridor: nbdl_table!("8", "corridor"),
    },
    NbdlSeverity {
        nominal_g: 12,
        id_label: "run",
        runs: nbdl_runs!("12": "1607", "1608", "1609", "1611", "1613", "1614", "1615", "1617"),
        mean: nbdl_table!("12", "mean"),
        corridor: nbdl_table!("12", "corridor"),
    },
];

impl NbdlSeverity {
    /// The mean scenario's name, `nbdl-<N>g-frontal`; a run is `<name>-<id>`.
    pub fn name(&self) -> String {
        format!("nbdl-{}g-frontal", self.nominal_g)
    }

    fn file(&self, what: &str) -> String {
        format!("nbdl_{}g_frontal_{what}.csv", self.nominal_g)
    }

    /// The run ids: `first-last` when consecutive, else listed.
    fn ids(&self) -> String {
        let ids: Vec<&str> = self.runs.iter().map(|(id, _)| *id).collect();
        let numbers: Vec<u64> = ids.iter().filter_map(|id| id.parse().ok()).collect();
        let consecutive =
            numbers.len() == ids.len() && numbers.windows(2).all(|w| w[1] == w[0] + 1);
        match (consecutive, ids.first(), ids.last()) {
            (true, Some(first), Some(last)) => format!("{first}-{last}"),
            _ => ids.join(", "),
        }
    }

    /// The mean record: mean T1 input, reference = mean with the corridor SD.
    fn mean_scenario(&self) -> Result<Scenario, ScenarioError> {
        let mut test = sled_csv::parse(self.mean, &self.file("mean"))?;
        test.reference.corridor_sd = corridor_sd(self.corridor);
        let description = format!(
            "NBDL {} g frontal sled, mean T1 input, {}s {} corridor (mean ± 1 SD)",
            self.nominal_g,
            self.id_label,
            self.ids()
        );
        Ok(Scenario::from_sled_test(
            self.name(),
            description,
            test,
            true,
        ))
    }

    /// One run: its measured T1 input and head response, with the severity's corridor SD.
    fn run_scenario(&self, id: &str) -> Option<Result<Scenario, ScenarioError>> {
        let (_, text) = self.runs.iter().find(|(p, _)| *p == id)?;
        Some(sled_csv::parse(text, &self.file(id)).map(|mut test| {
            test.reference.corridor_sd = corridor_sd(self.corridor);
            let lacking = test.reference.lacking();
            let description = format!(
                "NBDL {} g frontal sled, {} {id}: measured T1 motion and head response{}",
                self.nominal_g,
                self.id_label,
                if lacking.is_empty() {
                    String::new()
                } else {
                    format!(" (left out, wrong in the source: {})", lacking.join(", "))
                }
            );
            Scenario::from_sled_test(format!("{}-{id}", self.name()), description, test, true)
        }))
    }
}

/// The 15 g set: its mean is the base of `frontal-<N>g` and `@<N>g` scaling.
fn nbdl_15g() -> &'static NbdlSeverity {
    &NBDL_SEVERITIES[0]
}

/// Severities of the rear-end whiplash pulses of the literature (g).
pub const REAR_PEAKS_G: [f64; 4] = [2.5, 4.5, 6.5, 8.5];
/// Severities of the scaled frontal pulses of the MADYMO study (g).
pub const FRONTAL_PEAKS_G: [f64; 5] = [3.0, 6.0, 8.0, 10.0, 12.0];
/// Sample interval of the idealised pulses (s).
const PULSE_STEP_S: f64 = 1e-4;
/// Time before an idealised pulse starts (s), so a controller can sense its onset.
const PULSE_ONSET_S: f64 = 0.02;

impl Scenario {
    fn from_sled_test(
        name: String,
        description: String,
        test: sled_csv::SledTest,
        with_reference: bool,
    ) -> Self {
        Scenario {
            name,
            description,
            load: test.load,
            pdof_deg: test.pdof_deg,
            motion: PrescribedMotion::new(&test.motion),
            samples: test.motion,
            // a record whose every head column is empty has nothing to rate against
            reference: (with_reference && !test.reference.channels.is_empty())
                .then_some(test.reference),
        }
    }

    /// An idealised pulse: T1 rides on the sled, whose acceleration (m/s², lab) is given.
    fn pulse(
        name: String,
        description: String,
        load: LoadDirection,
        duration_s: f64,
        accel: impl Fn(f64) -> Vector3<f64>,
    ) -> Self {
        let n = (duration_s / PULSE_STEP_S).round() as usize + 1;
        let a: Vec<Vector3<f64>> = (0..n).map(|i| accel(i as f64 * PULSE_STEP_S)).collect();
        let mut samples = MotionSamples::still(PULSE_STEP_S, n);
        for axis in 0..3 {
            let ax: Vec<f64> = a.iter().map(|v| v[axis]).collect();
            samples.translation_m[axis] = integrate_trapezoid(
                &integrate_trapezoid(&ax, PULSE_STEP_S, 0.0),
                PULSE_STEP_S,
                0.0,
            );
        }
        Scenario {
            name,
            description,
            load,
            pdof_deg: load.nominal_pdof_deg(),
            motion: PrescribedMotion::new(&samples),
            samples,
            reference: None,
        }
    }

    /// The same load case with its T1 input scaled by `factor` in (0, MAX_AMPLITUDE_FACTOR]:
    /// a severity outside a training range. No reference response: none was measured there.
    pub fn amplified(&self, name: &str, factor: f64) -> Result<Scenario, ScenarioError> {
        if !(factor > 0.0 && factor <= MAX_AMPLITUDE_FACTOR) {
            return Err(ScenarioError(format!(
                "scenario \"{name}\": the amplitude factor must lie in (0, {MAX_AMPLITUDE_FACTOR}], got {factor}"
            )));
        }
        Ok(self.driven_by(
            name.to_string(),
            format!(
                "{}, its T1 input scaled by {factor} (no reference response)",
                self.description
            ),
            self.samples.scaled(factor),
            None,
        ))
    }

    /// The same load case with the pulse starting `delay_s` later and its amplitude scaled by
    /// `amplitude`; the reference response is delayed and kept in amplitude.
    pub fn perturbed(&self, delay_s: f64, amplitude: f64) -> Scenario {
        let samples = self.samples.delayed(delay_s).scaled(amplitude);
        let reference = self.reference.as_ref().map(|r| r.delayed(delay_s));
        self.driven_by(
            self.name.clone(),
            self.description.clone(),
            samples,
            reference,
        )
    }

    /// This load case renamed, driven by `samples` and rated against `reference`.
    fn driven_by(
        &self,
        name: String,
        description: String,
        samples: MotionSamples,
        reference: Option<ReferenceResponse>,
    ) -> Scenario {
        Scenario {
            name,
            description,
            load: self.load,
            pdof_deg: self.pdof_deg,
            motion: PrescribedMotion::new(&samples),
            samples,
            reference,
        }
    }

    /// Duration of the load case (s).
    pub fn duration_s(&self) -> f64 {
        self.motion.duration_s()
    }

    /// Load a scenario by name (see [`catalogue`]) or from a sled-test CSV file path.
    pub fn load(spec: &str) -> Result<Scenario, ScenarioError> {
        if spec.ends_with(".csv") || std::path::Path::new(spec).is_file() {
            let text = read_bounded(spec)
                .map_err(|e| ScenarioError(format!("cannot read scenario file {spec}: {e}")))?;
            return Scenario::from_csv_text(&text, spec);
        }
        Scenario::by_name(spec)
    }

    /// A user sled test from the text of its CSV (either layout); `source` names it (and the
    /// scenario). The description names the layout and what the loader made of it.
    pub fn from_csv_text(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
        let test = sled_csv::parse(text, source)?;
        Ok(Scenario::from_sled_test(
            source.to_string(),
            format!("user sled test {source}, {}", test.layout),
            test,
            true,
        ))
    }

    pub fn by_name(name: &str) -> Result<Scenario, ScenarioError> {
        let unknown = || {
            ScenarioError(format!(
                "unknown scenario \"{name}\"; known: {} (N a severity in g), or a path to a sled-test .csv",
                catalogue().iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ")
            ))
        };
        if let Some(case) = pmhs::case(name) {
            return case.scenario();
        }
        if let Some((base, angle)) = name
            .rsplit_once('@')
            .and_then(|(b, a)| Some((b, a.strip_suffix(direction::SUFFIX)?)))
        {
            let pdof: f64 = angle.parse().map_err(|_| {
                ScenarioError(format!(
                    "scenario \"{name}\": `@<θ>deg` turns a scenario to the principal direction of force θ (deg, 0 frontal, 90 from the right, 180 rear), got \"{angle}\""
                ))
            })?;
            return Scenario::by_name(base)?.turned_to(name, pdof);
        }
        if let Some((base, factor)) = name
            .rsplit_once('@')
            .and_then(|(b, k)| Some((b, k.strip_suffix(AMPLITUDE_SUFFIX)?)))
        {
            let factor: f64 = factor.parse().map_err(|_| {
                ScenarioError(format!(
                    "scenario \"{name}\": `@<k>x` scales a scenario's T1 input by k in (0, {MAX_AMPLITUDE_FACTOR}], got \"{factor}\""
                ))
            })?;
            return Scenario::by_name(base)?.amplified(name, factor);
        }
        if let Some((base, amplitude)) = name.rsplit_once('@') {
            return Scenario::nbdl_scaled(name, base, amplitude).ok_or_else(unknown);
        }
        for set in &NBDL_SEVERITIES {
            let Some(rest) = name.strip_prefix(set.name().as_str()) else {
                continue;
            };
            if rest.is_empty() {
                return parsed_once(name, || set.mean_scenario());
            }
            if let Some(id) = rest.strip_prefix('-') {
                return parsed_once(name, || {
                    set.run_scenario(id).unwrap_or_else(|| Err(unknown()))
                });
            }
        }
        if let Some(g) = severity(name, "frontal-") {
            let base = nbdl_15g();
            let mean = sled_csv::parse(base.mean, &base.file("mean"))?;
            let factor = g / NBDL_PEAK_G;
            let scaled = sled_csv::SledTest {
                motion: mean.motion.scaled(factor),
                ..mean
            };
            let description = format!("NBDL 15 g frontal mean T1 input scaled in amplitude to {g} g (no reference response)");
            return Ok(Scenario::from_sled_test(
                name.into(),
                description,
                scaled,
                false,
            ));
        }
        if let Some(g) = severity(name, "rear-") {
            // triangular sled pulse, 105 ms long, peak at mid-pulse
            let width = 0.105;
            let accel = move |t: f64| {
                let s = (t - PULSE_ONSET_S) / width;
                Vector3::x()
                    * g
                    * G_M_PER_S2
                    * if (0.0..=1.0).contains(&s) {
                        1.0 - (2.0 * s - 1.0).abs()
                    } else {
                        0.0
                    }
            };
            let description = format!(
                "rear-end whiplash: triangular T1 +x acceleration, 105 ms, {g} g peak, onset 20 ms"
            );
            return Ok(Scenario::pulse(
                name.into(),
                description,
                LoadDirection::Rear,
                0.3,
                accel,
            ));
        }
        if name == "lateral-7g" {
            // NBDL-like lateral pulse: 7 g half-sine of 90 ms in a 200 ms window
            let width = 0.09;
            let accel = move |t: f64| {
                let s = (t - PULSE_ONSET_S) / width;
                Vector3::y()
                    * 7.0
                    * G_M_PER_S2
                    * if (0.0..=1.0).contains(&s) {
                        (std::f64::consts::PI * s).sin()
                    } else {
                        0.0
                    }
            };
            let description = "idealised NBDL 7 g lateral: T1 +y half-sine, 90 ms, 7 g peak, onset 20 ms, 200 ms window".into();
            return Ok(Scenario::pulse(
                name.into(),
                description,
                LoadDirection::Lateral,
                0.2,
                accel,
            ));
        }
        Err(unknown())
    }
}

impl Scenario {
    /// `<base>@<N>g`: an NBDL 15 g record (mean or volunteer), T1 input and reference response
    /// both scaled by N/15, as the MADYMO study rated lower severities. `None` if `base` is not
    /// an NBDL record or `N g` not a severity.
    fn nbdl_scaled(name: &str, base: &str, amplitude: &str) -> Option<Scenario> {
        let g = severity(amplitude, "")?;
        if !base.starts_with(nbdl_15g().name().as_str()) || base.contains('@') {
            return None;
        }
        let record = Scenario::by_name(base).ok()?;
        let factor = g / NBDL_PEAK_G;
        let description = format!(
            "{} scaled in amplitude to {g} g, reference scaled linearly (a crude reference: no volunteer data at {g} g)",
            record.description
        );
        let reference = record.reference.as_ref().map(|r| r.scaled(factor));
        Some(record.driven_by(
            name.to_string(),
            description,
            record.samples.scaled(factor),
            reference,
        ))
    }
}

/// Largest scenario file (bytes): a full-length record at the finest interval fits in
/// ~150 MB; a device or pipe that never ends is cut off here.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

fn read_bounded(path: &str) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(format!("larger than {MAX_FILE_BYTES} bytes"));
    }
    Ok(text)
}

/// Nominal peak of the NBDL frontal sled pulses (g), the base of `@<N>g` scaling.
const NBDL_PEAK_G: f64 = 15.0;

/// An NBDL scenario, parsed from its CSV at its first load in the process and cloned after.
/// Each parse and corridor build takes about 4.4 M instructions (4 % of a 200 ms env episode),
/// and a sweep, a batch's resets or an evaluation loads the same few by name at every job or
/// episode. The NBDL catalogue is finite (its means and runs), so the cache is bounded; the parse
/// is a pure function of the embedded data, so a clone is the parse, bit for bit.
fn parsed_once(
    name: &str,
    parse: impl FnOnce() -> Result<Scenario, ScenarioError>,
) -> Result<Scenario, ScenarioError> {
    static PARSED: OnceLock<Mutex<HashMap<String, Scenario>>> = OnceLock::new();
    let parsed = PARSED.get_or_init(Default::default);
    let lock = || parsed.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(s) = lock().get(name) {
        return Ok(s.clone());
    }
    // parsed outside the lock: two threads may both parse a first load, to the same result
    let scenario = parse()?;
    lock().insert(name.to_string(), scenario.clone());
    Ok(scenario)
}

/// Parse `<prefix><N>g` with 0 < N ≤ 30.
fn severity(name: &str, prefix: &str) -> Option<f64> {
    let g: f64 = name.strip_prefix(prefix)?.strip_suffix('g')?.parse().ok()?;
    (g > 0.0 && g <= 30.0).then_some(g)
}

/// Every named scenario with a one-line description.
pub fn catalogue() -> Vec<(String, String)> {
    let mut list = Vec::new();
    for set in &NBDL_SEVERITIES {
        list.push((
            set.name(),
            format!(
                "NBDL {} g frontal, mean {} input and response, ±1 SD corridor",
                set.nominal_g, set.id_label
            ),
        ));
        for (id, _) in set.runs {
            let lacking = match set.run_scenario(id) {
                Some(Ok(Scenario {
                    reference: Some(r), ..
                })) => r.lacking().join(", "),
                _ => String::new(),
            };
            list.push((
                format!("{}-{id}", set.name()),
                format!(
                    "NBDL {} g frontal, {} {id}{}",
                    set.nominal_g,
                    set.id_label,
                    if lacking.is_empty() {
                        String::new()
                    } else {
                        format!(" (without {lacking}: wrong in the source)")
                    }
                ),
            ));
        }
    }
    for g in FRONTAL_PEAKS_G {
        list.push((
            format!("frontal-{g}g"),
            format!("15 g mean input scaled to {g} g (any N in (0, 30])"),
        ));
    }
    list.push((
        "nbdl-15g-frontal@8g".into(),
        "mean record, input and reference scaled to 8 g (any nbdl-15g-frontal[-<pid>]@<N>g)".into(),
    ));
    list.push((
        "rear-4.5g@90deg".into(),
        "any named scenario turned to a principal direction of force θ in [0, 360] deg (<scenario>@<θ>deg; 0 frontal, 90 a struck right side, 180 rear), without its reference".into(),
    ));
    list.push((
        "kang-side@1.3x".into(),
        format!("any named scenario with its T1 input scaled by k in (0, {MAX_AMPLITUDE_FACTOR}] (<scenario>@<k>x, before any @<θ>deg), without its reference"),
    ));
    list.push((
        "lateral-7g".into(),
        "idealised 7 g lateral half-sine pulse".into(),
    ));
    for g in REAR_PEAKS_G {
        list.push((
            format!("rear-{g}g"),
            format!("rear-end triangular 105 ms pulse, {g} g peak (any N in (0, 30])"),
        ));
    }
    for case in &pmhs::PMHS_CASES {
        list.push((case.name.to_string(), case.summary.to_string()));
    }
    list
}

#[cfg(test)]
mod tests {
    use super::*;

    fn debug(s: &Scenario) -> String {
        // Debug prints every f64 as its shortest round trip: equal text, equal bits
        format!("{s:?}")
    }

    #[test]
    fn a_named_nbdl_scenario_loads_as_its_fresh_parse_every_time() {
        // the mean first, then one of its runs: a cache keyed by the set's name alone, or a
        // clone that dropped a field, would hand back the wrong scenario
        let set = &NBDL_SEVERITIES[0];
        let mean = debug(&set.mean_scenario().unwrap());
        let (id, _) = set.runs[0];
        let run = debug(&set.run_scenario(id).unwrap().unwrap());
        let run_name = format!("{}-{id}", set.name());
        for _ in 0..2 {
            assert_eq!(debug(&Scenario::by_name(&set.name()).unwrap()), mean);
            assert_eq!(debug(&Scenario::by_name(&run_name).unwrap()), run);
        }
        // a turned scenario starts from the cached base and is still the turned parse
        let turned = format!("{}@30deg", set.name());
        let fresh_turned = set
            .mean_scenario()
            .unwrap()
            .turned_to(&turned, 30.0)
            .unwrap();
        assert_eq!(
            debug(&Scenario::by_name(&turned).unwrap()),
            debug(&fresh_turned)
        );
        // an unknown run is refused every time: an error is not cached as a scenario
        for _ in 0..2 {
            assert!(Scenario::by_name(&format!("{}-nosuchrun", set.name())).is_err());
        }
    }
}
