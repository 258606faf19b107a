//! Force elements, one module per kind. Each kind fills its own [`WrenchBuffer`];
//! the step sums the buffers (as MuJoCo keeps spring, damper and actuator forces apart).

pub mod bushing;
pub mod facet;
pub mod gravity;
pub mod ligament;
pub mod muscle_force;
pub mod muscle_path;

use nalgebra::{Point3, Vector3};

/// Force (N) and torque about the body's CoM (N·m), both in the lab frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Wrench {
    pub force_n: Vector3<f64>,
    pub torque_nm: Vector3<f64>,
}

/// One wrench per body.
#[derive(Debug, Clone, Default)]
pub struct WrenchBuffer {
    pub wrenches: Vec<Wrench>,
}

crate::reset_from_fields!(WrenchBuffer { wrenches });

impl WrenchBuffer {
    pub fn new(n_bodies: usize) -> Self {
        WrenchBuffer {
            wrenches: vec![Wrench::default(); n_bodies],
        }
    }

    pub fn clear(&mut self) {
        self.wrenches
            .iter_mut()
            .for_each(|w| *w = Wrench::default());
    }

    /// Add a force applied at a lab-frame point of a body whose CoM is `com`.
    #[inline]
    pub fn add_force_at(
        &mut self,
        body: usize,
        com: &Point3<f64>,
        point: &Point3<f64>,
        force_n: &Vector3<f64>,
    ) {
        let w = &mut self.wrenches[body];
        w.force_n += force_n;
        w.torque_nm += (point - com).cross(force_n);
    }

    #[inline]
    pub fn add_torque(&mut self, body: usize, torque_nm: &Vector3<f64>) {
        self.wrenches[body].torque_nm += torque_nm;
    }
}

/// Total wrench on a body from a set of buffers.
pub fn total_wrench<'a>(
    buffers: impl IntoIterator<Item = &'a WrenchBuffer>,
    body: usize,
) -> Wrench {
    buffers
        .into_iter()
        .fold(Wrench::default(), |acc, b| Wrench {
            force_n: acc.force_n + b.wrenches[body].force_n,
            torque_nm: acc.torque_nm + b.wrenches[body].torque_nm,
        })
}
