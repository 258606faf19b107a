//! Per-simulation mutable state (MuJoCo's `mjData`): everything that changes while a model
//! is simulated, allocated once per simulation.

use crate::elements::bushing::BushingState;
use crate::elements::facet::FacetState;
use crate::elements::ligament::LigamentState;
use crate::elements::muscle_path::{MusclePaths, MuscleState};
use crate::elements::WrenchBuffer;
use crate::model::Model;
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};

/// Pose and velocity of every body, lab frame. Body frames are parallel to the lab at neutral.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// CoM position (m).
    pub com_m: Vec<Point3<f64>>,
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// Rotation matrix of `orientation`, refreshed by [`Kinematics::refresh_rotations`].
    pub rotation: Vec<Matrix3<f64>>,
    /// CoM velocity (m/s).
    pub velocity_m_per_s: Vec<Vector3<f64>>,
    /// Angular velocity (rad/s).
    pub angular_velocity_rad_per_s: Vec<Vector3<f64>>,
}

impl Kinematics {
    pub fn neutral(model: &Model) -> Self {
        let n = model.n_bodies();
        Kinematics {
            com_m: model.bodies.iter().map(|b| b.neutral_com_m).collect(),
            orientation: vec![UnitQuaternion::identity(); n],
            rotation: vec![Matrix3::identity(); n],
            velocity_m_per_s: vec![Vector3::zeros(); n],
            angular_velocity_rad_per_s: vec![Vector3::zeros(); n],
        }
    }

    pub fn refresh_rotations(&mut self) {
        for (r, q) in self.rotation.iter_mut().zip(&self.orientation) {
            *r = q.to_rotation_matrix().into_inner();
        }
    }

    #[inline]
    pub fn com(&self, body: usize) -> &Point3<f64> {
        &self.com_m[body]
    }

    #[inline]
    pub fn rotation(&self, body: usize) -> &Matrix3<f64> {
        &self.rotation[body]
    }

    #[inline]
    pub fn orientation(&self, body: usize) -> &UnitQuaternion<f64> {
        &self.orientation[body]
    }

    #[inline]
    pub fn angular_velocity(&self, body: usize) -> &Vector3<f64> {
        &self.angular_velocity_rad_per_s[body]
    }

    /// Lab-frame position of a body-local point (m).
    #[inline]
    pub fn point(&self, body: usize, local_m: &Vector3<f64>) -> Point3<f64> {
        self.com_m[body] + self.rotation[body] * local_m
    }

    /// Lab-frame velocity of the body's material point now at lab position `point` (m/s).
    #[inline]
    pub fn point_velocity(&self, body: usize, point: &Point3<f64>) -> Vector3<f64> {
        self.velocity_m_per_s[body]
            + self.angular_velocity_rad_per_s[body].cross(&(point - self.com_m[body]))
    }
}

/// One buffer per force-element kind, summed by the step.
#[derive(Debug, Clone)]
pub struct ForceBuffers {
    pub bushing: WrenchBuffer,
    pub ligament: WrenchBuffer,
    pub facet: WrenchBuffer,
    pub muscle: WrenchBuffer,
    pub gravity: WrenchBuffer,
    /// Loads applied from outside (tests, strength probes), lab frame.
    pub external: WrenchBuffer,
}

impl ForceBuffers {
    fn new(n: usize) -> Self {
        ForceBuffers {
            bushing: WrenchBuffer::new(n),
            ligament: WrenchBuffer::new(n),
            facet: WrenchBuffer::new(n),
            muscle: WrenchBuffer::new(n),
            gravity: WrenchBuffer::new(n),
            external: WrenchBuffer::new(n),
        }
    }

    /// The buffers of the tissues that connect bodies, muscles included (all but gravity and external loads).
    pub fn tissue(&self) -> [&WrenchBuffer; 4] {
        [&self.bushing, &self.ligament, &self.facet, &self.muscle]
    }

    pub fn all(&self) -> [&WrenchBuffer; 6] {
        [
            &self.bushing,
            &self.ligament,
            &self.facet,
            &self.muscle,
            &self.gravity,
            &self.external,
        ]
    }
}

#[derive(Debug, Clone)]
pub struct Data {
    /// Simulated time (s), always `steps × timestep_s`.
    pub time_s: f64,
    /// Physics steps taken since the start.
    pub steps: u64,
    pub kin: Kinematics,
    /// CoM acceleration from the last force evaluation (m/s²), lab frame.
    pub acceleration_m_per_s2: Vec<Vector3<f64>>,
    /// Angular acceleration from the last force evaluation (rad/s²), lab frame.
    pub angular_acceleration_rad_per_s2: Vec<Vector3<f64>>,
    pub forces: ForceBuffers,
    pub bushings: Vec<BushingState>,
    pub ligaments: Vec<LigamentState>,
    pub facets: Vec<FacetState>,
    /// One per muscle: excitation (set by the controller), activation, length and force.
    pub muscles: Vec<MuscleState>,
    /// Scratch: lab-frame muscle path points and directions of the last evaluation.
    pub muscle_paths: MusclePaths,
    /// Bodies held fixed at their current pose (the driven T1 is always prescribed).
    pub held: Vec<bool>,
    /// Scratch of the implicit integrator.
    pub implicit: crate::step::implicit::Scratch,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let n = model.n_bodies();
        Data {
            time_s: 0.0,
            steps: 0,
            kin: Kinematics::neutral(model),
            acceleration_m_per_s2: vec![Vector3::zeros(); n],
            angular_acceleration_rad_per_s2: vec![Vector3::zeros(); n],
            forces: ForceBuffers::new(n),
            bushings: vec![BushingState::default(); model.bushings.len()],
            ligaments: vec![LigamentState::default(); model.ligaments.len()],
            facets: vec![FacetState::default(); model.facets.len()],
            muscles: vec![MuscleState::default(); model.muscles.len()],
            muscle_paths: MusclePaths::new(model),
            held: vec![false; n],
            implicit: crate::step::implicit::Scratch::new(model),
        }
    }

    /// Set every muscle's neural excitation, clipped to [0, 1].
    pub fn set_excitations(&mut self, excitations: &[f64]) {
        for (m, &u) in self.muscles.iter_mut().zip(excitations) {
            m.excitation = u.clamp(0.0, 1.0);
        }
    }

    /// Kinetic energy of the free bodies (J), lab frame.
    pub fn kinetic_energy(&self, model: &Model) -> f64 {
        (1..model.n_bodies())
            .map(|i| {
                let b = &model.bodies[i];
                let r = self.kin.rotation(i);
                let w_body = r.transpose() * self.kin.angular_velocity(i);
                0.5 * b.mass_kg * self.kin.velocity_m_per_s[i].norm_squared()
                    + 0.5 * b.inertia_kg_m2.component_mul(&w_body).dot(&w_body)
            })
            .sum()
    }
}
