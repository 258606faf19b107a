//! Muscle paths through frictionless via points: length and lengthening velocity of each
//! muscle, and its tension applied along every segment to the bodies the segment joins
//! (origin, insertion and the via-point vertebrae of the curved-muscle model).

use super::WrenchBuffer;
use crate::data::Kinematics;
use crate::model::{Model, T1};
use crate::step::{Row, System};
use nalgebra::{Point3, Vector3, Vector6};
use std::ops::Range;

/// Per-muscle state: path geometry, activation and force.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MuscleState {
    /// Neural excitation u ∈ [0, 1] set by the controller.
    pub excitation: f64,
    /// Excitation state (first activation stage), in [0, 1].
    pub excitation_state: f64,
    /// Active state A, in [0, 1].
    pub activation: f64,
    /// Path length (m).
    pub length_m: f64,
    /// Rate of change of the path length (m/s).
    pub lengthening_velocity_m_per_s: f64,
    /// Lengthening velocity low-passed for the force-velocity relation (m/s).
    pub filtered_velocity_m_per_s: f64,
    /// Tension (N).
    pub force_n: f64,
}

/// Lab-frame path points, their velocities and the unit directions of every muscle, indexed
/// like `Model::muscle_points` (the direction at point i points to point i + 1 of the same muscle).
#[derive(Debug, Clone, Default)]
pub struct MusclePaths {
    pub points_m: Vec<Point3<f64>>,
    pub velocities_m_per_s: Vec<Vector3<f64>>,
    pub directions: Vec<Vector3<f64>>,
}

impl MusclePaths {
    pub fn new(model: &Model) -> Self {
        let n = model.muscle_points.len();
        MusclePaths {
            points_m: vec![Point3::origin(); n],
            velocities_m_per_s: vec![Vector3::zeros(); n],
            directions: vec![Vector3::zeros(); n],
        }
    }
}

/// Update every muscle's path points, directions, length and lengthening velocity.
pub fn update(
    model: &Model,
    kin: &Kinematics,
    states: &mut [MuscleState],
    paths: &mut MusclePaths,
) {
    // each point once: position and velocity share the rotated arm
    for ((p, point), velocity) in model
        .muscle_points
        .iter()
        .zip(&mut paths.points_m)
        .zip(&mut paths.velocities_m_per_s)
    {
        let arm = kin.rotation[p.body] * p.local_m;
        *point = kin.com_m[p.body] + arm;
        *velocity =
            kin.velocity_m_per_s[p.body] + kin.angular_velocity_rad_per_s[p.body].cross(&arm);
    }
    for (muscle, state) in model.muscles.iter().zip(states.iter_mut()) {
        let (mut length, mut rate) = (0.0, 0.0);
        let range = muscle.points.start..muscle.points.end;
        let (points, velocities) = (
            &paths.points_m[range.clone()],
            &paths.velocities_m_per_s[range.clone()],
        );
        for ((p, v), direction) in points
            .windows(2)
            .zip(velocities.windows(2))
            .zip(&mut paths.directions[range])
        {
            let span = p[1] - p[0];
            let l = span.norm();
            *direction = span * (1.0 / l); // one division, not three
            length += l;
            // on one body the relative velocity ω × span is normal to the segment: it adds nothing
            rate += direction.dot(&(v[1] - v[0]));
        }
        state.length_m = length;
        state.lengthening_velocity_m_per_s = rate;
    }
}

/// Apply each muscle's tension along its segments (pulling every point towards its neighbours).
/// Each point takes the net of its two segments, T·(d_out − d_in): one torque per point, not
/// two per segment; a segment internal to one body contributes a cancelling pair.
pub fn apply_tension(
    model: &Model,
    kin: &Kinematics,
    states: &[MuscleState],
    paths: &MusclePaths,
    buffer: &mut WrenchBuffer,
) {
    buffer.clear();
    for (muscle, state) in model.muscles.iter().zip(states) {
        if state.force_n == 0.0 {
            continue;
        }
        for (i, incoming, outgoing) in point_segments(muscle, paths) {
            let body = model.muscle_points[i].body;
            buffer.add_force_at(
                body,
                kin.com(body),
                &paths.points_m[i],
                &(outgoing * state.force_n - incoming * state.force_n),
            );
        }
    }
}

