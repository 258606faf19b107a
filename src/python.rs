//! The Python extension `neckgym._core`: a thin pyo3 layer over the batched env core.
//! Stepping runs with the interpreter detached; arrays are handed to NumPy without copies.
//! Python's gymnasium and stable-baselines3 classes (python/neckgym) build on `Core`.
//! Configs, reset options, episode specs and summaries, env states and ratings cross as dicts
//! ([`boundary`]).

mod boundary;

use crate::controller::{self, Controller};
use crate::env::batch::{Autoreset, Batch};
use crate::env::config::EnvConfig;
use crate::env::rollout::{self, RolloutOptions};
use crate::env::{EnvSetup, Snapshot};
use crate::model::Model;
use crate::rating::{self, RatingJob};
use crate::simulate::RunOptions;
use boundary::{
    config_from, json_to_python, mapping_from_python, reset_options_from, to_python,
    value_type_error_type,
};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use std::sync::{Arc, Mutex};

/// One reference channel as NumPy arrays: (name, values, corridor SD).
type Channel<'py> = (String, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
/// One rollout: (return, steps, done, failure, summary, (columns, responses) if recorded).
type RolloutResult<'py> = (
    f64,
    usize,
    bool,
    Option<String>,
    Option<Bound<'py, PyAny>>,
    Option<(Vec<String>, Bound<'py, PyArray2<f64>>)>,
);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The model of `model_json`, or the embedded default.
fn model_from(model_json: Option<&str>) -> PyResult<Model> {
    match model_json {
        Some(text) => Model::from_json(text).map_err(value_error),
        None => Ok(Model::default_model()),
    }
}

/// N environments over one model (see `neckgym/_core.pyi`).
#[pyclass(module = "neckgym._core")]
struct Core {
    batch: Batch,
    model_json: Option<String>,
    /// The latest observation of every env (N × observation size), for partial resets.
    observations: Vec<f32>,
}

impl Core {
    fn env_index(&self, index: usize) -> PyResult<usize> {
        if index < self.batch.len() {
            Ok(index)
        } else {
            Err(PyIndexError::new_err(format!(
                "env index {index} out of range for {} envs",
                self.batch.len()
            )))
        }
    }
}

