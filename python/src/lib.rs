//! `skyfleet._skyfleet`: the Python bindings of skyfleet (the pure-Python package
//! `python/skyfleet/` wraps and documents them). Every entry point calls the same library
//! functions as the command line (`skyfleet::analysis`, `scene`, `systems`, `montecarlo`), so
//! Python sees the CLI's numbers and its one-line error messages, raised as
//! `skyfleet.SkyfleetError`. No panic crosses into Python: each call runs under
//! `catch_unwind` and a panic becomes a `SkyfleetError` too. Flying (`Fleet.step`,
//! `montecarlo`) releases the GIL.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use bevy_ecs::prelude::*;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use skyfleet::analysis::atmosphere::atmosphere_table;
use skyfleet::analysis::linearize::Linearized;
use skyfleet::analysis::trim::{Condition, trim_json};
use skyfleet::analysis::{check_threads, load_study};
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::environment::TropopausePressure;
use skyfleet::model::fields::{CONTROL_FIELDS, STATE_FIELDS};
use skyfleet::model::state::{CONTROL_COUNT, STATE_COUNT};
use skyfleet::model::Controls;
use skyfleet::montecarlo::study::status_name;
use skyfleet::montecarlo::{RunOptions, Shard, analysis_plots, plots};
use skyfleet::record::{RecordingHandle, scene_recording};
use skyfleet::outputs;
use skyfleet::scene;
use skyfleet::systems::{Aircraft, ControlInputs, Fleet};

create_exception!(_skyfleet, SkyfleetError, PyException, "A skyfleet error: the command line's one-line message.");

/// Runs `work`, turning its error and any panic into a `SkyfleetError`.
fn guarded<T>(work: impl FnOnce() -> Result<T, String>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(message)) => Err(SkyfleetError::new_err(message)),
        Err(payload) => {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(SkyfleetError::new_err(format!("internal error: {message}")))
        }
    }
}