/// Each path point of a muscle with the unit directions of its incoming and outgoing segments
/// (zero before the origin and after the insertion).
fn point_segments<'a>(
    muscle: &crate::model::Muscle,
    paths: &'a MusclePaths,
) -> impl Iterator<Item = (usize, Vector3<f64>, Vector3<f64>)> + 'a {
    let (first, last) = (muscle.points.start, muscle.points.end - 1);
    (first..=last).map(move |i| {
        let incoming = if i > first {
            paths.directions[i - 1]
        } else {
            Vector3::zeros()
        };
        let outgoing = if i < last {
            paths.directions[i]
        } else {
            Vector3::zeros()
        };
        (i, incoming, outgoing)
    })
}

/// What [`linearize`] keeps of every muscle for the implicit step's updates after its solve.
#[derive(Debug, Clone, Default)]
pub struct MuscleJacobians {
    /// Each muscle's rate Jacobian, one row per body it touches, at `ranges[muscle]`.
    pub rows: Vec<Row>,
    pub ranges: Vec<Range<usize>>,
    /// dT/d(filtered lengthening velocity) (N·s/m) the solve took; 0 for a slack muscle.
    pub damping_n_s_per_m: Vec<f64>,
}

impl MuscleJacobians {
    /// The change of a muscle's lengthening rate (m/s) that the bodies' twist changes make.
    pub fn rate_change(&self, muscle: usize, change: &[Vector6<f64>]) -> f64 {
        self.rows[self.ranges[muscle].clone()]
            .iter()
            .filter(|r| r.body != T1)
            .map(|r| r.row.dot(&change[r.body]))
            .sum()
    }
}

/// On a step that keeps the last matrix: each tensed muscle's drift of its filtered velocity,
/// with the rate Jacobian and damping of the step that built it.
pub fn add_increments(
    model: &Model,
    states: &[MuscleState],
    jacobians: &MuscleJacobians,
    system: &mut System,
) {
    let (w_start, w_end) = model.activation_rates.velocity_filter_ramp_weights();
    for (n, state) in states.iter().enumerate() {
        let damping = jacobians.damping_n_s_per_m[n];
        if damping <= 0.0 {
            continue;
        }
        let drift = (w_start + w_end)
            * (state.lengthening_velocity_m_per_s - state.filtered_velocity_m_per_s);
        system.add_increment(&jacobians.rows[jacobians.ranges[n].clone()], damping * drift);
    }
}

/// Add every tensed muscle's stiffness and force-velocity damping to the implicit step's system,
/// and keep each muscle's rate Jacobian and damping (`jacobians`) for the updates after the
/// solve. The force follows the filtered velocity, which moves over the step by
/// (1 − e^(−h/τ))·(rate − filtered) plus `w_end` times the rate's change.
pub fn linearize(
    model: &Model,
    kin: &Kinematics,
    states: &[MuscleState],
    paths: &MusclePaths,
    jacobians: &mut MuscleJacobians,
    system: &mut System,
) {
    let p = &model.muscle_parameters;
    let (w_start, w_end) = model.activation_rates.velocity_filter_ramp_weights();
    let MuscleJacobians {
        rows,
        ranges,
        damping_n_s_per_m,
    } = jacobians;
    rows.clear();
    ranges.clear();
    damping_n_s_per_m.clear();
    for (muscle, state) in model.muscles.iter().zip(states) {
        let start = rows.len();
        // lengthening rate = Σ (d_in − d_out)·ṗ over the points
        for (i, incoming, outgoing) in point_segments(muscle, paths) {
            let body = model.muscle_points[i].body;
            let arm = paths.points_m[i] - kin.com(body);
            let row = Row::point(body, &arm, &(incoming - outgoing));
            match rows[start..].iter_mut().find(|r| r.body == body) {
                Some(r) => r.row += row.row,
                None => rows.push(row),
            }
        }
        ranges.push(start..rows.len());
        if state.force_n <= 0.0 {
            damping_n_s_per_m.push(0.0);
            continue;
        }
        let (stiffness, damping) = super::muscle_force::tension_slopes(
            muscle,
            state.activation,
            muscle.relative_length(state.length_m),
            state.filtered_velocity_m_per_s / muscle.max_velocity_m_per_s,
            p,
        );
        damping_n_s_per_m.push(damping);
        let drift = (w_start + w_end)
            * (state.lengthening_velocity_m_per_s - state.filtered_velocity_m_per_s);
        system.add_scalar(&rows[start..], damping * w_end, stiffness, damping * drift);
    }
}
