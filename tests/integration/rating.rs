//! Rating a run: a reference equal to the model's own response scores R = 1 on every channel
//! (channel mapping, units and frames agree end to end); a scenario without a corridor still
//! gets its injury criteria and says so; activation rates better than the passive neck.

use neckgym::controller;
use neckgym::model::Model;
use neckgym::rating::{rate_all, rate_run, simulate_and_rate, RatingJob, RunRating};
use neckgym::responses::ResponseTable;
use neckgym::scenario::sled_csv::COLUMNS;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};

fn run(model: &Model, scenario: &Scenario, spec: &str) -> ResponseTable {
    let mut c = controller::parse(spec).unwrap();
    let out = simulate(model, scenario, c.as_mut(), &RunOptions::default()).unwrap();
    assert!(out.error.is_none());
    out.table
}

#[test]
fn a_reference_equal_to_the_models_own_response_scores_one() {
    let model = Model::default_model();
    let volunteer = Scenario::by_name("nbdl-15g-frontal-1636").unwrap();
    let table = run(&model, &volunteer, "reflex-step");
    // a sled test with the volunteer's T1 channels and the model's head channels
    let record = include_str!("../../data/scenarios/nbdl_15g_frontal_1636.csv");
    let mut csv = format!("{}\n", COLUMNS.join(","));
    for (row, line) in record
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("time"))
        .enumerate()
    {
        let cells: Vec<&str> = line.split(',').collect();
        let head: Vec<String> = COLUMNS[6..]
            .iter()
            .map(|c| format!("{}", table.column(c).unwrap()[row]))
            .collect();
        csv.push_str(&format!("{},{}\n", cells[..6].join(","), head.join(",")));
    }
    let path = std::env::temp_dir().join(format!("neckgym_rating_self_{}.csv", std::process::id()));
    std::fs::write(&path, csv).unwrap();
    let own = Scenario::load(path.to_str().unwrap()).unwrap();
    let rating = rate_run(
        &model,
        &own,
        "reflex-step",
        &run(&model, &own, "reflex-step"),
    )
    .unwrap();
    let _ = std::fs::remove_file(path);
    assert_eq!(rating.channels.len(), 6);
    for (name, s) in &rating.channels {
        for v in [s.r, s.z, s.ep, s.em, s.es] {
            assert!((v - 1.0).abs() < 1e-3, "{name}: {s:?}");
        }
    }
    assert!((rating.overall.unwrap() - 1.0).abs() < 1e-3);
}

#[test]
fn a_scenario_without_a_corridor_still_gets_its_injury_criteria() {
    let model = Model::default_model();
    let scenario = Scenario::by_name("rear-8.5g").unwrap();
    let rating = rate_run(
        &model,
        &scenario,
        "passive",
        &run(&model, &scenario, "passive"),
    )
    .unwrap();
    assert!(rating.channels.is_empty() && rating.overall.is_none());
    assert!(rating
        .note
        .as_deref()
        .unwrap()
        .contains("no reference corridor"));
    let i = &rating.injury;
    // a rear impact: the neck extends, T1 is pushed forward under the head (NIC)
    assert!(
        i.nic_m2_s2 > 1.0 && i.nic_m2_s2.is_finite(),
        "NIC {}",
        i.nic_m2_s2
    );
    assert!(i.hic15 > 0.0 && i.nij > 0.0 && i.upper_neck_extension_peak_nm > 0.0);
    assert_eq!(
        i.ligament_percent_of_dynamic_failure.len(),
        model.ligaments.len()
    );
    assert_eq!(i.rotation_percent_of_rom.len(), 8);
    let json = serde_json::to_value(&rating).unwrap();
    assert!(json["overall"].is_null() && json["injury"]["hic15"].is_number());
}

fn jobs(pairs: &[(&str, &str)]) -> Vec<RatingJob> {
    pairs
        .iter()
        .map(|(s, c)| RatingJob {
            scenario: s.to_string(),
            controller: c.to_string(),
        })
        .collect()
}

fn overall(ratings: &[Result<RunRating, String>]) -> Vec<f64> {
    ratings
        .iter()
        .map(|r| r.as_ref().unwrap().overall.unwrap())
        .collect()
}

