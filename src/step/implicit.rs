//! The linearly implicit midpoint step: one linear solve per step treats every bushing, ligament,
//! facet and muscle implicitly (their stiffness, damping and force-velocity slopes), so the axial
//! disc mode, the summed damping on the light vertebrae and the muscles' filtered force-velocity
//! element no longer bound the step.
//!
//! Drift half a step with the old velocities to a predicted midpoint, evaluate the forces and
//! their Jacobians there, then kick: (M + h/2·C + h²/4·K)·Δv = h·f (see [`ChainSystem`]), and drift
//! the other half with the new velocities. Between the solve and the second drift, one Newton
//! correction with the same factor puts the muscles' force-velocity curve itself in place of its
//! tangent ([`correct_force_velocity`]). With exact Jacobians this is the implicit midpoint
//! rule, second order and A-stable. What the Jacobian leaves out (the elements' geometric
//! stiffness, the gyroscopic term) is still evaluated at the midpoint, as in Störmer–Verlet, so
//! the step stays second order in the position-dependent forces.
//!
//! The matrix and its factor are kept for up to `Model::matrix_refresh_steps` steps, and rebuilt
//! at once whenever an element starts or stops carrying tension ([`engagement_changed`]); in
//! between only the right-hand side is new. The forces stay exact and only the implicit part
//! lags, by a bounded number of steps, so the step stays second order (docs/integrator.md).

use super::error::SimError;
use super::stages::{advance_activations, evaluate, move_poses, place_t1};
use crate::data::Data;
use crate::elements::muscle_path;
use crate::elements::{bushing, facet, ligament, muscle_force};
use crate::model::{Body, Model, T1};
use crate::motion::PrescribedMotion;
use nalgebra::{Matrix3, Vector3, Vector6};