#[pymethods]
impl Core {
    #[new]
    #[pyo3(signature = (num_envs, config = None, model_json = None))]
    fn new(
        num_envs: usize,
        config: Option<&Bound<'_, PyAny>>,
        model_json: Option<String>,
    ) -> PyResult<Self> {
        let config = config_from(config)?;
        let model = model_from(model_json.as_deref())?;
        let setup = Arc::new(EnvSetup::new(Arc::new(model), config).map_err(value_error)?);
        // the batch checks num_envs before anything sized by it is allocated
        let batch = Batch::new(setup, num_envs).map_err(value_error)?;
        let observations = vec![0.0; num_envs * batch.setup.observation_len()];
        Ok(Core {
            batch,
            model_json,
            observations,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }
    #[getter]
    fn observation_size(&self) -> usize {
        self.batch.setup.observation_len()
    }
    #[getter]
    fn action_size(&self) -> usize {
        self.batch.setup.actions.len()
    }
    #[getter]
    fn action_bounds(&self) -> (f32, f32) {
        self.batch.setup.actions.bounds()
    }
    /// Every observation entry lies within ±this.
    #[getter]
    fn observation_limit(&self) -> f32 {
        crate::env::observation::OBSERVATION_LIMIT
    }
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.batch.setup.actions.names.clone()
    }
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.batch.setup.observation_names.clone()
    }
    #[getter]
    fn muscle_names(&self) -> Vec<String> {
        self.batch
            .setup
            .model
            .muscles
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }
    /// Action component of each muscle.
    #[getter]
    fn muscle_action_index(&self) -> Vec<usize> {
        self.batch.setup.actions.component_of_muscle.clone()
    }
    #[getter]
    fn term_names(&self) -> Vec<String> {
        self.batch.setup.term_names.clone()
    }
    /// The full config, defaults filled in.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.batch.setup.config)
    }
    #[getter]
    fn model_json(&self) -> Option<String> {
        self.model_json.clone()
    }
    #[getter]
    fn scenarios(&self) -> Vec<String> {
        self.batch.setup.config.scenarios.clone()
    }

    /// Reset the envs in `indices` with their `seeds`; returns every env's observation.
    #[pyo3(signature = (indices, seeds, options = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        seeds: Vec<Option<u64>>,
        options: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if indices.len() != seeds.len() {
            return Err(value_error(format!(
                "{} indices but {} seeds",
                indices.len(),
                seeds.len()
            )));
        }
        let options = reset_options_from(options)?;
        let mut selected = vec![None; self.batch.len()];
        for (&i, &s) in indices.iter().zip(&seeds) {
            selected[self.env_index(i)?] = Some(s);
        }
        let batch = &mut self.batch;
        let obs = &mut self.observations;
        py.detach(|| batch.reset(&selected, &options, obs))
            .map_err(value_error)?;
        let d = self.batch.setup.observation_len();
        self.observations
            .clone()
            .into_pyarray(py)
            .reshape([self.batch.len(), d])
    }

    /// Step every env; see `_core.pyi` for the tuple returned.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
        autoreset: &str,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mode: Autoreset = autoreset.parse().map_err(value_error)?;
        let (n, a) = (self.batch.len(), self.batch.setup.actions.len());
        let actions = actions.as_array();
        let shape = actions.shape();
        if shape != [n, a] {
            return Err(value_error(format!(
                "actions must have shape ({n}, {a}), got {shape:?}"
            )));
        }
        let flat: Vec<f32> = actions.iter().copied().collect();
        let batch = &mut self.batch;
        let obs = &mut self.observations;
        let outcomes = py
            .detach(|| batch.step(&flat, obs, mode))
            .map_err(value_error)?;
        let d = self.batch.setup.observation_len();
        let k = self.batch.setup.term_names.len();
        let mut terms = Vec::with_capacity(n * k);
        let mut extras = Vec::new();
        for (i, o) in outcomes.iter().enumerate() {
            terms.extend_from_slice(&o.step.terms);
            if o.step.failure.is_some() || o.step.summary.is_some() || o.final_observation.is_some()
            {
                extras.push((
                    i,
                    o.step.failure.clone(),
                    o.step
                        .summary
                        .as_deref()
                        .map(|s| json_to_python(py, s))
                        .transpose()?,
                    o.final_observation.clone().map(|v| v.into_pyarray(py)),
                ));
            }
        }
        let column = |f: &dyn Fn(&crate::env::batch::BatchOutcome) -> f64| {
            outcomes
                .iter()
                .map(f)
                .collect::<Vec<f64>>()
                .into_pyarray(py)
        };
        let flags = |f: &dyn Fn(&crate::env::batch::BatchOutcome) -> bool| {
            outcomes
                .iter()
                .map(f)
                .collect::<Vec<bool>>()
                .into_pyarray(py)
        };
        let times: Vec<f64> = outcomes.iter().map(|o| o.step.time_s).collect();
        let t1: Vec<f64> = outcomes
            .iter()
            .flat_map(|o| o.step.t1_accel_m_per_s2)
            .collect();
        let items = (
            self.observations.clone().into_pyarray(py).reshape([n, d])?,
            column(&|o| o.step.reward),
            flags(&|o| o.step.terminated),
            flags(&|o| o.step.truncated),
            terms.into_pyarray(py).reshape([n, k])?,
            outcomes
                .iter()
                .map(|o| o.step.clipped)
                .collect::<Vec<u32>>()
                .into_pyarray(py),
            flags(&|o| o.reset),
            times.into_pyarray(py),
            t1.into_pyarray(py).reshape([n, 3])?,
            extras,
        );
        items.into_pyobject(py)
    }

    /// Simulated time of every env (s).
    #[getter]
    fn times_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.batch
            .envs
            .iter()
            .map(|e| e.time_s())
            .collect::<Vec<f64>>()
            .into_pyarray(py)
    }

    /// T1 acceleration of every env now (m/s², lab), N × 3.
    #[getter]
    fn t1_accelerations_m_s2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<f64> = self
            .batch
            .envs
            .iter()
            .flat_map(|e| e.t1_acceleration_m_per_s2())
            .collect();
        v.into_pyarray(py).reshape([self.batch.len(), 3])
    }

    /// The episode spec of env `index` (None before the first reset).
    fn episode<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Option<Bound<'py, PyAny>>> {
        let e = &self.batch.envs[self.env_index(index)?];
        e.episode_spec().map(|s| to_python(py, s)).transpose()
    }

    /// Responses of env `index`'s episode so far: (column names, array steps+1 × columns).
    fn responses<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<(Vec<String>, Bound<'py, PyArray2<f64>>)> {
        let table = self.batch.envs[self.env_index(index)?].responses();
        Ok((table.columns.clone(), table_array(py, table)?))
    }

    /// Open-loop rollouts in this core's config: one fresh env per scenario, reset with its seed
    /// (`seeds`: one per scenario) and `options`, stepped through its row of `actions`
    /// (rollouts × steps × action size) inside one task each, in parallel outside the GIL; see
    /// `_core.pyi`.
    #[pyo3(signature = (scenarios, actions, seeds, options = None, record = false, num_threads = None))]
    #[allow(clippy::too_many_arguments)] // the Python method's keyword arguments, one each
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        scenarios: Vec<String>,
        actions: PyReadonlyArray3<'py, f32>,
        seeds: Vec<u64>,
        options: Option<&Bound<'py, PyAny>>,
        record: bool,
        num_threads: Option<usize>,
    ) -> PyResult<Vec<RolloutResult<'py>>> {
        let shape = actions.shape().to_vec();
        let a = self.batch.setup.actions.len();
        if shape[0] != scenarios.len() || shape[2] != a {
            return Err(value_error(format!(
                "actions must have shape ({}, steps, {a}), got {shape:?}",
                scenarios.len()
            )));
        }
        let options = RolloutOptions {
            reset: reset_options_from(options)?,
            record,
        };
        let flat: Vec<f32> = actions.as_array().iter().copied().collect();
        let setup = &self.batch.setup;
        let results = on_threads(py, num_threads, || {
            rollout::rollout(setup, &scenarios, &seeds, &flat, shape[1], &options)
        })?;
        results
            .into_iter()
            .map(|r| {
                let responses = match r.responses {
                    Some(t) => {
                        let array = table_array(py, &t)?;
                        Some((t.columns, array))
                    }
                    None => None,
                };
                Ok((
                    r.episode_return,
                    r.steps,
                    r.done,
                    r.failure,
                    r.summary.map(|s| json_to_python(py, &s)).transpose()?,
                    responses,
                ))
            })
            .collect()
    }

    /// The reference of env `index`'s episode at the 1 ms sample times: {channel: (values, sd)}.
    fn reference<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Vec<Channel<'py>>> {
        Ok(self.batch.envs[self.env_index(index)?]
            .reference()
            .into_iter()
            .map(|(n, v, sd)| (n, v.into_pyarray(py), sd.into_pyarray(py)))
            .collect())
    }

    /// The action `recipe` takes now in env `index`.
    fn recipe_action<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        recipe: &Recipe,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let env = &self.batch.envs[self.env_index(index)?];
        let mut controller = recipe.controller.lock().expect("recipe lock");
        Ok(env
            .recipe_action(controller.as_mut())
            .map_err(value_error)?
            .into_pyarray(py))
    }

    /// RGB picture of env `index` (sagittal and coronal views, camera on T1, caption with the
    /// time, scenario and head angles): height × width × 3 bytes.
    fn render_rgb<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        check_render_size(width, height)?;
        let env = &self.batch.envs[self.env_index(index)?];
        let caption = crate::render::Caption::of_env(env);
        crate::render::render_rgb(&env.setup.model, env.data(), &caption, width, height)
            .into_pyarray(py)
            .reshape([height, width, 3])
    }

    fn render_text(&self, index: usize) -> PyResult<String> {
        Ok(self.batch.envs[self.env_index(index)?].describe())
    }

    /// The state of env `index` (its generator and current episode), a dict of plain values.
    fn get_state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyAny>> {
        let env = &self.batch.envs[self.env_index(index)?];
        to_python(py, &env.snapshot())
    }

    /// Restore env `index` from `get_state`'s dict (or the JSON text of one, as pickles of the
    /// earlier string API hold) by replaying its episode; returns the observation the original
    /// env returned last.
    fn set_state<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let i = self.env_index(index)?;
        let snapshot: Snapshot = match state.cast::<PyString>() {
            Ok(text) => serde_json::from_str(text.to_str()?)
                .map_err(|e| value_error(format!("invalid env state: {e}")))?,
            Err(_) => {
                let value = mapping_from_python(state, "env state")?;
                crate::json::from_value_checked(value, "env state", |_| Ok(()))
                    .map_err(value_error)?
            }
        };
        let d = self.batch.setup.observation_len();
        let obs = &mut self.observations[i * d..(i + 1) * d];
        self.batch.envs[i]
            .restore(&snapshot, obs)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot restore env state: {e}")))?;
        Ok(obs.to_vec().into_pyarray(py))
    }
}

