//! [`crate::elements::muscle_path`] for [`super::LANES`] runs at once: each muscle's path
//! points, rate Jacobian rows, length and lengthening rate, and its tension's wrenches.

use super::{KinematicsLanes, Lane, Vector3Lanes, LANES};
use crate::elements::muscle_force::MuscleState;
use crate::elements::muscle_path::MusclePaths;
use crate::model::Model;
use nalgebra::{Point3, Vector6};
use wide::CmpEq;

/// Every path point's lane values, indexed like `Model::muscle_points`, and every muscle's.
#[derive(Debug, Clone)]
pub struct MusclePathsLanes {
    /// Lab-frame path points (m).
    pub points_m: Vec<Vector3Lanes>,
    /// Each point's arm from its body's CoM, lab frame (m).
    arms_m: Vec<Vector3Lanes>,
    /// Each point's row of its muscle's rate Jacobian, (w, arm × w) as in `MusclePaths::rows`.
    pub rows: Vec<[Lane; 6]>,
    /// Each point's span to the next point of the list: its length (m) and unit direction.
    segment_lengths_m: Vec<Lane>,
    directions: Vec<Vector3Lanes>,
    /// Each muscle's path length (m) and lengthening rate (m/s).
    pub length_m: Vec<Lane>,
    pub lengthening_velocity_m_per_s: Vec<Lane>,
}

impl MusclePathsLanes {
    pub fn new(model: &Model) -> Self {
        let n = model.muscle_points.len();
        let m = model.muscles.len();
        MusclePathsLanes {
            points_m: vec![Vector3Lanes::default(); n],
            arms_m: vec![Vector3Lanes::default(); n],
            rows: vec![[Lane::ZERO; 6]; n],
            segment_lengths_m: vec![Lane::ZERO; n],
            directions: vec![Vector3Lanes::default(); n],
            length_m: vec![Lane::ZERO; m],
            lengthening_velocity_m_per_s: vec![Lane::ZERO; m],
        }
    }

    /// Write lane `l`'s path points, rows, lengths and lengthening rates into its run's scalar
    /// state, as `muscle_path::update` would have left them, for the scalar stages after it.
    pub fn scatter(&self, l: usize, paths: &mut MusclePaths, states: &mut [MuscleState]) {
        for ((point, lanes), (row, r)) in paths
            .points_m
            .iter_mut()
            .zip(&self.points_m)
            .zip(paths.rows.iter_mut().zip(&self.rows))
        {
            let [x, y, z] = lanes.lane(l);
            *point = Point3::new(x, y, z);
            row.row = Vector6::from_fn(|c, _| r[c].as_array_ref()[l]);
        }
        for ((s, length), rate) in states
            .iter_mut()
            .zip(&self.length_m)
            .zip(&self.lengthening_velocity_m_per_s)
        {
            s.length_m = length.as_array_ref()[l];
            s.lengthening_velocity_m_per_s = rate.as_array_ref()[l];
        }
    }
}

/// As `muscle_path::update`, each lane its run's.
pub fn update(model: &Model, kin: &KinematicsLanes, paths: &mut MusclePathsLanes) {
    for ((p, point), arm) in model
        .muscle_points
        .iter()
        .zip(&mut paths.points_m)
        .zip(&mut paths.arms_m)
    {
        // R·local as nalgebra's product: ((r₀·x + r₁·y) + r₂·z) along each row
        let [r0, r1, r2] = &kin.rotation_rows[p.body];
        let local = p.local_m;
        let row_times = |r: &Vector3Lanes| (r.x * local.x + r.y * local.y) + r.z * local.z;
        *arm = Vector3Lanes {
            x: row_times(r0),
            y: row_times(r1),
            z: row_times(r2),
        };
        *point = kin.com_m[p.body].add(arm);
    }
    let n = paths.points_m.len().saturating_sub(1);
    for i in 0..n {
        let span = paths.points_m[i + 1].sub(&paths.points_m[i]);
        // as the scalar: ((x² + y²) + z²)^½, then one division
        let length = ((span.x * span.x + span.y * span.y) + span.z * span.z).sqrt();
        let inverse = Lane::ONE / length;
        paths.segment_lengths_m[i] = length;
        paths.directions[i] = Vector3Lanes {
            x: span.x * inverse,
            y: span.y * inverse,
            z: span.z * inverse,
        };
    }
    for (m, muscle) in model.muscles.iter().enumerate() {
        let last = muscle.points.end - 1;
        let (mut length, mut incoming) = (Lane::ZERO, Vector3Lanes::default());
        let (mut linear, mut angular) = (Vector3Lanes::default(), Vector3Lanes::default());
        for i in muscle.points.clone() {
            let outgoing = if i < last {
                length += paths.segment_lengths_m[i];
                paths.directions[i]
            } else {
                Vector3Lanes::default()
            };
            let w = incoming.sub(&outgoing);
            let a = paths.arms_m[i].cross(&w);
            paths.rows[i] = [w.x, w.y, w.z, a.x, a.y, a.z];
            let body = model.muscle_points[i].body;
            linear = linear.add(&w.component_mul(&kin.velocity_m_per_s[body]));
            angular = angular.add(&a.component_mul(&kin.angular_velocity_rad_per_s[body]));
            incoming = outgoing;
        }
        paths.length_m[m] = length;
        paths.lengthening_velocity_m_per_s[m] = linear.sum() + angular.sum();
    }
}

/// A force (N) and a torque about the body's CoM (N·m) per run, lab frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WrenchLanes {
    pub force_n: Vector3Lanes,
    pub torque_nm: Vector3Lanes,
}

/// Every muscle's tension (N) in each run's lane: [`apply_tension`]'s input, gathered from the
/// runs' scalar muscle states (the runs share a model: as many muscles each).
pub fn gather_tensions(runs: [&[MuscleState]; LANES]) -> Vec<Lane> {
    (0..runs[0].len())
        .map(|m| Lane::new(std::array::from_fn(|l| runs[l][m].force_n)))
        .collect()
}

/// As `muscle_path::apply_tension`: each muscle's tension (N, one per run, `tensions_n[muscle]`)
/// puts −T·row on each of its points' bodies. A lane whose muscle is slack is left as it is, as
/// the scalar code skips the muscle.
pub fn apply_tension(
    model: &Model,
    tensions_n: &[Lane],
    paths: &MusclePathsLanes,
    wrenches: &mut [WrenchLanes],
) {
    wrenches.fill(WrenchLanes::default());
    for (muscle, t) in model.muscles.iter().zip(tensions_n) {
        let slack = t.cmp_eq(Lane::ZERO);
        if slack.all() {
            continue;
        }
        for i in muscle.points.clone() {
            let w = &mut wrenches[model.muscle_points[i].body];
            let r = &paths.rows[i];
            let minus = |acc: &mut Lane, row: &Lane| *acc = slack.blend(*acc, *acc - *row * *t);
            minus(&mut w.force_n.x, &r[0]);
            minus(&mut w.force_n.y, &r[1]);
            minus(&mut w.force_n.z, &r[2]);
            minus(&mut w.torque_nm.x, &r[3]);
            minus(&mut w.torque_nm.y, &r[4]);
            minus(&mut w.torque_nm.z, &r[5]);
        }
    }
}
