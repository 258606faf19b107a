//! What both sled-test layouts share: the bounds, the row reader, the time checks and the
//! double integral that gives T1's translation.

use crate::motion::MotionSamples;
use crate::scenario::load_case::{LoadDirection, ReferenceResponse, ScenarioError};
use crate::signal::integrate_trapezoid;
use crate::units::G_M_PER_S2;

/// Longest record (ms): far past any sled pulse and the head's rebound; an episode runs 1 ms
/// samples over the whole record, so this bounds its length.
pub const MAX_TIME_MS: f64 = 10_000.0;
/// Shortest sample interval (ms): 100 kHz, ten times the rate SAE J211 asks of crash data.
pub const MIN_STEP_MS: f64 = 0.01;
/// Most data rows: a full-length record at the shortest interval.
pub const MAX_ROWS: usize = 1_000_001;

/// The allowed range of a cell of `column` in its unit, with the unit: beyond any survivable
/// (or measurable) sled test, and small enough that integrating it stays finite. A corridor
/// `<channel>_sd` is a half-width in its channel's unit, never negative.
pub fn cell_range(column: &str) -> (f64, f64, &'static str) {
    let symmetric = |limit: f64, unit| (-limit, limit, unit);
    if let Some(channel) = column.strip_suffix("_sd") {
        let (_, hi, unit) = cell_range(channel);
        (0.0, hi, unit)
    } else if column == "time_ms" {
        (0.0, MAX_TIME_MS, "ms")
    } else if column.ends_with("_rad_s2") {
        symmetric(1e6, "rad/s²")
    } else if column.ends_with("_deg_s") {
        symmetric(1e5, "deg/s")
    } else if column.ends_with("_g") {
        symmetric(1000.0, "g")
    } else if column.ends_with("_deg") {
        symmetric(360.0, "deg")
    } else if column.ends_with("_nm") {
        symmetric(1e4, "N·m")
    } else if column.ends_with("_n") {
        symmetric(1e5, "N")
    } else {
        symmetric(10_000.0, "mm")
    }
}

/// A parsed sled test: prescribed T1 motion, reference response, and what the file implies.
#[derive(Debug, Clone)]
pub struct SledTest {
    pub motion: MotionSamples,
    pub reference: ReferenceResponse,
    /// Frontal for the sagittal layout; from T1's horizontal acceleration for the 3D one.
    pub load: LoadDirection,
    /// Principal direction of force (deg): 0 for the sagittal layout.
    pub pdof_deg: f64,
    /// The layout and its choices, for the scenario's description.
    pub layout: String,
}

pub(super) fn error(source: &str, line: usize, message: String) -> ScenarioError {
    ScenarioError(format!("{source}: line {line}: {message}"))
}

/// The values of every column of the data rows under the header `names` (already checked),
/// each cell within its [`cell_range`]. A column empty in every row comes back empty; only
/// columns `may_be_empty` may be, and `which_may` names them in the refusal.
pub(super) fn read_columns<'a>(
    lines: impl Iterator<Item = (usize, &'a str)>,
    source: &str,
    names: &[&str],
    may_be_empty: impl Fn(usize) -> bool,
    which_may: &str,
) -> Result<Vec<Vec<f64>>, ScenarioError> {
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    // per column, whether its first data row was empty (then every row must be)
    let mut empty_column: Vec<Option<bool>> = vec![None; names.len()];
    for (row, (line_no, line)) in lines.enumerate() {
        let at = |column: usize, message: String| {
            error(
                source,
                line_no,
                format!(
                    "data row {}, column `{}`: {message}",
                    row + 1,
                    names[column]
                ),
            )
        };
        if row == MAX_ROWS {
            return Err(error(
                source,
                line_no,
                format!("data row {}: a record holds at most {MAX_ROWS} data rows ({MAX_TIME_MS} ms at {MIN_STEP_MS} ms)", row + 1),
            ));
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(error(
                source,
                line_no,
                format!(
                    "data row {} has {} cells, expected {}",
                    row + 1,
                    cells.len(),
                    names.len()
                ),
            ));
        }
        for (col, cell) in cells.iter().enumerate() {
            let empty = cell.is_empty();
            if empty && !may_be_empty(col) {
                return Err(at(
                    col,
                    format!(
                        "the cell is empty; only {which_may} may be left out (empty in every row)"
                    ),
                ));
            }
            match *empty_column[col].get_or_insert(empty) {
                first_empty if first_empty != empty => {
                    return Err(at(
                        col,
                        format!(
                            "the cell is {} but data row 1's is {}; a channel is left out by leaving every cell of its column empty",
                            if empty { "empty" } else { "filled" },
                            if first_empty { "empty" } else { "filled" },
                        ),
                    ));
                }
                _ if empty => continue,
                _ => {}
            }
            let value: f64 = cell
                .parse()
                .map_err(|_| at(col, format!("cannot read \"{cell}\" as a number")))?;
            if !value.is_finite() {
                return Err(at(col, format!("value {cell} is not finite")));
            }
            let (lo, hi, unit) = cell_range(names[col]);
            if !(lo..=hi).contains(&value) {
                let why = if names[col].ends_with("_sd") && value < 0.0 {
                    " (a corridor half-width is never negative)"
                } else {
                    ""
                };
                return Err(at(
                    col,
                    format!("must lie in [{lo}, {hi}] {unit}, got {cell}{why}"),
                ));
            }
            columns[col].push(value);
        }
    }
    Ok(columns)
}

/// The sample interval (s) of the `time_ms` column: at least 3 rows, from 0, uniformly spaced
/// by at least [`MIN_STEP_MS`].
pub(super) fn sample_step_s(time: &[f64], source: &str) -> Result<f64, ScenarioError> {
    if time.len() < 3 {
        return Err(ScenarioError(format!(
            "{source}: needs at least 3 data rows, found {}",
            time.len()
        )));
    }
    if time[0] != 0.0 {
        return Err(ScenarioError(format!(
            "{source}: data row 1, column `time_ms`: the record must start at 0 ms, got {}",
            time[0]
        )));
    }
    let step_ms = time[1] - time[0];
    if step_ms <= 0.0 {
        return Err(ScenarioError(format!(
            "{source}: data row 2, column `time_ms`: time must increase"
        )));
    }
    if step_ms < MIN_STEP_MS {
        return Err(ScenarioError(format!(
            "{source}: data row 2, column `time_ms`: the sample interval must be at least {MIN_STEP_MS} ms, got {step_ms} ms"
        )));
    }
    for (i, w) in time.windows(2).enumerate() {
        if ((w[1] - w[0]) - step_ms).abs() > 1e-6 * step_ms.max(1.0) {
            return Err(ScenarioError(format!(
                "{source}: data row {}, column `time_ms`: samples must be uniformly spaced ({step_ms} ms), got a step of {} ms",
                i + 2,
                w[1] - w[0]
            )));
        }
    }
    Ok(step_ms * 1e-3)
}

/// Absolute T1 translation (m) along one axis from its absolute acceleration (g), from rest:
/// digitised displacement channels are step-wise, and a spline through them has a noisy
/// second derivative (±5 g in z before an NBDL pulse).
pub(super) fn translation_from_rest_m(accel_g: &[f64], step_s: f64) -> Vec<f64> {
    let a: Vec<f64> = accel_g.iter().map(|a| a * G_M_PER_S2).collect();
    integrate_trapezoid(&integrate_trapezoid(&a, step_s, 0.0), step_s, 0.0)
}