/// Render sizes allowed on each side (px): legible, and at most 48 MB a frame.
const RENDER_PX: std::ops::RangeInclusive<usize> = 16..=4096;

fn check_render_size(width: usize, height: usize) -> PyResult<()> {
    if RENDER_PX.contains(&width) && RENDER_PX.contains(&height) {
        return Ok(());
    }
    Err(value_error(format!(
        "render_size: width and height must each lie in [{}, {}] px, got {width} × {height}",
        RENDER_PX.start(),
        RENDER_PX.end()
    )))
}

/// Most threads `rate` may start: far more than cores, far fewer than the OS allows.
const MAX_RATE_THREADS: usize = 1024;

/// A fixed activation recipe of the literature, stateful per episode.
#[pyclass(module = "neckgym._core")]
struct Recipe {
    controller: Mutex<Box<dyn Controller>>,
}

#[pymethods]
impl Recipe {
    #[new]
    fn new(spec: &str) -> PyResult<Self> {
        Ok(Recipe {
            controller: Mutex::new(controller::parse(spec).map_err(value_error)?),
        })
    }

    /// The spec with every default filled in.
    #[getter]
    fn spec(&self) -> String {
        self.controller.lock().expect("recipe lock").spec()
    }

    /// Forget the trigger (a new episode starts).
    fn reset(&self) {
        self.controller.lock().expect("recipe lock").reset();
    }
}

