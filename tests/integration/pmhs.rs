//! PMHS load cases (Stemper et al. 2004 rear impact; Kang et al. 2018 side, oblique and
//! frontal): each
//! loads with its T1 pulse and reference; the pulse's Δv is the shared curve's; the reference
//! lies on the 1 ms grid inside its band; the passive neck rates every channel; and the
//! channel mapping's signs agree with the physics of each impact.

use neckgym::controller;
use neckgym::model::Model;
use neckgym::rating::{rate_run, simulate_and_rate, RunRating};
use neckgym::scenario::{catalogue, LoadDirection, ReferenceResponse, Scenario};
use neckgym::simulate::{simulate, RunOptions};

const CASES: [&str; 5] = [
    "stemper-rear-1.8",
    "stemper-rear-2.6",
    "kang-side",
    "kang-oblique",
    "kang-frontal",
];

fn load(name: &str) -> Scenario {
    Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn passive(model: &Model, scenario: &Scenario) -> RunRating {
    let mut c = controller::parse("passive").unwrap();
    simulate_and_rate(model, scenario, c.as_mut(), &RunOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", scenario.name))
}

/// Value of largest magnitude, with its sign.
fn signed_peak(v: &[f64]) -> f64 {
    v.iter()
        .fold(0.0f64, |m, &x| if x.abs() > m.abs() { x } else { m })
}

#[test]
fn every_case_is_catalogued_and_loads_with_a_reference_on_the_1_ms_grid() {
    let listed: Vec<String> = catalogue().into_iter().map(|(n, _)| n).collect();
    // (name, load, duration ms: the last whole ms every rated channel covers, channels)
    let expected: [(&str, LoadDirection, f64, &[&str]); 5] = [
        ("stemper-rear-1.8", LoadDirection::Rear, 126.0, &STEMPER),
        ("stemper-rear-2.6", LoadDirection::Rear, 126.0, &STEMPER),
        ("kang-side", LoadDirection::Lateral, 195.0, &KANG_SIDE),
        ("kang-oblique", LoadDirection::Oblique, 195.0, &KANG_OBLIQUE),
        ("kang-frontal", LoadDirection::Frontal, 198.0, &KANG_FRONTAL),
    ];
    for (name, load_dir, ms, channels) in expected {
        assert!(
            listed.iter().any(|n| n == name),
            "{name} not in the catalogue"
        );
        let s = load(name);
        assert_eq!(s.load, load_dir, "{name}");
        assert!(
            (s.duration_s() * 1e3 - ms).abs() < 1e-6,
            "{name}: {} ms",
            s.duration_s() * 1e3
        );
        assert!(
            s.description.contains("passive"),
            "{name}: {}",
            s.description
        );
        let r = s.reference.as_ref().expect("a PMHS case has a reference");
        assert!(
            (r.step_s - 1e-3).abs() < 1e-12,
            "{name}: step {} s",
            r.step_s
        );
        let names: Vec<&str> = r.channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, channels, "{name}");
        assert!(r.lacking().is_empty(), "{name}: lacks {:?}", r.lacking());
        for (c, v) in &r.channels {
            assert_eq!(
                v.len(),
                s.samples.len(),
                "{name} {c}: one value per T1 sample"
            );
        }
    }
}

const STEMPER: [&str; 6] = [
    "head_rel_t1_y_rot_deg",
    "level_C2_C3_y_rot_deg",
    "level_C3_C4_y_rot_deg",
    "level_C4_C5_y_rot_deg",
    "level_C5_C6_y_rot_deg",
    "level_C6_C7_y_rot_deg",
];
const KANG_SIDE: [&str; 6] = [
    "head_local_y_accel_g",
    "head_local_z_accel_g",
    "head_rel_t1_x_rot_deg",
    "load_cell_fy_n",
    "load_cell_fz_n",
    "load_cell_mx_nm",
];
const KANG_OBLIQUE: [&str; 12] = [
    "head_local_x_accel_g",
    "head_local_y_accel_g",
    "head_local_z_accel_g",
    "head_rel_t1_x_rot_deg",
    "head_rel_t1_y_rot_deg",
    "head_rel_t1_z_rot_deg",
    "load_cell_fx_n",
    "load_cell_fy_n",
    "load_cell_fz_n",
    "load_cell_mx_nm",
    "load_cell_my_nm",
    "load_cell_mz_nm",
];
const KANG_FRONTAL: [&str; 6] = [
    "head_local_x_accel_g",
    "head_local_z_accel_g",
    "head_rel_t1_y_rot_deg",
    "load_cell_my_nm",
    "load_cell_fx_n",
    "load_cell_fz_n",
];

/// The T1 velocity change reproduces the shared SAFER pulse: integrated over its samples the
/// Stemper curves give 1.83 and 2.385 m/s (the shared README's 1.86/2.43 also integrate the
/// curves' padding ramp to 1000 ms), the Kang curve 3.9 m/s = 14 km/h, the paper's nominal
/// speed, to the end of its positive phase (~68 ms). Tolerance 1 %. Only the impact
/// direction moves: x, y or z alone, or for the oblique case x and y at 45° (the SAFER deck
/// scales the pulse by −0.7071 on both, mirrored here to −x, +y).
#[test]
fn each_t1_input_reproduces_the_shared_pulse_delta_v_along_its_direction() {
    let oblique = 0.5f64.sqrt();
    // (name, unit direction, Δv m/s)
    let cases = [
        ("stemper-rear-1.8", [1.0, 0.0, 0.0], 1.83),
        ("stemper-rear-2.6", [1.0, 0.0, 0.0], 2.385),
        ("kang-side", [0.0, 1.0, 0.0], 14.0 / 3.6),
        ("kang-oblique", [-oblique, oblique, 0.0], 14.0 / 3.6),
        ("kang-frontal", [-1.0, 0.0, 0.0], 14.0 / 3.6),
    ];
    for (name, direction, dv) in cases {
        let s = load(name);
        let x = &s.samples.translation_m;
        let dt = s.samples.step_s;
        for (axis, share) in direction.iter().enumerate() {
            let velocity: Vec<f64> = x[axis].windows(2).map(|w| (w[1] - w[0]) / dt).collect();
            let peak = signed_peak(&velocity);
            assert!(
                (peak - share * dv).abs() <= 0.01 * dv,
                "{name}: Δv {peak:.3} m/s along axis {axis}, expected {:.3}",
                share * dv
            );
        }
        assert!(
            s.samples.rotation_rad.iter().flatten().all(|&r| r == 0.0),
            "{name}: T1 rotates"
        );
    }
}

/// Every band is a finite non-negative half-width around its reference (so the reference lies
/// inside its corridor), and the corridors keep the published extremes: in the 2.6 m/s file
/// the head-T1 corridor reaches about 63° of extension and C6–C7 about 17° (shared README,
/// Stemper 2004 Fig. 6–7), here within 2°, extension negative (the model's flexion-positive
/// convention). Kang frontal publishes one curve: no band.
#[test]
fn each_reference_lies_inside_its_band_and_keeps_the_published_extremes() {
    for name in CASES {
        let s = load(name);
        let r = s.reference.as_ref().unwrap();
        for (c, mean) in &r.channels {
            assert!(mean.iter().all(|v| v.is_finite()), "{name} {c}");
            let Some(sd) = r.sd(c) else {
                assert_eq!(name, "kang-frontal", "{c} has no band");
                continue;
            };
            assert_eq!(sd.len(), mean.len(), "{name} {c}");
            assert!(sd.iter().all(|b| b.is_finite() && *b >= 0.0), "{name} {c}");
            // a corridor, not a line: most of the record has a band wider than 0
            let open = sd.iter().filter(|b| **b > 1e-6).count();
            assert!(
                open * 10 >= sd.len() * 9,
                "{name} {c}: band closed at {open}/{} ms",
                sd.len()
            );
        }
        if name == "kang-frontal" {
            assert!(r.corridor_sd.is_empty());
        }
    }
    let r = load("stemper-rear-2.6").reference.unwrap();
    let most_extended = |c: &str| -> f64 {
        let (mean, sd) = (r.channel(c).unwrap(), r.sd(c).unwrap());
        mean.iter()
            .zip(sd)
            .map(|(m, s)| m - s)
            .fold(f64::INFINITY, f64::min)
    };
    let head = most_extended("head_rel_t1_y_rot_deg");
    assert!(
        (head + 63.0).abs() < 2.0,
        "head-T1 corridor extends to {head:.1} deg"
    );
    let c67 = most_extended("level_C6_C7_y_rot_deg");
    assert!(
        (c67 + 17.0).abs() < 2.0,
        "C6-C7 corridor extends to {c67:.1} deg"
    );
}

/// The passive neck (PMHS have no tone) rates every reference channel with a finite R in
/// [0, 1] and, where a band exists, a fraction of time inside the corridor in [0, 1].
#[test]
fn passive_rates_every_channel_with_r_and_time_inside_the_corridor() {
    let model = Model::default_model();
    for name in CASES {
        let s = load(name);
        let rating = passive(&model, &s);
        let r = s.reference.as_ref().unwrap();
        let rated: Vec<&str> = rating.channels.keys().map(String::as_str).collect();
        let mut expected: Vec<&str> = r.channels.iter().map(|(n, _)| n.as_str()).collect();
        expected.sort_unstable();
        assert_eq!(rated, expected, "{name}");
        for (c, score) in &rating.channels {
            assert!(
                score.r.is_finite() && (0.0..=1.0).contains(&score.r),
                "{name} {c}: R {}",
                score.r
            );
            assert_eq!(
                rating.inside_corridor.contains_key(c),
                r.sd(c).is_some(),
                "{name} {c}"
            );
        }
        for (c, f) in &rating.inside_corridor {
            assert!((0.0..=1.0).contains(f), "{name} {c}: inside {f}");
        }
        assert!(
            rating.overall.is_some() && rating.note.is_none(),
            "{name}: {:?}",
            rating.note
        );
        for c in rating.channels.keys() {
            assert!(rating.peaks.contains_key(c), "{name}: no peak of {c}");
        }
    }
}

/// The channel mapping's signs: in a rear impact the head extends relative to T1 and every
/// level extends (Stemper 2004: extension throughout the first 126 ms); in the (mirrored) side
/// impact the head bends right (+x) and the neck loads T1 with a +x moment and a −y shear (it
/// lags T1, which is pushed +y) and accelerates the head after T1, along +y (Kang's side "ax",
/// the head's lateral acceleration: scripts/derive_pmhs_scenarios.py); in the frontal impact
/// the head flexes (+y) with a flexion moment at T1; the oblique impact does both. The model's
/// peak has the reference's sign.
#[test]
fn the_models_peaks_have_the_references_signs() {
    let model = Model::default_model();
    let lateral = [
        "head_rel_t1_x_rot_deg",
        "load_cell_mx_nm",
        "head_local_y_accel_g",
    ];
    let checks: [(&str, &[&str], f64); 6] = [
        ("stemper-rear-1.8", &STEMPER, -1.0),
        ("stemper-rear-2.6", &STEMPER, -1.0),
        ("kang-side", &lateral, 1.0),
        ("kang-side", &["load_cell_fy_n"], -1.0),
        (
            "kang-oblique",
            &[
                "head_rel_t1_x_rot_deg",
                "head_rel_t1_y_rot_deg",
                "load_cell_mx_nm",
                "load_cell_my_nm",
            ],
            1.0,
        ),
        (
            "kang-frontal",
            &["head_rel_t1_y_rot_deg", "load_cell_my_nm"],
            1.0,
        ),
    ];
    for (name, channels, sign) in checks {
        let s = load(name);
        let rating = passive(&model, &s);
        let r = s.reference.as_ref().unwrap();
        for c in channels {
            let reference = signed_peak(r.channel(c).unwrap());
            let simulated = rating.peaks[*c];
            assert!(
                reference * sign > 0.0,
                "{name} {c}: reference peak {reference:.2}"
            );
            assert!(
                simulated * reference > 0.0,
                "{name} {c}: model peak {simulated:.2}, reference {reference:.2}"
            );
        }
    }
}

/// The generic channel rating end to end: a PMHS reference equal to the model's own response
/// rates R = 1 and 100 % inside on every channel; the band is 1e-6 (channel units), as the
/// reference is re-interpolated at the run's floating-point times (rounding ~1e-12).
#[test]
fn a_pmhs_reference_equal_to_the_models_own_response_rates_one_and_fully_inside() {
    let model = Model::default_model();
    let mut s = load("kang-side");
    let mut c = controller::parse("passive").unwrap();
    let out = simulate(&model, &s, c.as_mut(), &RunOptions::default()).unwrap();
    let reference = s.reference.as_ref().unwrap();
    let n = reference.channels[0].1.len();
    let own = |name: &str| out.table.column(name).unwrap()[..n].to_vec();
    s.reference = Some(ReferenceResponse {
        step_s: reference.step_s,
        channels: reference
            .channels
            .iter()
            .map(|(c, _)| (c.clone(), own(c)))
            .collect(),
        corridor_sd: reference
            .channels
            .iter()
            .map(|(c, _)| (c.clone(), vec![1e-6; n]))
            .collect(),
        expected: reference.expected.clone(),
        window: reference.window,
    });
    let rating = rate_run(&model, &s, "passive", &out.table).unwrap();
    for (c, score) in &rating.channels {
        assert!((score.r - 1.0).abs() < 1e-9, "{c}: R {}", score.r);
        assert_eq!(rating.inside_corridor[c], 1.0, "{c}");
    }
    assert_eq!(rating.channels.len(), 6);
}

/// The env runs every PMHS case in the protect task to its end, with finite rewards and the
/// rating (inside-corridor fractions included) in the summary; the track task takes its terms
/// from their corridors, and refuses a reset to a scenario that has none of them.
#[test]
fn the_env_runs_pmhs_cases_in_protect_and_tracks_their_corridors() {
    use neckgym::env::config::{EnvConfig, Task};
    use neckgym::env::{Env, EnvSetup, ResetOptions};
    use std::sync::Arc;
    let model = Arc::new(Model::default_model());
    let config = EnvConfig {
        task: Task::Protect,
        scenarios: CASES.map(String::from).to_vec(),
        ..EnvConfig::default()
    };
    let setup = Arc::new(EnvSetup::new(model.clone(), config.clone()).unwrap());
    for name in CASES {
        let mut env = Env::new(setup.clone());
        let mut obs = vec![0.0; setup.observation_len()];
        let options = ResetOptions {
            scenario: Some(name.into()),
            nominal: true,
            ..ResetOptions::default()
        };
        env.reset(Some(1), &options, &mut obs).unwrap();
        let mut passive = controller::parse("passive").unwrap();
        let summary = loop {
            let action = env.recipe_action(passive.as_mut()).unwrap();
            let out = env.step(&action, &mut obs).unwrap();
            assert!(out.reward.is_finite(), "{name}");
            assert!(out.failure.is_none(), "{name}: {:?}", out.failure);
            if out.terminated || out.truncated {
                break out.summary.expect("a summary at the end");
            }
        };
        let json: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let text = json.to_string();
        assert!(text.contains("inside_corridor"), "{name}: {text:.300}");
    }
    // tracked, the PMHS corridors are the reward's terms: every case's channels, once each
    let track = EnvConfig {
        task: Task::Track,
        ..config
    };
    let setup = Arc::new(EnvSetup::new(model, track).unwrap());
    for name in CASES {
        let scenario = neckgym::scenario::Scenario::load(name).unwrap();
        for (channel, _) in &scenario.reference.unwrap().channels {
            let terms = setup.term_names.iter().filter(|t| *t == channel).count();
            assert_eq!(terms, 1, "{name} {channel}: {:?}", setup.term_names);
        }
    }
    assert!(setup
        .term_names
        .iter()
        .any(|t| t == "level_C4_C5_y_rot_deg"));
    assert!(!setup.term_names.iter().any(|t| t == "head_x_disp_mm"));
    // a reset to a scenario sharing none of them (the NBDL head channels) is refused
    let mut env = Env::new(setup.clone());
    let mut obs = vec![0.0; setup.observation_len()];
    let options = ResetOptions {
        scenario: Some("nbdl-15g-frontal".into()),
        ..ResetOptions::default()
    };
    let e = env.reset(Some(1), &options, &mut obs).unwrap_err();
    assert!(
        e.contains(
            "nbdl-15g-frontal has none of this env's tracked channels (head_rel_t1_y_rot_deg"
        ),
        "{e}"
    );
}

/// The lower-neck load is what the neck and head above T1 need to move as they do: with no
/// gravity and nothing else outside, the neck's force on T1 is −Σ mᵢ·aᵢ over the free bodies,
/// and its moment about C7/T1 is −Σ (rᵢ × mᵢaᵢ + d(Iᵢωᵢ)/dt), all in T1 axes (T1 does not rotate
/// on the mini-sled). The load cell reads the same about its own point below T1, less its
/// reading at t = 0 (the tare). Checked at every ms of the oblique case, where every axis is
/// loaded, to 1e-6 of the load.
#[test]
fn the_lower_neck_and_load_cell_loads_are_the_rate_of_momentum_of_everything_above_t1() {
    use nalgebra::Vector3;
    use neckgym::data::Data;
    use neckgym::responses::Recorder;
    use neckgym::step;
    let model = Model::default_model();
    let scenario = load("kang-oblique");
    let mut data = Data::new(&model);
    let mut recorder = Recorder::new(&model);
    let index = |name: &str| recorder.table.column_index(name).unwrap();
    let force_columns = ["lower_neck_fx_n", "lower_neck_fy_n", "lower_neck_fz_n"].map(index);
    let moment_columns = ["lower_neck_mx_nm", "lower_neck_my_nm", "lower_neck_mz_nm"].map(index);
    // the oblique case rates all six, forces then moments
    let cell_columns: Vec<usize> = KANG_OBLIQUE[6..].iter().map(|c| index(c)).collect();
    // the cell below C7/T1, T1 axes (the T1 body's origin is the C7/T1 centre at neutral)
    let cell_arm = model.landmarks.load_cell_local_m - model.landmarks.t1_origin_local_m;
    assert!(
        cell_arm.z < -0.04,
        "the cell is {:.1} mm below C7/T1",
        -cell_arm.z * 1e3
    );
    let per_ms = (1e-3 / model.timestep_s).round() as usize;
    let (mut worst_force, mut worst_moment, mut worst_cell) = (0.0f64, 0.0f64, 0.0f64);
    let mut tare = None;
    for n in 0..150 * per_ms {
        let t1 = step::start_and_evaluate(&model, &scenario.motion, &mut data);
        if n % per_ms == 0 {
            recorder.record(&model, &t1, &data);
            let row = recorder.table.last_row().unwrap().to_vec();
            let (mut force, mut moment, mut cell_moment) =
                (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for (i, body) in model.bodies.iter().enumerate().skip(1) {
                let r = data.kin.rotation(i);
                let ma = data.acceleration_m_per_s2[i] * body.mass_kg;
                let w = data.kin.angular_velocity(i);
                let inertia =
                    r * nalgebra::Matrix3::from_diagonal(&body.inertia_kg_m2) * r.transpose();
                let spin =
                    inertia * data.angular_acceleration_rad_per_s2[i] + w.cross(&(inertia * w));
                // about the C7/T1 centre, the T1 origin: at neutral at the lab origin
                let arm = data.kin.com_m[i].coords - t1.displacement_m;
                force -= ma;
                moment -= arm.cross(&ma) + spin;
                cell_moment -= (arm - cell_arm).cross(&ma) + spin;
            }
            let got_f = Vector3::from(force_columns.map(|c| row[c]));
            let got_m = Vector3::from(moment_columns.map(|c| row[c]));
            worst_force = worst_force.max((got_f - force).norm() / force.norm().max(10.0));
            worst_moment = worst_moment.max((got_m - moment).norm() / moment.norm().max(1.0));
            let (f0, m0) = *tare.get_or_insert((force, cell_moment));
            let got_cell: Vec<f64> = cell_columns.iter().map(|&c| row[c]).collect();
            let (cell_f, cell_m) = (
                Vector3::new(got_cell[0], got_cell[1], got_cell[2]),
                Vector3::new(got_cell[3], got_cell[4], got_cell[5]),
            );
            worst_cell = worst_cell
                .max((cell_f - (force - f0)).norm() / force.norm().max(10.0))
                .max((cell_m - (cell_moment - m0)).norm() / cell_moment.norm().max(1.0));
        }
        step::advance(&model, &scenario.motion, &mut data).unwrap();
    }
    assert!(
        worst_force < 1e-6 && worst_moment < 1e-6 && worst_cell < 1e-6,
        "force off by {worst_force:e}, moment by {worst_moment:e}, the cell by {worst_cell:e} \
         (relative)"
    );
}

/// The Kang loads are rated where the test measured them: at the mini-sled's cell below T1,
/// tared and filtered as the SAFER catalogue reads its own (CFC 60 forces, CFC 180 moments). The
/// control is the same run's load about C7/T1, unfiltered, as it was rated before. At the cell,
/// every moment the PMHS give rates higher: measured 0.519 / 0.471 (side Mx); 0.433 / 0.342,
/// 0.410 / 0.359 and 0.601 / 0.328 (oblique Mx, My, Mz); 0.469 / 0.345 (frontal My). The SAFER
/// HBM rates 0.539 (side Mx) and 0.434, 0.445, 0.772 (oblique) at its section. Margin 0.03.
#[test]
fn the_kang_moments_rate_higher_at_the_load_cell_than_about_c7_t1() {
    let model = Model::default_model();
    let cases: [(&str, &[&str]); 3] = [
        ("kang-side", &["mx"]),
        ("kang-oblique", &["mx", "my", "mz"]),
        ("kang-frontal", &["my"]),
    ];
    for (name, moments) in cases {
        let at_cell = load(name);
        let rating = passive(&model, &at_cell);
        let table = simulate(
            &model,
            &at_cell,
            controller::parse("passive").unwrap().as_mut(),
            &RunOptions::default(),
        )
        .unwrap()
        .table;
        let mut about_c7_t1 = at_cell.clone();
        let reference = about_c7_t1.reference.as_mut().unwrap();
        for (channel, _) in reference
            .channels
            .iter_mut()
            .chain(reference.corridor_sd.iter_mut())
        {
            *channel = channel.replace("load_cell_", "lower_neck_");
        }
        for channel in reference.expected.iter_mut() {
            *channel = channel.replace("load_cell_", "lower_neck_");
        }
        let control = rate_run(&model, &about_c7_t1, "passive", &table).unwrap();
        for m in moments {
            let cell = rating.channels[&format!("load_cell_{m}_nm")].r;
            let c7_t1 = control.channels[&format!("lower_neck_{m}_nm")].r;
            assert!(
                cell >= c7_t1 + 0.03,
                "{name} {m}: R {cell:.3} at the cell, {c7_t1:.3} about C7/T1"
            );
        }
    }
}

/// The load cell sits where the test put the pot: Kang et al. 2018 positioned each specimen's
/// head CoG 81 ± 34 mm ahead of and 229 ± 21 mm above the pot (mean ± SD, as the SAFER
/// catalogue quotes it); the model's cell, derived from the catalogue's drawing, puts the
/// model's head CoG at 47 and 240 mm. Each within 1.5 SD, and the cell below and behind C7/T1.
#[test]
fn the_load_cell_puts_the_head_where_the_test_positioned_it() {
    let model = Model::default_model();
    let lm = &model.landmarks;
    let t1 = &model.bodies[neckgym::model::T1];
    let head = model.bodies[lm.head].neutral_com_m;
    let cell = t1.neutral_com_m + lm.load_cell_local_m;
    let c7_t1 = t1.neutral_com_m + lm.t1_origin_local_m;
    let (ahead_mm, above_mm) = ((head.x - cell.x) * 1e3, (head.z - cell.z) * 1e3);
    assert!(
        (ahead_mm - 81.0).abs() <= 1.5 * 34.0 && (above_mm - 229.0).abs() <= 1.5 * 21.0,
        "head CoG {ahead_mm:.0} mm ahead of and {above_mm:.0} mm above the cell"
    );
    assert!(
        cell.x < c7_t1.x && cell.z < c7_t1.z - 0.04,
        "the cell at {:?} mm from C7/T1",
        (cell - c7_t1) * 1e3
    );
}

/// The load cell is zeroed with the specimen at rest, as a cell is before the test: its tare is
/// the head and neck's weight (53 N) and that weight's moment about the cell, a flexion one of
/// about 53 N × 45 mm, the bodies' mean lever ahead of it. The model starts unloaded (at t = 0
/// the neck reads nothing), so the cell then reads minus the tare; forces move the same about
/// any point, so at every sample the cell's force is the neck's plus the weight.
#[test]
fn the_load_cell_is_tared_for_the_weight_at_rest() {
    let model = Model::default_model().with_gravity(true);
    let scenario = load("kang-side");
    let mut c = controller::parse("passive").unwrap();
    let table = simulate(&model, &scenario, c.as_mut(), &RunOptions::default())
        .unwrap()
        .table;
    let column = |n: &str| table.column(n).unwrap();
    let g = 9.80665;
    let cell = model.bodies[0].neutral_com_m + model.landmarks.load_cell_local_m;
    let weight_n: f64 = model.bodies.iter().map(|b| b.mass_kg).sum::<f64>() * g;
    let flexion_nm: f64 = model
        .bodies
        .iter()
        .map(|b| b.mass_kg * g * (b.neutral_com_m.x - cell.x))
        .sum();
    assert!(
        column("lower_neck_fz_n")[0].abs() < 1e-9,
        "the neck starts unloaded"
    );
    let (fz0, my0) = (column("load_cell_fz_n")[0], column("load_cell_my_nm")[0]);
    assert!(
        (fz0 - weight_n).abs() < 1e-6 && (my0 + flexion_nm).abs() < 1e-6 && flexion_nm > 1.5,
        "at t = 0 the cell reads {fz0:.2} N and {my0:.2} N·m; the weight is {weight_n:.2} N \
         with {flexion_nm:.2} N·m of flexion about the cell"
    );
    for (axis, tare) in [("fx_n", 0.0), ("fy_n", 0.0), ("fz_n", weight_n)] {
        let (cell, lower) = (
            column(&format!("load_cell_{axis}")),
            column(&format!("lower_neck_{axis}")),
        );
        for (c, l) in cell.iter().zip(&lower) {
            assert!((c - (l + tare)).abs() < 1e-6, "{axis}: {c} against {l}");
        }
    }
}