fn twist(v: &Vector3<f64>, w: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// M·a (N, N·m) of a body with accelerations `a` and `alpha` and orientation `r`.
fn momentum_rate(
    b: &Body,
    r: &Matrix3<f64>,
    a: &Vector3<f64>,
    alpha: &Vector3<f64>,
) -> Vector6<f64> {
    let torque = r * b.inertia_kg_m2.component_mul(&(r.transpose() * alpha));
    twist(&(a * b.mass_kg), &torque)
}

/// Whether the set of elements that carry tension (a ligament taut, a facet in contact, a
/// muscle tensed, a level past its range), or of the bodies held, differs from the one the
/// matrix was built with;
/// records the new set. An element entering tension brings its stiffness into the matrix at
/// once: a facet's contact is stiff enough that a matrix without it would lose accuracy.
fn engagement_changed(data: &mut Data) -> bool {
    let tensed = data
        .ligaments
        .iter()
        .map(|l| l.force_n > 0.0)
        .chain(data.facets.iter().map(|f| f.force_n > 0.0))
        .chain(data.muscles.iter().map(|m| m.force_n > 0.0))
        .chain(
            data.bushings
                .iter()
                .flat_map(|b| b.overshoot_rad.iter().map(|o| *o != 0.0)),
        )
        .chain(data.held.iter().copied());
    let mut changed = false;
    for (was, now) in data.implicit.engaged.iter_mut().zip(tensed) {
        changed |= *was != now;
        *was = now;
    }
    changed
}

/// One step from a state whose T1 [`super::start`] placed.
pub(super) fn integrate(
    model: &Model,
    motion: &PrescribedMotion,
    data: &mut Data,
) -> Result<(), SimError> {
    let h = model.timestep_s;
    // drift to the midpoint, and evaluate the forces there
    let midpoint = motion.eval(data.time_s + 0.5 * h);
    move_poses(model, &mut data.kin, &data.held, 0.5 * h);
    place_t1(model, &midpoint, data);
    evaluate(model, data);

    let refresh = engagement_changed(data) || data.implicit.age >= model.matrix_refresh_steps;
    let kin = &data.kin;
    let scratch = &mut data.implicit;
    let system = &mut scratch.system;
    let (accelerations, angular) = (
        &data.acceleration_m_per_s2,
        &data.angular_acceleration_rad_per_s2,
    );
    if refresh {
        scratch.age = 1;
        system.begin(
            h,
            &data.held,
            model.bodies.iter().enumerate().map(|(i, b)| {
                // lab inertia R·I·Rᵀ, and M·a from the accelerations (gyroscopic term included)
                let r = kin.rotation(i);
                let inertia: Matrix3<f64> =
                    r * Matrix3::from_diagonal(&b.inertia_kg_m2) * r.transpose();
                (
                    b.mass_kg,
                    inertia,
                    momentum_rate(b, r, &accelerations[i], &angular[i]),
                )
            }),
        );
        bushing::linearize(model, kin, &data.bushings, system);
        ligament::linearize(model, kin, &data.ligaments, system);
        facet::linearize(model, kin, &data.facets, system);
        muscle_path::linearize(
            model,
            &data.muscles,
            &data.muscle_paths,
            &mut scratch.muscles,
            system,
        );
    } else {
        scratch.age += 1;
        system.begin_reuse(
            model
                .bodies
                .iter()
                .enumerate()
                .map(|(i, b)| momentum_rate(b, kin.rotation(i), &accelerations[i], &angular[i])),
        );
        muscle_path::add_increments(
            model,
            &data.muscles,
            &data.muscle_paths,
            &scratch.muscles,
            system,
        );
    }
    if !system.solve(model.solve_refinements) {
        return Err(SimError {
            time_s: data.time_s,
            body: "all".into(),
            problem:
                "left the implicit step without a positive definite matrix: the state is not finite"
                    .into(),
        });
    }

    correct_force_velocity(model, data);

    // kick, then drift the second half with the new velocities
    let scratch = &mut data.implicit;
    let system = &scratch.system;
    let kin = &mut data.kin;
    for i in (T1 + 1)..model.n_bodies() {
        if !data.held[i] {
            let dv = &system.change[i];
            kin.velocity_m_per_s[i] += dv.fixed_rows::<3>(0);
            kin.angular_velocity_rad_per_s[i] += dv.fixed_rows::<3>(3);
        }
    }
    move_poses(model, kin, &data.held, 0.5 * h);
    // the filter follows the lengthening rate, which ramps by the kick's change over the step
    for (muscle, m) in model.muscles.iter().zip(data.muscles.iter_mut()) {
        let change = data.muscle_paths.rate_change(muscle, &system.change);
        model.activation_rates.filter_velocity_ramp(
            m.lengthening_velocity_m_per_s,
            m.lengthening_velocity_m_per_s + change,
            &mut m.filtered_velocity_m_per_s,
        );
    }
    advance_activations(model, data);
    Ok(())
}

/// The solve takes each muscle's tension over the step from its force-velocity curve linearized
/// at the step's start: T + ½·c·Δv_f, its filtered velocity moving by Δv_f. Where that velocity
/// runs along the curve's bend within one step (a muscle shortening fast under full activation:
/// the 2 ms filter is of the step's order) the tangent misses the curve. One Newton correction
/// with the same factor replaces it by the trapezoid of the curve itself, ½·(T + T(v_f + Δv_f)).
/// It keeps the tangent's damping in the matrix, which an evaluation of the curve ahead of the
/// solve loses (docs/integrator.md).
fn correct_force_velocity(model: &Model, data: &mut Data) {
    let p = &model.muscle_parameters;
    let (w_start, w_end) = model.activation_rates.velocity_filter_ramp_weights();
    let scratch = &mut data.implicit;
    let paths = &data.muscle_paths;
    let b = &mut scratch.correction;
    b.iter_mut().for_each(|v| *v = Vector6::zeros());
    let mut any = false;
    for (n, (muscle, m)) in model.muscles.iter().zip(&data.muscles).enumerate() {
        let damping = scratch.muscles.damping_n_s_per_m[n];
        if damping <= 0.0 {
            continue;
        }
        let start = m.lengthening_velocity_m_per_s;
        let end = start + paths.rate_change(muscle, &scratch.system.change);
        let filtered = m.filtered_velocity_m_per_s;
        let filtered_end = filtered + w_start * start + w_end * end - (w_start + w_end) * filtered;
        let tension_end = muscle_force::tension(
            muscle.max_isometric_force_n,
            m.activation,
            muscle.relative_length(m.length_m),
            filtered_end / muscle.max_velocity_m_per_s,
            p,
        );
        let defect_n = 0.5 * (tension_end - m.force_n) - 0.5 * damping * (filtered_end - filtered);
        for r in &paths.rows[muscle.points.clone()] {
            if r.body != T1 && !data.held[r.body] {
                b[r.body] -= r.row * (model.timestep_s * defect_n);
                any = true;
            }
        }
    }
    if any {
        scratch.system.correct(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn the_matrix_is_kept_until_its_age_or_an_element_entering_tension_rebuilds_it() {
        // 15 g passive: ligaments go taut and facets close as the neck flexes; every such step
        // rebuilds the matrix, and between them it is kept for at most matrix_refresh_steps
        let model = Model::default_model();
        let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
        let mut data = Data::new(&model);
        let (mut kept, mut rebuilt_on_change) = (0, 0);
        for _ in 0..400 {
            let before = data.implicit.engaged.clone();
            super::super::step(&model, &scenario.motion, &mut data).unwrap();
            let changed = before != data.implicit.engaged;
            let age = data.implicit.age;
            assert!(age <= model.matrix_refresh_steps, "age {age}");
            if changed {
                assert_eq!(
                    age, 1,
                    "an element entered or left tension at {} s",
                    data.time_s
                );
                rebuilt_on_change += 1;
            }
            kept += usize::from(age > 1);
        }
        assert!(
            rebuilt_on_change > 10,
            "{rebuilt_on_change} steps with a change"
        );
        assert!(
            kept > 200,
            "the matrix was kept on only {kept} of 400 steps"
        );
    }
}
