//! The sagittal layout, the NBDL records' own: exactly [`COLUMNS`], T1 moving in x and z and
//! rotating about y, the six head channels as the reference.

use super::rows::{error, read_columns, sample_step_s, translation_from_rest_m, SledTest};
use crate::motion::MotionSamples;
use crate::scenario::load_case::{LoadDirection, ReferenceResponse, ScenarioError};

/// The exact columns of a sagittal sled-test CSV, in order (units in the names).
pub const COLUMNS: [&str; 12] = [
    "time_ms",
    "t1_x_accel_g",
    "t1_z_accel_g",
    "t1_y_rot_deg",
    "t1_x_disp_mm",
    "t1_z_disp_mm",
    "head_x_accel_g",
    "head_z_accel_g",
    "head_y_rot_accel_rad_s2",
    "head_y_rot_deg",
    "head_x_disp_mm",
    "head_z_disp_mm",
];

/// The head channels, which become the reference response.
pub const HEAD_CHANNELS: std::ops::Range<usize> = 6..12;

/// What the model makes of a sagittal file, for the scenario's description.
const LAYOUT: &str = "sagittal (NBDL) layout: T1 x and z integrated twice from the \
                      accelerations, its y rotation as given, T1 displacement columns unused; \
                      load frontal";

/// A header is the sagittal layout's if it names a T1 displacement, which the 3D layout has
/// not (it is then checked against [`COLUMNS`]).
pub(super) fn is_sagittal(names: &[&str]) -> bool {
    names
        .iter()
        .any(|n| *n == "t1_x_disp_mm" || *n == "t1_z_disp_mm")
}

/// The head channels of an NBDL record, the ones every NBDL reference is expected to have.
pub fn nbdl_channels() -> Vec<String> {
    HEAD_CHANNELS.map(|c| COLUMNS[c].to_string()).collect()
}

/// The data rows after a sagittal header `names` at `header_line`.
pub(super) fn parse<'a>(
    lines: impl Iterator<Item = (usize, &'a str)>,
    header_line: usize,
    names: &[&str],
    source: &str,
) -> Result<SledTest, ScenarioError> {
    if names != COLUMNS {
        let missing: Vec<&str> = COLUMNS
            .iter()
            .filter(|c| !names.contains(c))
            .copied()
            .collect();
        let unexpected: Vec<&str> = names
            .iter()
            .filter(|c| !COLUMNS.contains(c))
            .copied()
            .collect();
        return Err(error(
            source,
            header_line,
            format!(
                "the header must be exactly `{}`; missing: [{}], unexpected: [{}]{}",
                COLUMNS.join(","),
                missing.join(", "),
                unexpected.join(", "),
                if missing.is_empty() && unexpected.is_empty() {
                    " (the order differs)"
                } else {
                    ""
                }
            ),
        ));
    }
    let columns = read_columns(
        lines,
        source,
        &COLUMNS,
        |c| HEAD_CHANNELS.contains(&c),
        "a head column",
    )?;
    let time = &columns[0];
    let step_s = sample_step_s(time, source)?;

    // the digitised T1 displacements are not used: see translation_from_rest_m
    let mut motion = MotionSamples::still(step_s, time.len());
    motion.translation_m[0] = translation_from_rest_m(&columns[1], step_s);
    motion.translation_m[2] = translation_from_rest_m(&columns[2], step_s);
    motion.rotation_rad[1] = columns[3].iter().map(|r| r.to_radians()).collect();

    // an empty head column collected no values: the record lacks that channel
    let channels = HEAD_CHANNELS
        .filter(|&c| !columns[c].is_empty())
        .map(|c| (COLUMNS[c].to_string(), columns[c].clone()))
        .collect();
    Ok(SledTest {
        motion,
        reference: ReferenceResponse {
            step_s,
            channels,
            corridor_sd: Vec::new(),
            expected: nbdl_channels(),
            window: Default::default(),
        },
        load: LoadDirection::Frontal,
        pdof_deg: 0.0,
        layout: LAYOUT.to_string(),
    })
}
