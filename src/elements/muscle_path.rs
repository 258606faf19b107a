//! Muscle paths through frictionless via points: length and lengthening velocity of each
//! muscle, and its tension applied along every segment to the bodies the segment joins
//! (origin, insertion and the via-point vertebrae of the curved-muscle model).

use super::muscle_force::{self, MuscleState};
use super::WrenchBuffer;
use crate::chain_system::{ChainSystem, JacobianRow};
use crate::kinematics::Kinematics;
use crate::model::{Model, Muscle};
use nalgebra::{Point3, Vector3, Vector6};

/// Lab-frame path points of every muscle and their rows of its rate Jacobian, both indexed like
/// `Model::muscle_points`.
#[derive(Debug, Clone, Default)]
pub struct MusclePaths {
    pub points_m: Vec<Point3<f64>>,
    /// Each point's arm from its body's CoM, lab frame (m).
    arms_m: Vec<Vector3<f64>>,
    /// Each point's row of its muscle's rate Jacobian: the lengthening rate is Σ rowᵀ·(v, ω)
    /// (m/s) over the muscle's points, and a tension T puts the wrench −T·row on each point's
    /// body (N, N·m about its CoM). The rate, the tension's wrenches and the implicit step's
    /// Jacobian all take these rows.
    pub rows: Vec<JacobianRow>,
    /// Each point's segment to the next point of the whole list: its length (m) and unit
    /// direction, by components. A muscle's last point's entry spans to the next muscle and is
    /// not read. Flat arrays, so that the square roots and divisions run in vector registers.
    segment_lengths_m: Vec<f64>,
    directions: [Vec<f64>; 3],
}

crate::reset_from_fields!(MusclePaths {
    points_m,
    arms_m,
    rows,
    segment_lengths_m,
    directions,
});

impl MusclePaths {
    pub fn new(model: &Model) -> Self {
        let n = model.muscle_points.len();
        MusclePaths {
            points_m: vec![Point3::origin(); n],
            arms_m: vec![Vector3::zeros(); n],
            rows: zero_rows(model),
            segment_lengths_m: vec![0.0; n],
            directions: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        }
    }

    /// The change of a muscle's lengthening rate (m/s) that the bodies' twist changes make, on
    /// the rows of the last [`update`] (zero for T1, which the solve does not move).
    pub fn rate_change(&self, muscle: &Muscle, change: &[Vector6<f64>]) -> f64 {
        // by components, summed once: one horizontal sum per muscle, not per row
        self.rows[muscle.points.clone()]
            .iter()
            .fold(Vector6::zeros(), |sum, r| {
                sum + r.row.component_mul(&change[r.body])
            })
            .sum()
    }
}

/// Every consecutive pair of points' span: its length (m) and unit direction.
fn segments(points: &[Point3<f64>], lengths: &mut [f64], directions: &mut [Vec<f64>; 3]) {
    let [dx, dy, dz] = directions;
    let n = points.len().saturating_sub(1);
    for i in 0..n {
        let (a, b) = (&points[i], &points[i + 1]);
        let (x, y, z) = (b.x - a.x, b.y - a.y, b.z - a.z);
        // as nalgebra's norm: ((x² + y²) + z²)^½, then one division, not three
        let l = ((x * x + y * y) + z * z).sqrt();
        let inverse = 1.0 / l;
        lengths[i] = l;
        dx[i] = x * inverse;
        dy[i] = y * inverse;
        dz[i] = z * inverse;
    }
}

/// One zero row per path point, on the point's body.
fn zero_rows(model: &Model) -> Vec<JacobianRow> {
    model
        .muscle_points
        .iter()
        .map(|p| JacobianRow {
            body: p.body,
            row: Vector6::zeros(),
        })
        .collect()
}

