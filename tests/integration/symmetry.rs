//! Left/right symmetry: the model is mirror-symmetric, so a sagittal pulse produces no
//! lateral motion and mirrored elements (ligaments, muscles) carry equal forces, passive or active.

use neckgym::controller::Passive;
use neckgym::model::Model;
use neckgym::responses::ResponseTable;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

/// Responses of a sagittal pulse under a controller, for `duration_s`.
fn sagittal_run(model: &Model, spec: &str, duration_s: f64) -> ResponseTable {
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut controller = neckgym::controller::parse(spec).unwrap();
    let out = simulate(
        model,
        &scenario,
        controller.as_mut(),
        &RunOptions {
            duration_s: Some(duration_s),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(out.error.is_none());
    out.table
}

fn assert_mirror_symmetric(model: &Model, t: &ResponseTable) {
    // the head pitches by tens of degrees; anything lateral must stay at round-off level:
    // 1e-6 mm or deg, and 1e-3 N or N·m for loads of order kN (1e-6 relative)
    assert!(t.peak_abs("head_rel_t1_y_rot_deg").unwrap() > 20.0);
    let lateral = [
        ("head_y_disp_mm", 1e-6),
        ("oc_y_t1_mm", 1e-6),
        ("head_x_rot_deg", 1e-6),
        ("head_z_rot_deg", 1e-6),
    ];
    let lateral_loads = [
        ("neck_x_rot_deg", 1e-6),
        ("upper_neck_fy_n", 1e-3),
        ("upper_neck_mx_nm", 1e-3),
    ];
    for (c, tolerance) in lateral.into_iter().chain(lateral_loads) {
        let peak = t.peak_abs(c).unwrap();
        assert!(peak < tolerance, "{c} reached {peak}");
    }
    // mirrored forces: equal within 1e-3 N plus 1e-4 of the force (an active muscle's steep
    // force-velocity slope turns a 1e-6 m/s velocity round-off into ~0.01 N)
    let mirrored = |a: &str, b: &str| {
        let (l, r) = (t.column(a).unwrap(), t.column(b).unwrap());
        for (x, y) in l.iter().zip(&r) {
            assert!(
                (x - y).abs() < 1e-3 + 1e-4 * x.abs(),
                "{a} and {b} differ: {x} vs {y} N"
            );
        }
    };
    for lig in &model.ligaments {
        if let Some(left) = lig.name.strip_suffix("_L") {
            mirrored(
                &format!("ligament_{}_n", lig.name),
                &format!("ligament_{left}_R_n"),
            );
        }
    }
    for muscle in &model.muscles {
        if let Some(right) = muscle.name.strip_suffix("_L") {
            mirrored(
                &format!("muscle_{}_n", muscle.name),
                &format!("muscle_{right}_n"),
            );
        }
    }
}

#[test]
fn a_sagittal_pulse_produces_no_lateral_motion() {
    let model = Model::default_model();
    assert_mirror_symmetric(&model, &sagittal_run(&model, "passive", 0.299));
    // co-contraction of all muscles compresses the neck past the lateral buckling load of a
    // level (P·h ≈ 2 kN × 16 mm > 18 N·m/rad): the exactly symmetric state is unstable and
    // round-off grows ~100× per 20 ms (to ~1e-3 N by 150 ms), so symmetry is checked to 120 ms
    assert_mirror_symmetric(
        &model,
        &sagittal_run(&model, "reflex-step:all=1,level=0.5", 0.12),
    );
}

#[test]
fn a_pulse_to_the_left_bends_the_head_to_the_right() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("lateral-7g").unwrap();
    let out = simulate(&model, &scenario, &mut Passive, &RunOptions::default()).unwrap();
    assert!(out.error.is_none());
    let t = &out.table;
    // T1 accelerates to the left (+y), the head lags to the right: +x rotation comes first
    for c in ["head_rel_t1_x_rot_deg", "neck_x_rot_deg"] {
        let bend = t.column(c).unwrap();
        let first_big = bend.iter().find(|v| v.abs() > 5.0).copied().unwrap();
        assert!(first_big > 0.0, "{c} first exceeds 5 deg at {first_big}");
    }
}

/// A mirror-symmetric neck answers a push from the other side with the mirror image: the
/// lateral 7 g pulse turned from 90° to 270° bends the head as far the other way (to 1e-6
/// relative) under a direction-aware reflex, which recruits the other side's muscles; and
/// turned to 0° it is a frontal pulse, which bends the head forward and not sideways.
#[test]
fn a_turned_pulse_from_the_other_side_is_the_mirror_image() {
    let model = Model::default_model();
    let run = |name: &str| {
        let scenario = Scenario::by_name(name).unwrap();
        let mut reflex = neckgym::controller::parse("reflex-step:level=0.6").unwrap();
        let out = simulate(&model, &scenario, reflex.as_mut(), &RunOptions::default()).unwrap();
        assert!(out.error.is_none(), "{name}");
        out.table
    };
    let (left, right) = (run("lateral-7g"), run("lateral-7g@270deg"));
    let peak = left.peak_abs("head_rel_t1_x_rot_deg").unwrap();
    assert!(peak > 10.0, "a real bend: {peak}°");
    for (column, sign) in [
        ("head_rel_t1_x_rot_deg", -1.0),
        ("head_rel_t1_y_rot_deg", 1.0),
        ("head_y_disp_mm", -1.0),
        ("upper_neck_mx_nm", -1.0),
    ] {
        let (a, b) = (left.column(column).unwrap(), right.column(column).unwrap());
        let scale = a.iter().fold(1e-3f64, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - sign * y).abs() < 1e-6 * scale,
                "{column} at {i} ms: {x} vs {y}"
            );
        }
    }
    let front = run("lateral-7g@0deg");
    assert!(front.peak_abs("head_rel_t1_y_rot_deg").unwrap() > 10.0);
    assert!(front.peak_abs("head_rel_t1_x_rot_deg").unwrap() < 1e-6);
}
