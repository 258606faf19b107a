//! One 200 ms NBDL 15 g frontal simulation with 72 muscles (the speed target: ≥ 100× real
//! time, i.e. ≤ 2 ms of wall time on one core): the physics alone (also without muscles), and
//! whole runs with responses recorded every millisecond under the passive and reflex-step
//! recipes; and the RL env's 200 control steps, single and as a batch of 8; each with the
//! embedded model's implicit 0.5 ms step, the implicit step at 1 ms and the explicit step
//! (0.05 ms).

use criterion::{criterion_group, criterion_main, Criterion};
use neckgym::controller;
use neckgym::data::Data;
use neckgym::model::Model;
use neckgym::scenario::Scenario;
use neckgym::simulate::{simulate, RunOptions};
use neckgym::step;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::default_model();
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let options = RunOptions {
        duration_s: Some(0.2),
        ..RunOptions::default()
    };
    let default_file: neckgym::model::ModelFile =
        serde_json::from_str(neckgym::model::DEFAULT_MODEL_JSON).unwrap();
    let mut ligamentous_file = default_file.clone();
    ligamentous_file.muscles.clear();
    let ligamentous = Model::compile(&ligamentous_file).unwrap();
    // the explicit integrator at its step, beside the embedded model's implicit 0.5 ms
    let mut explicit_file = default_file.clone();
    explicit_file.integrator = neckgym::model::Integrator::Explicit;
    explicit_file.timestep_s = explicit_file.integrator.default_timestep_s();
    let explicit = Model::compile(&explicit_file).unwrap();
    // and the implicit step at 1 ms, faster but off under sustained activation (docs/integrator.md)
    let mut one_ms_file = default_file.clone();
    one_ms_file.timestep_s = 1e-3;
    let one_ms = Model::compile(&one_ms_file).unwrap();
    let mut group = c.benchmark_group("nbdl_15g_frontal_200ms");
    for (name, m) in [
        ("physics_only", &model),
        ("physics_only_without_muscles", &ligamentous),
        ("explicit_50us_physics_only", &explicit),
        ("implicit_1ms_physics_only", &one_ms),
    ] {
        let steps = (0.2 / m.timestep_s).round() as usize;
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut data = Data::new(m);
                for _ in 0..steps {
                    step::step(m, &scenario.motion, &mut data).unwrap();
                }
                black_box(data.kin.com_m[8])
            })
        });
    }
    for (prefix, m) in [
        ("", &model),
        ("explicit_50us_", &explicit),
        ("implicit_1ms_", &one_ms),
    ] {
        // every muscle held at half excitation from t = 0: the physics of the env bench below
        for (name, spec) in [
            ("passive", "passive"),
            ("reflex-step", "reflex-step"),
            (
                "all_muscles",
                "reflex-step:level=0.5,delay_ms=0,threshold_g=0,all=1",
            ),
        ] {
            let mut c = controller::parse(spec).unwrap();
            group.bench_function(format!("{prefix}with_responses_1ms_{name}"), |b| {
                b.iter(|| {
                    black_box(
                        simulate(m, &scenario, c.as_mut(), &options)
                            .unwrap()
                            .table
                            .len(),
                    )
                })
            });
        }
    }
    group.finish();

    // the RL env: 200 control steps of 1 ms (two implicit physics steps each, one at 1 ms, or 20
    // explicit), responses, senses and reward
    let options = neckgym::env::ResetOptions {
        scenario: Some("nbdl-15g-frontal".into()),
        nominal: true,
        ..Default::default()
    };
    let mut group = c.benchmark_group("env_200_control_steps");
    for (prefix, m) in [
        ("", model),
        ("explicit_50us_", explicit),
        ("implicit_1ms_", one_ms),
    ] {
        let setup = std::sync::Arc::new(
            neckgym::env::EnvSetup::new(
                std::sync::Arc::new(m),
                neckgym::env::config::EnvConfig::default(),
            )
            .unwrap(),
        );
        for n in [1usize, 8] {
            let mut batch = neckgym::env::batch::Batch::new(setup.clone(), n).unwrap();
            let mut obs = vec![0.0f32; n * setup.observation_len()];
            let actions = vec![0.5f32; n * 72];
            group.bench_function(format!("{prefix}batch_of_{n}"), |b| {
                b.iter(|| {
                    batch
                        .reset(&vec![Some(Some(0)); n], &options, &mut obs)
                        .unwrap();
                    for _ in 0..200 {
                        batch
                            .step(&actions, &mut obs, neckgym::env::batch::Autoreset::Disabled)
                            .unwrap();
                    }
                    black_box(obs[0])
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