/// A JSON value as Python objects (objects keep their key order).
fn json_to_py<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(flag) => flag.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(number) => match (number.as_u64(), number.as_i64(), number.as_f64()) {
            (Some(unsigned), ..) => unsigned.into_pyobject(py)?.into_any(),
            (None, Some(signed), _) => signed.into_pyobject(py)?.into_any(),
            (None, None, float) => float.unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(text) => text.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (key, item) in map {
                dict.set_item(key, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// Exactly one way of giving the speed, as `skyfleet trim` requires.
fn speed_spec(mach: Option<f64>, tas_mps: Option<f64>, cas_mps: Option<f64>, eas_mps: Option<f64>) -> Result<SpeedSpec, String> {
    match (mach, tas_mps, cas_mps, eas_mps) {
        (Some(mach), None, None, None) => Ok(SpeedSpec::Mach(mach)),
        (None, Some(tas), None, None) => Ok(SpeedSpec::Tas(tas)),
        (None, None, Some(cas), None) => Ok(SpeedSpec::Cas(cas)),
        (None, None, None, Some(eas)) => Ok(SpeedSpec::Eas(eas)),
        _ => Err("give exactly one of mach, tas_mps, cas_mps, eas_mps".into()),
    }
}

/// The trim of `skyfleet trim --json` (`answer` "trim") or the linearisation of
/// `skyfleet linearize --json` (`answer` "linearize") as a dict; the Python layer makes
/// numpy arrays of the matrices.
#[pyfunction]
#[pyo3(signature = (answer, aircraft, altitude_m, *, mach=None, tas_mps=None, cas_mps=None, eas_mps=None, bank_deg=None, turn_rate_degps=None, flight_path_deg=0.0, flap_deg=0.0, geopotential=false))]
#[allow(clippy::too_many_arguments)]
fn solve_condition<'py>(
    py: Python<'py>,
    answer: &str,
    aircraft: PathBuf,
    altitude_m: f64,
    mach: Option<f64>,
    tas_mps: Option<f64>,
    cas_mps: Option<f64>,
    eas_mps: Option<f64>,
    bank_deg: Option<f64>,
    turn_rate_degps: Option<f64>,
    flight_path_deg: f64,
    flap_deg: f64,
    geopotential: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let json = guarded(|| {
        if bank_deg.is_some() && turn_rate_degps.is_some() {
            return Err("give bank_deg or turn_rate_degps, not both".into());
        }
        let speed = speed_spec(mach, tas_mps, cas_mps, eas_mps)?;
        let condition = Condition { aircraft, altitude_m, geopotential, speed, flight_path_deg, bank_deg, turn_rate_degps, flap_deg };
        let trimmed = condition.solve().map_err(|e| e.to_string())?;
        match answer {
            "trim" => Ok(trim_json(&trimmed.definition.name, &trimmed.point)),
            "linearize" => Ok(Linearized::new(&trimmed).to_json(&trimmed)),
            other => Err(format!("unknown answer '{other}' (trim or linearize)")),
        }
    })?;
    json_to_py(py, &json)
}

/// The table of `skyfleet atmosphere` as columns: {name: float64 array}.
#[pyfunction]
#[pyo3(signature = (altitudes_m, machs=None, geopotential=false, tropopause="printed"))]
fn atmosphere<'py>(
    py: Python<'py>,
    altitudes_m: Vec<f64>,
    machs: Option<Vec<f64>>,
    geopotential: bool,
    tropopause: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let table = guarded(|| {
        let tropopause = match tropopause {
            "printed" => TropopausePressure::Printed,
            "derived" => TropopausePressure::Derived,
            other => return Err(format!("tropopause '{other}' is not 'printed' or 'derived'")),
        };
        atmosphere_table(&altitudes_m, geopotential, machs.as_deref().unwrap_or_default(), tropopause)
    })?;
    let columns = PyDict::new(py);
    for (index, name) in table.columns.iter().enumerate() {
        let column: Vec<f64> = table.rows.iter().map(|row| row[index]).collect();
        columns.set_item(name, column.into_pyarray(py))?;
    }
    Ok(columns)
}

/// A scene's fleet in the engine, stepped from Python.
#[pyclass(module = "skyfleet._skyfleet", name = "Fleet")]
struct PyFleet {
    fleet: Fleet,
    /// The MCAP recorder when `from_scene(record=…)`, until `finish_recording`.
    recorder: Option<RecordingHandle>,
    scene_path: String,
    dt_s: f64,
    scene_steps: u64,
}

#[pymethods]
impl PyFleet {
    /// The fleet of a scene file (its groups, trims, dispersions and autopilots), on
    /// `threads` worker threads (in place of `[simulation] threads`); with `record`, recorded
    /// to that MCAP file as `skyfleet run --out` does, until `finish_recording()`. `record`
    /// passes the checks of `skyfleet run --out` (`skyfleet::outputs`): never an input of the
    /// run or a folder, never over an unrecovered `.part` unless `force` (as `--force`).
    #[staticmethod]
    #[pyo3(signature = (path, threads=1, record=None, force=false))]
    fn from_scene(py: Python<'_>, path: PathBuf, threads: usize, record: Option<PathBuf>, force: bool) -> PyResult<Self> {
        py.detach(|| {
            guarded(|| {
                let mut scene = scene::load(&path).map_err(|e| e.to_string())?;
                scene.file.simulation.threads = check_threads("threads", threads)?;
                let groups = scene.groups().map_err(|e| e.to_string())?;
                if let Some(file) = &record {
                    let output = outputs::Output { flag: "record", path: file, recording: true };
                    outputs::check(&outputs::scene_inputs(&scene), &[output], outputs::Force { given: force, option: Some("force=True") })?;
                }
                let recording = record.map(|file| scene_recording::scene_recording(&scene, file)).transpose()?;
                let mut fleet = scene_recording::scene_fleet(&scene, &groups, recording.as_ref())?;
                let recorder = match &recording {
                    Some(config) => Some(skyfleet::record::install(&mut fleet, config).map_err(|e| format!("recording: {e}"))?),
                    None => None,
                };
                Ok(PyFleet {
                    fleet,
                    recorder,
                    scene_path: scene.path.display().to_string(),
                    dt_s: scene.file.simulation.dt_s,
                    scene_steps: scene.steps(),
                })
            })
        })
    }

    /// Flies `n` steps of dt_s with the GIL released, taking it back every ~2 M
    /// aircraft-steps to let Ctrl-C (KeyboardInterrupt) stop between steps.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let between_checks = (2_000_000 / self.fleet.len().max(1) as u64).clamp(1, 100_000);
        let mut left = n;
        while left > 0 {
            let steps = left.min(between_checks);
            let fleet = &mut self.fleet;
            py.detach(|| {
                guarded(|| {
                    fleet.run(steps);
                    Ok(())
                })
            })?;
            left -= steps;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Finishes the recording (`record=` of `from_scene`): a dict with `path`, `bytes`,
    /// `layout` (Foxglove) and `blueprint` (Rerun); None when not recording.
    fn finish_recording<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(recorder) = self.recorder.take() else { return Ok(None) };
        let summary = py.detach(|| guarded(|| recorder.finish().map_err(|e| format!("recording: {e}"))))?;
        let dict = PyDict::new(py);
        dict.set_item("path", summary.path.display().to_string())?;
        dict.set_item("bytes", summary.bytes)?;
        dict.set_item("layout", summary.layout.display().to_string())?;
        dict.set_item("blueprint", summary.blueprint.display().to_string())?;
        Ok(Some(dict))
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// Leaving a `with` block finishes the recording.
    fn __exit__(&mut self, py: Python<'_>, _kind: Py<PyAny>, _value: Py<PyAny>, _traceback: Py<PyAny>) -> PyResult<bool> {
        self.finish_recording(py)?;
        Ok(false)
    }

    /// Every aircraft's state, shape (N, 11), in id order and `STATE_NAMES` order.
    fn states<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = guarded(|| Ok(self.fleet.states()))?;
        let flat: Vec<f64> = rows.iter().flat_map(|(_, state, _)| state.to_array()).collect();
        let array = Array2::from_shape_vec((rows.len(), STATE_COUNT), flat).map_err(|e| SkyfleetError::new_err(e.to_string()))?;
        Ok(array.into_pyarray(py))
    }

    /// Every aircraft's status ("flying", "landed", "limit_exceeded", "diverged", "above_ceiling",
    /// "airspeed_not_positive"), in id order.
    fn statuses(&mut self) -> PyResult<Vec<&'static str>> {
        guarded(|| Ok(self.fleet.states().iter().map(|(_, _, health)| status_name(health.status)).collect()))
    }

    /// Every aircraft's control inputs, shape (N, 4), in id order and `CONTROL_NAMES` order.
    fn controls<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let count = self.fleet.len();
        let flat = guarded(|| {
            let mut flat = vec![0.0; count * CONTROL_COUNT];
            let world = self.fleet.world_mut();
            let mut query = world.query::<(&Aircraft, &ControlInputs)>();
            for (aircraft, controls) in query.iter(world) {
                let at = aircraft.id.0 as usize * CONTROL_COUNT;
                flat[at..at + CONTROL_COUNT].copy_from_slice(&controls.0.to_array());
            }
            Ok(flat)
        })?;
        let array = Array2::from_shape_vec((count, CONTROL_COUNT), flat).map_err(|e| SkyfleetError::new_err(e.to_string()))?;
        Ok(array.into_pyarray(py))
    }

    /// Sets every aircraft's control inputs from an (N, 4) array; they hold until set again
    /// (an aircraft flown by a scene's plan or autopilot has them replaced at its next step).
    fn set_controls(&mut self, controls: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let values = controls.as_array();
        let count = self.fleet.len();
        guarded(|| {
            if values.shape() != [count, CONTROL_COUNT] {
                return Err(format!("set_controls: expected shape ({count}, {CONTROL_COUNT}), got {:?}", values.shape()));
            }
            if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                return Err(format!("set_controls: {bad} is not a finite control input"));
            }
            let world = self.fleet.world_mut();
            let mut query = world.query::<(&Aircraft, &mut ControlInputs)>();
            for (aircraft, mut inputs) in query.iter_mut(world) {
                let row = values.row(aircraft.id.0 as usize);
                inputs.0 = Controls::from_array([row[0], row[1], row[2], row[3]]);
            }
            Ok(())
        })
    }

    /// Events so far: dicts with `aircraft`, `kind`, `time_s` and `state` (11 floats).
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for event in self.fleet.events() {
            let dict = PyDict::new(py);
            dict.set_item("aircraft", event.aircraft.0)?;
            dict.set_item("kind", event.kind.name())?;
            dict.set_item("time_s", event.time_s)?;
            dict.set_item("state", PyArray1::from_slice(py, &event.state.to_array()))?;
            list.append(dict)?;
        }
        Ok(list)
    }

    /// Simulated time at the start of the next step, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.fleet.time_s()
    }

    /// Number of aircraft.
    #[getter]
    fn aircraft_count(&self) -> usize {
        self.fleet.len()
    }

    /// The step, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The scene's duration in steps (`[simulation] duration_s / dt_s`).
    #[getter]
    fn scene_steps(&self) -> u64 {
        self.scene_steps
    }

    fn __repr__(&self) -> String {
        format!("Fleet({}: {} aircraft, t = {} s)", self.scene_path, self.fleet.len(), self.fleet.time_s())
    }
}

