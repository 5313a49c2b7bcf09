//! `rubsim._rubsim`: the Rust half of the Python package. It runs the CLI's own
//! pipelines (`rubsim::{modes, regions, simulate, sweep, transient, branches}::execute`, `merge_execute`,
//! `execute_parameter`, `import_ross::import`: the same engines,
//! the same HDF5 writer) with the GIL released, then reads the written file back whole
//! (`rub_io::tree`), so every array a Python call returns is the file's numbers, bit
//! for bit, the numbers `rubsim <command>` writes for the same config. Config text
//! goes through `rub_config::parse_case` (the CLI's schema and validation), and its
//! errors become `rubsim.ConfigError` with the key path. Nothing here prints: notes
//! go to the progress callback or into the result.
//!
//! The Python-facing API (`rubsim/__init__.py`) wraps these functions; see
//! docs/python.md.

// Named for their features only (Cargo.toml): the extension's build then resolves them as
// `cargo test --workspace` does and reuses its libraries.
use bitflags as _;
use either as _;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rub_io::tree::{TreeData, TreeGroup};

/// An instance of one of the package's exception classes (`rubsim/_errors.py`), built
/// from Python so that each has its documented bases (`ConfigError` is a `ValueError`,
/// `OutputExistsError` a `FileExistsError`, `IntegrationError` a `RuntimeError`, all of
/// them `rubsim.Error`).
fn python_error(py: Python<'_>, class: &str, message: String, key_path: Option<&str>) -> PyErr {
    let made = py.import("rubsim._errors").and_then(|module| {
        let constructor = module.getattr(class)?;
        let value = if class == "ConfigError" {
            constructor.call1((message.clone(), key_path))?
        } else {
            constructor.call1((message.clone(),))?
        };
        Ok(PyErr::from_value(value))
    });
    // Importing a module of this package cannot fail once the package is imported; if
    // it did, its error says why.
    made.unwrap_or_else(|error| error)
}

/// A `ConfigError` with `key_path` set.
fn config_error(py: Python<'_>, message: String, key_path: Option<&str>) -> PyErr {
    python_error(py, "ConfigError", message, key_path)
}

/// The CLI's wording of a refused overwrite, in the terms of the Python call.
fn python_wording(message: &str) -> String {
    message
        .replace(
            "pass --force to overwrite it",
            "pass force=True to overwrite it",
        )
        .replace("--resume to continue it", "resume=True to continue it")
        .replace("or --no-figure", "or figures=False")
}

/// The CLI's option names in a refused input, as the Python call's arguments.
fn argument_wording(message: &str) -> String {
    [
        ("--spin-min-rad-per-s", "spin_min_rad_per_s"),
        ("--spin-max-rad-per-s", "spin_max_rad_per_s"),
        ("--spin-rad-per-s ", "spin_rad_per_s = "),
        ("--param-min ", "param_min = "),
        ("--param-max ", "param_max = "),
        ("--param ", "param "),
        ("--sweep ", "sweep "),
        ("--allow-foreign-map", "allow_foreign_map=True"),
    ]
    .iter()
    .fold(message.to_string(), |text, (cli, python)| {
        text.replace(cli, python)
    })
}

/// An error of a pipeline: an existing output (refused without `force`) becomes
/// `OutputExistsError`, the user's input (`rubsim::InputError`, exit 2 in the CLI)
/// `ConfigError`, anything else (an integration that failed, a file that cannot be
/// written) `IntegrationError`, each with the CLI's message.
fn pipeline_error(py: Python<'_>, error: anyhow::Error) -> PyErr {
    let text = format!("{error:#}");
    if text.contains(" exists") && text.contains("pass --force") {
        return python_error(py, "OutputExistsError", python_wording(&text), None);
    }
    if let Some(input) = error.downcast_ref::<rubsim::InputError>() {
        config_error(py, argument_wording(&input.0), None)
    } else {
        python_error(py, "IntegrationError", text, None)
    }
}

/// Raises a pending Ctrl-C (`KeyboardInterrupt`) before any Python object is built
/// from a finished run: with a signal pending, the first numpy call would fail inside
/// the array API's import.
fn pending_signals(py: Python<'_>) -> PyResult<()> {
    py.check_signals()
}

