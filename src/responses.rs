//! Responses as defined in the NBDL analyses, one row per output sample.
//!
//! Frames: "lab" is inertial; "t1" moves and rotates with T1 (origin at C7/T1). Head
//! displacements are taken relative to T1's translation in lab axes, as the NBDL head
//! displacement channels are (∬ head acceleration − ∬ T1 acceleration, verified to < 1 mm).
//! Rotations are rotation-vector components (exact angles for planar motion): +y is
//! flexion, +x tilts the head to the right, +z turns it to the left. `head_local_*` is the
//! head's acceleration in the head's own axes (an accelerometer on the head), `head_*` in lab
//! axes. Section loads are those of the part above on the part below (tension +, flexion +):
//! `upper_neck_*` the head's on the neck at the occipital condyles in head axes,
//! `lower_neck_*` the neck's on T1 about the C7/T1 centre in T1 axes, and `load_cell_*` the same
//! load as a load cell under a potted T1 reads it: about the model's `load_cell_m` landmark (the
//! Kang et al. 2018 mini-sled's section), in T1 axes (the sled's, T1 being potted), tared for
//! the head and neck's weight at rest in the neutral posture, as a cell is zeroed with the
//! specimen hanging still before the test (no tare without gravity).

use crate::data::Data;
use crate::elements::total_wrench;
use crate::model::{Model, T1};
use crate::motion::T1State;
use crate::units::G_M_PER_S2;
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// A table of response samples with named columns (units in the names), stored flat: row after
/// row, so that recording a sample into reserved capacity allocates nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ResponseTable {
    pub columns: Vec<String>,
    values: Vec<f64>,
}

impl ResponseTable {
    /// An empty table of these columns.
    pub fn new(columns: Vec<String>) -> Self {
        ResponseTable {
            columns,
            values: Vec::new(),
        }
    }

    /// The number of rows (samples).
    pub fn len(&self) -> usize {
        self.values.len() / self.columns.len().max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Row `i` (panics past the last).
    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.columns.len();
        &self.values[i * w..(i + 1) * w]
    }

    pub fn last_row(&self) -> Option<&[f64]> {
        self.len().checked_sub(1).map(|i| self.row(i))
    }

    /// The rows in order.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, f64> {
        self.values.chunks_exact(self.columns.len().max(1))
    }

    /// Every value, row after row (rows × columns).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Append one row; it must have one value per column.
    pub fn push_row(&mut self, row: &[f64]) {
        assert_eq!(
            row.len(),
            self.columns.len(),
            "a row has one value per column"
        );
        self.values.extend_from_slice(row);
    }

    /// Room for `rows` more rows without reallocating.
    pub fn reserve_rows(&mut self, rows: usize) {
        self.values.reserve(rows * self.columns.len());
    }

    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// All samples of one column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows().map(|r| r[i]).collect())
    }

    /// Largest absolute value of a column.
    pub fn peak_abs(&self, name: &str) -> Option<f64> {
        self.signed_peak(name).map(f64::abs)
    }

    /// The value of largest magnitude of a column, with its sign.
    pub fn signed_peak(&self, name: &str) -> Option<f64> {
        Some(
            self.column(name)?
                .into_iter()
                .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m }),
        )
    }

    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        writeln!(out, "{}", self.columns.join(","))?;
        let mut line = Vec::new();
        for row in self.rows() {
            line.clear();
            for (i, &v) in row.iter().enumerate() {
                if i > 0 {
                    line.push(b',');
                }
                push_fixed6(&mut line, v);
            }
            line.push(b'\n');
            out.write_all(&line)?;
        }
        Ok(())
    }
}

