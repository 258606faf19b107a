//! Each level's moment accounted for: the disc, each ligament, the facets and the muscles that
//! cross a level sum to the section moment that the motion of the chain above demands
//! (Newton–Euler, less gravity and external loads), at every level and every sample, in a
//! frontal run with muscles acting and in an oblique one with gravity on.

use neckgym::controller;
use neckgym::model::Model;
use neckgym::moment_account::run_accounts;
use neckgym::responses::ResponseTable;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

fn accounts(model: &Model, scenario: &str, spec: &str) -> Vec<ResponseTable> {
    let scenario = Scenario::by_name(scenario).unwrap();
    let mut c = controller::parse(spec).unwrap();
    run_accounts(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap()
}

/// The parts' sum, per axis, minus the section moment, over the section's size: at most 1 %
/// (1e-6 N·m near a zero crossing) at every sample of every level.
fn assert_parts_sum_to_the_section(model: &Model, tables: &[ResponseTable], case: &str) {
    for (level, t) in model.levels.iter().zip(tables) {
        // per axis: the section's column and its parts' columns
        let by_axis = ["x", "y", "z"].map(|a| {
            let suffix = format!("_{a}_nm");
            let section = t.column_index(&format!("section{suffix}")).unwrap();
            let parts: Vec<usize> = (0..t.columns.len())
                .filter(|&i| t.columns[i].ends_with(&suffix) && i != section)
                .collect();
            (section, parts)
        });
        assert!(
            by_axis[1].1.len() >= 4,
            "{}: disc, facets, muscles and a ligament",
            level.name
        );
        let mut peak: f64 = 0.0;
        for row in t.rows() {
            let (mut diff, mut size) = (0.0f64, 0.0f64);
            for (section, parts) in &by_axis {
                let sum: f64 = parts.iter().map(|&c| row[c]).sum();
                diff += (sum - row[*section]).powi(2);
                size += row[*section].powi(2);
            }
            let (diff, size) = (diff.sqrt(), size.sqrt());
            peak = peak.max(size);
            assert!(
                diff <= 0.01 * size + 1e-6,
                "{case} {} at {} ms: parts miss the section by {diff} N·m of {size}",
                level.name,
                row[0]
            );
        }
        assert!(
            peak > 1.0,
            "{case} {}: a section moment of {peak} N·m",
            level.name
        );
    }
}

#[test]
fn every_levels_parts_sum_to_its_section_moment() {
    let model = Model::default_model();
    let frontal = accounts(&model, "nbdl-15g-frontal", "reflex-step");
    assert_parts_sum_to_the_section(&model, &frontal, "nbdl-15g-frontal");
    let gravity = model.clone().with_gravity(true);
    let oblique = accounts(&gravity, "kang-oblique", "passive");
    assert_parts_sum_to_the_section(&gravity, &oblique, "kang-oblique");
}

/// At C7–T1 the section moment is the recorder's lower-neck moment (the neck's load on T1 about
/// the C7/T1 centre, T1 axes), found another way: within 0.1 % of the run's peak at every sample.
#[test]
fn the_c7_t1_section_is_the_lower_neck_moment() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut c = controller::parse("reflex-step").unwrap();
    let run = simulate(&model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    let tables = accounts(&model, "nbdl-15g-frontal", "reflex-step");
    let c7_t1 = model.levels.iter().position(|l| l.name == "C7_T1").unwrap();
    let section = tables[c7_t1].column("section_y_nm").unwrap();
    let lower_neck = run.table.column("lower_neck_my_nm").unwrap();
    let peak = lower_neck.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 50.0, "15 g flexes the lower neck: {peak} N·m");
    for (i, (s, l)) in section.iter().zip(&lower_neck).enumerate() {
        assert!(
            (s - l).abs() <= 1e-3 * peak,
            "{i} ms: section {s}, lower neck {l}"
        );
    }
}

/// Why C0–C1 and C1–C2 barely flex in frontal runs, pinned: with no muscle active (passive
/// 15 g), the muscles crossing them still carry at least 90 % of their peak flexion-resisting
/// section moment, by the passive stretch of the long skull extensors (semispinalis capitis,
/// skull to T1, at 2.8 × its Fmax at 140 ms), while the articulations and ligaments carry the
/// rest; so neither level reaches its 1.5 N·m flexion limit (IV-NIC below 1).
#[test]
fn the_upper_levels_are_held_by_the_stretched_skull_extensors() {
    let model = Model::default_model();
    let tables = accounts(&model, "nbdl-15g-frontal", "passive");
    for name in ["C0_C1", "C1_C2"] {
        let t = &tables[model.levels.iter().position(|l| l.name == name).unwrap()];
        let (section, muscles, rot) = (
            t.column("section_y_nm").unwrap(),
            t.column("muscles_y_nm").unwrap(),
            t.column("rot_y_deg").unwrap(),
        );
        let at = (0..section.len())
            .max_by(|&a, &b| section[a].total_cmp(&section[b]))
            .unwrap();
        assert!(
            section[at] > 50.0,
            "{name}: peak section moment {} N·m",
            section[at]
        );
        assert!(
            muscles[at] >= 0.9 * section[at],
            "{name} at {at} ms: muscles {} of {} N·m",
            muscles[at],
            section[at]
        );
        let limit = model.physiological_limits.as_ref().unwrap()
            [model.levels.iter().position(|l| l.name == name).unwrap()]
        .flexion_deg;
        let flexion = rot.iter().fold(0.0f64, |m, r| m.max(*r));
        assert!(
            flexion < limit,
            "{name}: flexes {flexion}° past its {limit}° limit"
        );
    }
}

/// The lower levels' passive tissue (disc, facets, ligaments) at 15 g with the declared recipe,
/// at each level's peak flexion-resisting moment, against dynamic single-level flexion to
/// failure in vitro (Voo et al. 1998: 22.9–34.4° at 14.0–31.8 N·m). C6–C7 to C4–C5 stay below
/// the failure range; C7–T1 reaches its rotations, and carries more than its moments by a named
/// deviation: 3.7 N·m (docs/physiology.md), bounded here at 6 N·m.
#[test]
fn the_lower_levels_passive_tissue_against_dynamic_flexion_to_failure() {
    const SEVERITY_RECIPE: &str = include_str!("../../data/validation/nbdl_severity_recipe.txt");
    let model = Model::default_model();
    let tables = accounts(&model, "nbdl-15g-frontal", SEVERITY_RECIPE.trim());
    for (name, t) in model.levels.iter().map(|l| l.name.as_str()).zip(&tables) {
        if !["C7_T1", "C6_C7", "C5_C6", "C4_C5"].contains(&name) {
            continue;
        }
        let section = t.column("section_y_nm").unwrap();
        let at = (0..section.len())
            .max_by(|&a, &b| section[a].total_cmp(&section[b]))
            .unwrap();
        let rotation = t.column("rot_y_deg").unwrap()[at];
        let tissue: f64 = (0..t.columns.len())
            .filter(|&c| {
                let n = &t.columns[c];
                n.ends_with("_y_nm") && !n.starts_with("section") && !n.starts_with("muscles")
            })
            .map(|c| t.row(at)[c])
            .sum();
        if name == "C7_T1" {
            assert!((22.9..=34.4).contains(&rotation), "{name}: {rotation}°");
            assert!(tissue > 31.8 && tissue < 31.8 + 6.0, "{name}: {tissue} N·m");
        } else {
            assert!(
                rotation < 22.9 && tissue < 31.8,
                "{name}: {rotation}°, {tissue} N·m"
            );
        }
    }
}