/// Parses and validates config text as the CLI does (`origin` prefixes messages, as
/// the CLI prefixes the file path).
fn parse(py: Python<'_>, text: &str, origin: &str) -> PyResult<rub_config::Case> {
    rub_config::parse_case(text)
        .map_err(|error| config_error(py, format!("{origin}: {error}"), error.key_path()))
}

/// Converts one Python value of a config dict into TOML, naming the key path of
/// anything TOML cannot hold.
fn to_toml(py: Python<'_>, value: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    let refuse = |what: String| config_error(py, format!("{path}: {what}"), Some(path));
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        let integer: i64 = value
            .extract()
            .map_err(|_| refuse(format!("integer {value} does not fit in 64 bits")))?;
        return Ok(toml::Value::Integer(integer));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (key, item) in dict.iter() {
            let key: String = key.extract().map_err(|_| {
                refuse(format!(
                    "key {}: keys must be strings",
                    key.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            if item.is_none() {
                // TOML has no null: an absent key is how a default is asked for.
                continue;
            }
            table.insert(key, to_toml(py, &item, &child)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut array = Vec::new();
        for (idx, item) in value.try_iter()?.enumerate() {
            array.push(to_toml(py, &item?, &format!("{path}[{idx}]"))?);
        }
        return Ok(toml::Value::Array(array));
    }
    // numpy arrays and scalars: their plain-Python form.
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return to_toml(py, &plain, path);
        }
    }
    Err(refuse(format!(
        "{} is not a TOML value (use str, int, float, bool, dict or list)",
        value.get_type().name()?
    )))
}

/// Config dict → TOML text (the same schema as a file; `None` values are left out).
#[pyfunction]
fn toml_from_dict(py: Python<'_>, config: &Bound<'_, PyDict>) -> PyResult<String> {
    let toml::Value::Table(table) = to_toml(py, config.as_any(), "")? else {
        unreachable!("a dict converts to a table")
    };
    toml::to_string(&table).map_err(|e| config_error(py, format!("config: {e}"), None))
}

/// TOML value → Python (for `from_ross`, which returns a dict the user edits).
fn from_toml<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_toml(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, from_toml(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// Whether config text holds a transient sweep (`[sweep] mode = "transient"`).
#[pyfunction]
fn is_transient(py: Python<'_>, text: &str, origin: &str) -> PyResult<bool> {
    Ok(parse(py, text, origin)?.transient.is_some())
}

/// Validates config text; returns the case name.
#[pyfunction]
fn check_config(py: Python<'_>, text: &str, origin: &str) -> PyResult<String> {
    Ok(parse(py, text, origin)?.name)
}

/// A key with its unit: `time` in `s` → `time_s`, `spin` in `rad/s` → `spin_rad_per_s`;
/// dimensionless (`1`) and mixed (`SI`, `as named`) keep their name.
fn with_unit(name: &str, units: &str) -> String {
    match units.trim() {
        "" | "1" | "SI" | "as named" => name.to_string(),
        units => {
            let mut suffix = String::new();
            let mut chars = units.chars().peekable();
            if units.starts_with("1/") {
                suffix.push_str("per_");
                chars.next();
                chars.next();
            }
            for c in chars {
                match c {
                    '/' => suffix.push_str("_per_"),
                    ' ' | '^' | '.' | '·' => suffix.push('_'),
                    c => suffix.extend(c.to_lowercase()),
                }
            }
            format!("{name}_{suffix}")
        }
    }
}

/// The file tree as nested dicts: datasets as numpy arrays (labels as lists of str)
/// under their name with the unit appended, groups as dicts, attributes in `attrs`.
fn tree_to_python<'py>(py: Python<'py>, tree: &TreeGroup) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let attrs = PyDict::new(py);
    for (name, value) in &tree.attrs {
        attrs.set_item(name, value)?;
    }
    for dataset in &tree.datasets {
        let value = match &dataset.data {
            TreeData::Floats { shape, values } => PyArray1::from_slice(py, values)
                .reshape(shape.clone())?
                .into_any(),
            TreeData::Strings(labels) => PyList::new(py, labels)?.into_any(),
        };
        dict.set_item(with_unit(&dataset.name, &dataset.units), value)?;
        for (name, value) in &dataset.attrs {
            attrs.set_item(format!("{}.{name}", dataset.name), value)?;
        }
    }
    for (name, group) in &tree.groups {
        dict.set_item(name, tree_to_python(py, group)?)?;
    }
    if !attrs.is_empty() {
        dict.set_item("attrs", attrs)?;
    }
    Ok(dict)
}

/// Reads any rubsim HDF5 file into the dicts the engine functions return.
#[pyfunction]
fn read_file<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let tree = py
        .detach(|| rub_io::tree::read_tree(&path))
        .map_err(|e| python_error(py, "Error", format!("{}: {e}", path.display()), None))?;
    pending_signals(py)?;
    tree_to_python(py, &tree)
}

/// The run options of one call.
fn options(force: bool, figures: bool, command_line: String) -> rubsim::RunOptions {
    rubsim::RunOptions {
        force,
        figures,
        command_line,
    }
}

/// `(summary JSON, file tree)` of a finished pipeline.
fn finish<'py, S: serde::Serialize>(
    py: Python<'py>,
    summary: &S,
    output: &Path,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    pending_signals(py)?;
    let json = serde_json::to_string(summary)
        .map_err(|e| PyRuntimeError::new_err(format!("summary: {e}")))?;
    Ok((json, read_file(py, output.to_path_buf())?))
}

/// `rubsim modes` in-process.
#[pyfunction]
fn modes<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let case = parse(py, text, origin)?;
    let options = options(force, figures, command_line);
    let summary = py
        .detach(|| rubsim::modes::execute(&case, &output, &options))
        .map_err(|e| pipeline_error(py, e))?;
    finish(py, &summary, &output)
}