/// Parallel rating is the sequential rating, job for job, bit for bit, on 1 or 2 threads.
#[test]
fn rating_many_runs_in_parallel_gives_each_runs_own_rating_in_order() {
    let model = Model::default_model();
    let list = jobs(&[
        ("nbdl-15g-frontal-1635", "reflex-step"),
        ("nbdl-15g-frontal@6g", "passive"),
        ("nbdl-15g-frontal-1635", "reflex-step:level=0.5,delay_ms=40"),
    ]);
    let options = RunOptions::default();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| rate_all(&model, &list, &options)).unwrap()
    };
    let (one, two) = (overall(&on(1)), overall(&on(2)));
    let sequential: Vec<f64> = list
        .iter()
        .map(|j| {
            let s = Scenario::load(&j.scenario).unwrap();
            let mut c = controller::parse(&j.controller).unwrap();
            simulate_and_rate(&model, &s, c.as_mut(), &options)
                .unwrap()
                .overall
                .unwrap()
        })
        .collect();
    assert_eq!(one, sequential);
    assert_eq!(two, sequential);
    assert_ne!(one[0], one[2], "different controllers, different ratings");
}

#[test]
fn rating_many_names_the_job_with_a_bad_spec_before_running_any() {
    let model = Model::default_model();
    let options = RunOptions::default();
    let e = rate_all(
        &model,
        &jobs(&[
            ("nbdl-15g-frontal", "passive"),
            ("frontal-8g", "reflex-step:level=x"),
        ]),
        &options,
    )
    .unwrap_err();
    assert!(e.starts_with("job 1:"), "{e}");
    let e = rate_all(&model, &jobs(&[("no-such-scenario", "passive")]), &options).unwrap_err();
    assert!(e.contains("job 0") && e.contains("unknown scenario"), "{e}");
}

/// The trend of the parametric studies: lower activation fits a low-severity pulse
/// better, full activation the 15 g pulse. Rated against the linearly scaled mean record,
/// as the MADYMO study did; docs/validation.md measured 0.443 vs 0.354 at 3 g and 0.538 vs
/// 0.680 at 15 g, so the margin asserted (0.05) is well inside what the model shows.
#[test]
fn lower_activation_fits_the_low_severity_pulse_better_and_full_activation_the_15g_pulse() {
    let model = Model::default_model();
    let r = overall(
        &rate_all(
            &model,
            &jobs(&[
                ("nbdl-15g-frontal@3g", "reflex-step:level=0.25"),
                ("nbdl-15g-frontal@3g", "reflex-step"),
                ("nbdl-15g-frontal", "reflex-step:level=0.25"),
                ("nbdl-15g-frontal", "reflex-step"),
            ]),
            &RunOptions::default(),
        )
        .unwrap(),
    );
    assert!(
        r[0] > r[1] + 0.05,
        "3 g: level 0.25 {:.3} vs level 1 {:.3}",
        r[0],
        r[1]
    );
    assert!(
        r[3] > r[2] + 0.05,
        "15 g: level 1 {:.3} vs level 0.25 {:.3}",
        r[3],
        r[2]
    );
}

/// `whole_record` rates every channel over the whole record: a Kang case (rated to 1.2 × each
/// channel's peak time by default, as the SAFER catalogue) scores differently on it, while an
/// NBDL run, already rated whole, scores the same to the bit.
#[test]
fn whole_record_rates_past_the_scenarios_window_and_only_there() {
    let model = Model::default_model();
    let whole = RunOptions {
        whole_record: true,
        ..RunOptions::default()
    };
    let rated = |scenario: &str, options: &RunOptions| {
        let s = Scenario::by_name(scenario).unwrap();
        let mut c = controller::parse("passive").unwrap();
        simulate_and_rate(&model, &s, c.as_mut(), options)
            .unwrap()
            .overall
            .unwrap()
    };
    let (window, all) = (
        rated("kang-side", &RunOptions::default()),
        rated("kang-side", &whole),
    );
    assert!(
        (window - all).abs() > 0.02,
        "catalogue window {window}, whole record {all}"
    );
    let nbdl = "nbdl-8g-frontal";
    assert_eq!(rated(nbdl, &RunOptions::default()), rated(nbdl, &whole));
}
