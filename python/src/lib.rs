//! `boomsim._boomsim`: the compiled half of the Python package `boomsim` (python/boomsim/).
//!
//! Over the library API, not the CLI: scenarios load with the library's loader (presets by
//! name, `--set` overrides), records are the library's own serialisation (`solve --json`'s
//! [`SolveOutput`], the column table of frames.csv), so the package and the CLI give the same
//! keys and the same bits. Long calls run without the GIL, report progress to a Python
//! callable and honour Ctrl-C. The Python half (`boomsim/__init__.py`) turns keyword arguments
//! into `--set` arguments and JSON text into dicts.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use boomsim::physics::dynamics::{time_domain, DynamicsMode};
use boomsim::physics::Pose;
use boomsim::report::drive::{self as drive_report, DriveOptions, DriveOutput, DriveRunError};
use boomsim::report::solve::{swing_limit, SolveOutput};
use boomsim::report::{ensure_finite, SolveRecord, TireRecord};
use boomsim::scenario::{self, blame, Scenario};
use numpy::ndarray::Array3;
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

mod table;

use table::{records_dict, Table};

pyo3::create_exception!(
    _boomsim,
    BoomsimError,
    PyException,
    "Any error of boomsim (a scenario that does not load, a pose the model refuses, ...)."
);
pyo3::create_exception!(
    _boomsim,
    ScenarioError,
    BoomsimError,
    "A scenario that does not load: the message names the file, the line and the field, which \
     are also the attributes `file`, `line`, `field` and `set_by` (the `set` entry that gave the \
     value); `issues` lists every field issue as dicts of those keys and `message`."
);
pyo3::create_exception!(
    _boomsim,
    SolveError,
    BoomsimError,
    "A pose (or load) the model refuses: the message names the scenario fields behind it, which \
     are also the attribute `fields`, a list of (path, value) pairs; `index` is the pose's row \
     in a `solve_many` call (None elsewhere)."
);

/// Any displayable error as a `BoomsimError`.
pub(crate) fn error_text(e: impl std::fmt::Display) -> PyErr {
    BoomsimError::new_err(e.to_string())
}

/// The error's chain of causes, as the CLI prints them (`a: b: c`).
fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
    }
    s
}

/// The 1-based line a TOML parser's message names (`... at line 3, column 7`).
fn line_in(message: &str) -> Option<usize> {
    let at = message.find("line ")?;
    let digits: String = message[at + 5..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// A loader error as a `ScenarioError` with its file, line, field and issues as attributes.
fn scenario_error(py: Python<'_>, source: &str, e: &scenario::ScenarioError) -> PyErr {
    use scenario::ScenarioError as E;
    let err = ScenarioError::new_err(format!("loading scenario `{source}`: {e}"));
    let mut file: Option<String> = None;
    let mut line: Option<usize> = None;
    let mut field: Option<String> = None;
    let mut set_by: Option<String> = None;
    let issues = PyList::empty(py);
    match e {
        E::NotFound { given, .. } => file = Some(given.clone()),
        E::Io { file: f, .. } | E::Refused { file: f, .. } => file = Some(f.clone()),
        E::Syntax { file: f, message } => {
            file = Some(f.clone());
            line = line_in(message);
        }
        E::Override(o) => {
            field = o.arg.split_once('=').map(|(k, _)| k.trim().to_string());
            set_by = Some(o.arg.clone());
        }
        E::Invalid {
            file: f,
            issues: list,
        } => {
            file = Some(f.clone());
            if let Some(first) = list.first() {
                field = Some(first.field.clone());
                line = first.line;
                set_by = first.set_by.clone();
            }
            for i in list {
                let d = PyDict::new(py);
                let _ = d.set_item("field", &i.field);
                let _ = d.set_item("line", i.line);
                let _ = d.set_item("set_by", &i.set_by);
                let _ = d.set_item("message", &i.message);
                let _ = issues.append(d);
            }
        }
    }
    let v = err.value(py);
    let _ = v.setattr("file", file);
    let _ = v.setattr("line", line);
    let _ = v.setattr("field", field);
    let _ = v.setattr("set_by", set_by);
    let _ = v.setattr("issues", issues);
    err
}

/// A physics refusal traced to its fields as a `SolveError`.
fn blamed_error(py: Python<'_>, b: &blame::Blamed, index: Option<usize>) -> PyErr {
    let err = SolveError::new_err(b.text.clone());
    let fields: Vec<(String, String)> = b
        .fields
        .iter()
        .map(|f| (f.path.clone(), f.value.clone()))
        .collect();
    let v = err.value(py);
    let _ = v.setattr("fields", fields);
    let _ = v.setattr("index", index);
    err
}

/// A plain refusal as a `SolveError` without fields.
fn solve_error(py: Python<'_>, text: String, index: Option<usize>) -> PyErr {
    let err = SolveError::new_err(text);
    let v = err.value(py);
    let _ = v.setattr("fields", Vec::<(String, String)>::new());
    let _ = v.setattr("index", index);
    err
}

/// Runs `f` on a thread of its own while this thread waits without the GIL, every 100 ms
/// checking for Ctrl-C (a `KeyboardInterrupt` returns at once; the work already started runs
/// to its end in the background and its result is dropped) and, when `progress` is given,
/// calling it with `(done, total)` from `counter` whenever they change.
fn run_interruptible<T: Send + 'static>(
    py: Python<'_>,
    progress: Option<&Py<PyAny>>,
    counter: Arc<[AtomicU64; 2]>,
    f: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("boomsim-worker".into())
        .spawn(move || {
            let _ = tx.send(f());
        })
        .map_err(error_text)?;
    let mut rx = rx;
    let mut shown = (u64::MAX, u64::MAX);
    loop {
        let (got, back) = py.detach(move || {
            let r = rx.recv_timeout(Duration::from_millis(100));
            (r, rx)
        });
        rx = back;
        let now = (
            counter[0].load(Ordering::Relaxed),
            counter[1].load(Ordering::Relaxed),
        );
        if let Some(cb) = progress {
            if now != shown && now.1 > 0 {
                cb.call1(py, now)?;
                shown = now;
            }
        }
        match got {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(BoomsimError::new_err(
                    "the worker thread stopped without a result (a bug: please report it)",
                ))
            }
        }
    }
}