/// `rubsim regions` in-process.
#[pyfunction]
fn regions<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let case = parse(py, text, origin)?;
    let options = options(force, figures, command_line);
    let summary = py
        .detach(|| rubsim::regions::execute(&case, &output, &options))
        .map_err(|e| pipeline_error(py, e))?;
    finish(py, &summary, &output)
}

/// Tells the Python `progress` callback of a run's advance on simulated time, at most
/// every thousandth of the run (the GIL is taken only then), and checks for Ctrl-C
/// there. The first exception (KeyboardInterrupt, or the callback's own) is kept and
/// raised when the call returns; the callback is not called after it.
struct TimeProgress {
    callback: Option<Py<PyAny>>,
    /// What the events name the run (`"simulate"`, `"run-up"`, `"coast-down"`).
    run: &'static str,
    end_time: f64,
    next: f64,
    error: Option<PyErr>,
}

impl TimeProgress {
    fn new(callback: Option<Py<PyAny>>, run: &'static str) -> Self {
        Self {
            callback,
            run,
            end_time: f64::NAN,
            next: 0.0,
            error: None,
        }
    }

    fn tell(&mut self, time: f64, spin: f64) {
        if self.error.is_some() {
            return;
        }
        let result = Python::attach(|py| -> PyResult<()> {
            if let Some(callback) = &self.callback {
                let event = PyDict::new(py);
                event.set_item("event", "time")?;
                event.set_item("run", self.run)?;
                event.set_item("time_s", time)?;
                event.set_item("end_time_s", self.end_time)?;
                event.set_item("spin_rad_per_s", spin)?;
                callback.call1(py, (event,))?;
            }
            py.check_signals()
        });
        if let Err(error) = result {
            self.error = Some(error);
        }
    }

    fn advance(&mut self, time: f64, spin: f64) {
        if time >= self.next {
            self.next = time + self.end_time / 1000.0;
            self.tell(time, spin);
        }
    }
}

impl rubsim::simulate::RunProgress for TimeProgress {
    fn start(&mut self, end_time: f64) {
        self.end_time = end_time;
        self.next = 0.0;
    }
    fn sample(&mut self, time: f64, spin: f64) {
        self.advance(time, spin);
    }
}

