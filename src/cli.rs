//! The `neckgym` command line: simulate and rate load cases, list and describe the scenarios,
//! print the model. The `neckgym` binary runs it, and so does the Python package's console
//! script (`neckgym._core.cli`), so `pip install` puts the same command on PATH.

use crate::controller;
use crate::model::{Model, ModelFile};
use crate::scenario::{self, Scenario};
use crate::simulate::{simulate, RunOptions};
use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "neckgym",
    version,
    about = "3D head-neck impact simulator for neck muscle control"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a load case and write its responses, one row per millisecond.
    Simulate {
        #[command(flatten)]
        run: RunArgs,
        /// Output CSV file; `-` writes to standard output.
        #[arg(long, default_value = "responses.csv")]
        out: PathBuf,
        /// Also write an SVG of the key responses against the reference.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Simulate a load case and account for one level's moment, sample by sample: the section
    /// moment (N·m, the chain above on the body below, about the level's disc centre on that body,
    /// in its axes, flexion +y) beside the disc's, the facets', the muscles' and each ligament's
    /// share of it. The shares sum to the section moment.
    Moments {
        #[command(flatten)]
        run: RunArgs,
        /// The level, e.g. C7_T1 or C0_C1.
        #[arg(long, default_value = "C7_T1")]
        level: String,
        /// Output CSV file; `-` writes to standard output.
        #[arg(long, default_value = "-")]
        out: PathBuf,
    },
    /// List the named scenarios.
    Scenarios,
    /// What the loader makes of a scenario (a name or a sled-test CSV file): its direction, T1's
    /// peak acceleration, the T1 channels that move, and the reference channels and their window.
    Describe {
        /// Scenario name (see `neckgym scenarios`) or a sled-test CSV file.
        #[arg(long)]
        scenario: String,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Simulate a load case and rate it: ISO/TS 18571 against the reference, peaks, injury criteria.
    Rate {
        #[command(flatten)]
        run: RunArgs,
        /// Print one JSON object instead of tables.
        #[arg(long)]
        json: bool,
        /// Rate every channel over the whole record, not the scenario's window (the Kang cases'
        /// is the SAFER catalogue's: each channel to 1.2 × its reference peak time).
        #[arg(long)]
        whole_record: bool,
    },
    /// Maximum isometric neck moments at T1 (N·m), neutral posture, bodies held.
    Strength {
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Model JSON file; defaults to the embedded model.
        #[arg(long)]
        model: Option<PathBuf>,
    },
    /// The flexibility test: each level's rotation (deg) from neutral under a 1.5 N·m pure moment on
    /// the head of the ligamentous spine (muscles removed, no gravity, T1 fixed), in six
    /// directions. These are the physiological limits that IV-NIC divides by; a model file
    /// keeps them as `physiological_limits`.
    Flexibility {
        /// Print one JSON object, {level: {flexion_deg: …}}, instead of a table.
        #[arg(long)]
        json: bool,
        /// Model JSON file; defaults to the embedded model. Its stored limits are ignored.
        #[arg(long)]
        model: Option<PathBuf>,
    },
    /// Print the embedded model file (JSON), to edit and pass back with `--model`.
    Model {
        /// Time integrator: `implicit` (the embedded model's, 0.5 ms steps) or `explicit` (0.05 ms).
        #[arg(long)]
        integrator: Option<String>,
        /// Physics step (ms); it must divide 1 ms. Defaults to the integrator's: 0.5 ms implicit, 0.05 ms explicit.
        /// Implicit 1 ms is faster and fit for ratings, not for disc, facet or ligament loads (docs/integrator.md).
        #[arg(long)]
        timestep_ms: Option<f64>,
        /// Most steps the implicit step keeps its matrix, 1–100 (8 in the embedded model; 1
        /// rebuilds it every step). It is rebuilt sooner whenever an element's tension starts or stops.
        #[arg(long)]
        matrix_refresh_steps: Option<u32>,
    },
}

/// What one simulation needs, shared by `simulate` and `rate`.
#[derive(clap::Args)]
struct RunArgs {
    /// Scenario name (see `neckgym scenarios`) or a sled-test CSV file.
    #[arg(long, default_value = "nbdl-15g-frontal")]
    scenario: String,
    /// Controller spec, `name` or `name:key=value,...`: passive, reflex-step, fixed-onset,
    /// trigger-reflex-curve, onset-and-hold, or `severity-scheduled|<recipe>|<bound g>|<recipe>...`
    /// (the recipe for the early T1 peak; quote it). An unknown name lists each with its defaults.
    #[arg(long, default_value = "passive")]
    controller: String,
    /// Simulated duration (ms); defaults to the whole scenario.
    #[arg(long)]
    duration_ms: Option<f64>,
    /// Model JSON file; defaults to the embedded model.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Apply gravity (off by default, as in the reference studies).
    #[arg(long)]
    gravity: bool,
}

/// Model, scenario, controller and options of a run, each checked.
fn checked_run(
    args: RunArgs,
) -> Result<(Model, Scenario, Box<dyn controller::Controller>, RunOptions), String> {
    let model = load_model(args.model)?.with_gravity(args.gravity);
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let controller = controller::parse(&args.controller).map_err(|e| e.to_string())?;
    let options = RunOptions {
        duration_s: args.duration_ms.map(|ms| ms * 1e-3),
        ..RunOptions::default()
    };
    Ok((model, scenario, controller, options))
}

fn load_model(path: Option<PathBuf>) -> Result<Model, String> {
    match path {
        Some(path) => Model::from_path(&path).map_err(|e| e.to_string()),
        None => Ok(Model::default_model()),
    }
}

fn execute(command: Command) -> Result<(), String> {
    match command {
        Command::Scenarios => {
            let lines: Vec<String> = scenario::catalogue()
                .into_iter()
                .map(|(name, description)| format!("{name:<24} {description}\n"))
                .collect();
            print_out(&lines.concat())
        }
        Command::Rate {
            run,
            json,
            whole_record,
        } => {
            let (model, scenario, mut controller, mut options) = checked_run(run)?;
            options.whole_record = whole_record;
            let rating =
                crate::rating::simulate_and_rate(&model, &scenario, controller.as_mut(), &options)?;
            if json {
                let text = serde_json::to_string_pretty(&rating).expect("ratings serialise");
                print_out(&format!("{text}\n"))
            } else {
                print_out(&crate::rating::describe(&rating))
            }
        }
        Command::Describe { scenario, json } => {
            let scenario = Scenario::load(&scenario).map_err(|e| e.to_string())?;
            let summary = scenario::describe(&scenario);
            if json {
                let text = serde_json::to_string_pretty(&summary).expect("summaries serialise");
                print_out(&format!("{text}\n"))
            } else {
                print_out(&summary.to_string())
            }
        }
        Command::Strength { json, model } => {
            let model = load_model(model)?;
            let s = crate::strength::strength(&model);
            if json {
                let text = serde_json::to_string(&s).expect("plain numbers serialise");
                print_out(&format!("{text}\n"))
            } else {
                let mut text =
                    "maximum isometric moment at T1 (N·m), neutral posture, bodies held\n"
                        .to_string();
                for (name, v) in [
                    ("flexion", s.flexion_nm),
                    ("extension", s.extension_nm),
                    ("lateral bending left", s.lateral_left_nm),
                    ("lateral bending right", s.lateral_right_nm),
                    ("axial rotation left", s.axial_left_nm),
                    ("axial rotation right", s.axial_right_nm),
                ] {
                    text += &format!("  {name:<22} {v:7.1}\n");
                }
                print_out(&text)
            }
        }
        Command::Flexibility { json, model } => {
            let model = load_model(model)?;
            let limits = crate::flexibility::physiological_limits(&model)
                .map_err(|e| format!("the flexibility test did not come to rest: {e}"))?;
            let named: std::collections::BTreeMap<&str, _> = model
                .levels
                .iter()
                .map(|l| l.name.as_str())
                .zip(&limits)
                .collect();
            if json {
                let text = serde_json::to_string(&named).expect("plain numbers serialise");
                print_out(&format!("{text}\n"))
            } else {
                let directions = crate::model::ROTATION_DIRECTIONS;
                let mut text = format!(
                    "level rotation (deg) under {} N·m on the head, ligamentous spine\n{:<7}",
                    crate::flexibility::FLEXIBILITY_TEST_MOMENT_NM,
                    "level"
                );
                for (name, _, _) in directions {
                    text += &format!(" {name:>13}");
                }
                for (level, l) in model.levels.iter().zip(&limits).rev() {
                    text += &format!("\n{:<7}", level.name);
                    for v in l.values() {
                        text += &format!(" {v:13.2}");
                    }
                }
                print_out(&format!("{text}\n"))
            }
        }
        Command::Model {
            integrator,
            timestep_ms,
            matrix_refresh_steps,
        } => {
            let mut file: ModelFile = serde_json::from_str(crate::model::DEFAULT_MODEL_JSON)
                .expect("the embedded model parses");
            if let Some(name) = integrator {
                file.integrator = serde_json::from_value(serde_json::Value::String(name.clone()))
                    .map_err(|_| {
                    format!("--integrator: expected explicit or implicit, got {name:?}")
                })?;
                file.timestep_s = file.integrator.default_timestep_s();
            }
            if let Some(ms) = timestep_ms {
                file.timestep_s = ms * 1e-3;
            }
            if let Some(steps) = matrix_refresh_steps {
                file.matrix_refresh_steps = steps;
            }
            Model::compile(&file).map_err(|e| e.to_string())?;
            let text = serde_json::to_string_pretty(&file).expect("model files serialise");
            print_out(&format!("{text}\n"))
        }
        Command::Moments { run, level, out } => {
            let (model, scenario, mut controller, options) = checked_run(run)?;
            let at = model
                .levels
                .iter()
                .position(|l| l.name == level)
                .ok_or_else(|| {
                    let names: Vec<&str> = model.levels.iter().map(|l| l.name.as_str()).collect();
                    format!(
                        "--level: no level {level:?}; the levels are {}",
                        names.join(", ")
                    )
                })?;
            let tables = crate::moment_account::run_accounts(
                &model,
                &scenario,
                controller.as_mut(),
                &options,
            )?;
            write_table(&tables[at], &out)
        }
        Command::Simulate { run, out, plot } => {
            let (model, scenario, mut controller, options) = checked_run(run)?;
            let outcome = simulate(&model, &scenario, controller.as_mut(), &options)?;
            write_table(&outcome.table, &out)?;
            if let Some(path) = &plot {
                let svg = crate::response_plot::response_svg(
                    &scenario,
                    &[(&controller.spec(), &outcome.table)],
                );
                std::fs::write(path, svg)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            let t = &outcome.table;
            let peak = |c: &str| t.signed_peak(c).unwrap_or(f64::NAN);
            eprintln!(
                "{} / {}: {} samples to {}\npeaks: head rotation {:.1} deg flexion(+)/extension(-) and {:.1} deg lateral (relative to T1), \
                 neck rotation {:.1} deg, head x acceleration {:.1} g, upper-neck axial force {:.0} N",
                scenario.name,
                controller.spec(),
                t.len(),
                out.display(),
                peak("head_rel_t1_y_rot_deg"),
                peak("head_rel_t1_x_rot_deg"),
                peak("neck_y_rot_deg"),
                peak("head_x_accel_g"),
                peak("upper_neck_fz_n"),
            );
            match outcome.error {
                Some(e) => Err(format!("{e} (responses up to then were written)")),
                None => Ok(()),
            }
        }
    }
}

/// Write a table as CSV to `out`, or to standard output if it is `-`.
fn write_table(table: &crate::responses::ResponseTable, out: &PathBuf) -> Result<(), String> {
    let write = |w: &mut dyn Write| -> std::io::Result<()> {
        // 64 KB: a 200 ms run's 0.7 MB in 12 writes; a buffer of it all costs more in page
        // faults than the writes it saves
        let mut buffered = std::io::BufWriter::with_capacity(1 << 16, w);
        table.write_csv(&mut buffered)
    };
    let written = if out.as_os_str() == "-" {
        match write(&mut std::io::stdout().lock()) {
            // `neckgym simulate --out - | head` is not a failure
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            other => other,
        }
    } else {
        std::fs::File::create(out).and_then(|mut f| write(&mut f))
    };
    written.map_err(|e| format!("cannot write {}: {e}", out.display()))
}

/// Write a command's output to standard output; a reader that stops early (`| head`) is not a
/// failure.
fn print_out(text: &str) -> Result<(), String> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to standard output: {e}"))
        }
        _ => Ok(()),
    }
}

/// Run the command line on `args` (the program's name first) and return its exit status: 0
/// on success or `--help`, 1 when the command fails (the reason on standard error), 2 when
/// the arguments are refused (clap's usage message).
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let command = match Cli::try_parse_from(args) {
        Ok(cli) => cli.command,
        Err(e) => {
            // help and version are printed to standard output, and are not failures
            let _ = e.print();
            return e.exit_code();
        }
    };
    let outcome = execute(command);
    // a host process (the Python console script) may exit without flushing Rust's stdout
    let _ = std::io::stdout().flush();
    match outcome {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}
