//! Muscles: path length is continuous and its rate is the computed lengthening velocity;
//! without activation a muscle carries only its passive force; left and right muscles are
//! mirror images; neck strength lies in the physiological range; and reflex activation
//! reduces head rotation, the central published finding.

use crate::common;
use neckgym::controller::{self, Passive};
use neckgym::data::Data;
use neckgym::elements::muscle_force::parallel_elastic;
use neckgym::elements::muscle_path;
use neckgym::model::{Integrator, Model, Side};
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};
use neckgym::step;
use neckgym::strength::strength;

/// Every muscle's path length with each body moved along its current velocity for `dt` s.
fn lengths_moved(model: &Model, data: &Data, dt: f64) -> Vec<f64> {
    let mut moved = data.clone();
    let kin = &mut moved.kin;
    for i in 0..model.n_bodies() {
        kin.com_m[i] += kin.velocity_m_per_s[i] * dt;
        let turn =
            nalgebra::UnitQuaternion::from_scaled_axis(kin.angular_velocity_rad_per_s[i] * dt);
        kin.orientation[i] = turn * kin.orientation[i];
    }
    kin.refresh_rotations();
    muscle_path::update(
        model,
        &moved.kin,
        &mut moved.muscles,
        &mut moved.muscle_paths,
    );
    moved.muscles.iter().map(|m| m.length_m).collect()
}

#[test]
fn path_length_is_continuous_and_its_rate_is_the_lengthening_velocity() {
    // the explicit step at 0.05 ms: a jump between two steps this close is a path defect
    let mut file = common::default_model_file();
    file.integrator = Integrator::Explicit;
    file.timestep_s = Integrator::Explicit.default_timestep_s();
    let model = Model::compile(&file).unwrap();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut data = Data::new(&model);
    let mut previous: Option<Vec<f64>> = None;
    let mut fastest: f64 = 0.0;
    for n in 0..(0.2 / model.timestep_s) as usize {
        step::start_and_evaluate(&model, &scenario.motion, &mut data);
        let lengths: Vec<f64> = data.muscles.iter().map(|m| m.length_m).collect();
        if let Some(before) = &previous {
            for (l0, l1) in before.iter().zip(&lengths) {
                assert!(
                    (l1 - l0).abs() < 2e-3,
                    "a path jumped by {} m in one step",
                    l1 - l0
                );
            }
        }
        previous = Some(lengths);
        // every 10 ms: the central difference of the length along the motion is the computed rate
        if n % (0.01 / model.timestep_s).round() as usize == 0 {
            let e = 1e-7;
            let (ahead, behind) = (
                lengths_moved(&model, &data, e),
                lengths_moved(&model, &data, -e),
            );
            for (k, m) in data.muscles.iter().enumerate() {
                let rate = (ahead[k] - behind[k]) / (2.0 * e);
                let v = m.lengthening_velocity_m_per_s;
                fastest = fastest.max(v.abs());
                assert!(
                    (rate - v).abs() < 1e-5 + 1e-4 * v.abs(),
                    "{} at {:.0} ms: {rate} vs {v} m/s",
                    model.muscles[k].name,
                    data.time_s * 1e3
                );
            }
        }
        step::advance(&model, &scenario.motion, &mut data).unwrap();
    }
    assert!(
        fastest > 0.1,
        "the impact should stretch muscles quickly, fastest {fastest} m/s"
    );
}

#[test]
fn without_activation_a_muscle_carries_only_its_passive_force() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut data = Data::new(&model);
    let mut stretched = 0;
    for _ in 0..(0.25 / model.timestep_s) as usize {
        step::start_and_evaluate(&model, &scenario.motion, &mut data);
        for (m, s) in model.muscles.iter().zip(&data.muscles) {
            assert_eq!(s.activation, 0.0);
            let relative = m.relative_length(s.length_m);
            let passive =
                m.max_isometric_force_n * parallel_elastic(relative, &model.muscle_parameters);
            assert!(
                (s.force_n - passive).abs() <= 1e-9 * passive.max(1.0),
                "{}",
                m.name
            );
            stretched += (s.force_n > 1.0) as usize;
        }
        step::advance(&model, &scenario.motion, &mut data).unwrap();
    }
    assert!(
        stretched > 0,
        "a 15 g flexion should stretch some muscles past their PE rest length"
    );
}

#[test]
fn left_and_right_muscles_are_mirror_images() {
    let model = Model::default_model();
    let lefts: Vec<_> = model
        .muscles
        .iter()
        .filter(|m| m.side == Side::Left)
        .collect();
    assert_eq!(lefts.len(), 36);
    for left in lefts {
        let right = &model.muscles[model
            .muscle_index(left.name.strip_suffix("_L").unwrap())
            .unwrap()];
        assert_eq!(right.side, Side::Right);
        assert_eq!(
            left.max_isometric_force_n, right.max_isometric_force_n,
            "{}",
            left.name
        );
        assert!((left.neutral_length_m - right.neutral_length_m).abs() < 1e-12);
        // mirroring in y flips the lateral and axial moment arms and keeps the sagittal one
        let (l, r) = (left.moment_arm_m, right.moment_arm_m);
        assert!(
            (l.x + r.x).abs() < 1e-9 && (l.y - r.y).abs() < 1e-9 && (l.z + r.z).abs() < 1e-9,
            "{}: {l:?} vs {r:?}",
            left.name
        );
        let (lp, rp) = (
            &model.muscle_points[left.points.clone()],
            &model.muscle_points[right.points.clone()],
        );
        for (a, b) in lp.iter().zip(rp) {
            assert_eq!(a.body, b.body);
            assert!(
                (a.local_m.x - b.local_m.x).abs() < 1e-12
                    && (a.local_m.y + b.local_m.y).abs() < 1e-12
                    && (a.local_m.z - b.local_m.z).abs() < 1e-12
            );
        }
    }
}

#[test]
fn neck_strength_lies_in_the_physiological_range() {
    // Happee & Thunnissen's model target: about 100 N·m extension and 44 N·m flexion;
    // measured humans 52 ± 11 and 30 ± 5 N·m
    let s = strength(&Model::default_model());
    assert!(
        (25.0..=50.0).contains(&s.flexion_nm),
        "flexion {:.1} N·m",
        s.flexion_nm
    );
    assert!(
        (40.0..=110.0).contains(&s.extension_nm),
        "extension {:.1} N·m",
        s.extension_nm
    );
    let ratio = s.extension_nm / s.flexion_nm;
    assert!((1.3..=2.5).contains(&ratio), "extension/flexion {ratio:.2}");
    assert!((s.lateral_left_nm - s.lateral_right_nm).abs() < 0.01 * s.lateral_left_nm);
    assert!((s.axial_left_nm - s.axial_right_nm).abs() < 0.01 * s.axial_left_nm);
    assert!(s.lateral_left_nm > 0.0 && s.axial_left_nm > 0.0);
}

#[test]
fn the_passive_recipe_is_no_controller_at_all() {
    // (that activation reduces head rotation and rates better than passive is
    // tests/integration/calibration.rs's, on the 15 g mean corridor)
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let options = RunOptions {
        duration_s: Some(0.2),
        ..RunOptions::default()
    };
    let mut c = controller::parse("passive").unwrap();
    let passive = simulate(&model, &scenario, c.as_mut(), &options).unwrap();
    assert!(passive.error.is_none(), "{:?}", passive.error);
    let out = simulate(&model, &scenario, &mut Passive, &options).unwrap();
    assert_eq!(out.table.values(), passive.table.values());
}