/// Update every muscle's path points, rate Jacobian, length and lengthening velocity.
pub fn update(
    model: &Model,
    kin: &Kinematics,
    states: &mut [MuscleState],
    paths: &mut MusclePaths,
) {
    for ((p, point), arm) in model
        .muscle_points
        .iter()
        .zip(&mut paths.points_m)
        .zip(&mut paths.arms_m)
    {
        *arm = kin.rotation[p.body] * p.local_m;
        *point = kin.com_m[p.body] + *arm;
    }
    segments(
        &paths.points_m,
        &mut paths.segment_lengths_m,
        &mut paths.directions,
    );
    let [dx, dy, dz] = &paths.directions;
    for (muscle, state) in model.muscles.iter().zip(states.iter_mut()) {
        let range = muscle.points.clone();
        let last = range.end - 1;
        let arms = &paths.arms_m[range.clone()];
        let rows = &mut paths.rows[range.clone()];
        // each point's velocity ṗ = v + ω × arm enters the rate as (d_in − d_out)·ṗ, with d the
        // segments' unit directions: w·v + (arm × w)·ω for w = d_in − d_out
        let (mut length, mut incoming) = (0.0, Vector3::zeros());
        // the rate's terms by components, summed once
        let (mut linear, mut angular) = (Vector3::zeros(), Vector3::zeros());
        for ((i, arm), r) in range.zip(arms).zip(rows.iter_mut()) {
            let outgoing = if i < last {
                length += paths.segment_lengths_m[i];
                Vector3::new(dx[i], dy[i], dz[i])
            } else {
                Vector3::zeros()
            };
            let w = incoming - outgoing;
            *r = JacobianRow::point(r.body, arm, &w);
            linear += w.component_mul(&kin.velocity_m_per_s[r.body]);
            angular += r
                .row
                .fixed_rows::<3>(3)
                .component_mul(&kin.angular_velocity_rad_per_s[r.body]);
            incoming = outgoing;
        }
        state.length_m = length;
        state.lengthening_velocity_m_per_s = linear.sum() + angular.sum();
    }
}

/// Apply each muscle's tension T: −T·row at each of its points, T·(d_out − d_in) with its
/// moment (a segment internal to one body adds a cancelling pair).
pub fn apply_tension(
    model: &Model,
    states: &[MuscleState],
    paths: &MusclePaths,
    buffer: &mut WrenchBuffer,
) {
    buffer.clear();
    for (muscle, state) in model.muscles.iter().zip(states) {
        if state.force_n == 0.0 {
            continue;
        }
        for r in &paths.rows[muscle.points.clone()] {
            let w = &mut buffer.wrenches[r.body];
            w.force_n -= r.row.fixed_rows::<3>(0) * state.force_n;
            w.torque_nm -= r.row.fixed_rows::<3>(3) * state.force_n;
        }
    }
}

/// What [`linearize`] keeps of every muscle for the steps that reuse its matrix.
#[derive(Debug, Clone)]
pub struct MuscleDamping {
    /// dT/d(filtered lengthening velocity) (N·s/m) the solve took; 0 for a slack muscle.
    pub damping_n_s_per_m: Vec<f64>,
}

crate::reset_from_fields!(MuscleDamping { damping_n_s_per_m });

impl MuscleDamping {
    pub fn new(model: &Model) -> Self {
        MuscleDamping {
            damping_n_s_per_m: Vec::with_capacity(model.muscles.len()),
        }
    }
}

/// On a step that keeps the last matrix: each tensed muscle's drift of its filtered velocity,
/// with the damping of the step that built the matrix and the rate Jacobian of this one (the
/// right-hand side is exact; only the matrix lags).
pub fn add_increments(
    model: &Model,
    states: &[MuscleState],
    paths: &MusclePaths,
    kept: &MuscleDamping,
    system: &mut ChainSystem,
) {
    let (w_start, w_end) = model.activation_rates.velocity_filter_ramp_weights();
    for ((muscle, state), &damping) in model
        .muscles
        .iter()
        .zip(states)
        .zip(&kept.damping_n_s_per_m)
    {
        if damping <= 0.0 {
            continue;
        }
        let drift = (w_start + w_end)
            * (state.lengthening_velocity_m_per_s - state.filtered_velocity_m_per_s);
        system.add_increment(&paths.rows[muscle.points.clone()], damping * drift);
    }
}