/// Append `v` as `format!("{v:.6}")` does, without its cost (the general formatter was most
/// of a CLI run's time). Integer arithmetic where it is provably the same digits: |v| < 1e6
/// (so v·1e6 is within 2⁻¹³ of exact) and not within 1e-3 of a rounding tie.
fn push_fixed6(out: &mut Vec<u8>, v: f64) {
    use std::io::Write;
    let scaled = v.abs() * 1e6;
    if !scaled.is_finite() || scaled >= 1e12 {
        write!(out, "{v:.6}").expect("writing to a Vec cannot fail");
        return;
    }
    let whole = scaled as u64; // truncates: a cast, not a libm call
    let fraction = scaled - whole as f64;
    if (fraction - 0.5).abs() < 1e-3 {
        write!(out, "{v:.6}").expect("writing to a Vec cannot fail");
        return;
    }
    let micros = whole + u64::from(fraction > 0.5);
    if v.is_sign_negative() {
        out.push(b'-');
    }
    // most response cells are exactly zero (the channels out of the impact's plane)
    if micros == 0 {
        out.extend_from_slice(b"0.000000");
        return;
    }
    // digits two at a time, from a table: half the divisions
    const PAIRS: [[u8; 2]; 100] = {
        let mut table = [[0; 2]; 100];
        let mut i = 0;
        while i < 100 {
            table[i] = [b'0' + (i / 10) as u8, b'0' + (i % 10) as u8];
            i += 1;
        }
        table
    };
    let pair = |n: u64| PAIRS[n as usize];
    let mut text = [b'0'; 20];
    let (mut units, decimals) = (micros / 1_000_000, micros % 1_000_000);
    let n = text.len();
    text[n - 2..].copy_from_slice(&pair(decimals % 100));
    text[n - 4..n - 2].copy_from_slice(&pair(decimals / 100 % 100));
    text[n - 6..n - 4].copy_from_slice(&pair(decimals / 10_000));
    text[n - 7] = b'.';
    let mut start = n - 7;
    while units >= 10 {
        start -= 2;
        text[start..start + 2].copy_from_slice(&pair(units % 100));
        units /= 100;
    }
    if units > 0 || start == n - 7 {
        start -= 1;
        text[start] = b'0' + units as u8;
    }
    out.extend_from_slice(&text[start..]);
}

#[cfg(test)]
mod tests {
    use super::push_fixed6;

    /// The fast path writes exactly what `{:.6}` writes, over every magnitude, ties, signed
    /// zeros and non-finite values.
    #[test]
    fn fixed6_matches_the_standard_formatter() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut values = vec![
            0.0,
            -0.0,
            1e-7,
            -1e-7,
            5e-7,
            0.0078125,
            -0.0078125,
            0.5e-6,
            999_999.999_999_6,
            1e6,
            -1e6,
            123.456_789_5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
        ];
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mantissa = (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (state % 19) as i32 - 10;
            let sign = if state & 1 == 0 { 1.0 } else { -1.0 };
            values.push(sign * mantissa * 10f64.powi(exponent));
        }
        for v in values {
            let mut fast = Vec::new();
            push_fixed6(&mut fast, v);
            assert_eq!(
                String::from_utf8(fast).unwrap(),
                format!("{v:.6}"),
                "value {v:e}"
            );
        }
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];
const WRENCH: [&str; 6] = ["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"];

fn triple(prefix: &str, suffix: &str) -> [String; 3] {
    AXES.map(|a| format!("{prefix}{a}{suffix}"))
}

/// Column names for a model, in the order [`Recorder::record`] writes them.
pub fn columns(model: &Model) -> Vec<String> {
    let mut c = vec!["time_ms".to_string()];
    c.extend(triple("t1_", "_disp_mm"));
    c.extend(triple("t1_", "_accel_g"));
    c.extend(triple("t1_", "_rot_deg"));
    c.extend(triple("head_", "_accel_g"));
    c.extend(triple("head_local_", "_accel_g"));
    c.extend(triple("head_", "_rot_accel_rad_s2"));
    c.extend(triple("head_", "_rot_deg"));
    c.extend(triple("head_", "_disp_mm"));
    c.extend(triple("head_rel_t1_", "_rot_deg"));
    c.extend(triple("oc_", "_t1_mm"));
    c.extend(triple("head_cg_", "_t1_mm"));
    c.extend(["neck_x_rot_deg", "neck_y_rot_deg", "neck_length_mm"].map(String::from));
    c.extend(WRENCH.map(|w| format!("upper_neck_{w}")));
    c.extend(WRENCH.map(|w| format!("lower_neck_{w}")));
    c.extend(WRENCH.map(|w| format!("load_cell_{w}")));
    for level in &model.levels {
        c.extend(triple(&format!("level_{}_", level.name), "_rot_deg"));
    }
    for b in &model.bushings {
        c.extend(WRENCH.map(|w| format!("bushing_{}_{w}", b.name)));
    }
    c.extend(
        model
            .ligaments
            .iter()
            .map(|l| format!("ligament_{}_n", l.name)),
    );
    c.extend(model.facets.iter().map(|f| format!("facet_{}_n", f.name)));
    c.extend(model.muscles.iter().map(|m| format!("muscle_{}_n", m.name)));
    c.extend(
        model
            .muscles
            .iter()
            .map(|m| format!("muscle_{}_activation", m.name)),
    );
    c.extend(
        model
            .muscles
            .iter()
            .map(|m| format!("muscle_{}_excitation", m.name)),
    );
    c
}

