//! The lane layout's first kernels against the scalar code they replace: four runs' muscle paths
//! (`muscle_path::update`) and tensions (`muscle_path::apply_tension`), once per run in scalar
//! form and once for all four in lanes (the update also scattered back into each run's scalar
//! state), on four impact runs' states at 60 ms (every muscle at excitation 0.5, so all are
//! tensed).

use criterion::{criterion_group, criterion_main, Criterion};
use neckgym::data::Data;
use neckgym::elements::{muscle_path, WrenchBuffer};
use neckgym::lanes::muscle_path::{self as lane_path, MusclePathsLanes, WrenchLanes};
use neckgym::lanes::{KinematicsLanes, LANES};
use neckgym::model::Model;
use neckgym::scenario::Scenario;
use neckgym::step;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::default_model();
    let mut runs: Vec<Data> = [
        "nbdl-15g-frontal",
        "nbdl-8g-frontal",
        "lateral-7g",
        "rear-8.5g",
    ]
    .iter()
    .map(|name| {
        let s = Scenario::by_name(name).unwrap();
        let mut d = Data::new(&model);
        d.set_excitations(&vec![0.5; model.muscles.len()]);
        step::start_and_evaluate(&model, &s.motion, &mut d);
        for _ in 0..120 {
            step::step(&model, &s.motion, &mut d).unwrap();
        }
        d
    })
    .collect();
    let mut group = c.benchmark_group("muscle_paths_of_4_runs");
    group.bench_function("update_scalar", |b| {
        b.iter(|| {
            for d in runs.iter_mut() {
                muscle_path::update(&model, &d.kin, &mut d.muscles, &mut d.muscle_paths);
            }
            black_box(&runs);
        })
    });
    let mut kin = KinematicsLanes::new(model.n_bodies());
    let mut lanes = MusclePathsLanes::new(&model);
    group.bench_function("update_lanes_with_gather", |b| {
        b.iter(|| {
            kin.gather(std::array::from_fn(|l| &runs[l].kin));
            lane_path::update(&model, &kin, &mut lanes);
            black_box(&lanes);
        })
    });
    // and back into each run's scalar state, for the scalar stages after the update
    group.bench_function("update_lanes_with_gather_and_scatter", |b| {
        b.iter(|| {
            kin.gather(std::array::from_fn(|l| &runs[l].kin));
            lane_path::update(&model, &kin, &mut lanes);
            for (l, d) in runs.iter_mut().enumerate() {
                lanes.scatter(l, &mut d.muscle_paths, &mut d.muscles);
            }
            black_box(&runs);
        })
    });
    let mut buffers = vec![WrenchBuffer::new(model.n_bodies()); LANES];
    group.bench_function("apply_tension_scalar", |b| {
        b.iter(|| {
            for (d, w) in runs.iter().zip(&mut buffers) {
                muscle_path::apply_tension(&model, &d.muscles, &d.muscle_paths, w);
            }
            black_box(&buffers);
        })
    });
    let tensions = lane_path::gather_tensions(std::array::from_fn(|l| &runs[l].muscles[..]));
    let mut wrenches = vec![WrenchLanes::default(); model.n_bodies()];
    group.bench_function("apply_tension_lanes", |b| {
        b.iter(|| {
            lane_path::apply_tension(&model, &tensions, &lanes, &mut wrenches);
            black_box(&wrenches);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
