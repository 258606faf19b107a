//! The integration tests, one crate with a module per behaviour: a single test binary links
//! the library once, where one binary per file linked it 24 times.

mod allocation;
mod calibration;
mod cli;
mod common;
mod dissipation;
mod env;
mod env_residual;
mod equilibrium;
mod feedback;
mod fuzz;
mod held_out;
mod implicit;
mod integrator;
mod iso18571_parity;
mod iv_nic;
mod lanes;
mod model_validation;
mod moment_account;
mod muscles;
mod nbdl_conventions;
mod nbdl_severities;
mod passive_stiffness;
mod pmhs;
mod protect;
mod rating;
mod render;
mod scenarios;
mod sled_csv_3d;
mod symmetry;
mod t1_kinematics;
mod targets;
mod validation_matrix;
