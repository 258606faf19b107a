//! Passive moment-rotation within published ranges: single lower-cervical levels against
//! Moroney et al. 1988 and every level of the whole spine against Panjabi et al. 2001, on the
//! ligamentous spine (muscles removed) as those in-vitro specimens were.
//! Under a pure moment on the head every level carries that same moment (free-body chain),
//! so one quasi-static solve gives all single-level responses at once.

use crate::common;
use nalgebra::Vector3;

/// Rotation (deg) of each level about y, C0_C1 first, under a pure head moment about y.
fn rotations(model: &neckgym::model::Model, moment_nm: f64) -> Vec<(String, f64)> {
    let data = common::equilibrium_under_head_moment(model, Vector3::new(0.0, moment_nm, 0.0));
    assert!(
        data.kin
            .angular_velocity_rad_per_s
            .iter()
            .all(|w| w.norm() < 1e-4),
        "not at rest"
    );
    common::level_rotations_deg(model, &data, 1)
}

fn level(r: &[(String, f64)], name: &str) -> f64 {
    r.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn lower_cervical_levels_match_moroney_1988_at_1_8_nm() {
    // Moroney et al. 1988 (J Biomech 21:769), intact C3-C7 motion segments at 1.8 N·m:
    // flexion 5.55 ± 1.84 deg, extension 3.52 ± 1.94 deg (mean ± SD, as commonly quoted)
    let model = common::ligamentous_model();
    let flexion = rotations(&model, 1.8);
    let extension = rotations(&model, -1.8);
    let levels = ["C3_C4", "C4_C5", "C5_C6", "C6_C7"];
    let mean =
        |r: &[(String, f64)]| levels.iter().map(|l| level(r, l)).sum::<f64>() / levels.len() as f64;
    let (f, e) = (mean(&flexion), -mean(&extension));
    assert!(
        (5.55 - 1.84..=5.55 + 1.84).contains(&f),
        "mean flexion {f:.2} deg"
    );
    assert!(
        (3.52 - 1.94..=3.52 + 1.94).contains(&e),
        "mean extension {e:.2} deg"
    );
    for l in levels {
        let (fl, ex) = (level(&flexion, l), -level(&extension, l));
        assert!(
            (5.55 - 2.0 * 1.84..=5.55 + 2.0 * 1.84).contains(&fl),
            "{l} flexion {fl:.2} deg outside ±2 SD"
        );
        assert!(
            (3.52 - 2.0 * 1.94..=3.52 + 2.0 * 1.94).contains(&ex),
            "{l} extension {ex:.2} deg outside ±2 SD"
        );
    }
}

#[test]
fn whole_spine_flexion_extension_matches_panjabi_2001_at_1_5_nm() {
    // Panjabi et al. 2001 (Spine 26:2692), C0-C7 specimens at ±1.5 N·m, flexion + extension
    // range per level (deg, mean ± SD) as tabulated in J Orthop Surg Res (2024) 19:s13018-024-04567-5
    let published = [
        ("C0_C1", 27.4, 3.7),
        ("C1_C2", 24.4, 5.6),
        ("C2_C3", 6.8, 1.4),
        ("C3_C4", 8.2, 4.7),
        ("C4_C5", 9.8, 4.0),
        ("C5_C6", 10.4, 5.2),
        ("C6_C7", 8.0, 4.3),
    ];
    let model = common::ligamentous_model();
    let flexion = rotations(&model, 1.5);
    let extension = rotations(&model, -1.5);
    let mut total = 0.0;
    for (name, mean, sd) in published {
        let range = level(&flexion, name) - level(&extension, name);
        total += range;
        assert!(
            (range - mean).abs() <= 2.0 * sd,
            "{name}: {range:.1} deg vs {mean} ± {sd}"
        );
    }
    // C0-C7 total: 95.0 deg; SD of the sum taken as the root-sum-square, 11.8 deg
    assert!(
        (total - 95.0).abs() <= 2.0 * 11.8,
        "C0-C7 range {total:.1} deg"
    );
}

#[test]
fn the_neck_stiffens_with_rotation() {
    // ligaments engage after their slack: the secant stiffness at 10 N·m exceeds that at 1.5 N·m
    let model = common::ligamentous_model();
    let total = |m: f64| rotations(&model, m).iter().map(|x| x.1).sum::<f64>();
    let (small, large) = (total(1.5), total(10.0));
    assert!(
        10.0 / large > 1.5 * (1.5 / small),
        "secant stiffness {:.3} vs {:.3} N·m/deg",
        10.0 / large,
        1.5 / small
    );
}