/// Where each column of a model's responses lies: `at(name)` is its index (a name that is no
/// column is a programming error, and panics).
pub fn column_positions(model: &Model) -> impl Fn(&str) -> usize {
    let names = columns(model);
    move |n: &str| {
        names
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("responses lack {n}"))
    }
}

/// Samples responses; remembers the neutral geometry they are measured from.
#[derive(Debug, Clone)]
pub struct Recorder {
    pub table: ResponseTable,
    head_com_neutral: Point3<f64>,
    t1_origin_neutral: Point3<f64>,
    neck_angles_neutral: (f64, f64),
    t1_rotation: ContinuousRotation,
    head_rotation: ContinuousRotation,
    head_rel_t1_rotation: ContinuousRotation,
    /// What the load cell reads with the head and neck at rest in the neutral posture (N, N·m):
    /// their weight. Taken off every sample.
    load_cell_tare: [f64; 6],
}

fn rotvec_deg(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.scaled_axis().map(f64::to_degrees)
}

/// Rotation vector that stays continuous past 180°: the quaternion is kept in the
/// hemisphere of the previous sample, so the angle runs on to 360°.
#[derive(Debug, Clone, Copy)]
struct ContinuousRotation {
    previous: nalgebra::Quaternion<f64>,
}

impl ContinuousRotation {
    fn new() -> Self {
        ContinuousRotation {
            previous: nalgebra::Quaternion::identity(),
        }
    }

    fn rotvec_deg(&mut self, q: &UnitQuaternion<f64>) -> Vector3<f64> {
        let mut q = q.into_inner();
        if q.dot(&self.previous) < 0.0 {
            q = -q;
        }
        self.previous = q;
        let sin_half = q.imag().norm();
        if sin_half < 1e-12 {
            return q.imag().map(|v| (2.0 * v).to_degrees());
        }
        q.imag() * (2.0 * sin_half.atan2(q.w) / sin_half).to_degrees()
    }
}

/// T1→OC vector in the T1 frame (m).
fn neck_link(model: &Model, data: &Data) -> (Point3<f64>, Vector3<f64>) {
    let lm = &model.landmarks;
    let t1_origin = data.kin.point(T1, &lm.t1_origin_local_m);
    let oc = data.kin.point(lm.head, &lm.oc_local_m);
    (
        t1_origin,
        data.kin.rotation(T1).transpose() * (oc - t1_origin),
    )
}

/// Lateral angle (out of the sagittal plane, towards −y: about +x) and sagittal angle (about
/// y, from the vertical) of a T1-frame vector (rad).
fn link_angles(d: &Vector3<f64>) -> (f64, f64) {
    ((-d.y).atan2(d.x.hypot(d.z)), d.x.atan2(d.z))
}

/// The load cell's reading with every body above T1 at rest in the neutral posture: their
/// weight, carried down to T1 (T1 axes are the lab's at neutral).
fn static_load_cell_reading(model: &Model) -> [f64; 6] {
    let t1 = &model.bodies[T1];
    let cell = t1.neutral_com_m + model.landmarks.load_cell_local_m;
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for body in &model.bodies[T1 + 1..] {
        let weight = model.gravity_m_per_s2 * body.mass_kg;
        force += weight;
        moment += (body.neutral_com_m - cell).cross(&weight);
    }
    [force.x, force.y, force.z, moment.x, moment.y, moment.z]
}

impl Recorder {
    pub fn new(model: &Model) -> Self {
        let data = Data::new(model);
        Recorder {
            table: ResponseTable::new(columns(model)),
            head_com_neutral: model.bodies[model.landmarks.head].neutral_com_m,
            t1_origin_neutral: model.bodies[T1].neutral_com_m + model.landmarks.t1_origin_local_m,
            neck_angles_neutral: link_angles(&neck_link(model, &data).1),
            t1_rotation: ContinuousRotation::new(),
            head_rotation: ContinuousRotation::new(),
            head_rel_t1_rotation: ContinuousRotation::new(),
            load_cell_tare: static_load_cell_reading(model),
        }
    }

    /// Ready for a new run of the same model: no rows (their room kept), every rotation
    /// unwound; the columns, the neutral pose and the tare stay.
    pub fn reset(&mut self) {
        self.table.values.clear();
        self.t1_rotation = ContinuousRotation::new();
        self.head_rotation = ContinuousRotation::new();
        self.head_rel_t1_rotation = ContinuousRotation::new();
    }

