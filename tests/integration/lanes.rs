//! The lane layout runs the scalar step's arithmetic: four runs' muscle paths and tensions,
//! computed at once in lanes, are each run's own scalar results, bit for bit.

use crate::common;
use neckgym::data::Data;
use neckgym::elements::muscle_force::MuscleState;
use neckgym::elements::{muscle_path, WrenchBuffer};
use neckgym::lanes::muscle_path::{self as lane_path, MusclePathsLanes, WrenchLanes};
use neckgym::lanes::{KinematicsLanes, LANES};
use neckgym::model::Model;
use neckgym::motion::PrescribedMotion;
use neckgym::scenario::Scenario;
use neckgym::step;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use std::sync::OnceLock;

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(Model::default_model)
}

fn bits(x: f64) -> u64 {
    x.to_bits()
}

/// Steps one run per lane for 200 ms, each muscle's excitation redrawn every 1–40 steps (a
/// quarter of the muscles off each time), and compares the lanes with the scalar code on every
/// step's end state. Returns how many muscle-steps were slack in some lanes and tensed in others.
fn lanes_match_scalar(motions: [&PrescribedMotion; LANES], seed: u64) -> usize {
    let model = model();
    let mut runs: Vec<Data> = (0..LANES).map(|_| Data::new(model)).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut excitations = vec![0.0; model.muscles.len()];
    for (m, d) in motions.iter().zip(&mut runs) {
        step::start_and_evaluate(model, m, d);
    }
    let mut kin = KinematicsLanes::new(model.n_bodies());
    let mut lanes = MusclePathsLanes::new(model);
    let mut wrenches = vec![WrenchLanes::default(); model.n_bodies()];
    let mut buffer = WrenchBuffer::new(model.n_bodies());
    let mut mixed = 0;
    for n in 0..400 {
        for (m, d) in motions.iter().zip(&mut runs) {
            if n % rng.random_range(1..=40) == 0 {
                excitations
                    .iter_mut()
                    .for_each(|u| *u = (rng.random::<f64>() - 0.25).max(0.0));
                d.set_excitations(&excitations);
            }
            step::step(model, m, d).unwrap();
        }
        kin.gather(std::array::from_fn(|l| &runs[l].kin));
        lane_path::update(model, &kin, &mut lanes);
        let tensions = lane_path::gather_tensions(std::array::from_fn(|l| &runs[l].muscles[..]));
        lane_path::apply_tension(model, &tensions, &lanes, &mut wrenches);
        for (l, d) in runs.iter().enumerate() {
            let mut states = d.muscles.clone();
            let mut paths = d.muscle_paths.clone();
            muscle_path::update(model, &d.kin, &mut states, &mut paths);
            muscle_path::apply_tension(model, &states, &paths, &mut buffer);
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
            // scattered back into a run's scalar state (every 10th step: the copies cost more
            // than the comparison), the lane is what the scalar update leaves
            if n % 10 == 0 {
                let (mut scattered, mut scattered_states) =
                    (d.muscle_paths.clone(), d.muscles.clone());
                lanes.scatter(l, &mut scattered, &mut scattered_states);
                let path_bits = |p: &neckgym::elements::muscle_path::MusclePaths,
                                 s: &[MuscleState]| {
                    let rows = p.rows.iter().flat_map(|r| r.row.iter().map(|x| bits(*x)));
                    let points = p.points_m.iter().flat_map(|x| x.iter().map(|x| bits(*x)));
                    let lengths = s
                        .iter()
                        .flat_map(|m| [bits(m.length_m), bits(m.lengthening_velocity_m_per_s)]);
                    rows.chain(points).chain(lengths).collect::<Vec<u64>>()
                };
                assert!(
                    path_bits(&scattered, &scattered_states) == path_bits(&paths, &states),
                    "run {l} at {t} s: the scattered lane differs"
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
        }
        let slack = |m: usize| {
            tensions[m]
                .as_array_ref()
                .iter()
                .filter(|&&t| t == 0.0)
                .count()
        };
        mixed += (0..model.muscles.len())
            .filter(|&m| (1..LANES).contains(&slack(m)))
            .count();
    }
    mixed
}

#[test]
fn four_runs_in_lanes_are_each_runs_scalar_muscle_paths_and_tensions_bit_for_bit() {
    // four impact directions
    let scenarios: Vec<Scenario> = [
        "nbdl-15g-frontal",
        "nbdl-8g-frontal",
        "lateral-7g",
        "rear-8.5g",
    ]
    .iter()
    .map(|s| Scenario::by_name(s).unwrap())
    .collect();
    let mixed = lanes_match_scalar(std::array::from_fn(|l| &scenarios[l].motion), 7);
    // the comparison covered muscles slack in some lanes and tensed in others
    assert!(mixed > 1000, "{mixed} mixed muscle-steps");
}

proptest! {
    // 50 groups of 4: 200 random-excitation runs
    #![proptest_config(ProptestConfig { cases: 50, ..ProptestConfig::default() })]

    #[test]
    fn and_under_random_pulses_in_any_direction(
        peaks_g in prop::array::uniform4(3.0f64..30.0),
        azimuths in prop::array::uniform4(0.0f64..std::f64::consts::TAU),
        widths_ms in prop::array::uniform4(40.0f64..120.0),
        seed in any::<u64>(),
    ) {
        let motions: Vec<PrescribedMotion> = (0..LANES)
            .map(|l| {
                let direction = [azimuths[l].cos(), azimuths[l].sin(), 0.0];
                common::half_sine_pulse(peaks_g[l], direction, widths_ms[l] * 1e-3, 0.2)
            })
            .collect();
        lanes_match_scalar(std::array::from_fn(|l| &motions[l]), seed);
    }
}