/// Every named scenario with its description.
#[pyfunction]
fn scenario_catalogue() -> Vec<(String, String)> {
    crate::scenario::catalogue()
}

/// Simulate and rate every `(scenario, controller)` job in parallel (outside the GIL), on
/// `num_threads` threads (default: rayon's pool); one rating dict per job, in order, or
/// `{"scenario", "controller", "error"}` for a run that failed. A bad spec raises ValueError.
// the arguments are the Python function's keyword arguments, one each
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (jobs, model_json = None, gravity = false, num_threads = None, duration_ms = None, reaction_latency_ms = None, whole_record = false))]
fn rate<'py>(
    py: Python<'py>,
    jobs: Vec<(String, String)>,
    model_json: Option<&str>,
    gravity: bool,
    num_threads: Option<usize>,
    duration_ms: Option<f64>,
    reaction_latency_ms: Option<f64>,
    whole_record: bool,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if let Some(d) = duration_ms.filter(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(value_error(format!(
            "duration_ms: must be positive and finite (ms), got {d}"
        )));
    }
    if let Some(n) = num_threads.filter(|n| !(1..=MAX_RATE_THREADS).contains(n)) {
        return Err(value_error(format!(
            "num_threads: must lie in [1, {MAX_RATE_THREADS}], got {n}"
        )));
    }
    let model = model_from(model_json)?.with_gravity(gravity);
    let max = crate::controller::reaction::MAX_REACTION_LATENCY_MS;
    if let Some(l) = reaction_latency_ms.filter(|l| !(0.0..=max).contains(l)) {
        return Err(value_error(format!(
            "reaction_latency_ms: must lie in [0, {max}] ms, got {l}"
        )));
    }
    let options = RunOptions {
        duration_s: duration_ms.map(|ms| ms * 1e-3),
        reaction_latency_ms,
        whole_record,
        ..RunOptions::default()
    };
    let jobs: Vec<RatingJob> = jobs
        .into_iter()
        .map(|(scenario, controller)| RatingJob {
            scenario,
            controller,
        })
        .collect();
    let results = on_threads(py, num_threads, || {
        rating::rate_all(&model, &jobs, &options)
    })?;
    results
        .iter()
        .zip(&jobs)
        .map(|(r, job)| match r {
            Ok(rating) => to_python(py, rating),
            Err(e) => to_python(
                py,
                &serde_json::json!({"scenario": job.scenario, "controller": job.controller, "error": e}),
            ),
        })
        .collect()
}