/// `rubsim simulate` in-process (`spin_rad_per_s` overrides `[simulate]`'s spin, as
/// `--spin-rad-per-s` does). Returns the warnings too.
#[pyfunction]
#[pyo3(signature = (text, origin, output, force, figures, command_line, spin_rad_per_s=None, progress=None))]
fn simulate<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
    spin_rad_per_s: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, Bound<'py, PyDict>, Vec<String>)> {
    let case = parse(py, text, origin)?;
    let mut settings = case.simulate.clone().ok_or_else(|| {
        config_error(
            py,
            format!("{}: no [simulate] section (see docs/config.md)", case.name),
            Some("simulate"),
        )
    })?;
    if let Some(spin) = spin_rad_per_s {
        if !(spin.is_finite() && spin >= 0.0) {
            return Err(config_error(
                py,
                format!("spin_rad_per_s = {spin}: must be finite and >= 0"),
                None,
            ));
        }
        settings.spin = Some(rub_dynamics::SpinProfile::Constant { spin });
    }
    let options = options(force, figures, command_line);
    let mut observer = TimeProgress::new(progress, "simulate");
    let done = py.detach(|| {
        rubsim::simulate::execute_observed(&case, &settings, &output, &options, &mut observer)
    });
    if let Some(error) = observer.error.take() {
        return Err(error);
    }
    let (summary, warnings) = done.map_err(|e| pipeline_error(py, e))?;
    let (json, tree) = finish(py, &summary, &output)?;
    Ok((json, tree, warnings))
}

/// Calls the Python progress callback (GIL taken briefly), checks for Ctrl-C, and
/// stops the map (no new sweep starts; running ones finish and are persisted) when
/// either raises.
struct Progress<'a> {
    callback: Option<Py<PyAny>>,
    stop: &'a AtomicBool,
    /// The first exception raised (KeyboardInterrupt, or the callback's own).
    error: Option<PyErr>,
    notes: Vec<String>,
    speeds_done: usize,
    speeds_total: usize,
}

impl Progress<'_> {
    fn tell(&mut self, event: impl for<'py> FnOnce(Python<'py>) -> PyResult<Bound<'py, PyDict>>) {
        if self.error.is_some() {
            return;
        }
        let result = Python::attach(|py| -> PyResult<()> {
            if let Some(callback) = &self.callback {
                callback.call1(py, (event(py)?,))?;
            }
            py.check_signals()
        });
        if let Err(error) = result {
            self.error = Some(error);
            self.stop.store(true, Ordering::SeqCst);
        }
    }
}

impl rubsim::sweep::SweepObserver for Progress<'_> {
    fn note(&mut self, message: String) {
        self.notes.push(message.clone());
        self.tell(|py| {
            let event = PyDict::new(py);
            event.set_item("event", "note")?;
            event.set_item("message", message)?;
            Ok(event)
        });
    }

    fn start(&mut self, map: rubsim::sweep::MapStart) {
        self.speeds_total = map.pending * map.speeds_per_job;
        self.tell(|py| {
            let event = PyDict::new(py);
            event.set_item("event", "start")?;
            event.set_item("pending_sweeps", map.pending)?;
            event.set_item("speeds_per_sweep", map.speeds_per_job)?;
            event.set_item("threads", map.threads)?;
            Ok(event)
        });
    }

    fn speed_done(&mut self, job_id: usize, speed_idx: usize, spin: f64) {
        self.speeds_done += 1;
        let (done, total) = (self.speeds_done, self.speeds_total);
        self.tell(|py| {
            let event = PyDict::new(py);
            event.set_item("event", "speed")?;
            event.set_item("job_id", job_id)?;
            event.set_item("speed_idx", speed_idx)?;
            event.set_item("spin_rad_per_s", spin)?;
            event.set_item("speeds_done", done)?;
            event.set_item("speeds_total", total)?;
            Ok(event)
        });
    }

    fn sweep_done(&mut self, job_id: usize, speeds: usize) {
        self.tell(|py| {
            let event = PyDict::new(py);
            event.set_item("event", "sweep")?;
            event.set_item("job_id", job_id)?;
            event.set_item("speeds", speeds)?;
            Ok(event)
        });
    }
}

/// `rubsim sweep` in-process. Returns `(summary JSON or None when stopped, file tree,
/// notes)`; raises the callback's exception (or KeyboardInterrupt) after the running
/// sweeps are persisted.
#[pyfunction]
#[pyo3(signature = (text, origin, output, force, figures, command_line, resume, retry_failed, threads=None, shard=None, progress=None))]
fn sweep<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
    resume: bool,
    retry_failed: bool,
    threads: Option<usize>,
    shard: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Option<String>, Bound<'py, PyDict>, Vec<String>)> {
    let case = parse(py, text, origin)?;
    let options = rubsim::sweep::SweepOptions {
        run: options(force, figures, command_line),
        resume,
        retry_failed,
        threads,
        shard,
        origin: origin.to_string(),
    };
    let stop = AtomicBool::new(false);
    let mut observer = Progress {
        callback: progress,
        stop: &stop,
        error: None,
        notes: Vec::new(),
        speeds_done: 0,
        speeds_total: 0,
    };
    let ended =
        py.detach(|| rubsim::sweep::execute(&case, &output, &options, &mut observer, &stop));
    if let Some(error) = observer.error.take() {
        return Err(error);
    }
    let json = match ended.map_err(|e| pipeline_error(py, e))? {
        rubsim::sweep::SweepEnd::Finished(summary) => Some(
            serde_json::to_string(&summary)
                .map_err(|e| PyRuntimeError::new_err(format!("summary: {e}")))?,
        ),
        rubsim::sweep::SweepEnd::Stopped { .. } => None,
    };
    Ok((json, read_file(py, output)?, observer.notes))
}

