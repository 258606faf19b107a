//! The physics step as named stages (`stages`):
//! prescribed T1 motion → muscle paths → element forces → accelerations →
//! integrate (bodies, then activation dynamics) → finiteness check.
//!
//! A step is [`start`] (T1 placed at the current time, and whatever the integrator takes from
//! the step's start), then [`advance`]. Between the two a controller may set the excitations,
//! as between MuJoCo's `mj_step1` and `mj_step2`; [`start_and_evaluate`] also leaves every
//! force and acceleration of the current state for the recorder and the senses to read.
//!
//! Two integrators, chosen in the model file ([`Integrator`]), siblings over the shared stages:
//! - **explicit** (`explicit`), semi-implicit (symplectic) Euler: the reference.
//! - **implicit** (`implicit`): a linearly implicit midpoint step that treats the stiff and
//!   damped elements implicitly: stable at 1 ms, and at 0.5 ms within the converged ratings
//!   and loads.
//!
//! `tests/integration/integrator.rs` and `tests/integration/implicit.rs` check that both
//! converge to the same responses and that an unstable or non-finite step ends the run cleanly.

mod error;
mod explicit;
mod implicit;
mod stages;

pub use error::SimError;

use crate::data::Data;
use crate::model::{Integrator, Model};
use crate::motion::{PrescribedMotion, T1State};

/// One whole step: [`start`], then [`advance`]. The forces and accelerations it leaves are
/// not those of the new state: call [`start_and_evaluate`] before reading them.
pub fn step(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> Result<(), SimError> {
    start(model, motion, data);
    advance(model, motion, data)
}

/// The part of a step before control, and no more than [`advance`] needs: T1 placed at the
/// current time, and the forces if the integrator takes them from the start of the step (the
/// implicit step evaluates its own at the midpoint). Cheaper than [`start_and_evaluate`] on
/// steps whose forces nobody reads.
pub fn start(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> T1State {
    let t1 = stages::prescribe_t1(model, motion, data);
    if model.integrator == Integrator::Explicit {
        stages::evaluate(model, data);
    }
    t1
}

/// [`start`], with every force and acceleration of the current state evaluated for reading.
pub fn start_and_evaluate(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> T1State {
    let t1 = stages::prescribe_t1(model, motion, data);
    stages::evaluate(model, data);
    t1
}

/// The part of a step after control, from a state that [`start`] began: integrate, then check
/// the new state.
pub fn advance(model: &Model, motion: &PrescribedMotion, data: &mut Data) -> Result<(), SimError> {
    match model.integrator {
        Integrator::Explicit => explicit::integrate(model, data),
        Integrator::Implicit => implicit::integrate(model, motion, data)?,
    }
    stages::check_state(model, data)
}