/// The peak T1 acceleration (g) of a scenario over its first `window_ms` after T1 passes
/// `threshold_g`: what the `severity-scheduled` recipe senses.
#[pyfunction]
#[pyo3(signature = (scenario, window_ms = 30.0, threshold_g = 0.5))]
fn early_peak_g(scenario: &str, window_ms: f64, threshold_g: f64) -> PyResult<f64> {
    let s = crate::scenario::Scenario::load(scenario).map_err(|e| value_error(e.to_string()))?;
    if !(1.0..=200.0).contains(&window_ms) || !(0.0..=100.0).contains(&threshold_g) {
        return Err(value_error(format!(
            "window_ms must lie in [1, 200] ms and threshold_g in [0, 100] g, got {window_ms}, {threshold_g}"
        )));
    }
    Ok(controller::scheduled::early_peak_g(
        &s,
        window_ms,
        threshold_g,
    ))
}

/// Run the `neckgym` command line on `args` (the program's name first), the interpreter
/// detached; returns its exit status. The package's console script calls it.
#[pyfunction]
fn cli(py: Python<'_>, args: Vec<String>) -> i32 {
    py.detach(|| crate::cli::run(args))
}

/// The default env config: every key with its default.
#[pyfunction]
fn default_config(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_python(py, &EnvConfig::default())
}

/// Run `work` outside the GIL on `num_threads` threads (default: rayon's global pool).
fn on_threads<T: Send>(
    py: Python<'_>,
    num_threads: Option<usize>,
    work: impl FnOnce() -> Result<T, String> + Send,
) -> PyResult<T> {
    py.detach(|| match num_threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| e.to_string())
            .and_then(|pool| pool.install(work)),
        None => work(),
    })
    .map_err(value_error)
}

/// A response table as a NumPy array, samples × columns.
fn table_array<'py>(
    py: Python<'py>,
    table: &crate::responses::ResponseTable,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    table
        .values()
        .to_vec()
        .into_pyarray(py)
        .reshape([table.len(), table.columns.len()])
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Core>()?;
    m.add_class::<Recipe>()?;
    m.add_function(wrap_pyfunction!(scenario_catalogue, m)?)?;
    m.add_function(wrap_pyfunction!(default_config, m)?)?;
    m.add_function(wrap_pyfunction!(rate, m)?)?;
    m.add_function(wrap_pyfunction!(early_peak_g, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add("ValueTypeError", value_type_error_type(m.py())?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_ENVS", crate::env::batch::MAX_ENVS)?;
    m.add("DEFAULT_MODEL_JSON", crate::model::DEFAULT_MODEL_JSON)?;
    // the step each integrator gets in `neckgym.write_model` (s), as `neckgym model --integrator`
    let steps = pyo3::types::PyDict::new(m.py());
    for i in [
        crate::model::Integrator::Explicit,
        crate::model::Integrator::Implicit,
    ] {
        let name = serde_json::to_value(i).expect("integrators serialise");
        steps.set_item(name.as_str(), i.default_timestep_s())?;
    }
    m.add("DEFAULT_TIMESTEP_S", steps)?;
    m.add("RENDER_PX", (*RENDER_PX.start(), *RENDER_PX.end()))?;
    // facts the Python studies read instead of copying: each level's range of motion (deg:
    // flexion + extension, lateral bending, axial rotation) and the rated head channels
    let rom = pyo3::types::PyDict::new(m.py());
    for (level, [flexion_extension, lateral, axial]) in crate::rating::injury::RANGE_OF_MOTION_DEG {
        rom.set_item(level, (flexion_extension, lateral, axial))?;
    }
    m.add("RANGE_OF_MOTION_DEG", rom)?;
    // IV-NIC's thresholds: {direction: {level: (mean, low or None, high or None, source)}}
    let thresholds = pyo3::types::PyDict::new(m.py());
    for (direction, ..) in crate::model::ROTATION_DIRECTIONS {
        let by_level = pyo3::types::PyDict::new(m.py());
        for level in crate::rating::injury::RANGE_OF_MOTION_DEG.map(|(l, _)| l) {
            let t = crate::rating::iv_nic::threshold(direction, level);
            let (low, high) = t.bounds.unzip();
            by_level.set_item(level, (t.mean, low, high, t.source))?;
        }
        thresholds.set_item(direction, by_level)?;
    }
    m.add("IV_NIC_THRESHOLDS", thresholds)?;
    let sled = &crate::scenario::sled_csv::COLUMNS;
    m.add(
        "HEAD_CHANNELS",
        sled[crate::scenario::sled_csv::HEAD_CHANNELS].to_vec(),
    )?;
    Ok(())
}
