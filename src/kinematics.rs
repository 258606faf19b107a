//! Pose and velocity of every body: the state that the force elements read.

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

crate::reset_from_fields!(Kinematics {
    com_m,
    orientation,
    rotation,
    velocity_m_per_s,
    angular_velocity_rad_per_s,
});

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