/// `rubsim sweep` of a transient sweep (`[sweep] mode = "transient"`) in-process:
/// the run-up and the coast-down (`rubsim::transient::execute`). `progress` gets one
/// `"time"` event per thousandth of each run (`run` names it); Ctrl-C, or an exception
/// of `progress`, is raised when the runs end (nothing is written then).
#[pyfunction]
#[pyo3(signature = (text, origin, output, force, figures, command_line, threads=None, stepped=None, stepped_grid=None, progress=None, allow_foreign_map=false))]
#[allow(clippy::too_many_arguments)]
fn transient<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
    threads: Option<usize>,
    stepped: Option<PathBuf>,
    stepped_grid: Option<usize>,
    progress: Option<Py<PyAny>>,
    allow_foreign_map: bool,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let case = parse(py, text, origin)?;
    let config = case.transient.ok_or_else(|| {
        config_error(
            py,
            format!("{}: no [sweep] mode = \"transient\"", case.name),
            Some("sweep.mode"),
        )
    })?;
    let options = rubsim::transient::TransientOptions {
        run: options(force, figures, command_line),
        threads,
        stepped,
        stepped_grid,
        allow_foreign_map,
    };
    // One observer per run; the two may run on two threads at once.
    let make = |run: &'static str, duration: Option<f64>| {
        let mut observer = TimeProgress::new(progress.as_ref().map(|p| p.clone_ref(py)), run);
        observer.end_time = duration.unwrap_or(f64::NAN);
        std::sync::Mutex::new(observer)
    };
    let up = make("run-up", config.run_up.map(|t| t.duration));
    let down = make("coast-down", config.coast_down.map(|t| t.duration));
    let report = |direction: rub_sweep::Direction, time: f64, spin: f64| {
        let observer = match direction {
            rub_sweep::Direction::Up => &up,
            rub_sweep::Direction::Down => &down,
        };
        if let Ok(mut observer) = observer.lock() {
            observer.tell(time, spin);
        }
    };
    let done = py.detach(|| rubsim::transient::execute(&case, &output, &options, &report));
    for observer in [up, down] {
        if let Some(error) = observer.into_inner().ok().and_then(|mut o| o.error.take()) {
            return Err(error);
        }
    }
    let summary = done.map_err(|e| pipeline_error(py, e))?;
    finish(py, &summary, &output)
}

/// `rubsim merge` in-process: the shard files `inputs` of one map into `output`.
/// Returns the summary, the file tree and the warnings the CLI prints.
#[pyfunction]
#[pyo3(signature = (inputs, output, force, figures, command_line, allow_partial))]
fn merge<'py>(
    py: Python<'py>,
    inputs: Vec<PathBuf>,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
    allow_partial: bool,
) -> PyResult<(String, Bound<'py, PyDict>, Vec<String>)> {
    let options = rubsim::sweep::MergeOptions {
        run: options(force, figures, command_line),
        allow_partial,
    };
    let (summary, warnings) = py
        .detach(|| rubsim::sweep::merge_execute(&inputs, &output, &options))
        .map_err(|e| pipeline_error(py, e))?;
    let (json, tree) = finish(py, &summary, &output)?;
    Ok((json, tree, warnings))
}

