//! neckgym: a fast 3D head-neck impact simulator (head, C1..C7 free, T1 driven) with
//! discs, ligaments and facet joints, built for reinforcement learning of neck muscle control.
//!
//! Layout follows MuJoCo's split: an immutable [`model::Model`] shared by many
//! per-simulation [`data::Data`]; the step is a list of named stages in [`step`].
//! SI units throughout; lab axes +x forward, +y left, +z up.

pub mod chain_system;
pub mod cli;
pub mod controller;
pub mod data;
pub mod elements;
pub mod env;
pub mod flexibility;
pub mod json;
pub mod kinematics;
pub mod lanes;
pub mod model;
pub mod moment_account;
pub mod motion;
pub mod plot;
#[cfg(feature = "python")]
mod python;
pub mod rating;
pub mod render;
pub mod response_plot;
pub mod responses;
pub mod reuse;
pub mod sample_clock;
pub mod scenario;
pub mod signal;
pub mod simulate;
pub mod step;
pub mod strength;
pub mod units;