/// How a render failed, for the exception it raises.
enum RenderFailure {
    /// The frame range or the animation's length (a `ValueError`).
    Argument,
    /// A frame's solve, the route or the simulation (`SolveError`).
    Solve,
    /// The renderer or the output files (`BoomsimError`).
    Other,
}

/// A part of a `solve_many` call: its rows, and each row's refusal (`None`: solved).
type Part = (Table, Vec<Option<String>>);

/// A loaded, validated scenario (`boomsim.load`).
#[pyclass(frozen, module = "boomsim._boomsim", name = "Scenario")]
struct PyScenario {
    sc: Arc<Scenario>,
    /// The source as given (a path or a preset name).
    source: String,
    /// The scenario's text, as read once.
    text: String,
    /// The `--set` arguments it was loaded with.
    sets: Vec<String>,
}

impl PyScenario {
    /// The same source with more `--set` arguments (after these, so they win), validated anew.
    fn with_sets(&self, py: Python<'_>, extra: &[String]) -> PyResult<Arc<Scenario>> {
        if extra.is_empty() {
            return Ok(self.sc.clone());
        }
        let all = self.all_sets(extra);
        scenario::from_text(&self.sc.origin, &self.text, &all)
            .map(Arc::new)
            .map_err(|e| scenario_error(py, &self.source, &e))
    }

    fn all_sets(&self, extra: &[String]) -> Vec<String> {
        self.sets.iter().chain(extra).cloned().collect()
    }
}