/// A Monte Carlo study as `skyfleet montecarlo` flies it: a dict with the outcome table's
/// `columns` (input and outcome names), `sample` (u64), `status` (str), `values` (rows ×
/// columns float64) and `summary` (summary.json as a dict, requirements included). With
/// `out`, writes the CLI's files there (outcomes.csv, summary.json, fan.json, plots/,
/// watch.mcap). `sampling` replaces the scene's plan (random, sobol, latin_hypercube).
#[pyfunction]
#[pyo3(signature = (scene, samples=None, seed=None, threads=1, out=None, plots=true, record=true, sampling=None))]
#[allow(clippy::too_many_arguments)]
fn montecarlo<'py>(
    py: Python<'py>,
    scene: PathBuf,
    samples: Option<u64>,
    seed: Option<u64>,
    threads: usize,
    out: Option<PathBuf>,
    plots: bool,
    record: bool,
    sampling: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let (table, summary) = py.detach(|| {
        guarded(|| {
            let study = load_study(&scene, samples, seed, sampling.as_deref())?;
            let threads = check_threads("threads", threads)?;
            if let Some(folder) = &out {
                std::fs::create_dir_all(folder).map_err(|e| format!("cannot create {}: {e}", folder.display()))?;
            }
            let record = out.as_ref().filter(|_| record && !study.section.watch.is_empty()).map(|folder| folder.join("watch.mcap"));
            let options = RunOptions { record, ..RunOptions::new(threads) };
            let results = study.run(&options, &mut |_, _| {}).map_err(|e| e.to_string())?;
            let table = results.table();
            let summary = match &out {
                Some(folder) => {
                    let summary = table.write(folder, Shard::WHOLE).map_err(|e| e.to_string())?;
                    results.fan.write(folder).map_err(|e| e.to_string())?;
                    if plots {
                        let plots_folder = folder.join("plots");
                        plots::histograms(&table, &plots::study_name(&scene), &plots_folder).map_err(|e| e.to_string())?;
                        plots::fans(&results.fan, &plots_folder).map_err(|e| e.to_string())?;
                        analysis_plots::analysis_plots(&table, &plots_folder).map_err(|e| e.to_string())?;
                    }
                    summary
                }
                None => table.summary(Shard::WHOLE),
            };
            let summary = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
            Ok((table, summary))
        })
    })?;
    let columns: Vec<&str> = table.input_names.iter().chain(&table.outcome_names).map(String::as_str).collect();
    let flat: Vec<f64> = table.rows.iter().flat_map(|row| row.inputs.iter().chain(&row.outcomes).copied()).collect();
    let values = Array2::from_shape_vec((table.rows.len(), columns.len()), flat).map_err(|e| SkyfleetError::new_err(e.to_string()))?;
    let result = PyDict::new(py);
    result.set_item("columns", columns)?;
    result.set_item("sample", table.rows.iter().map(|row| row.index).collect::<Vec<u64>>().into_pyarray(py))?;
    result.set_item("status", table.rows.iter().map(|row| row.status.as_str()).collect::<Vec<&str>>())?;
    result.set_item("values", values.into_pyarray(py))?;
    result.set_item("summary", json_to_py(py, &summary)?)?;
    Ok(result)
}

