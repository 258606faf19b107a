//! Each level's moment, accounted for element by element: the section moment at a level (the
//! load of the chain above it on the body below, about the level's disc centre on the body
//! below, in that body's axes, flexion +y; at C7–T1 the recorder's `lower_neck_*` point)
//! split into the disc, each ligament and the facets that cross the level, and each muscle
//! that crosses it. The section moment itself comes from the chain's
//! motion less the loads applied to it (Newton–Euler of every body above, gravity and external
//! loads taken off), so the parts summing to it checks that no crossing load is lost.

use crate::data::Data;
use crate::model::{Level, Model};
use crate::responses::ResponseTable;
use crate::scenario::Scenario;
use crate::simulate::{simulate_observed, RunOptions};
use nalgebra::{Point3, Vector3};

/// One level's moment at one evaluated state (N·m, lower-body axes): what the chain above
/// puts on the body below, part by part.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelAccount {
    /// The section moment: what the motion of the chain above demands, less the gravity and
    /// external loads on it.
    pub section_nm: Vector3<f64>,
    /// The disc (or upper-cervical articulation) bushing of the level.
    pub disc_nm: Vector3<f64>,
    /// The level's facet contacts.
    pub facets_nm: Vector3<f64>,
    /// Each muscle that crosses the level: (index in `model.muscles`, moment), the pull of its
    /// path on the bodies above (its segments inside the chain cancel).
    pub muscles_nm: Vec<(usize, Vector3<f64>)>,
    /// Each ligament that crosses the level: (index in `model.ligaments`, moment).
    pub ligaments_nm: Vec<(usize, Vector3<f64>)>,
}

impl LevelAccount {
    /// Every crossing muscle's moment, summed.
    pub fn all_muscles_nm(&self) -> Vector3<f64> {
        self.muscles_nm.iter().map(|(_, m)| m).sum()
    }
}

/// Whether an element between bodies `a` and `b` crosses `level` (the chain above it starts
/// at its upper body).
fn crosses(level: &Level, a: usize, b: usize) -> bool {
    (a >= level.upper) != (b >= level.upper)
}

/// The account of `level` at the state `data` was last evaluated at.
pub fn level_account(model: &Model, data: &Data, level: &Level) -> LevelAccount {
    let kin = &data.kin;
    let bushing = model
        .bushings
        .iter()
        .position(|b| b.lower == level.lower && b.upper == level.upper)
        .expect("every level has its bushing");
    let b = &model.bushings[bushing];
    let centre = kin.point(level.lower, &b.local_lower_m);
    let to_lower = kin.rotation(level.lower).transpose();
    // a load on the chain above, as its reaction on the body below, in lower-body axes
    let on_below = |point: &Point3<f64>, force: &Vector3<f64>, torque: &Vector3<f64>| {
        -(to_lower * (torque + (point - centre).cross(force)))
    };
    let above = level.upper..model.n_bodies();

    // the bushing's force and moment act on the upper body at its centre there
    let disc = &data.bushings[bushing];
    let disc_nm = on_below(
        &kin.point(level.upper, &b.local_upper_m),
        &(kin.rotation(level.lower) * disc.force_n),
        &(kin.rotation(level.lower) * disc.moment_nm),
    );
    let mut facets_nm = Vector3::zeros();
    for (f, s) in model.facets.iter().zip(&data.facets) {
        if crosses(level, f.lower, f.upper) && s.force_n > 0.0 {
            let force = kin.rotation(f.lower) * f.local_normal * s.force_n;
            let contact = kin.point(f.upper, &f.local_contact_m);
            facets_nm += on_below(&contact, &force, &Vector3::zeros());
        }
    }
    let ligaments_nm = model
        .ligaments
        .iter()
        .zip(&data.ligaments)
        .enumerate()
        .filter(|(_, (l, _))| crosses(level, l.body_a, l.body_b))
        .map(|(i, (l, s))| {
            let pa = kin.point(l.body_a, &l.local_a_m);
            let pb = kin.point(l.body_b, &l.local_b_m);
            let along = (pb - pa).normalize() * s.force_n;
            // the tension pulls a towards b and b towards a
            let (point, force) = if l.body_a >= level.upper {
                (pa, along)
            } else {
                (pb, -along)
            };
            (i, on_below(&point, &force, &Vector3::zeros()))
        })
        .collect();
    // a tension T puts −T·row on each path point's body (muscle_path::apply_tension)
    let muscles_nm = model
        .muscles
        .iter()
        .zip(&data.muscles)
        .enumerate()
        .filter(|(_, (m, _))| {
            let mut bodies = model.muscle_points[m.points.clone()].iter().map(|p| p.body);
            let first = bodies.next().expect("a muscle has points");
            bodies.any(|b| crosses(level, first, b))
        })
        .map(|(i, (m, s))| {
            let moment = data.muscle_paths.rows[m.points.clone()]
                .iter()
                .filter(|r| r.body >= level.upper)
                .map(|r| {
                    let force = -r.row.fixed_rows::<3>(0) * s.force_n;
                    let torque = -r.row.fixed_rows::<3>(3) * s.force_n;
                    on_below(kin.com(r.body), &force, &torque)
                })
                .sum();
            (i, moment)
        })
        .collect();
    let mut section_nm = Vector3::zeros();
    for j in above {
        let com = kin.com(j);
        for w in [
            &data.forces.gravity.wrenches[j],
            &data.forces.external.wrenches[j],
        ] {
            section_nm -= on_below(com, &w.force_n, &w.torque_nm);
        }
        // what the body's motion demands: m·a and the rate of its angular momentum
        let body = &model.bodies[j];
        let r = kin.rotation(j);
        let omega = r.transpose() * kin.angular_velocity(j);
        let alpha = r.transpose() * data.angular_acceleration_rad_per_s2[j];
        let inertia = &body.inertia_kg_m2;
        let spin =
            r * (inertia.component_mul(&alpha) + omega.cross(&inertia.component_mul(&omega)));
        section_nm += on_below(com, &(body.mass_kg * data.acceleration_m_per_s2[j]), &spin);
    }
    LevelAccount {
        section_nm,
        disc_nm,
        facets_nm,
        muscles_nm,
        ligaments_nm,
    }
}