    /// Append one row for the current state; `data` must hold the forces and accelerations
    /// of this instant (i.e. after `step::start_and_evaluate`). Into reserved capacity
    /// ([`ResponseTable::reserve_rows`]) it allocates nothing.
    pub fn record(&mut self, model: &Model, t1: &T1State, data: &Data) {
        let kin = &data.kin;
        let head = model.landmarks.head;
        let r_t1 = kin.rotation(T1);
        let q_t1 = kin.orientation(T1);
        let width = self.table.columns.len();
        let row = &mut self.table.values;
        let start = row.len();
        row.push(data.time_s * 1e3);
        // the T1 body's pose as simulated (lab frame), not the prescription it was given
        let (t1_origin, link) = neck_link(model, data);
        row.extend(((t1_origin - self.t1_origin_neutral) * 1e3).iter());
        row.extend((t1.acceleration_m_per_s2 / G_M_PER_S2).iter());
        row.extend(self.t1_rotation.rotvec_deg(q_t1).iter());
        let head_accel_g = data.acceleration_m_per_s2[head] / G_M_PER_S2;
        row.extend(head_accel_g.iter());
        // as a head-mounted accelerometer reads it (no gravity: the model's runs have none)
        row.extend((kin.rotation(head).transpose() * head_accel_g).iter());
        row.extend(data.angular_acceleration_rad_per_s2[head].iter());
        row.extend(self.head_rotation.rotvec_deg(kin.orientation(head)).iter());
        let head_rel_t1 =
            (kin.com_m[head] - self.head_com_neutral) - (t1_origin - self.t1_origin_neutral);
        row.extend((head_rel_t1 * 1e3).iter());
        row.extend(
            self.head_rel_t1_rotation
                .rotvec_deg(&(q_t1.inverse() * kin.orientation(head)))
                .iter(),
        );

        row.extend((link * 1e3).iter());
        row.extend(((r_t1.transpose() * (kin.com_m[head] - t1_origin)) * 1e3).iter());
        let (lateral, sagittal) = link_angles(&link);
        row.push((lateral - self.neck_angles_neutral.0).to_degrees());
        row.push((sagittal - self.neck_angles_neutral.1).to_degrees());
        row.push(link.norm() * 1e3);

        // load of the head on the neck's top section at the OC, head frame (fz tension +, my flexion +)
        let w = total_wrench(data.forces.tissue(), head);
        let oc = kin.point(head, &model.landmarks.oc_local_m);
        let moment_oc = w.torque_nm + (kin.com_m[head] - oc).cross(&w.force_n);
        let r_head_t = kin.rotation(head).transpose();
        row.extend((-(r_head_t * w.force_n)).iter());
        row.extend((-(r_head_t * moment_oc)).iter());
        // load of the neck on T1 about the C7/T1 centre, T1 frame (a load cell under T1)
        let w = total_wrench(data.forces.tissue(), T1);
        let moment_t1 = w.torque_nm + (kin.com_m[T1] - t1_origin).cross(&w.force_n);
        row.extend((r_t1.transpose() * w.force_n).iter());
        row.extend((r_t1.transpose() * moment_t1).iter());
        // the same load about the load cell under T1, less the weight at rest (the tare)
        let cell = kin.point(T1, &model.landmarks.load_cell_local_m);
        let moment_cell = moment_t1 + (t1_origin - cell).cross(&w.force_n);
        let force = r_t1.transpose() * w.force_n;
        let moment = r_t1.transpose() * moment_cell;
        let reading = [force.x, force.y, force.z, moment.x, moment.y, moment.z];
        row.extend(reading.iter().zip(self.load_cell_tare).map(|(r, t)| r - t));

        for level in &model.levels {
            row.extend(
                rotvec_deg(
                    &(kin.orientation(level.lower).inverse() * kin.orientation(level.upper)),
                )
                .iter(),
            );
        }
        for b in &data.bushings {
            row.extend(b.force_n.iter().chain(b.moment_nm.iter()));
        }
        row.extend(data.ligaments.iter().map(|l| l.force_n));
        row.extend(data.facets.iter().map(|f| f.force_n));
        row.extend(data.muscles.iter().map(|m| m.force_n));
        row.extend(data.muscles.iter().map(|m| m.activation));
        row.extend(data.muscles.iter().map(|m| m.excitation));
        debug_assert_eq!(row.len() - start, width);
    }
}
