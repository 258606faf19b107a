//! The implicit integrator at 0.5 ms (the embedded model's) and 1 ms against the converged
//! reference (the explicit integrator at 0.02 ms), and its stability over random excitations and
//! pulses at its largest step, 1 ms.

use crate::common;
use neckgym::controller;
use neckgym::data::Data;
use neckgym::model::{Integrator, Model};
use neckgym::rating::{rate_run, InjuryReport};
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};
use neckgym::step;
use proptest::prelude::*;

fn model(integrator: Integrator, timestep_s: f64) -> Model {
    let mut file = common::default_model_file();
    file.integrator = integrator;
    file.timestep_s = timestep_s;
    Model::compile(&file).unwrap()
}

/// Overall R and the peak head rotation relative to T1 (deg).
fn rate(model: &Model, scenario: &str, recipe: &str) -> (f64, f64) {
    let (r, peak, _) = rate_with_injury(model, scenario, recipe);
    (r, peak)
}

/// Overall R, the peak head rotation relative to T1 (deg) and the injury criteria.
fn rate_with_injury(model: &Model, scenario: &str, recipe: &str) -> (f64, f64, InjuryReport) {
    let scenario = Scenario::by_name(scenario).unwrap();
    let mut c = controller::parse(recipe).unwrap();
    let out = simulate(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    let rating = rate_run(model, &scenario, recipe, &out.table).unwrap();
    let peak = out.table.peak_abs("head_rel_t1_y_rot_deg").unwrap();
    (rating.overall.unwrap(), peak, rating.injury)
}

/// The largest relative difference of a run's injury criteria to the reference's, by kind:
/// (whole-run criteria, per-element loads, the discs' compression and shear peaks). An
/// element's difference is relative to its reference value, but to no less than a tenth of its
/// kind's largest in the run (a ligament all but slack would otherwise give relative noise), as
/// `studies/integrator_accuracy.py`.
fn injury_differences(reference: &InjuryReport, run: &InjuryReport) -> (f64, f64, f64) {
    let relative = |a: f64, b: f64, floor: f64| (b - a).abs() / a.abs().max(floor);
    let whole = [
        (reference.hic15, run.hic15),
        (reference.hic36, run.hic36),
        (reference.nij, run.nij),
        (reference.nic_m2_s2, run.nic_m2_s2),
        (
            reference.upper_neck_tension_peak_n,
            run.upper_neck_tension_peak_n,
        ),
        (
            reference.upper_neck_flexion_peak_nm,
            run.upper_neck_flexion_peak_nm,
        ),
    ]
    .iter()
    .map(|&(a, b)| relative(a, b, 1e-12))
    .fold(0.0, f64::max);
    let kind = |pairs: Vec<(f64, f64)>| {
        let floor = 0.1 * pairs.iter().map(|p| p.0.abs()).fold(1e-12, f64::max);
        pairs
            .iter()
            .map(|&(a, b)| relative(a, b, floor))
            .fold(0.0, f64::max)
    };
    let by_name = |a: &std::collections::BTreeMap<String, f64>,
                   b: &std::collections::BTreeMap<String, f64>| {
        a.iter().map(|(k, v)| (*v, b[k])).collect::<Vec<_>>()
    };
    let discs = |load: fn(&neckgym::rating::DiscPeaks) -> f64| {
        reference
            .disc_peaks
            .iter()
            .map(|(k, v)| (load(v), load(&run.disc_peaks[k])))
            .collect::<Vec<_>>()
    };
    let disc = kind(discs(|d| d.compression_n)).max(kind(discs(|d| d.shear_n)));
    let elements = [
        kind(by_name(
            &reference.ligament_percent_of_dynamic_failure,
            &run.ligament_percent_of_dynamic_failure,
        )),
        kind(by_name(&reference.facet_peak_n, &run.facet_peak_n)),
    ]
    .into_iter()
    .fold(disc, f64::max);
    (whole, elements, disc)
}

const SEVERITY_RECIPE: &str = include_str!("../../data/validation/nbdl_severity_recipe.txt");

#[test]
fn the_default_half_ms_step_rates_and_loads_the_neck_as_the_converged_reference_does() {
    // the accuracy bars: |ΔR| ≤ 0.005 and |Δ peak head rotation| ≤ 1° against the explicit step at
    // 0.02 ms, here on the three NBDL means with every literature recipe and the validation's
    // severity recipe, and on the runs that missed before the force-velocity correction
    // (docs/integrator.md: with it 0.5 ms meets both bars on all 144 NBDL runs x recipes, worst
    // |ΔR| 0.0033; 1 ms misses on 10, worst |ΔR| 0.0115 and peak 1.48°, 12 g 1617 reflex-step).
    // 1 ms misses these bars on 10 of the 144 NBDL runs x recipes (docs/integrator.md): its bars
    // are that study's worst, |ΔR| 0.0115 and the peak 1.48°, rounded up (here up to 0.0064,
    // 15 g fixed-onset, and 1.11°, 12 g reflex-step; 1590 reflex-step was 15.4° off without the
    // force-velocity correction).
    let reference = model(Integrator::Explicit, 2e-5);
    let (half, one) = (
        model(Integrator::Implicit, 5e-4),
        model(Integrator::Implicit, 1e-3),
    );
    let recipes = [
        "passive",
        "reflex-step",
        "fixed-onset",
        "trigger-reflex-curve",
        "onset-and-hold",
        SEVERITY_RECIPE.trim(),
    ];
    let means = ["nbdl-8g-frontal", "nbdl-12g-frontal", "nbdl-15g-frontal"];
    let cases = means
        .iter()
        .flat_map(|s| recipes.iter().map(move |r| (*s, *r)))
        .chain([
            ("nbdl-8g-frontal-1590", "reflex-step"),
            ("nbdl-8g-frontal-1590", "trigger-reflex-curve"),
            ("nbdl-12g-frontal-1607", "fixed-onset"),
            ("nbdl-15g-frontal-1638", "fixed-onset"),
        ]);
    // The injury criteria at 0.5 ms (docs/integrator.md, over all 144): HIC15, HIC36, Nij, NIC,
    // upper-neck tension and flexion moment within 6.1 % of the reference; every ligament's
    // force, facet's contact force and disc's compression and shear peak within 19.8 %
    // (8 g 1590 reflex-step, LF_C6_C7). At 1 ms, on these runs, the whole-run criteria within
    // 15.8 % and the disc peaks within 13.4 % (12 g 1607 fixed-onset; 2.1 % was measured while
    // the record's last sample, where T1 stopped dead, set every disc's peak). Without the damping weight of overdamped modes
    // (system::damping_weight) the disc shear there flipped sign every step on 12 g passive, and
    // its peak was 12.7× the reference's (279 % on the floor below), tension 22.7 % off.
    for (scenario, recipe) in cases {
        let (r0, peak0, injury0) = rate_with_injury(&reference, scenario, recipe);
        for (implicit, bar, peak_bar) in [(&half, 0.005, 1.0), (&one, 0.012, 1.5)] {
            let (r1, peak1, injury1) = rate_with_injury(implicit, scenario, recipe);
            let ms = implicit.timestep_s * 1e3;
            assert!(
                (r1 - r0).abs() <= bar && (peak1 - peak0).abs() <= peak_bar,
                "{scenario} {recipe} at {ms} ms: R {r1:.4} vs {r0:.4}, peak {peak1:.2} vs {peak0:.2} deg",
            );
            let (whole, elements, disc) = injury_differences(&injury0, &injury1);
            // 0.5 ms, measured here: whole-run 3.4 %, elements 16.4 %, discs 5.8 %. The 1 ms model
            // is for ratings and rotations: its injury criteria are not claimed (here up to
            // 20.5 % off whole-run, 46 % on a ligament or facet); its disc peaks keep a bar of
            // 25 % (measured 13.4 %) against the shear chatter the damping weight removed (1170 %).
            let half_ms = implicit.timestep_s == half.timestep_s;
            let within = if half_ms {
                whole <= 0.08 && elements <= 0.25 && disc <= 0.1
            } else {
                disc <= 0.25
            };
            assert!(
                within,
                "{scenario} {recipe} at {ms} ms: injury criteria off by {:.1} %, element loads by {:.1} %, disc peaks by {:.1} %",
                100.0 * whole,
                100.0 * elements,
                100.0 * disc
            );
        }
    }
}

#[test]
fn in_lateral_and_oblique_impacts_past_the_stops_the_half_ms_step_rates_as_the_reference_does() {
    // Kang side and oblique (passive) and the 7 g lateral pulse with reflex-step take levels past
    // their lateral and axial ranges, onto the end-of-range stops the implicit step linearizes:
    // the same bars as the NBDL runs, |ΔR| ≤ 0.005 and the peak head rotation within 1° (about
    // x and y here; lateral-7g has no reference, so its peaks alone)
    let reference = model(Integrator::Explicit, 2e-5);
    let half = model(Integrator::Implicit, 5e-4);
    let run = |model: &Model, scenario: &str, recipe: &str| {
        let scenario = Scenario::by_name(scenario).unwrap();
        let mut c = controller::parse(recipe).unwrap();
        let out = simulate(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
        assert!(out.error.is_none(), "{:?}", out.error);
        let rating = rate_run(model, &scenario, recipe, &out.table).unwrap();
        let peaks = ["head_rel_t1_x_rot_deg", "head_rel_t1_y_rot_deg"]
            .map(|c| out.table.peak_abs(c).unwrap());
        (rating.overall, peaks)
    };
    for (scenario, recipe) in [
        ("kang-side", "passive"),
        ("kang-oblique", "passive"),
        ("lateral-7g", "reflex-step"),
    ] {
        let ((r0, p0), (r1, p1)) = (
            run(&reference, scenario, recipe),
            run(&half, scenario, recipe),
        );
        // the Kang cases have a reference and must be rated; lateral-7g has none
        let rated = scenario.starts_with("kang-");
        assert_eq!((r0.is_some(), r1.is_some()), (rated, rated), "{scenario}");
        if let (Some(r0), Some(r1)) = (r0, r1) {
            assert!((r1 - r0).abs() <= 0.005, "{scenario}: R {r1:.4} vs {r0:.4}");
        }
        for (a, b) in p0.iter().zip(p1) {
            assert!(
                (a - b).abs() <= 1.0,
                "{scenario}: peak {b:.2} vs {a:.2} deg"
            );
        }
    }
}

#[test]
fn at_1_ms_a_facet_in_contact_follows_the_reference_instead_of_chattering() {
    // 12 g passive, 160–200 ms: the C3–C4 facet is in contact and its force changes smoothly
    // (the reference, explicit at 0.02 ms, 16–287 N, changing direction once). The midpoint's
    // ½ on the discs' shear damping (h·λ ≈ 8 on the 0.17 kg vertebrae at 1 ms) flipped that mode's
    // sign every step, and the contact with it: 0–971 N, 39 changes of direction in 39 steps.
    // The damping weight of overdamped modes (system::damping_weight) gives 15–288 N, once.
    let force = |model: &Model| {
        let scenario = Scenario::by_name("nbdl-12g-frontal").unwrap();
        let mut c = controller::parse("passive").unwrap();
        let out = simulate(model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
        let (t, f) = (
            out.table.column("time_ms").unwrap(),
            out.table.column("facet_facet_C3_C4_L_n").unwrap(),
        );
        t.iter()
            .zip(f)
            .filter(|(t, _)| (160.0..=200.0).contains(*t))
            .map(|(_, f)| f)
            .collect::<Vec<_>>()
    };
    let (reference, one) = (
        force(&model(Integrator::Explicit, 2e-5)),
        force(&model(Integrator::Implicit, 1e-3)),
    );
    let turns = |f: &[f64]| {
        f.windows(3)
            .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
            .count()
    };
    let peak = |f: &[f64]| f.iter().copied().fold(0.0, f64::max);
    assert!(peak(&reference) > 100.0, "the facet is in contact");
    assert!(
        turns(&one) <= 3 && (peak(&one) / peak(&reference) - 1.0).abs() < 0.1,
        "1 ms: {} changes of direction, peak {:.0} N against the reference's {:.0} N",
        turns(&one),
        peak(&one),
        peak(&reference)
    );
}

#[test]
fn keeping_the_matrix_for_up_to_8_steps_moves_the_ratings_by_less_than_0_001() {
    // the embedded model keeps the implicit step's matrix for up to 8 steps (4 ms), and rebuilds
    // it whenever an element enters or leaves tension; against rebuilding it every step
    // (docs/integrator.md: on all 144 NBDL runs x recipes worst |ΔR| to the reference 0.0033
    // kept, 0.0030 rebuilt)
    let kept = model(Integrator::Implicit, 5e-4);
    assert_eq!(kept.matrix_refresh_steps, 8);
    let mut file = common::default_model_file();
    file.matrix_refresh_steps = 1;
    let rebuilt = Model::compile(&file).unwrap();
    for scenario in ["nbdl-8g-frontal", "nbdl-15g-frontal-1637"] {
        for recipe in ["passive", "fixed-onset", SEVERITY_RECIPE.trim()] {
            let ((r0, peak0), (r1, peak1)) = (
                rate(&rebuilt, scenario, recipe),
                rate(&kept, scenario, recipe),
            );
            assert!(
                (r1 - r0).abs() < 1e-3 && (peak1 - peak0).abs() < 0.2,
                "{scenario} {recipe}: R {r1:.4} kept vs {r0:.4} rebuilt, peak {peak1:.2} vs {peak0:.2} deg"
            );
        }
    }
}

#[test]
fn the_implicit_step_converges_at_second_order_to_the_explicit_reference() {
    // The midpoint rule is second order: each halving of the step should cut the error by ~4
    // (first order: 2). Measured on the discs' peak compression, a load with real error at 1 ms
    // (~0.4 %), at 1, 0.5 and 0.25 ms against the step's own limit (1/16 ms, whose own error is
    // a sixteenth of 0.25 ms's), passive at 12 and 15 g. Measured ratios 2.8–5.4, geometric
    // mean 4.2 (on two calibrations of the model). And the limit is the explicit reference's
    // (0.02 ms) within 0.02 % (0.05 % bar).
    let steps_s = [1e-3, 5e-4, 2.5e-4];
    let limit_s = 6.25e-5;
    let peaks = |model: &Model, scenario: &Scenario| {
        let mut c = controller::parse("passive").unwrap();
        let out = simulate(model, scenario, c.as_mut(), &RunOptions::default()).unwrap();
        assert!(out.error.is_none(), "{:?}", out.error);
        let injury = rate_run(model, scenario, "passive", &out.table)
            .unwrap()
            .injury;
        ["C5_C6", "C6_C7"].map(|l| injury.disc_peaks[l].compression_n)
    };
    let mut log_ratios = Vec::new();
    for name in ["nbdl-12g-frontal", "nbdl-15g-frontal"] {
        let scenario = Scenario::by_name(name).unwrap();
        let limit = peaks(&model(Integrator::Implicit, limit_s), &scenario);
        let reference = peaks(&model(Integrator::Explicit, 2e-5), &scenario);
        let runs: Vec<[f64; 2]> = steps_s
            .iter()
            .map(|&h| peaks(&model(Integrator::Implicit, h), &scenario))
            .collect();
        for disc in 0..2 {
            let errors: Vec<f64> = runs.iter().map(|r| (r[disc] - limit[disc]).abs()).collect();
            for pair in errors.windows(2) {
                let ratio = pair[0] / pair[1];
                assert!(
                    (2.5..=6.5).contains(&ratio),
                    "{name} disc {disc}: errors {errors:?} N, a halving cut one by {ratio:.2}"
                );
                log_ratios.push(ratio.log2());
            }
            let off = (limit[disc] - reference[disc]).abs() / reference[disc];
            assert!(
                off < 5e-4,
                "{name} disc {disc}: limit {limit:?} vs reference {reference:?} N"
            );
        }
    }
    let order = log_ratios.iter().sum::<f64>() / log_ratios.len() as f64;
    assert!((1.6..=2.4).contains(&order), "observed order {order:.2}");
}

/// Steps 200 ms of a random pulse under random excitations; an error if the run diverges.
fn random_run(
    model: &Model,
    peak_g: f64,
    azimuth: f64,
    elevation: f64,
    width_ms: f64,
    seed: u64,
) -> Result<(), TestCaseError> {
    use rand::{Rng, SeedableRng};
    let direction = [
        elevation.cos() * azimuth.cos(),
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
    ];
    let motion = common::half_sine_pulse(peak_g, direction, width_ms * 1e-3, 0.2);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut data = Data::new(model);
    let mut u = vec![0.0; model.muscles.len()];
    for n in 0..200 {
        // a new random excitation of every muscle every 1–20 ms
        if n % rng.random_range(1..=20) == 0 {
            u.iter_mut().for_each(|x| *x = rng.random::<f64>());
            data.set_excitations(&u);
        }
        step::start_and_evaluate(model, &motion, &mut data);
        let result = step::advance(model, &motion, &mut data);
        prop_assert!(
            result.is_ok(),
            "{peak_g:.1} g along {direction:?}: {}",
            result.unwrap_err()
        );
    }
    prop_assert!(data
        .kin
        .com_m
        .iter()
        .all(|p| p.coords.iter().all(|x| x.is_finite())));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn random_excitations_never_diverge_from_3_to_30_g_in_any_direction(
        peak_g in 3.0f64..30.0,
        azimuth in 0.0f64..std::f64::consts::TAU,
        elevation in -0.5f64..0.5,
        width_ms in 40.0f64..120.0,
        seed in any::<u64>(),
    ) {
        random_run(implicit_model(), peak_g, azimuth, elevation, width_ms, seed)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn nor_with_the_matrix_kept_as_long_as_a_model_file_allows(
        peak_g in 3.0f64..30.0,
        azimuth in 0.0f64..std::f64::consts::TAU,
        elevation in -0.5f64..0.5,
        width_ms in 40.0f64..120.0,
        seed in any::<u64>(),
    ) {
        // 100 steps of 1 ms, rebuilt only when an element enters or leaves tension
        static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
        let model = MODEL.get_or_init(|| {
            let mut file = common::default_model_file();
            file.timestep_s = 1e-3;
            file.matrix_refresh_steps = neckgym::model::MAX_MATRIX_REFRESH_STEPS;
            Model::compile(&file).unwrap()
        });
        random_run(model, peak_g, azimuth, elevation, width_ms, seed)?;
    }
}

#[test]
fn the_implicit_step_lets_no_out_of_plane_motion_grow_in_a_frontal_impact_under_full_activation() {
    // fixed-onset holds every muscle fully active to the record's end. One muscle made stronger
    // by a millionth seeds an out-of-plane asymmetry. The explicit step amplifies it
    // (docs/integrator.md): at 0.02 ms to 970 rad/s² of head angular acceleration about z by
    // 299 ms, at 0.05 ms from about 150 ms on. The implicit 0.5 ms step keeps it at the forced
    // response, 1e-5 rad/s² measured: no mode it excites grows.
    let mut file = common::default_model_file();
    file.muscles[0].max_isometric_force_n *= 1.0 + 1e-6;
    let model = Model::compile(&file).unwrap();
    let scenario = Scenario::by_name("nbdl-8g-frontal").unwrap();
    let mut c = controller::parse("fixed-onset").unwrap();
    let out = simulate(&model, &scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    let largest = |name: &str| out.table.peak_abs(name).unwrap();
    let out_of_plane = largest("head_x_rot_accel_rad_s2").max(largest("head_z_rot_accel_rad_s2"));
    assert!(
        out_of_plane < 1e-2,
        "out-of-plane head angular acceleration grew to {out_of_plane:.3e} rad/s²"
    );
    // and the run is a whole impact, its sagittal angular acceleration peaking above 300 rad/s²
    assert!(largest("head_y_rot_accel_rad_s2") > 300.0);
}

fn implicit_model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| model(Integrator::Implicit, 1e-3))
}

#[test]
fn a_non_finite_state_ends_the_implicit_run_with_a_clear_error() {
    let model = implicit_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut data = Data::new(model);
    step::start_and_evaluate(model, &scenario.motion, &mut data);
    data.kin.velocity_m_per_s[3].x = f64::NAN;
    step::start_and_evaluate(model, &scenario.motion, &mut data);
    let message = step::advance(model, &scenario.motion, &mut data)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("not finite")
            || message.contains("non-finite")
            || message.contains("diverged"),
        "{message}"
    );
}