/// Every level's account at every sample of a run of `controller` on `scenario`: one table
/// per level (in the order of `model.levels`), with columns `time_ms`, the level's rotation
/// `rot_{x,y,z}_deg`, and `{part}_{x,y,z}_nm` for `section`, `disc`, `facets`, `muscles` (every
/// crossing muscle summed) and `ligament_<name>` of each crossing ligament.
pub fn run_accounts(
    model: &Model,
    scenario: &Scenario,
    controller: &mut dyn crate::controller::Controller,
    options: &RunOptions,
) -> Result<Vec<ResponseTable>, String> {
    let xyz = |part: &str| ["x", "y", "z"].map(|a| format!("{part}_{a}_nm"));
    let mut tables: Vec<ResponseTable> = model
        .levels
        .iter()
        .map(|level| {
            let mut columns = vec!["time_ms".to_string()];
            columns.extend(["x", "y", "z"].map(|a| format!("rot_{a}_deg")));
            for part in ["section", "disc", "facets", "muscles"] {
                columns.extend(xyz(part));
            }
            for l in model
                .ligaments
                .iter()
                .filter(|l| crosses(level, l.body_a, l.body_b))
            {
                columns.extend(xyz(&format!("ligament_{}", l.name)));
            }
            ResponseTable::new(columns)
        })
        .collect();
    let outcome = simulate_observed(model, scenario, controller, options, &mut |data: &Data| {
        for (level, table) in model.levels.iter().zip(tables.iter_mut()) {
            let a = level_account(model, data, level);
            let q = data.kin.orientation(level.lower).inverse() * data.kin.orientation(level.upper);
            let mut row = vec![data.time_s * 1e3];
            row.extend(q.scaled_axis().iter().map(|r| r.to_degrees()));
            for v in [a.section_nm, a.disc_nm, a.facets_nm, a.all_muscles_nm()]
                .iter()
                .chain(a.ligaments_nm.iter().map(|(_, m)| m))
            {
                row.extend(v.iter());
            }
            table.push_row(&row);
        }
    })?;
    match outcome.error {
        Some(e) => Err(format!("the run went wrong: {e}")),
        None => Ok(tables),
    }
}