/// `rubsim branches` in-process: the steady branches in spin (`spin_min_rad_per_s`,
/// `spin_max_rad_per_s` as `--spin-min-rad-per-s`, `--spin-max-rad-per-s`; `sweep` and
/// `allow_foreign_map` as `--sweep`, `--allow-foreign-map`). Returns the summary, the
/// file tree and the warnings the CLI prints.
#[pyfunction]
#[pyo3(signature = (text, origin, output, force, figures, command_line, spin_min_rad_per_s=None, spin_max_rad_per_s=None, sweep=None, allow_foreign_map=false))]
#[allow(clippy::too_many_arguments)]
fn branches<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    output: PathBuf,
    force: bool,
    figures: bool,
    command_line: String,
    spin_min_rad_per_s: Option<f64>,
    spin_max_rad_per_s: Option<f64>,
    sweep: Option<PathBuf>,
    allow_foreign_map: bool,
) -> PyResult<(String, Bound<'py, PyDict>, Vec<String>)> {
    let case = parse(py, text, origin)?;
    let options = rubsim::branches::BranchesOptions {
        run: options(force, figures, command_line),
        spin_min: spin_min_rad_per_s,
        spin_max: spin_max_rad_per_s,
        sweep,
        allow_foreign_map,
    };
    let traced = py
        .detach(|| rubsim::branches::execute_any(&case, &output, &options))
        .map_err(|e| pipeline_error(py, e))?;
    let (json, tree) = finish(py, &traced, &output)?;
    let warnings = match &traced {
        rubsim::branches::Traced::Circular(_, warnings) => {
            warnings.iter().map(|w| argument_wording(w)).collect()
        }
        rubsim::branches::Traced::Periodic(_) => Vec::new(),
    };
    Ok((json, tree, warnings))
}

/// `rubsim branches --param KEY` in-process: the branches continued in the config key
/// `key` over `[param_min, param_max]` at the fixed spin `spin_rad_per_s`. Writes no
/// file; returns the summary JSON `--json` prints.
#[pyfunction]
fn branches_parameter(
    py: Python<'_>,
    text: &str,
    origin: &str,
    key: String,
    param_min: f64,
    param_max: f64,
    spin_rad_per_s: f64,
) -> PyResult<String> {
    let case = parse(py, text, origin)?;
    let summary = py
        .detach(|| {
            rubsim::branches::execute_parameter_any(
                &case,
                &key,
                (param_min, param_max),
                spin_rad_per_s,
            )
        })
        .map_err(|e| pipeline_error(py, e))?;
    pending_signals(py)?;
    serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(format!("summary: {e}")))
}

/// A ROSS rotor file → `(config dict with the stator/contacts template left out, the
/// config text with it as comments, notes, the ROSS version)`, through the conversion of
/// `rubsim import-ross` (`rubsim::import_ross::import`: the same name rule, speed check
/// and validation of the imported rotor), writing nothing.
#[pyfunction]
#[pyo3(signature = (path, name=None, speed_rad_per_s=None))]
fn import_ross<'py>(
    py: Python<'py>,
    path: PathBuf,
    name: Option<String>,
    speed_rad_per_s: Option<f64>,
) -> PyResult<(Bound<'py, PyAny>, String, Vec<String>, String)> {
    let options = rubsim::import_ross::ImportRossOptions {
        name,
        speed: speed_rad_per_s,
    };
    let imported =
        rubsim::import_ross::import(&path, &options).map_err(|error| pipeline_error(py, error))?;
    let value: toml::Value = toml::from_str(&imported.config_text)
        .map_err(|e| PyRuntimeError::new_err(format!("imported config: {e}")))?;
    Ok((
        from_toml(py, &value)?,
        imported.config_text,
        imported.summary.notes,
        imported.summary.ross_version,
    ))
}

/// The module.
#[pymodule]
fn _rubsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The numpy array API is looked up once, now, while no signal can be pending: a
    // Ctrl-C during the first engine call must become KeyboardInterrupt, not a failed
    // import inside numpy.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "TESTED_ROSS_VERSIONS",
        rub_config::ross::TESTED_ROSS_VERSIONS.to_vec(),
    )?;
    m.add_function(wrap_pyfunction!(toml_from_dict, m)?)?;
    m.add_function(wrap_pyfunction!(check_config, m)?)?;
    m.add_function(wrap_pyfunction!(is_transient, m)?)?;
    m.add_function(wrap_pyfunction!(read_file, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(regions, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(transient, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(branches, m)?)?;
    m.add_function(wrap_pyfunction!(branches_parameter, m)?)?;
    m.add_function(wrap_pyfunction!(import_ross, m)?)?;
    Ok(())
}
