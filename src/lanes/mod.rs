//! The lane layout of a batch: one model stepped for [`LANES`] runs at once, each value a
//! [`Lane`] of the runs' values, in structure-of-arrays order. Every run shares the model, so an
//! element's body index is the same in every lane: a lane's inputs load contiguously, with no
//! gather, each [`Lane`] one AVX register. The batched paths do not use them: docs/speed.md
//! measures these kernels against the scalar ones, and why no lane step reaches its bars.
//!
//! Each lane runs the scalar step's operations in the scalar step's order, and IEEE 754 makes
//! +, −, ×, ÷ and √ exact roundings, so a lane's results are the scalar step's bit for bit
//! (tests/integration/lanes.rs). Where the scalar code branches (a slack muscle), a lane selects.

pub mod muscle_path;

use crate::kinematics::Kinematics;

/// Runs per lane group: 4 × f64 fill one AVX2 register.
pub const LANES: usize = 4;

/// One value per run: `wide`'s 4 × f64 (one AVX register where the CPU has AVX), whose
/// +, −, ×, ÷ and √ are the lane-wise IEEE operations.
pub type Lane = wide::f64x4;

/// A lab-frame 3-vector per run, by components.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vector3Lanes {
    pub x: Lane,
    pub y: Lane,
    pub z: Lane,
}

impl Vector3Lanes {
    #[inline(always)]
    fn add(&self, b: &Self) -> Self {
        Vector3Lanes {
            x: self.x + b.x,
            y: self.y + b.y,
            z: self.z + b.z,
        }
    }

    #[inline(always)]
    fn sub(&self, b: &Self) -> Self {
        Vector3Lanes {
            x: self.x - b.x,
            y: self.y - b.y,
            z: self.z - b.z,
        }
    }

    #[inline(always)]
    fn component_mul(&self, b: &Self) -> Self {
        Vector3Lanes {
            x: self.x * b.x,
            y: self.y * b.y,
            z: self.z * b.z,
        }
    }

    /// As nalgebra's `cross`: (a_y·b_z − a_z·b_y, a_z·b_x − a_x·b_z, a_x·b_y − a_y·b_x).
    #[inline(always)]
    fn cross(&self, b: &Self) -> Self {
        Vector3Lanes {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }

    /// As nalgebra's `sum`: ((0 + x) + y) + z.
    #[inline(always)]
    fn sum(&self) -> Lane {
        ((Lane::ZERO + self.x) + self.y) + self.z
    }

    /// Run `l`'s vector.
    pub fn lane(&self, l: usize) -> [f64; 3] {
        [
            self.x.as_array_ref()[l],
            self.y.as_array_ref()[l],
            self.z.as_array_ref()[l],
        ]
    }
}

/// The bodies' poses and twists of [`LANES`] runs of one model, by body.
#[derive(Debug, Clone)]
pub struct KinematicsLanes {
    /// CoM position (m).
    pub com_m: Vec<Vector3Lanes>,
    /// Rotation matrix, by rows.
    pub rotation_rows: Vec<[Vector3Lanes; 3]>,
    /// CoM velocity (m/s).
    pub velocity_m_per_s: Vec<Vector3Lanes>,
    /// Angular velocity (rad/s).
    pub angular_velocity_rad_per_s: Vec<Vector3Lanes>,
}

impl KinematicsLanes {
    pub fn new(n_bodies: usize) -> Self {
        KinematicsLanes {
            com_m: vec![Vector3Lanes::default(); n_bodies],
            rotation_rows: vec![[Vector3Lanes::default(); 3]; n_bodies],
            velocity_m_per_s: vec![Vector3Lanes::default(); n_bodies],
            angular_velocity_rad_per_s: vec![Vector3Lanes::default(); n_bodies],
        }
    }

    /// Take each run's kinematics into its lane (the runs share a model: as many bodies each).
    pub fn gather(&mut self, runs: [&Kinematics; LANES]) {
        let put = |v: &mut Vector3Lanes, l: usize, x: [f64; 3]| {
            v.x.as_array_mut()[l] = x[0];
            v.y.as_array_mut()[l] = x[1];
            v.z.as_array_mut()[l] = x[2];
        };
        for (l, k) in runs.iter().enumerate() {
            for i in 0..self.com_m.len() {
                put(&mut self.com_m[i], l, k.com_m[i].coords.into());
                put(
                    &mut self.velocity_m_per_s[i],
                    l,
                    k.velocity_m_per_s[i].into(),
                );
                let w = k.angular_velocity_rad_per_s[i];
                put(&mut self.angular_velocity_rad_per_s[i], l, w.into());
                let r = &k.rotation[i];
                for (row, lanes) in self.rotation_rows[i].iter_mut().enumerate() {
                    put(lanes, l, [r[(row, 0)], r[(row, 1)], r[(row, 2)]]);
                }
            }
        }
    }
}