/// Test-only (python/tests/test_panic.py): panics with `message` inside a binding call, with
/// the GIL released when `detached`, as a bug in the engine would; the caller gets the
/// `SkyfleetError` "internal error: MESSAGE" every binding turns a panic into. Compiled in
/// always, so the tests check the module users install; not part of the API.
#[pyfunction]
#[pyo3(signature = (message, detached=false))]
fn _testing_panic(py: Python<'_>, message: String, detached: bool) -> PyResult<()> {
    let panic = || guarded(|| -> Result<(), String> { panic!("{message}") });
    if detached { py.detach(panic) } else { panic() }
}

#[pymodule]
fn _skyfleet(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    skyfleet::maths::lanes::InstructionSet::check_environment().map_err(SkyfleetError::new_err)?;
    module.add("SkyfleetError", py.get_type::<SkyfleetError>())?;
    module.add("STATE_NAMES", STATE_FIELDS.to_vec())?;
    module.add("CONTROL_NAMES", CONTROL_FIELDS.to_vec())?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    module.add_function(wrap_pyfunction!(solve_condition, module)?)?;
    module.add_function(wrap_pyfunction!(atmosphere, module)?)?;
    module.add_function(wrap_pyfunction!(montecarlo, module)?)?;
    module.add_function(wrap_pyfunction!(_testing_panic, module)?)?;
    module.add_class::<PyFleet>()?;
    Ok(())
}
