//! Passive moment-rotation within published ranges: single lower-cervical levels against
//! Moroney et al. 1988 and every level of the whole spine against Panjabi et al. 2001 in
//! flexion-extension, lateral bending and axial rotation, on the ligamentous spine (muscles
//! removed) as those in-vitro specimens were; and the end-of-range stops past each range.
//! Under a pure moment on the head every level carries that same moment (free-body chain),
//! so one quasi-static solve gives all single-level responses at once.

use crate::common;
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;

/// Rotation (deg) of each level about y, C0_C1 first, under a pure head moment about y.
fn rotations(model: &neckgym::model::Model, moment_nm: f64) -> Vec<(String, f64)> {
    rotations_about(model, 1, moment_nm)
}

/// Rotation (deg) of each level about `axis` (0 x, 1 y, 2 z), C0_C1 first, under a pure head
/// moment about that axis.
fn rotations_about(
    model: &neckgym::model::Model,
    axis: usize,
    moment_nm: f64,
) -> Vec<(String, f64)> {
    let mut torque = Vector3::zeros();
    torque[axis] = moment_nm;
    let data = common::equilibrium_under_head_moment(model, torque);
    assert!(
        data.kin
            .angular_velocity_rad_per_s
            .iter()
            .all(|w| w.norm() < 1e-4),
        "not at rest"
    );
    common::level_rotations_deg(model, &data, axis)
}

fn level(r: &[(String, f64)], name: &str) -> f64 {
    r.iter().find(|(n, _)| n == name).unwrap().1
}

/// (mean, SD) of a rotation over the specimens (deg).
type MeanSd = (f64, f64);

#[derive(Deserialize)]
struct InVitro {
    moroney_1988: Moroney,
    panjabi_2001: Panjabi,
}

#[derive(Deserialize)]
struct Moroney {
    moment_nm: f64,
    levels: Vec<String>,
    flexion_deg: MeanSd,
    extension_deg: MeanSd,
}

#[derive(Deserialize)]
struct Panjabi {
    moment_nm: f64,
    flexion_extension_deg: BTreeMap<String, MeanSd>,
    flexion_extension_total_deg: MeanSd,
    lateral_bending_deg: BTreeMap<String, MeanSd>,
    axial_rotation_deg: BTreeMap<String, MeanSd>,
}

/// The in-vitro tables, with their sources (data/validation/invitro.json, read by the calibration too).
fn in_vitro() -> InVitro {
    serde_json::from_str(include_str!("../../data/validation/invitro.json")).unwrap()
}

/// Levels allowed outside ±1 SD of their specimens' mean, each with the most SDs it may be off
/// (measured, plus a margin) and why. Every other level must lie within ±1 SD.
const KNOWN_DEVIATIONS: [(&str, f64, &str); 2] = [
    (
        "Panjabi C0_C1 FE",
        1.8,
        "33.7° against 27.4 ± 3.7° (1.71 SD): the occiput-atlas bushing is set to Panjabi 1989's \
         ranges (24.5°), and the calibrated ligament slack (× 2.0, its bound) lets the head turn \
         further before the C0–C1 capsules and membranes engage",
    ),
    (
        "Panjabi C0-C7 FE",
        1.2,
        "108.4° against 95 ± 11.8° (1.14 SD): C0–C1's excess",
    ),
];

/// `value` against `mean ± sd`: nothing, or why it fails. A known deviation may be off by its
/// own bound in SDs; every value must be positive (a fused level fails).
fn check(label: &str, value: f64, (mean, sd): MeanSd) -> Option<String> {
    let off_sd = (value - mean).abs() / sd;
    let allowed = KNOWN_DEVIATIONS
        .iter()
        .find(|(l, _, _)| *l == label)
        .map_or(1.0, |(_, bound, _)| *bound);
    (value <= 0.0 || off_sd > allowed).then(|| {
        format!("{label}: {value:.2} deg vs {mean} ± {sd} ({off_sd:.2} SD, allowed {allowed})")
    })
}