#[pymethods]
impl PyScenario {
    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.sc.name
    }

    /// The file path, or `preset:NAME`.
    #[getter]
    fn origin(&self) -> &str {
        &self.sc.origin
    }

    /// The `--set` arguments the scenario was loaded with, as `key=value` strings.
    #[getter]
    fn sets(&self) -> Vec<String> {
        self.sets.clone()
    }

    /// Legal but unusual values, each naming the place, the field and the usual range (the
    /// CLI prints them as warnings on stderr).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.sc.warnings.clone()
    }

    /// The load model, `dynamics.mode`: `static`, `quasi-static` or `time-domain`.
    #[getter]
    fn dynamics(&self) -> &'static str {
        self.sc.machine.options.dynamics.name()
    }

    /// The tires' names under `[tires]`.
    #[getter]
    fn tires(&self) -> Vec<String> {
        self.sc
            .machine
            .tires
            .iter()
            .map(|t| t.name.clone())
            .collect()
    }

    /// Whether the scenario has a `[route]` (for `drive` and `solve(at_m=...)`).
    #[getter]
    fn has_route(&self) -> bool {
        self.sc.route.is_some()
    }

    /// The `[pose]` as written (deg, m), overrides applied.
    #[getter]
    fn pose(&self) -> Vec<(&'static str, f64)> {
        let p = &self.sc.spec.pose;
        vec![
            ("theta1_deg", p.theta1_deg),
            ("theta2_deg", p.theta2_deg),
            ("theta3_deg", p.theta3_deg),
            ("theta4_deg", p.theta4_deg),
            ("ext_m", p.ext_m),
        ]
    }

    /// The resolved scenario as TOML (overrides applied).
    fn resolved_toml(&self) -> String {
        self.sc.resolved_toml()
    }

    fn __repr__(&self) -> String {
        format!(
            "<boomsim.Scenario {} ({}){}>",
            self.sc.name,
            self.sc.origin,
            if self.sets.is_empty() {
                String::new()
            } else {
                format!(" set {:?}", self.sets)
            }
        )
    }

    /// `solve --json`'s record as JSON text; `extra` are more `--set` arguments (the pose).
    #[pyo3(signature = (extra, at_s=None, at_m=None, step_m=drive_report::DEFAULT_STEP_M))]
    fn _solve_json(
        &self,
        py: Python<'_>,
        extra: Vec<String>,
        at_s: Option<f64>,
        at_m: Option<f64>,
        step_m: f64,
    ) -> PyResult<String> {
        let sc = self.with_sets(py, &extra)?;
        let overrides = self.all_sets(&extra);
        if let Some(at_m) = at_m {
            if at_s.is_some() {
                return Err(PyValueError::new_err("give at_m or at_s, not both"));
            }
            let o = DriveOptions::every_step(step_m);
            let sc2 = sc.clone();
            let rec = py
                .detach(move || drive_report::solve_at_with(&sc2, &o, at_m))
                .map_err(|e| {
                    solve_error(
                        py,
                        format!("solving {} on its route: {}", sc.name, chain(&e)),
                        None,
                    )
                })?;
            ensure_finite(&rec).map_err(error_text)?;
            return serde_json::to_string(&rec).map_err(error_text);
        }
        let time_domain = sc.machine.options.dynamics == DynamicsMode::TimeDomain;
        let origin = sc.origin.clone();
        let result = match at_s {
            None if time_domain => {
                return Err(PyValueError::new_err(format!(
                    "{origin}: field `dynamics.mode` = \"time-domain\" integrates the animation in time: give at_s=T for the simulated instant at T, or call simulate() for the whole history"
                )))
            }
            Some(t_s) if time_domain => {
                let end_s = sc.animation.duration_s() + sc.after_s;
                if !(t_s.is_finite() && (0.0..=end_s).contains(&t_s)) {
                    return Err(PyValueError::new_err(format!(
                        "at_s={t_s}: give a time from 0 to the animation's end plus dynamics.after_s, {end_s} s ({origin})"
                    )));
                }
                let sc2 = sc.clone();
                py.detach(move || {
                    let state_at = |t: f64| sc2.animation.state_at(t);
                    let sim = time_domain::simulate(
                        &sc2.machine,
                        &state_at,
                        t_s,
                        &sc2.time_domain,
                        &mut |_| {},
                    )
                    .map_err(|e| format!("{}: {e}", sc2.origin))?;
                    time_domain::pose_result(&sc2.machine, &sim, sim.at(t_s))
                        .map_err(|e| format!("{}: {e}", sc2.origin))
                })
                .map_err(|t| solve_error(py, t, None))?
            }
            None => blame::solve_pose(&sc, &overrides).map_err(|b| blamed_error(py, &b, None))?,
            Some(t_s) => {
                let end_s = sc.animation.duration_s();
                if !(t_s.is_finite() && (0.0..=end_s).contains(&t_s)) {
                    return Err(PyValueError::new_err(format!(
                        "at_s={t_s}: give a time from 0 to the animation's end, {end_s} s ({origin})"
                    )));
                }
                if sc.route.is_some() {
                    return Err(PyValueError::new_err(format!(
                        "at_s on {origin}: the scenario drives a route; solve a place on it with at_m"
                    )));
                }
                blame::solve_state(&sc, &sc.animation.state_at(t_s), &overrides)
                    .map_err(|b| blamed_error(py, &b, None))?
            }
        };
        let swing = swing_limit(&sc, &result).map_err(|e| {
            solve_error(
                py,
                format!("the largest safe swing rate of {}: {e}", sc.name),
                None,
            )
        })?;
        let out = SolveOutput::new(&result, &swing);
        ensure_finite(&out).map_err(error_text)?;
        serde_json::to_string(&out).map_err(error_text)
    }

    /// Solves the poses `poses` (an (N, 5) float64 array: theta1..theta4 in degrees, ext in m)
    /// into the columns of frames.csv; `mask`: a refused pose gives an empty row (`ok` False,
    /// `error` its reason) instead of raising.
    #[pyo3(signature = (poses, mask=false, progress=None, chunk=16384))]
    fn _solve_many<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        mask: bool,
        progress: Option<Py<PyAny>>,
        chunk: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sc = &*self.sc;
        if sc.machine.options.dynamics == DynamicsMode::TimeDomain {
            return Err(PyValueError::new_err(format!(
                "{}: field `dynamics.mode` = \"time-domain\": solve_many solves poses at rest; load the scenario with set={{'dynamics.mode': 'static'}} or call simulate()",
                sc.origin
            )));
        }
        let a = poses.as_array();
        if a.ncols() != 5 {
            return Err(PyValueError::new_err(format!(
                "poses must have 5 columns (theta1_deg, theta2_deg, theta3_deg, theta4_deg, ext_m), not {}",
                a.ncols()
            )));
        }
        let rows: Vec<Pose> = a
            .rows()
            .into_iter()
            .map(|r| Pose {
                theta1_rad: r[0].to_radians(),
                theta2_rad: r[1].to_radians(),
                theta3_rad: r[2].to_radians(),
                theta4_rad: r[3].to_radians(),
                ext_m: r[4],
            })
            .collect();
        let total = rows.len();
        let chunk = chunk.max(1);
        let mut table = Table::default();
        let mut ok: Vec<bool> = Vec::with_capacity(if mask { total } else { 0 });
        let mut errors: Vec<Option<String>> = Vec::new();
        let mut done = 0usize;
        for (k, part) in rows.chunks(chunk).enumerate() {
            let base = k * chunk;
            let solved: Result<Vec<Part>, (usize, String)> = py.detach(|| {
                part.par_chunks(256)
                    .enumerate()
                    .map(|(j, small)| {
                        let mut t = Table::default();
                        let mut errs = Vec::with_capacity(small.len());
                        for (i, p) in small.iter().enumerate() {
                            let index = base + j * 256 + i;
                            let pushed = boomsim::physics::solve_pose(&sc.machine, p)
                                .map_err(|e| e.to_string())
                                .and_then(|r| t.push_record(&SolveRecord::from(&r)));
                            match pushed {
                                Ok(()) => errs.push(None),
                                Err(e) if mask => {
                                    t.push_empty();
                                    errs.push(Some(e));
                                }
                                Err(e) => return Err((index, e)),
                            }
                        }
                        Ok((t, errs))
                    })
                    .collect()
            });
            let solved = solved.map_err(|(i, e)| {
                let p = a.row(i);
                solve_error(
                    py,
                    format!(
                        "{}: pose {i} (theta1 {} deg, theta2 {} deg, theta3 {} deg, theta4 {} deg, ext {} m): {e}",
                        sc.origin, p[0], p[1], p[2], p[3], p[4]
                    ),
                    Some(i),
                )
            })?;
            for (t, errs) in solved {
                table.append(t).map_err(error_text)?;
                if mask {
                    ok.extend(errs.iter().map(Option::is_none));
                    errors.extend(errs);
                }
            }
            done += part.len();
            py.check_signals()?;
            if let Some(cb) = &progress {
                cb.call1(py, (done, total))?;
            }
        }
        let d = table.into_dict(py)?;
        if mask {
            d.set_item("ok", PyArray1::from_vec(py, ok))?;
            let errs: Vec<Py<PyAny>> = errors
                .into_iter()
                .map(|e| {
                    pyo3::types::PyString::new(py, &e.unwrap_or_default())
                        .into_any()
                        .unbind()
                })
                .collect();
            d.set_item("error", PyArray1::from_vec(py, errs))?;
        }
        Ok(d)
    }

    /// `tire --csv`'s columns for the tire `tire` at the loads `loads_n` (N).
    fn _tire<'py>(
        &self,
        py: Python<'py>,
        tire: &str,
        loads_n: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sc = &*self.sc;
        let m = &sc.machine;
        let Some(t) = m.tires.iter().find(|t| t.name == tire) else {
            return Err(PyValueError::new_err(format!(
                "tire={tire:?}: no such tire; the scenario defines: {}",
                m.tires
                    .iter()
                    .map(|t| t.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        let loads = loads_n.as_array();
        let mut rows = Vec::with_capacity(loads.len());
        for &w in loads.iter() {
            if !(w > 0.0 && w.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "loads_n: every load must be a finite number > 0 N (got {w})"
                )));
            }
            let state =
                blame::solve_tire(sc, &self.sets, t, w).map_err(|b| blamed_error(py, &b, None))?;
            rows.push(TireRecord::from_tire(&t.name, &state));
        }
        records_dict(py, &rows)
    }

    /// The sweep over the scenario's pose space: the summary (JSON text), the heat maps and
    /// the Pareto front's columns.
    #[pyo3(signature = (step_deg, ext_step_m, max_poses, isa=None))]
    fn _sweep<'py>(
        &self,
        py: Python<'py>,
        step_deg: f64,
        ext_step_m: f64,
        max_poses: f64,
        isa: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use boomsim::sweep::grid::{GridSpec, PoseGrid, Shard};
        use boomsim::sweep::report::{front_rows, maps, summary, ShardFile};
        use boomsim::sweep::run::SweepOptions;
        use boomsim::sweep::simd::Isa;
        let sc = self.sc.clone();
        let grid = GridSpec {
            step_deg,
            ext_step_m,
        };
        let total =
            PoseGrid::count(&sc.machine, grid).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if total.is_nan() || total > max_poses {
            return Err(PyValueError::new_err(format!(
                "the grid would hold {total:e} poses, above the limit of {max_poses:e} poses per run; use larger steps (step_deg, ext_step_m), or raise max_poses"
            )));
        }
        let isa = match isa {
            None => Isa::detect(),
            Some(s) => <Isa as std::str::FromStr>::from_str(s)
                .map_err(|e| PyValueError::new_err(format!("isa={s:?}: {e}")))?,
        };
        let opts = SweepOptions {
            grid,
            shard: Shard::WHOLE,
            progress: false,
            isa,
            ..Default::default()
        };
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
        let file = run_interruptible(py, None, counter, move || {
            let out = boomsim::sweep::run::sweep(&sc.machine, &sc.pose, opts)
                .map_err(|e| format!("sweeping {}: {}", sc.name, chain(&e)))?;
            let toml = sc.resolved_toml();
            Ok::<_, String>(ShardFile::new(
                out,
                &sc.name,
                &sc.origin,
                &toml,
                Shard::WHOLE,
            ))
        })?
        .map_err(error_text)?;
        let s = summary(&file, Vec::new());
        ensure_finite(&s).map_err(error_text)?;
        let d = PyDict::new(py);
        d.set_item("summary", serde_json::to_string(&s).map_err(error_text)?)?;
        let list = PyList::empty(py);
        for m in maps(&file) {
            let md = PyDict::new(py);
            md.set_item("file", m.file)?;
            md.set_item("title", &m.title)?;
            md.set_item("x_label", &m.x_label)?;
            md.set_item("y_label", &m.y_label)?;
            md.set_item("unit", m.unit)?;
            let (nx, ny) = (m.xs.len(), m.ys.len());
            md.set_item("x", PyArray1::from_vec(py, m.xs))?;
            md.set_item("y", PyArray1::from_vec(py, m.ys))?;
            let cells: Vec<f64> = m.cells.iter().map(|c| c.unwrap_or(f64::NAN)).collect();
            let values = PyArray1::from_vec(py, cells);
            md.set_item("values", values.reshape([ny, nx])?)?;
            list.append(md)?;
        }
        d.set_item("maps", list)?;
        d.set_item("front", records_dict(py, &front_rows(&file))?)?;
        Ok(d)
    }

    /// The drive along the scenario's route: the summary (JSON text), route.csv's columns and
    /// the events (JSON text).
    #[pyo3(signature = (step_m, record_every_m, max_steps=None, progress=None))]
    fn _drive<'py>(
        &self,
        py: Python<'py>,
        step_m: f64,
        record_every_m: f64,
        max_steps: Option<usize>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sc = self.sc.clone();
        let mut o = DriveOptions {
            step_m,
            record_every_m,
            ..DriveOptions::default()
        };
        if let Some(n) = max_steps {
            o.max_steps = n;
        }
        let length_m = drive_report::route_of(&sc)
            .map(|r| r.length_m())
            .map_err(|e| PyValueError::new_err(chain(&e)))?;
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new((length_m * 1e3) as u64)]);
        let c2 = counter.clone();
        /// The drive stopped by the model, or by a record the table refused.
        enum Stop {
            Run(DriveRunError),
            Table(String),
        }
        impl From<DriveRunError> for Stop {
            fn from(e: DriveRunError) -> Self {
                Stop::Run(e)
            }
        }
        let done = run_interruptible(py, progress.as_ref(), counter, move || {
            let mut ruts = o.virgin_ground()?;
            let mut table = Table::default();
            let mut events = Vec::new();
            let summary = drive_report::drive_scenario(&sc, &o, &mut ruts, |out| {
                match out {
                    DriveOutput::Row(r) => {
                        c2[0].store((r.route_distance_m * 1e3) as u64, Ordering::Relaxed);
                        table.push_record(&r.csv_row()).map_err(Stop::Table)?;
                    }
                    DriveOutput::Event(e) => events.push(e.clone()),
                }
                Ok::<(), Stop>(())
            })?;
            Ok::<_, Stop>((table, events, summary))
        })?;
        let (table, events, summary) = done.map_err(|e| match e {
            Stop::Run(e) => {
                solve_error(py, format!("driving {}: {}", self.sc.name, chain(&e)), None)
            }
            Stop::Table(t) => error_text(t),
        })?;
        ensure_finite(&summary).map_err(error_text)?;
        let d = PyDict::new(py);
        d.set_item(
            "summary",
            serde_json::to_string(&summary).map_err(error_text)?,
        )?;
        d.set_item("records", table.into_dict(py)?)?;
        d.set_item(
            "events",
            serde_json::to_string(&events).map_err(error_text)?,
        )?;
        Ok(d)
    }

    /// The Monte-Carlo study over the soil's scatter: the summary without its per-pose rows
    /// (JSON text) and the per-pose rows' columns.
    #[pyo3(signature = (over, samples=None, seed=None, step_deg=None, ext_step_m=None, max_poses=None, stage_m=1.0, max_pose_samples=None, half_width=0.01, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn _uncertainty<'py>(
        &self,
        py: Python<'py>,
        over: &str,
        samples: Option<u64>,
        seed: Option<u64>,
        step_deg: Option<f64>,
        ext_step_m: Option<f64>,
        max_poses: Option<u64>,
        stage_m: f64,
        max_pose_samples: Option<u64>,
        half_width: f64,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use boomsim::uncertainty::files::{run_state, RunOptions};
        use boomsim::uncertainty::report::summarise;
        use boomsim::uncertainty::Over;
        let over = match over {
            "fig4" => Over::Fig4,
            "pose-grid" | "pose_grid" => Over::PoseGrid,
            "route" => Over::Route,
            o => {
                return Err(PyValueError::new_err(format!(
                    "over={o:?}: give \"fig4\", \"pose-grid\" or \"route\""
                )))
            }
        };
        if !(half_width > 0.0 && half_width < 0.5) {
            return Err(PyValueError::new_err(format!(
                "half_width={half_width} must be in (0, 0.5)"
            )));
        }
        let d0 = RunOptions::default();
        let o = RunOptions {
            over,
            samples,
            seed,
            step_deg: step_deg.unwrap_or(d0.step_deg),
            ext_step_m: ext_step_m.unwrap_or(d0.ext_step_m),
            max_poses: max_poses.unwrap_or(d0.max_poses),
            stage_m,
            max_pose_samples,
            shard: (0, 1),
            half_width,
        };
        let sc = self.sc.clone();
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
        let c2 = counter.clone();
        let state = run_interruptible(py, progress.as_ref(), counter, move || {
            let p = move |done: u64, total: u64| {
                c2[1].store(total, Ordering::Relaxed);
                c2[0].store(done, Ordering::Relaxed);
            };
            run_state(&sc, &o, &p).map_err(|e| chain(&e))
        })?
        .map_err(|t| solve_error(py, format!("uncertainty of {}: {t}", self.sc.name), None))?;
        let s = summarise(&state, half_width);
        ensure_finite(&s).map_err(error_text)?;
        let mut v = serde_json::to_value(&s).map_err(error_text)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("poses");
        }
        let d = PyDict::new(py);
        d.set_item("summary", serde_json::to_string(&v).map_err(error_text)?)?;
        d.set_item("poses", records_dict(py, &s.poses)?)?;
        Ok(d)
    }

    /// The time-domain simulation (`boomsim simulate`, nothing written): the summary (JSON
    /// text, `simulate --json`'s), motion.csv's columns and the events (JSON text, as
    /// events.json's `events`). A scenario in another mode is simulated as if it said
    /// `dynamics.mode = "time-domain"`, as the CLI does.
    #[pyo3(signature = (stop_swing_at_s=None, every_s=boomsim::output::motion::DEFAULT_EVERY_S, progress=None))]
    fn _simulate<'py>(
        &self,
        py: Python<'py>,
        stop_swing_at_s: Option<f64>,
        every_s: f64,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use boomsim::output::motion::{self, MotionRecord, SimulateSummary};
        let stride = motion::stride_of(every_s)
            .map_err(|e| PyValueError::new_err(format!("every_s: {e}")))?;
        let sc = if self.sc.machine.options.dynamics == DynamicsMode::TimeDomain {
            self.sc.clone()
        } else {
            self.with_sets(
                py,
                &[format!("dynamics.mode={}", DynamicsMode::TimeDomain.name())],
            )?
        };
        let (stop, field) = match stop_swing_at_s {
            Some(t) => (Some(t), "stop_swing_at_s"),
            None => (sc.stop_swing_at_s, "dynamics.stop_swing_at_s"),
        };
        if let Some(t) = stop {
            motion::check_stop(&sc, t, field)
                .map_err(|e| PyValueError::new_err(format!("{}: {e}", sc.origin)))?;
        }
        let total_ms = (motion::run_duration_s(&sc) * 1e3).round() as u64;
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(total_ms)]);
        let c2 = counter.clone();
        let sc2 = sc.clone();
        let sim = run_interruptible(py, progress.as_ref(), counter, move || {
            motion::simulate_scenario(&sc2, stop, &mut |t| {
                c2[0].store((t * 1e3) as u64, Ordering::Relaxed)
            })
            .map_err(|e| chain(&e))
        })?
        .map_err(|t| solve_error(py, t, None))?;
        let rows = motion::row_samples(&sim, stride);
        let mut table = Table::default();
        for (frame, &i) in rows.iter().enumerate() {
            let rec = MotionRecord::of(frame, &sim, &sim.samples[i]);
            ensure_finite(&rec).map_err(|e| error_text(format!("motion row {frame}: {e}")))?;
            table.push_record(&rec).map_err(error_text)?;
        }
        let every_s = stride as f64 * boomsim::physics::dynamics::rigid::STEP_S;
        let summary = SimulateSummary::of(&sc, &sim, stop, every_s, rows.len());
        ensure_finite(&summary).map_err(error_text)?;
        let events = motion::event_records(&sim, &rows);
        let d = PyDict::new(py);
        d.set_item(
            "summary",
            serde_json::to_string(&summary).map_err(error_text)?,
        )?;
        d.set_item("records", table.into_dict(py)?)?;
        d.set_item(
            "events",
            serde_json::to_string(&events).map_err(error_text)?,
        )?;
        Ok(d)
    }

    /// The boom-morphing plan along the route (`boomsim plan`, nothing written): plan.json's
    /// text and the planned scenario's TOML text. `None` takes the scenario's `[plan]`
    /// settings (else the CLI's defaults).
    #[pyo3(signature = (goal, weight_margin_n=1000.0, stage_m=None, min_margin_m=None, margins=None, min_longitudinal_margin=None, refine=10, max_tip_height_m=None, bucket_inside_outline=false, lattice=None, max_stage_poses=boomsim::plan::DEFAULT_MAX_STAGE_POSES))]
    #[allow(clippy::too_many_arguments)]
    fn _plan(
        &self,
        py: Python<'_>,
        goal: &str,
        weight_margin_n: f64,
        stage_m: Option<f64>,
        min_margin_m: Option<f64>,
        margins: Option<&str>,
        min_longitudinal_margin: Option<f64>,
        refine: usize,
        max_tip_height_m: Option<f64>,
        bucket_inside_outline: bool,
        lattice: Option<String>,
        max_stage_poses: u64,
    ) -> PyResult<(String, String)> {
        use boomsim::plan::fast::{Constraints, Envelope, Margins};
        use boomsim::plan::{files, Goal, PlanOptions};
        let goal = match goal {
            "min-energy" | "min_energy" => Goal::MinEnergy,
            "max-margin" | "max_margin" => Goal::MaxMargin,
            "weighted" => Goal::Weighted,
            g => {
                return Err(PyValueError::new_err(format!(
                    "goal={g:?}: give \"min-energy\", \"max-margin\" or \"weighted\""
                )))
            }
        };
        let margins = match margins {
            None => Margins::default(),
            Some(m) => Margins::parse(m)
                .map_err(|e| PyValueError::new_err(format!("margins={m:?}: {e}")))?,
        };
        let sc = self.sc.clone();
        boomsim::plan::check_plannable(&sc).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let settings = boomsim::scenario::plan::settings(&sc);
        let opts = PlanOptions {
            goal,
            weight_margin_n,
            stage_m: stage_m.unwrap_or(settings.stage_m),
            constraints: Constraints {
                min_margin_m: min_margin_m.unwrap_or(settings.min_margin_m),
                min_longitudinal_margin,
                envelope: Envelope {
                    max_tip_height_m,
                    bucket_inside_outline,
                },
            },
            lattice: lattice.unwrap_or(settings.lattice.clone()),
            rates: settings.rates,
            margins,
            refine_sweeps: refine,
            max_stage_poses,
            progress: false,
        };
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
        run_interruptible(py, None, counter, move || {
            let plan = boomsim::plan::plan_scenario(&sc, &opts)
                .map_err(|e| format!("planning the route of {}: {}", sc.name, chain(&e)))?;
            let json = files::plan_json(&plan).map_err(|e| chain(&e))?;
            let toml = files::planned_scenario_toml(&sc, &plan).map_err(|e| chain(&e))?;
            Ok::<_, String>((json, toml))
        })?
        .map_err(|t| solve_error(py, t, None))
    }

    /// The whole render job, as `boomsim render` runs it (the library's
    /// `output::job::render_scenario`): PNG frames, `frames.csv`, `frames.json`, `events.json`,
    /// `run.json` and, with `video`, `video.mp4` into `out`, for the scenario with `extra`
    /// `--set` arguments applied. Returns run.json's text and the paths of the PNG frames of
    /// the range.
    #[pyo3(signature = (out, extra, frames=None, video=true, cpu=false, max_frames=boomsim::output::job::DEFAULT_MAX_FRAMES, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn _render(
        &self,
        py: Python<'_>,
        out: std::path::PathBuf,
        extra: Vec<String>,
        frames: Option<(usize, Option<usize>)>,
        video: bool,
        cpu: bool,
        max_frames: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<(String, Vec<String>)> {
        use boomsim::output::job::{self, JobError, JobOptions, Progress};
        use boomsim::render::AdapterChoice;
        let sc = self.with_sets(py, &extra)?;
        let adapter = AdapterChoice::cpu_if(cpu);
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
        let c2 = counter.clone();
        let dir = out.clone();
        let done = run_interruptible(py, progress.as_ref(), counter, move || {
            let report = move |done: usize, total: usize| {
                c2[1].store(total as u64, Ordering::Relaxed);
                c2[0].store(done as u64, Ordering::Relaxed);
            };
            let opts = JobOptions {
                out_dir: dir.clone(),
                frames,
                adapter,
                video,
                max_frames,
                progress: Progress::Callback(&report),
            };
            let context = |e: &JobError| {
                format!(
                    "rendering `{}` into {}: {}",
                    sc.name,
                    dir.display(),
                    chain(e)
                )
            };
            match job::render_scenario(&sc, &opts) {
                Ok(rec) => Ok(rec),
                // The caller's arguments or the scenario's length: a ValueError.
                Err(e @ (JobError::FrameRange { .. } | JobError::TooManyFrames { .. })) => {
                    Err((RenderFailure::Argument, context(&e)))
                }
                Err(
                    e @ (JobError::Solve { .. }
                    | JobError::Drive { .. }
                    | JobError::Route(_)
                    | JobError::Simulation(_)
                    | JobError::Simulated { .. }),
                ) => Err((RenderFailure::Solve, context(&e))),
                Err(e) => Err((RenderFailure::Other, context(&e))),
            }
        })?;
        let rec = done.map_err(|(kind, text)| match kind {
            RenderFailure::Argument => PyValueError::new_err(text),
            RenderFailure::Solve => solve_error(py, text, None),
            RenderFailure::Other => error_text(text),
        })?;
        let frames_dir = out.join("frames");
        let pngs = (rec.frames_first..rec.frames_end)
            .map(|i| {
                boomsim::output::png::frame_path(&frames_dir, i)
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        Ok((serde_json::to_string(&rec).map_err(error_text)?, pngs))
    }

    /// One frame of the scenario (its pose with `extra` `--set` arguments applied) as an
    /// (H, W, 4) uint8 RGBA array.
    #[pyo3(signature = (extra, width_px=None, height_px=None, cpu=false))]
    fn _render_still<'py>(
        &self,
        py: Python<'py>,
        extra: Vec<String>,
        width_px: Option<u32>,
        height_px: Option<u32>,
        cpu: bool,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        use boomsim::output::still::{render_still_with, still_renderer_options};
        use boomsim::render::{AdapterChoice, Renderer};
        let sc = self.with_sets(py, &extra)?;
        let adapter = AdapterChoice::cpu_if(cpu);
        let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
        let img = run_interruptible(py, None, counter, move || {
            let mut o = still_renderer_options(&sc, adapter);
            if let Some(w) = width_px {
                o.width_px = w;
            }
            if let Some(h) = height_px {
                o.height_px = h;
            }
            let mut r = Renderer::new(o).map_err(|e| chain(&e))?;
            let camera = *sc.render.camera();
            render_still_with(&mut r, &sc, &sc.pose, &camera).map_err(|e| chain(&e))
        })?
        .map_err(error_text)?;
        let (w, h) = (img.width() as usize, img.height() as usize);
        let a = Array3::from_shape_vec((h, w, 4), img.into_raw()).map_err(error_text)?;
        Ok(PyArray3::from_owned_array(py, a))
    }
}

