//! A fixed workload for profilers: passive NBDL 15 g runs of 500 ms of the physics alone, 100
//! or as many as the first argument says; with `env` as the second argument, episodes of 200
//! control steps of the RL env instead (the bench's `env_200_control_steps`), of a batch of as
//! many envs as the third argument says (1 by default), stepped on one thread.
//! `perf record -g ./target/release/examples/profile_step` (build with debug info), or
//! `valgrind --tool=callgrind ./target/release/examples/profile_step 2` for instruction
//! counts, which do not vary with the machine's load.
use neckgym::data::Data;
use neckgym::env::batch::{Autoreset, Batch};
use neckgym::env::{config::EnvConfig, EnvSetup, ResetOptions};
use neckgym::model::Model;
use neckgym::scenario::Scenario;
use neckgym::step;
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs: usize = args
        .get(1)
        .map_or(100, |a| a.parse().expect("the number of runs"));
    let model = Model::default_model();
    if args.get(2).map(String::as_str) == Some("env") {
        let setup = Arc::new(EnvSetup::new(Arc::new(model), EnvConfig::default()).unwrap());
        let n: usize = args
            .get(3)
            .map_or(1, |a| a.parse().expect("the number of envs"));
        let mut batch = Batch::new(setup.clone(), n).unwrap();
        let mut obs = vec![0.0f32; n * setup.observation_len()];
        let actions = vec![0.5f32; n * 72];
        let options = ResetOptions {
            scenario: Some("nbdl-15g-frontal".into()),
            nominal: true,
            ..Default::default()
        };
        for _ in 0..runs {
            batch
                .reset(&vec![Some(Some(0)); n], &options, &mut obs)
                .unwrap();
            for _ in 0..200 {
                batch.step(&actions, &mut obs, Autoreset::Disabled).unwrap();
            }
        }
        println!("{}", obs[0]);
        return;
    }
    let scenario = Scenario::by_name("nbdl-15g-frontal").unwrap();
    let mut sum = 0.0;
    for _ in 0..runs {
        let mut data = Data::new(&model);
        for _ in 0..1000 {
            step::step(&model, &scenario.motion, &mut data).unwrap();
        }
        sum += data.kin.com_m[8].x;
    }
    println!("{sum}");
}