/// Add every tensed muscle's stiffness and force-velocity damping to the implicit step's system,
/// on its rate Jacobian (`paths`), and keep each muscle's damping in `kept` for the steps that
/// reuse the matrix. The force follows the filtered velocity, which moves over the step by
/// (1 − e^(−h/τ))·(rate − filtered) plus `w_end` times the rate's change.
pub fn linearize(
    model: &Model,
    states: &[MuscleState],
    paths: &MusclePaths,
    kept: &mut MuscleDamping,
    system: &mut ChainSystem,
) {
    let p = &model.muscle_parameters;
    let (w_start, w_end) = model.activation_rates.velocity_filter_ramp_weights();
    kept.damping_n_s_per_m.clear();
    for (muscle, state) in model.muscles.iter().zip(states) {
        if state.force_n <= 0.0 {
            kept.damping_n_s_per_m.push(0.0);
            continue;
        }
        let (stiffness, damping) = muscle_force::tension_slopes(
            muscle,
            state.activation,
            muscle.relative_length(state.length_m),
            state.filtered_velocity_m_per_s / muscle.max_velocity_m_per_s,
            p,
        );
        kept.damping_n_s_per_m.push(damping);
        let drift = (w_start + w_end)
            * (state.lengthening_velocity_m_per_s - state.filtered_velocity_m_per_s);
        system.add_scalar(
            &paths.rows[muscle.points.clone()],
            damping * w_end,
            stiffness,
            damping * drift,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Data;
    use nalgebra::UnitQuaternion;

    #[test]
    fn a_tension_is_internal_and_its_power_is_minus_tension_times_the_lengthening_rate() {
        // a muscle pulls its bodies towards each other: its wrenches sum to no force and no
        // moment about the origin, and the power they put into the bodies is −T·(dL/dt)
        // (virtual power), on any pose and twists
        let model = Model::default_model();
        let mut data = Data::new(&model);
        let kin = &mut data.kin;
        for i in 0..model.n_bodies() {
            let s = i as f64;
            kin.com_m[i] += Vector3::new(0.004 * s.sin(), 0.002 * s.cos(), -0.001 * s);
            kin.orientation[i] =
                UnitQuaternion::from_scaled_axis(Vector3::new(0.05 * s.cos(), 0.1 * s.sin(), 0.03));
            kin.velocity_m_per_s[i] = Vector3::new(2.0 - 0.3 * s, 0.4 * s.sin(), -0.5 * s.cos());
            kin.angular_velocity_rad_per_s[i] = Vector3::new(3.0 * s.cos(), -12.0 + s, 2.0);
        }
        kin.refresh_rotations();
        update(&model, &data.kin, &mut data.muscles, &mut data.muscle_paths);
        let mut buffer = WrenchBuffer::new(model.n_bodies());
        for n in 0..model.muscles.len() {
            let tension_n = 150.0;
            let mut states = data.muscles.clone();
            states.iter_mut().for_each(|m| m.force_n = 0.0);
            states[n].force_n = tension_n;
            apply_tension(&model, &states, &data.muscle_paths, &mut buffer);
            let (mut force, mut moment, mut power) = (Vector3::zeros(), Vector3::zeros(), 0.0);
            for (i, w) in buffer.wrenches.iter().enumerate() {
                force += w.force_n;
                moment += data.kin.com_m[i].coords.cross(&w.force_n) + w.torque_nm;
                power += w.force_n.dot(&data.kin.velocity_m_per_s[i])
                    + w.torque_nm.dot(&data.kin.angular_velocity_rad_per_s[i]);
            }
            let name = &model.muscles[n].name;
            assert!(force.norm() < 1e-9 * tension_n, "{name}: net force {force}");
            assert!(
                moment.norm() < 1e-9 * tension_n,
                "{name}: net moment {moment}"
            );
            let expected = -tension_n * states[n].lengthening_velocity_m_per_s;
            assert!(
                (power - expected).abs() < 1e-9 * tension_n,
                "{name}: power {power} W against {expected} W"
            );
        }
    }
}