/// Loads and validates a scenario: a TOML file, or a preset by name, with `--set` arguments
/// (`key.path=value` strings; `boomsim.load` builds them from its `set` dict).
#[pyfunction]
#[pyo3(signature = (source, sets=Vec::new()))]
fn _load(py: Python<'_>, source: &str, sets: Vec<String>) -> PyResult<PyScenario> {
    let (origin, text) =
        scenario::read_source(source).map_err(|e| scenario_error(py, source, &e))?;
    let sc =
        scenario::from_text(&origin, &text, &sets).map_err(|e| scenario_error(py, source, &e))?;
    Ok(PyScenario {
        sc: Arc::new(sc),
        source: source.to_string(),
        text,
        sets,
    })
}

/// The calibration (`boomsim calibrate`, nothing written): `calibration.json`'s text and the
/// `soil.toml` text. `scenario`: whose tires made the field observations
/// (needed with `field`).
#[pyfunction]
#[pyo3(signature = (plates, shear=None, field=None, scenario=None, soil_name=None, preset=None, residuals="pressure", field_samples=10_000, seed=1))]
#[allow(clippy::too_many_arguments)]
fn _calibrate(
    py: Python<'_>,
    plates: std::path::PathBuf,
    shear: Option<std::path::PathBuf>,
    field: Option<std::path::PathBuf>,
    scenario: Option<PyRef<'_, PyScenario>>,
    soil_name: Option<String>,
    preset: Option<String>,
    residuals: &str,
    field_samples: u64,
    seed: u64,
) -> PyResult<(String, String)> {
    use boomsim::calibrate::field::ChainSettings;
    use boomsim::calibrate::run::{calibrate, read_source, Request};
    use boomsim::calibrate::ResidualKind;
    if field_samples > 10_000_000 {
        return Err(PyValueError::new_err(format!(
            "field_samples={field_samples} must be at most 1e7"
        )));
    }
    if let Some(p) = &preset {
        if boomsim::scenario::soils::preset(p).is_none() {
            return Err(PyValueError::new_err(format!(
                "preset={p:?} is not a soil preset; allowed: {}",
                boomsim::scenario::soils::names().join(", ")
            )));
        }
    }
    let residuals = match residuals {
        "pressure" => ResidualKind::PressureKpa,
        "log" => ResidualKind::LogPressure,
        r => {
            return Err(PyValueError::new_err(format!(
                "residuals={r:?}: give \"pressure\" or \"log\""
            )))
        }
    };
    let machine = match (&field, &scenario) {
        (Some(_), None) => {
            return Err(PyValueError::new_err(
                "field= needs scenario= (the scenario whose tires made the field observations)",
            ))
        }
        (_, Some(s)) => Some(s.sc.clone()),
        (None, None) => None,
    };
    let name = soil_name.unwrap_or_else(|| {
        plates
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "calibrated".into())
    });
    let counter = Arc::new([AtomicU64::new(0), AtomicU64::new(0)]);
    run_interruptible(py, None, counter, move || {
        let field = field.as_deref().map(read_source).transpose()?;
        let req = Request {
            plates: read_source(&plates)?,
            shear: shear.as_deref().map(read_source).transpose()?,
            field: field.zip(machine.as_ref().map(|s| &s.machine)),
            soil_name: name,
            residuals,
            preset,
            chain: ChainSettings {
                samples: field_samples as usize,
                seed,
                ..ChainSettings::default()
            },
        };
        let cal = calibrate(&req)?;
        Ok::<_, boomsim::calibrate::CalibrateError>((cal.json(), cal.soil_toml()))
    })?
    .map_err(|e| error_text(chain(&e)))
}

/// The preset scenarios' names.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    scenario::PRESETS.iter().map(|p| p.0).collect()
}

/// The instruction sets this CPU runs the sweep kernel on (`portable`, `avx2`, `avx512`), and
/// the one `sweep` picks by default, last.
#[pyfunction]
fn isa() -> (Vec<&'static str>, &'static str) {
    use boomsim::sweep::simd::Isa;
    (
        Isa::available().into_iter().map(Isa::name).collect(),
        Isa::detect().name(),
    )
}

#[pymodule]
fn _boomsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("BoomsimError", py.get_type::<BoomsimError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(_load, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(_calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(isa, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
