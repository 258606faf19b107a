//! The NBDL volunteer runs at 8, 12 and 15 g: every run and mean loads on its 0..299 ms grid;
//! each run's T1 pulse lies in its severity's band; the mean scenario is the mean of its runs
//! and its corridor SD the sample SD; a channel a record lacks (12 g run 1613's head z
//! displacement) is neither rated nor rewarded, and the rating says so.

use neckgym::controller;
use neckgym::env::config::EnvConfig;
use neckgym::env::{Env, EnvSetup, ResetOptions};
use neckgym::model::Model;
use neckgym::rating::{describe, rate_run};
use neckgym::scenario::sled_csv::{COLUMNS, HEAD_CHANNELS};
use neckgym::scenario::{NbdlSeverity, Scenario, NBDL_SEVERITIES};
use neckgym::simulate::{simulate, RunOptions};
use neckgym::units::G_M_PER_S2;
use std::sync::Arc;

const LACKING_RUN: &str = "nbdl-12g-frontal-1613";
const LACKING_CHANNEL: &str = "head_z_disp_mm";

fn by_name(name: &str) -> Scenario {
    Scenario::by_name(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn severity(g: u32) -> &'static NbdlSeverity {
    NBDL_SEVERITIES.iter().find(|s| s.nominal_g == g).unwrap()
}

fn runs(set: &NbdlSeverity) -> Vec<Scenario> {
    set.runs
        .iter()
        .map(|(id, _)| by_name(&format!("{}-{id}", set.name())))
        .collect()
}

/// Largest magnitude of a signal.
fn peak_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn every_run_and_mean_loads_on_the_0_to_299_ms_grid() {
    for set in &NBDL_SEVERITIES {
        let mut names = vec![set.name()];
        names.extend(
            set.runs
                .iter()
                .map(|(id, _)| format!("{}-{id}", set.name())),
        );
        for name in names {
            let s = by_name(&name);
            assert_eq!(s.name, name);
            assert_eq!(s.samples.step_s, 1e-3, "{name}: 1 ms samples");
            assert_eq!(s.samples.len(), 300, "{name}: 0..299 ms");
            assert!((s.duration_s() - 0.299).abs() < 1e-12, "{name}");
            let r = s.reference.as_ref().expect("a measured response");
            let lacking: &[&str] = if name == LACKING_RUN {
                &[LACKING_CHANNEL]
            } else {
                &[]
            };
            assert_eq!(r.lacking(), lacking, "{name}");
            for c in &COLUMNS[HEAD_CHANNELS] {
                assert_eq!(
                    r.sd(c).map(<[f64]>::len),
                    Some(300),
                    "{name} {c}: corridor SD"
                );
            }
        }
    }
}

/// The T1 x pulse as the model is driven by it (1 ms samples of the prescribed motion):
/// (peak acceleration (g, signed), velocity change at 250 ms (m/s)).
fn t1_pulse(s: &Scenario) -> (f64, f64) {
    let peak = (0..300)
        .map(|i| s.motion.eval(i as f64 * 1e-3).acceleration_m_per_s2.x / G_M_PER_S2)
        .fold(f64::INFINITY, f64::min);
    (peak, s.motion.eval(0.25).velocity_m_per_s.x)
}

#[test]
fn each_runs_t1_pulse_lies_in_its_severity_band() {
    // T1 peaks well beyond the nominal sled level (the torso loads the belts): the shared
    // README gives −13 to −23 g at 8 g and −19 to −26 g at 12 g; 15 g measures −25 to −38 g.
    // Bands: those ranges ± 0.5 g (the README rounds to 1 g), 15 g ± 1 g.
    let bands = [(15, -39.3, -24.0), (8, -23.8, -12.5), (12, -26.8, -18.5)];
    let mut mean_dv = Vec::new();
    for (g, lo, hi) in bands {
        let pulses: Vec<(f64, f64)> = runs(severity(g)).iter().map(t1_pulse).collect();
        for (peak, _) in &pulses {
            assert!((lo..=hi).contains(peak), "{g} g: T1 x peak {peak:.2} g");
        }
        // the velocity change is the sharper severity measure: every run within 0.4 m/s of
        // its severity's mean (measured spread ±0.25 m/s)
        let dv = pulses.iter().map(|p| p.1).sum::<f64>() / pulses.len() as f64;
        for (_, v) in &pulses {
            assert!((v - dv).abs() < 0.4, "{g} g: Δv {v:.2} m/s vs mean {dv:.2}");
        }
        mean_dv.push((g, dv));
    }
    mean_dv.sort_by_key(|&(g, _)| g);
    // 8 < 12 < 15 g, each more than 1 m/s apart (measured −12.1, −15.9, −17.3 m/s)
    for w in mean_dv.windows(2) {
        assert!(w[1].1 < w[0].1 - 1.0, "Δv by severity {mean_dv:?}");
    }
}

/// Mean and sample SD over the runs that have `channel`, per sample; and the population SD.
fn statistics(runs: &[Scenario], channel: &str) -> Vec<(f64, f64, f64)> {
    let have: Vec<&[f64]> = runs
        .iter()
        .filter_map(|s| s.reference.as_ref().unwrap().channel(channel))
        .collect();
    let n = have.len() as f64;
    (0..have[0].len())
        .map(|i| {
            let mean = have.iter().map(|v| v[i]).sum::<f64>() / n;
            let ss = have.iter().map(|v| (v[i] - mean).powi(2)).sum::<f64>();
            (mean, (ss / (n - 1.0)).sqrt(), (ss / n).sqrt())
        })
        .collect()
}

#[test]
fn the_mean_scenario_is_the_mean_of_its_runs_and_its_corridor_the_sample_sd() {
    for set in &NBDL_SEVERITIES {
        let runs = runs(set);
        let mean = by_name(&set.name());
        let reference = mean.reference.as_ref().unwrap();
        for channel in &COLUMNS[HEAD_CHANNELS] {
            let stats = statistics(&runs, channel);
            let scale = peak_abs(reference.channel(channel).unwrap());
            // the tables hold 6 significant digits: a value is off by ≤ 5e-6 of itself
            let tolerance = 1e-5 * scale;
            let (mut worst_mean, mut worst_sd, mut population_gap) = (0.0f64, 0.0f64, 0.0f64);
            for (i, (m, sd, pop)) in stats.iter().enumerate() {
                worst_mean = worst_mean.max((reference.channel(channel).unwrap()[i] - m).abs());
                let shipped = reference.sd(channel).unwrap()[i];
                worst_sd = worst_sd.max((shipped - sd).abs());
                population_gap = population_gap.max((shipped - pop).abs());
            }
            let what = format!("{} {channel}", set.name());
            assert!(
                worst_mean <= tolerance,
                "{what}: mean off by {worst_mean:e}"
            );
            assert!(worst_sd <= tolerance, "{what}: SD off by {worst_sd:e}");
            // n − 1, not n: the population SD is ~7 % smaller (n = 8), far beyond rounding
            assert!(
                population_gap > 100.0 * tolerance,
                "{what}: the SD is the population SD"
            );
        }
        // the T1 input is the mean input: the double integral is linear in the acceleration.
        // Rounding to 6 digits moves an acceleration of ≤ 40 g by ≤ 2e-3 m/s², which over
        // 0.3 s integrates to ≤ 1e-4 m; allow 2e-5 m (the errors of 6-8 runs largely cancel)
        for axis in [0, 2] {
            let n = runs.len() as f64;
            for i in 0..mean.samples.len() {
                let avg = runs
                    .iter()
                    .map(|s| s.samples.translation_m[axis][i])
                    .sum::<f64>()
                    / n;
                let d = (mean.samples.translation_m[axis][i] - avg).abs();
                assert!(
                    d <= 2e-5,
                    "{} T1 axis {axis} sample {i}: {d:e} m",
                    set.name()
                );
            }
        }
        // a run carries its severity's corridor
        assert_eq!(
            runs[0].reference.as_ref().unwrap().sd("head_x_accel_g"),
            reference.sd("head_x_accel_g"),
            "{}",
            set.name()
        );
    }
}

#[test]
fn the_lacking_channels_mean_and_sd_are_over_the_other_runs() {
    // 12 g head z displacement over the 7 runs that have it: 1613's ±15 mm would pull the
    // mean towards zero
    let runs = runs(severity(12));
    let have = runs
        .iter()
        .filter(|s| {
            s.reference
                .as_ref()
                .unwrap()
                .channel(LACKING_CHANNEL)
                .is_some()
        })
        .count();
    assert_eq!(have, 7);
    let mean = by_name("nbdl-12g-frontal");
    assert!(
        peak_abs(
            mean.reference
                .as_ref()
                .unwrap()
                .channel(LACKING_CHANNEL)
                .unwrap()
        ) > 100.0
    );
}

fn passive_rating(scenario: &Scenario) -> neckgym::rating::RunRating {
    let model = Model::default_model();
    let mut c = controller::parse("passive").unwrap();
    let out = simulate(&model, scenario, c.as_mut(), &RunOptions::default()).unwrap();
    rate_run(&model, scenario, "passive", &out.table).unwrap()
}

#[test]
fn run_1613_is_rated_without_its_head_z_displacement_and_the_report_says_so() {
    let rating = passive_rating(&by_name(LACKING_RUN));
    let rated: Vec<&str> = rating.channels.keys().map(String::as_str).collect();
    let mut expected: Vec<&str> = COLUMNS[HEAD_CHANNELS]
        .iter()
        .copied()
        .filter(|c| *c != LACKING_CHANNEL)
        .collect();
    expected.sort();
    assert_eq!(rated, expected);
    // the overall R is the mean over the five rated channels only
    let mean = rating.channels.values().map(|s| s.r).sum::<f64>() / 5.0;
    assert!((rating.overall.unwrap() - mean).abs() < 1e-12);
    let note = rating
        .note
        .as_deref()
        .expect("a note on the left-out channel");
    assert!(
        note.contains(LACKING_CHANNEL) && note.contains("not rated"),
        "{note}"
    );
    assert!(
        describe(&rating).contains(note),
        "the text report prints the note"
    );
    let json = serde_json::to_value(&rating).unwrap();
    assert!(json["note"].as_str().unwrap().contains(LACKING_CHANNEL));

    // a complete run of the same severity rates all six channels and carries no note
    let full = passive_rating(&by_name("nbdl-12g-frontal-1607"));
    assert_eq!(full.channels.len(), 6);
    assert!(full.note.is_none(), "{:?}", full.note);
}

#[test]
fn a_lacking_channel_contributes_no_reward_term() {
    let names = [LACKING_RUN, "nbdl-12g-frontal-1607"];
    let setup = Arc::new(
        EnvSetup::new(
            Arc::new(Model::default_model()),
            EnvConfig {
                scenarios: names.map(String::from).to_vec(),
                ..EnvConfig::default()
            },
        )
        .unwrap(),
    );
    let term = setup
        .term_names
        .iter()
        .position(|n| n == LACKING_CHANNEL)
        .unwrap();
    let mut env = Env::new(Arc::clone(&setup));
    let mut obs = vec![0.0; setup.observation_len()];
    let zero = vec![0.0; setup.actions.len()];
    let mut totals = Vec::new();
    for name in names {
        let options = ResetOptions {
            scenario: Some(name.into()),
            nominal: true,
            ..ResetOptions::default()
        };
        env.reset(Some(0), &options, &mut obs).unwrap();
        let tracked: Vec<String> = env.reference().into_iter().map(|(c, _, _)| c).collect();
        assert_eq!(
            tracked.contains(&LACKING_CHANNEL.to_string()),
            name != LACKING_RUN,
            "{name}: {tracked:?}"
        );
        let mut total = 0.0;
        loop {
            let out = env.step(&zero, &mut obs).unwrap();
            total += out.terms[term];
            if out.terminated || out.truncated {
                break;
            }
        }
        totals.push(total);
    }
    // exactly zero where the record lacks the channel; a real cost where it has it
    assert_eq!(totals[0], 0.0, "{LACKING_RUN}");
    assert!(
        totals[1] < 0.0,
        "1607 head z displacement term {}",
        totals[1]
    );
}
