//! Per-simulation mutable state (MuJoCo's `mjData`): everything that changes while a model
//! is simulated, allocated once per simulation and reset in place ([`crate::reuse::ResetFrom`]).

use crate::chain_system::ChainSystem;
use crate::elements::bushing::BushingState;
use crate::elements::facet::FacetState;
use crate::elements::ligament::LigamentState;
use crate::elements::muscle_force::MuscleState;
use crate::elements::muscle_path::{MuscleDamping, MusclePaths};
use crate::elements::WrenchBuffer;
use crate::kinematics::Kinematics;
use crate::model::Model;
use crate::reuse::ResetFrom;
use nalgebra::{Vector3, Vector6};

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

crate::reset_from_fields!(ForceBuffers {
    bushing,
    ligament,
    facet,
    muscle,
    gravity,
    external,
});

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
    /// The implicit step's matrix and what it was built with.
    pub implicit: ImplicitWorkspace,
}

/// Per-run workspace of the implicit step: its linear system and factor, which it keeps for up
/// to `Model::matrix_refresh_steps` steps, and what the kept matrix was built with.
#[derive(Debug, Clone)]
pub struct ImplicitWorkspace {
    pub system: ChainSystem,
    pub(crate) muscles: MuscleDamping,
    /// The force-velocity correction's right-hand side, per body.
    pub(crate) correction: Vec<Vector6<f64>>,
    /// Steps since the matrix was last built, and which elements carried tension then.
    pub(crate) age: usize,
    pub(crate) engaged: Vec<bool>,
}

impl ResetFrom for ChainSystem {
    fn reset_from(&mut self, src: &Self) {
        self.copy_from(src);
    }
}

crate::reset_from_fields!(ImplicitWorkspace {
    system,
    muscles,
    correction,
    age,
    engaged,
});

impl ImplicitWorkspace {
    pub fn new(model: &Model) -> Self {
        ImplicitWorkspace {
            system: ChainSystem::new(model.n_bodies()),
            muscles: MuscleDamping::new(model),
            correction: vec![Vector6::zeros(); model.n_bodies()],
            age: usize::MAX,
            engaged: vec![
                false;
                model.ligaments.len()
                    + model.facets.len()
                    + model.muscles.len()
                    + 3 * model.bushings.len()
                    + model.n_bodies()
            ],
        }
    }
}

crate::reset_from_fields!(Data {
    time_s,
    steps,
    kin,
    acceleration_m_per_s2,
    angular_acceleration_rad_per_s2,
    forces,
    bushings,
    ligaments,
    facets,
    muscles,
    muscle_paths,
    held,
    implicit,
});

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
            implicit: ImplicitWorkspace::new(model),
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
