//! The lane layout runs the scalar step's arithmetic: four runs' muscle paths and tensions,
//! computed at once in lanes, are each run's own scalar results, bit for bit.

use neckgym::data::Data;
use neckgym::elements::{muscle_path, WrenchBuffer};
use neckgym::lanes::muscle_path::{self as lane_path, MusclePathsLanes, WrenchLanes};
use neckgym::lanes::{KinematicsLanes, Lane, LANES};
use neckgym::model::Model;
use neckgym::scenario::Scenario;
use neckgym::step;
use rand::{Rng, SeedableRng};

fn bits(x: f64) -> u64 {
    x.to_bits()
}

/// Steps four runs (four impact directions, each muscle's excitation redrawn every 1–20 ms) and
/// compares the lanes with the scalar code on every step's end state.
#[test]
fn four_runs_in_lanes_are_each_runs_scalar_muscle_paths_and_tensions_bit_for_bit() {
    let model = Model::default_model();
    let scenarios: Vec<Scenario> = [
        "nbdl-15g-frontal",
        "nbdl-8g-frontal",
        "lateral-7g",
        "rear-8.5g",
    ]
    .iter()
    .map(|s| Scenario::by_name(s).unwrap())
    .collect();
    let mut runs: Vec<Data> = scenarios.iter().map(|_| Data::new(&model)).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut excitations = vec![vec![0.0; model.muscles.len()]; LANES];
    for (s, d) in scenarios.iter().zip(&mut runs) {
        step::start_and_evaluate(&model, &s.motion, d);
    }
    let mut kin = KinematicsLanes::new(model.n_bodies());
    let mut lanes = MusclePathsLanes::new(&model);
    let mut wrenches = vec![WrenchLanes::default(); model.n_bodies()];
    let mut buffer = WrenchBuffer::new(model.n_bodies());
    let (mut compared, mut slack_and_tensed) = (0, 0);
    for n in 0..400 {
        for (l, (s, d)) in scenarios.iter().zip(&mut runs).enumerate() {
            if n % rng.random_range(1..=40) == 0 {
                // a quarter of the muscles off, so that lanes differ in which muscles are slack
                excitations[l]
                    .iter_mut()
                    .for_each(|u| *u = (rng.random::<f64>() - 0.25).max(0.0));
                d.set_excitations(&excitations[l]);
            }
            step::step(&model, &s.motion, d).unwrap();
        }
        kin.gather(std::array::from_fn(|l| &runs[l].kin));
        lane_path::update(&model, &kin, &mut lanes);
        let tensions: Vec<Lane> = (0..model.muscles.len())
            .map(|m| Lane::new(std::array::from_fn(|l| runs[l].muscles[m].force_n)))
            .collect();
        lane_path::apply_tension(&model, &tensions, &lanes, &mut wrenches);
        for (l, d) in runs.iter().enumerate() {
            let mut states = d.muscles.clone();
            let mut paths = d.muscle_paths.clone();
            muscle_path::update(&model, &d.kin, &mut states, &mut paths);
            muscle_path::apply_tension(&model, &states, &paths, &mut buffer);
            let t = d.time_s;
            for (i, (r, lane)) in paths.rows.iter().zip(&lanes.rows).enumerate() {
                for (c, (x, lane)) in r.row.iter().zip(lane).enumerate() {
                    assert_eq!(
                        bits(*x),
                        bits(lane.as_array_ref()[l]),
                        "run {l} at {t} s: point {i}'s row[{c}]"
                    );
                }
                let p = lanes.points_m[i].lane(l);
                for (x, y) in paths.points_m[i].iter().zip(p) {
                    assert_eq!(bits(*x), bits(y), "run {l} at {t} s: point {i}");
                }
            }
            for (m, s) in states.iter().enumerate() {
                let name = &model.muscles[m].name;
                assert_eq!(
                    bits(s.length_m),
                    bits(lanes.length_m[m].as_array_ref()[l]),
                    "run {l} at {t} s: {name}'s length"
                );
                assert_eq!(
                    bits(s.lengthening_velocity_m_per_s),
                    bits(lanes.lengthening_velocity_m_per_s[m].as_array_ref()[l]),
                    "run {l} at {t} s: {name}'s lengthening rate"
                );
            }
            for (b, (w, lane)) in buffer.wrenches.iter().zip(&wrenches).enumerate() {
                let (f, tq) = (lane.force_n.lane(l), lane.torque_nm.lane(l));
                for c in 0..3 {
                    assert_eq!(
                        bits(w.force_n[c]),
                        bits(f[c]),
                        "run {l} at {t} s: body {b}'s force"
                    );
                    assert_eq!(
                        bits(w.torque_nm[c]),
                        bits(tq[c]),
                        "run {l} at {t} s: body {b}'s torque"
                    );
                }
            }
            compared += 1;
        }
        let slack = |m: usize| {
            tensions[m]
                .as_array_ref()
                .iter()
                .filter(|&&t| t == 0.0)
                .count()
        };
        slack_and_tensed += (0..model.muscles.len())
            .filter(|&m| (1..LANES).contains(&slack(m)))
            .count();
    }
    assert_eq!(compared, 400 * LANES);
    // the comparison covered muscles slack in some lanes and tensed in others
    assert!(
        slack_and_tensed > 1000,
        "{slack_and_tensed} mixed muscle-steps"
    );
}