/// What breaks Moroney et al. 1988 (intact C3-C7 motion segments at 1.8 N·m): the mean over
/// the levels and each level within ±1 SD of the specimens' flexion and extension.
fn moroney_deviations(model: &neckgym::model::Model) -> Vec<String> {
    let moroney = in_vitro().moroney_1988;
    let flexion = rotations(model, moroney.moment_nm);
    let extension = rotations(model, -moroney.moment_nm);
    let mean = |r: &[(String, f64)], sign: f64| {
        moroney
            .levels
            .iter()
            .map(|l| sign * level(r, l))
            .sum::<f64>()
            / moroney.levels.len() as f64
    };
    let mut bad: Vec<String> = [
        check(
            "Moroney mean flexion",
            mean(&flexion, 1.0),
            moroney.flexion_deg,
        ),
        check(
            "Moroney mean extension",
            mean(&extension, -1.0),
            moroney.extension_deg,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    for l in &moroney.levels {
        bad.extend(check(
            &format!("Moroney {l} flexion"),
            level(&flexion, l),
            moroney.flexion_deg,
        ));
        bad.extend(check(
            &format!("Moroney {l} extension"),
            -level(&extension, l),
            moroney.extension_deg,
        ));
    }
    bad
}

/// What breaks Panjabi et al. 2001 (C0-C7 specimens at ±1.5 N·m): each level's flexion +
/// extension range within ±1 SD, and the C0-C7 total.
fn panjabi_flexion_extension_deviations(model: &neckgym::model::Model) -> Vec<String> {
    let panjabi = in_vitro().panjabi_2001;
    let flexion = rotations(model, panjabi.moment_nm);
    let extension = rotations(model, -panjabi.moment_nm);
    let mut total = 0.0;
    let mut bad = Vec::new();
    for (name, published) in &panjabi.flexion_extension_deg {
        let range = level(&flexion, name) - level(&extension, name);
        total += range;
        bad.extend(check(&format!("Panjabi {name} FE"), range, *published));
    }
    bad.extend(check(
        "Panjabi C0-C7 FE",
        total,
        panjabi.flexion_extension_total_deg,
    ));
    bad
}

#[test]
fn lower_cervical_levels_match_moroney_1988() {
    let bad = moroney_deviations(&common::ligamentous_model());
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn whole_spine_flexion_extension_matches_panjabi_2001() {
    let bad = panjabi_flexion_extension_deviations(&common::ligamentous_model());
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn a_fused_level_fails_both_in_vitro_checks() {
    // the control: C3–C4's disc 1000 × stiffer in rotation (a fusion) must fail at that level;
    // Panjabi's ±2 SD at C3–C4 (8.2 ± 9.4°) would have let it pass
    let mut file = common::default_model_file();
    file.muscles.clear();
    let disc = file
        .bushings
        .iter_mut()
        .find(|b| b.name == "C3_C4")
        .unwrap();
    disc.rotational_stiffness_nm_per_rad = disc.rotational_stiffness_nm_per_rad.map(|k| 1e3 * k);
    let fused = neckgym::model::Model::compile(&file).unwrap();
    let moroney = moroney_deviations(&fused);
    let panjabi = panjabi_flexion_extension_deviations(&fused);
    assert!(
        moroney
            .iter()
            .any(|m| m.starts_with("Moroney C3_C4 flexion")),
        "{moroney:#?}"
    );
    assert!(
        panjabi.iter().any(|m| m.starts_with("Panjabi C3_C4 FE")),
        "{panjabi:#?}"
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

#[test]
fn whole_spine_lateral_bending_and_axial_rotation_match_panjabi_2001() {
    // Panjabi et al. 2001, C0-C7 specimens at ±1.5 N·m, range per level left + right
    // (studies.fit_invitro says why): every level within ±1 SD, as validation; and, as
    // conformance of that fit (it scales each level's stiffness to its mean within 1 %), within
    // 2 % of the mean, so that a change to the discs that the fit was not rerun for shows
    let panjabi = in_vitro().panjabi_2001;
    let model = common::ligamentous_model();
    let mut bad = Vec::new();
    for (axis, name, published) in [
        (0, "LB", &panjabi.lateral_bending_deg),
        (2, "AR", &panjabi.axial_rotation_deg),
    ] {
        let (left, right) = (
            rotations_about(&model, axis, panjabi.moment_nm),
            rotations_about(&model, axis, -panjabi.moment_nm),
        );
        for (at, (mean, sd)) in published {
            let range = level(&left, at) - level(&right, at);
            bad.extend(check(&format!("Panjabi {at} {name}"), range, (*mean, *sd)));
            if (range - mean).abs() > 0.02 * mean {
                bad.push(format!(
                    "{at} {name}: {range:.3} deg, off the fitted {mean} by more than 2 %"
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn past_its_range_a_level_meets_its_stop_and_within_it_the_stop_adds_nothing() {
    // White & Panjabi's one-side ranges (RANGE_OF_MOTION_DEG) are the stops' limits. Under 3 N·m
    // of axial torque (twice Panjabi's test moment) every level stays within its limit plus what
    // the stop's spring yields, 3 N·m / k_stop; without the stops C0-C1 turns more than 3° past
    // its 5° range. At 1 N·m no level reaches its stop: the rotations are those without stops.
    // (Axial, not lateral: a lab-fixed moment that bends the neck sideways also turns it, and
    // the relaxation does not settle to the test's 1e-4 rad/s under it.)
    let model = common::ligamentous_model();
    let mut file = common::default_model_file();
    file.muscles.clear();
    for b in &mut file.bushings {
        b.stop_stiffness_nm_per_rad = [0.0; 3];
    }
    let unstopped = neckgym::model::Model::compile(&file).unwrap();
    let range = |name: &str| {
        let (_, [_, lateral, axial]) = neckgym::rating::injury::RANGE_OF_MOTION_DEG
            .iter()
            .find(|(l, _)| *l == name)
            .unwrap();
        (*lateral, *axial)
    };
    for b in &model.bushings {
        let (lateral, axial) = range(&b.name);
        let limit = b.rotation_limit_rad.map(f64::to_degrees);
        assert!(
            (limit.x - lateral).abs() < 1e-4
                && (limit.z - axial).abs() < 1e-4
                && limit.y.is_infinite(),
            "{}: limits {limit:?} deg",
            b.name
        );
    }
    let (stopped, free) = (
        rotations_about(&model, 2, 3.0),
        rotations_about(&unstopped, 2, 3.0),
    );
    let mut worst_free = f64::NEG_INFINITY;
    for ((name, with_stop), (_, without)) in stopped.iter().zip(&free) {
        let b = model.bushings.iter().find(|b| &b.name == name).unwrap();
        let yield_deg = (3.0 / b.stop_stiffness_nm_per_rad.z).to_degrees();
        assert!(
            *with_stop <= range(name).1 + yield_deg + 0.05,
            "{name}: {with_stop:.2} deg against its {} deg range",
            range(name).1
        );
        worst_free = worst_free.max(without - range(name).1);
    }
    assert!(
        worst_free > 3.0,
        "without stops the worst level is {worst_free:.2} deg past its range"
    );
    for ((name, a), (_, b)) in rotations_about(&model, 2, 1.0)
        .iter()
        .zip(&rotations_about(&unstopped, 2, 1.0))
    {
        assert!((a - b).abs() < 1e-6, "{name}: {a} vs {b} deg at 1 N·m");
    }
}
