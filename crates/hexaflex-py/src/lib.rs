//! `hexaflex._hexaflex`: the Python binding of the hexaflex library (PyO3), imported by the
//! package `hexaflex` (`python/hexaflex/__init__.py`).
//!
//! The binding holds no physics: every number comes from a library function the `hexaflex`
//! command calls too ([`hexaflex::load`] for loading, [`hexaflex::summary`] for the JSON
//! objects, [`hexaflex::state_space`], [`hexaflex::freqresp`], [`hexaflex::uncertainty`], ...).
//! It converts: matrices to NumPy arrays (SI units, DOF order `x, y, z, rx, ry, rz`), the
//! commands' JSON objects to dicts (through `json.loads` of the same serialisation, so a dict
//! equals the command's `--json` output), errors to `hexaflex.ModelError` (a `ValueError`)
//! with the command's message.
//!
//! Long calls run on a worker thread with the GIL released; the calling thread waits for it,
//! checking for Ctrl-C ([`interruptible`]) every 50 ms. On an interrupt it asks the library to
//! stop ([`hexaflex::cancel::request`]: the integrators, the Monte Carlo and the sweep poll
//! it), waits for the computation to stop, withdraws the request and raises
//! `KeyboardInterrupt`.

use std::path::PathBuf;
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

use hexaflex::dof::LOAD_NAMES;
use hexaflex::freqresp::{FrequencyResponse, transfer_dofs};
use hexaflex::input::keys;
use hexaflex::load::Loaded;
use hexaflex::math::Vec3;
use hexaflex::pose::PoseAnalysis;
use hexaflex::requirements::RequirementsReport;
use hexaflex::sensitivity::Sensitivities;
use hexaflex::state_space::{Realization, StateSpace as RustStateSpace};
use hexaflex::summary::SummaryError;
use hexaflex::summary::analyze::Report;
use hexaflex::sweep::{self, Axis};
use hexaflex::two_port::{TwoPortStiffness, base_centroid_m};
use hexaflex::uncertainty::{DEFAULT_PERCENTILES, MonteCarlo, RunOptions};
use hexaflex::{Analysis as RustAnalysis, LinearSystem};
use nalgebra::{DMatrix, Matrix, RawStorage};
use numpy::ndarray::Array2;
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _hexaflex,
    ModelError,
    PyValueError,
    "A model or option the library refuses: the message names the key (and line) and the problem, as the hexaflex command says it."
);

/// How long an interrupted call waits for its computation to reach a cancellation point.
const STOP_WAIT: Duration = Duration::from_secs(10);

/// The most Monte Carlo frequencies (samples times modes) one call keeps: 4.8 GB, 100 million
/// samples of a fixed base's six.
const MAX_FREQUENCIES: u64 = 600_000_000;

/// `ModelError(message)` of any library error.
fn refused(e: impl std::fmt::Display) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// Runs `work` on a worker thread with the GIL released, checking for Ctrl-C while it runs;
/// on Ctrl-C, stops it (module doc) and raises `KeyboardInterrupt`.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (send, receive) = channel();
    std::thread::Builder::new()
        .name("hexaflex".into())
        .spawn(move || {
            let _ = send.send(work());
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut receive = receive;
    loop {
        // The receiver goes into the detached closure and comes back (it is not `Sync`).
        let (result, back) =
            py.detach(move || (receive.recv_timeout(Duration::from_millis(50)), receive));
        receive = back;
        match result {
            Ok(v) => return Ok(v),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    hexaflex::cancel::request();
                    // Every long loop polls the request within milliseconds; the wait is
                    // bounded all the same, and the request withdrawn either way.
                    let _ = py.detach(move || receive.recv_timeout(STOP_WAIT));
                    hexaflex::cancel::clear();
                    return Err(interrupt);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the computation stopped without a result (a bug: please report it)",
                ));
            }
        }
    }
}

/// A JSON-serialisable value as the Python object `json.loads` makes of it; `ModelError`
/// naming the quantity if a number in it is NaN or infinite (the command's check,
/// [`hexaflex::finite::check`]).
fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    hexaflex::finite::check(value).map_err(refused)?;
    let text = serde_json::to_string(value).map_err(refused)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A result as a JSON value, on the worker thread: refused (naming the quantity) if a number in
/// it is NaN or infinite, as [`to_python`] does (a `serde_json::Value` would hold `null`).
fn json_value(value: &impl serde::Serialize) -> Result<serde_json::Value, SummaryError> {
    hexaflex::finite::check(value).map_err(|e| SummaryError(e.to_string()))?;
    serde_json::to_value(value).map_err(|e| SummaryError(e.to_string()))
}

/// A matrix as a 2-D NumPy array (row-major copy).
fn array2<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// Rows as a 2-D NumPy array.
fn rows_array<'py, const N: usize>(
    py: Python<'py>,
    rows: &[[f64; N]],
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), N), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// A hexapod model, validated: loaded from a TOML model file, TOML text or the paper's case.
///
/// Every method analyses the whole model (or refuses with the feature named) and returns SI
/// units: m, rad, kg, s, N; DOF order x, y, z, rx, ry, rz (twists at the reference point,
/// platform frame).
#[pyclass(module = "hexaflex", frozen)]
#[derive(Clone)]
struct Model {
    loaded: Loaded,
}

impl Model {
    /// The loaded model, with massless struts when asked.
    fn analysed(&self, massless_legs: bool) -> Loaded {
        let mut loaded = self.loaded.clone();
        if massless_legs {
            loaded.model = loaded.model.with_massless_legs();
        }
        loaded
    }
}

#[pymethods]
impl Model {
    /// Loads the model file at `path` (TOML); files it refers to are read relative to it.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let loaded = hexaflex::load::load(Some(&path)).map_err(refused)?;
        Ok(Self { loaded })
    }

    /// Validates a model given as TOML text; files it refers to are read relative to
    /// `directory` (default: the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, directory = None))]
    fn from_toml(text: String, directory: Option<PathBuf>) -> PyResult<Self> {
        let loaded = hexaflex::load::load_text(text, directory.as_deref()).map_err(refused)?;
        Ok(Self { loaded })
    }

    /// The paper's case study (Table A1; `examples/athena.toml`), built in.
    #[staticmethod]
    fn paper_case() -> PyResult<Self> {
        let loaded = hexaflex::load::load(None).map_err(refused)?;
        Ok(Self { loaded })
    }

    /// A new model with the numeric keys of `values` changed (dotted keys, as `hexaflex
    /// sweep --param` takes them: `legs.youngs_modulus`, `platform.inertia[0][1]`), validated
    /// again. This model is unchanged.
    fn with_values(&self, values: std::collections::BTreeMap<String, f64>) -> PyResult<Self> {
        let mut file = self.loaded.file.clone();
        for (key, value) in &values {
            file = keys::set(&file, key, *value).map_err(refused)?;
        }
        let loaded = self.loaded.with_file(file).map_err(refused)?;
        Ok(Self { loaded })
    }

    /// The numeric keys `with_values` and `sweep` take, in the file's order.
    fn keys(&self) -> Vec<String> {
        keys::numeric_keys(&self.loaded.file)
    }

    /// The value of one numeric key.
    fn value(&self, key: &str) -> PyResult<f64> {
        keys::get(&self.loaded.file, key).map_err(refused)
    }

    /// The SI unit of a numeric key (`""` for a dimensionless one).
    #[staticmethod]
    fn unit(key: &str) -> &'static str {
        keys::unit(key)
    }

    /// The validation's warnings, each `key: message`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warnings.iter().map(|w| w.to_string()).collect()
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.loaded.model.name.clone()
    }

    /// Where the model came from: its path, `built-in (examples/athena.toml)` or `model text`.
    #[getter]
    fn source(&self) -> String {
        self.loaded.origin()
    }

    /// What the linear model includes (`axial legs`, `leg bending`, ...), as every command's
    /// JSON says it under `physics`.
    #[getter]
    fn physics(&self) -> Vec<&'static str> {
        hexaflex::summary::physics_names(&self.loaded.model)
    }

    /// The model text it was loaded from (the built-in case's for `paper_case()`).
    #[getter]
    fn text(&self) -> String {
        self.loaded.text.clone()
    }

    /// The same model with massless struts (the paper's pure equivalent model).
    fn with_massless_legs(&self) -> Self {
        let mut loaded = self.loaded.clone();
        loaded.model = loaded.model.with_massless_legs();
        Self { loaded }
    }

    /// The modal analysis: K, M, C, the modes and the Table A2 impulse responses (impulse in
    /// N s or N m s); `to_dict()` is `hexaflex analyze --json`.
    #[pyo3(signature = (impulse = hexaflex::response::TABLE_A2_IMPULSE, massless_legs = false))]
    fn analyze(&self, py: Python<'_>, impulse: f64, massless_legs: bool) -> PyResult<Analysis> {
        if !(impulse.is_finite() && impulse > 0.0) {
            return Err(ModelError::new_err(format!(
                "impulse: must be a positive finite number (got {impulse})"
            )));
        }
        let loaded = self.analysed(massless_legs);
        let (analysis, report) = interruptible(py, move || {
            hexaflex::summary::analyze::analyze(&loaded, impulse)
        })?
        .map_err(refused)?;
        hexaflex::finite::check(&report).map_err(refused)?;
        Ok(Analysis { analysis, report })
    }

    /// The state-space model (A, B, C, D) with named inputs (default: the platform wrench
    /// fx..tz) and outputs (default: the platform DOFs x..rz), as `hexaflex export`.
    /// `realization`: `auto` (modal for an undamped model, physical for a damped one),
    /// `physical` (states [x; dx/dt]) or `modal`.
    #[pyo3(signature = (inputs = None, outputs = None, realization = "auto"))]
    fn state_space(
        &self,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
        realization: &str,
    ) -> PyResult<StateSpace> {
        let realization = match realization {
            "auto" => Realization::Auto,
            "physical" => Realization::Physical,
            "modal" => Realization::Modal,
            other => {
                return Err(ModelError::new_err(format!(
                    "realization: `{other}` is not one of auto, physical, modal"
                )));
            }
        };
        let inputs = inputs.unwrap_or_else(|| LOAD_NAMES.iter().map(|s| s.to_string()).collect());
        let outputs = outputs.unwrap_or_else(hexaflex::state_space::platform_dofs);
        let (ss, modal) =
            RustStateSpace::try_realized(&self.loaded.model, &inputs, &outputs, realization)
                .map_err(refused)?;
        Ok(StateSpace { ss, modal })
    }

    /// The hexapod's 12x12 two-port stiffness, DOFs [x_P; x_B], the platform port at the
    /// model's reference point, the base port at `base_point` (m, platform frame; default: the
    /// centroid of the base attachment points), as `hexaflex export --two-port`.
    #[pyo3(signature = (base_point = None))]
    fn two_port(&self, base_point: Option<[f64; 3]>) -> TwoPort {
        let base =
            base_point.map_or_else(|| base_centroid_m(&self.loaded.model.geometry), Vec3::from);
        TwoPort {
            t: TwoPortStiffness::new(&self.loaded.model, &base),
        }
    }

    /// The complex frequency response H(j 2 pi f) of the model's linear system from the input
    /// `input` (fx, fy, fz, tx, ty, tz; base_fx, ... on a free base) to the DOF `output` (x ..
    /// rz, base_x, ...), at each of `frequencies_hz`: m/N, rad/N, m/(N m) or rad/(N m). An
    /// undamped model's natural frequency is a pole (ModelError).
    fn bode<'py>(
        &self,
        py: Python<'py>,
        input: &str,
        output: &str,
        frequencies_hz: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let system = LinearSystem::of_model(&self.loaded.model);
        let (i, o) = transfer_dofs(&system, input, output).map_err(refused)?;
        if let Some(f) = frequencies_hz
            .iter()
            .find(|f| !(f.is_finite() && **f >= 0.0))
        {
            return Err(ModelError::new_err(format!(
                "frequencies_hz: every frequency must be finite and >= 0 (got {f})"
            )));
        }
        let h = FrequencyResponse::try_new(&system, i, o, &frequencies_hz).map_err(refused)?;
        Ok(PyArray1::from_slice(py, h.values()))
    }

    /// Monte Carlo over the model file's `[tolerances]`: `samples` as-built hexapods drawn
    /// from `seed` (sample i of seed S is always the same), on `threads` worker threads
    /// (default: one per core; the statistics do not depend on it). `summary` is `hexaflex
    /// montecarlo --json`'s object for the same seed, threads and percentiles.
    #[pyo3(signature = (samples, seed = 0, threads = None, percentiles = None, massless_legs = false))]
    fn montecarlo(
        &self,
        py: Python<'_>,
        samples: u64,
        seed: u64,
        threads: Option<usize>,
        percentiles: Option<Vec<f64>>,
        massless_legs: bool,
    ) -> PyResult<MonteCarloResult> {
        let model = self.analysed(massless_legs).model;
        if threads.is_some_and(|t| !(1..=4096).contains(&t)) {
            return Err(ModelError::new_err(
                "threads: must be between 1 and 4096".to_string(),
            ));
        }
        let tolerances = self.loaded.model.tolerances;
        let options = RunOptions {
            samples,
            threads,
            percentiles: percentiles.unwrap_or_else(|| DEFAULT_PERCENTILES.to_vec()),
            keep_samples: false,
            keep_frequencies: true,
            // The frequencies are the result (samples are capped above): the table is kept
            // whatever the count.
            max_table_samples: usize::MAX,
        };
        let (summary, report) = interruptible(py, move || {
            let mc = MonteCarlo::try_new(&model, tolerances, seed).map_err(refused)?;
            let modes = mc.modes() as u64;
            if samples.saturating_mul(modes) > MAX_FREQUENCIES {
                return Err(ModelError::new_err(format!(
                    "samples: at most {} for this model (every sample's {modes} frequencies are kept, 8 bytes each, {MAX_FREQUENCIES} in all; got {samples})",
                    MAX_FREQUENCIES / modes
                )));
            }
            let mut summary = mc
                .run(&options, &|_| {}, &mut |_| Ok(()))
                .map_err(refused)?;
            let columns = summary.frequency_samples_hz.take();
            let report = hexaflex::summary::montecarlo::report(&summary, &model, &mc);
            Ok::<_, PyErr>((columns, report))
        })??;
        let columns = summary.unwrap_or_default();
        let n = columns.first().map_or(0, Vec::len);
        let frequencies = Array2::from_shape_fn((n, columns.len()), |(i, j)| columns[j][i]);
        Ok(MonteCarloResult {
            frequencies_hz: frequencies.into_pyarray(py).unbind(),
            summary: to_python(py, &report)?.unbind(),
        })
    }

    /// The hexapod commanded to a pose: the reference point displaced by `translation` (m)
    /// and rotated by the rotation vector `rotation_deg` (deg) about it; leg lengths, joint
    /// angles, K and the frequencies there, as `hexaflex pose --json`.
    #[pyo3(signature = (translation = [0.0; 3], rotation_deg = [0.0; 3], massless_legs = false))]
    fn pose<'py>(
        &self,
        py: Python<'py>,
        translation: [f64; 3],
        rotation_deg: [f64; 3],
        massless_legs: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let loaded = self.analysed(massless_legs);
        let pose = hexaflex::summary::pose::pose_of(&translation, &rotation_deg);
        let analysis = PoseAnalysis::try_new(&loaded.model, &pose).map_err(refused)?;
        to_python(
            py,
            &hexaflex::summary::pose::Report::new(&loaded, &analysis),
        )
    }

    /// The model's `[requirements]` with values, limits and margins, as `hexaflex check
    /// --json` (`passed` says whether all are met; a failed requirement does not raise).
    #[pyo3(signature = (massless_legs = false))]
    fn check<'py>(&self, py: Python<'py>, massless_legs: bool) -> PyResult<Bound<'py, PyAny>> {
        let loaded = self.analysed(massless_legs);
        let r = RequirementsReport::try_new(&loaded.model).map_err(refused)?;
        to_python(
            py,
            &hexaflex::summary::check::Report::new(&loaded.model, &r),
        )
    }

    /// The frequencies on a one- or two-parameter grid: each of `params` an axis
    /// `key=start:stop:count` as `hexaflex sweep --param` takes it; the result is `hexaflex
    /// sweep --json`'s object. Releases the GIL; Ctrl-C interrupts it.
    fn sweep<'py>(&self, py: Python<'py>, params: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
        let axes = params
            .iter()
            .map(|p| Axis::parse(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(refused)?;
        let loaded = self.loaded.clone();
        let report = interruptible(py, move || {
            let resolve = hexaflex::load::resolver_in(loaded.directory.clone());
            sweep::run_with(&loaded.file, &axes, &resolve)
                .map(|points| hexaflex::summary::sweep::report(&loaded, &axes, &points))
        })?
        .map_err(refused)?;
        to_python(py, &report)
    }

    /// The analytic sensitivities of every frequency to every numeric key, as `hexaflex
    /// sensitivity --json`; with `check`, also by central differences, with the verdict at
    /// `tolerance` (a failed check does not raise: see `["check"]["passed"]`).
    #[pyo3(signature = (check = false, tolerance = 1e-6))]
    fn sensitivity<'py>(
        &self,
        py: Python<'py>,
        check: bool,
        tolerance: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(ModelError::new_err(format!(
                "tolerance: must be a positive finite number (got {tolerance})"
            )));
        }
        let loaded = self.loaded.clone();
        let report = interruptible(py, move || {
            let resolve = hexaflex::load::resolver_in(loaded.directory.clone());
            let s = Sensitivities::try_new_with(&loaded.file, &resolve)
                .map_err(|e| SummaryError::context("sensitivity", &e))?;
            let deviations = if check {
                Some(hexaflex::summary::sensitivity::deviations(&loaded, &s)?)
            } else {
                None
            };
            hexaflex::summary::sensitivity::report(
                &loaded,
                &s,
                deviations.as_deref().map(|d| (d, tolerance)),
            )
        })?
        .map_err(refused)?;
        to_python(py, &report)
    }

    /// The paper's verification (Section 4.3), as `hexaflex verify --json` with the same
    /// options: each Table A2 impulse (`impulse`, N s or N m s; `input`: one case, `fx` ..
    /// `tz`) integrated (`integrator`: `rk4`, `exact` or `newmark`; `steps_per_period` of the
    /// highest mode or `dt` in s; `duration` in s, default 20 periods of the slowest mode), its
    /// oscillations identified blind and compared with the analytic ones at the relative
    /// tolerances. `convergence=True`: the RK4 convergence study (`verify --convergence`);
    /// `history`: a wrench history CSV integrated and compared with the exact discretisation
    /// (`verify --history`). A failed check does not raise: see `["pass"]`. Releases the GIL;
    /// Ctrl-C stops it.
    #[pyo3(signature = (
        input = None, integrator = None, steps_per_period = None, dt = None, duration = None,
        impulse = None, amplitude_tolerance = None, frequency_tolerance = None,
        decay_rate_tolerance = None, convergence = false, history = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn verify<'py>(
        &self,
        py: Python<'py>,
        input: Option<String>,
        integrator: Option<&str>,
        steps_per_period: Option<f64>,
        dt: Option<f64>,
        duration: Option<f64>,
        impulse: Option<f64>,
        amplitude_tolerance: Option<f64>,
        frequency_tolerance: Option<f64>,
        decay_rate_tolerance: Option<f64>,
        convergence: bool,
        history: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use hexaflex::summary::verify::{self as summary, Options};
        let defaults = Options::default();
        let options = Options {
            integrator: integrator
                .map(|s| {
                    s.parse()
                        .map_err(|e| ModelError::new_err(format!("integrator: {e}")))
                })
                .transpose()?,
            steps_per_period,
            dt,
            duration,
            input,
            impulse: impulse.unwrap_or(defaults.impulse),
            amplitude_tolerance: amplitude_tolerance.unwrap_or(defaults.amplitude_tolerance),
            frequency_tolerance: frequency_tolerance.unwrap_or(defaults.frequency_tolerance),
            decay_rate_tolerance: decay_rate_tolerance.unwrap_or(defaults.decay_rate_tolerance),
            keep_series: false,
        };
        summary::check_study(&options, convergence, history.is_some()).map_err(refused)?;
        let history = history
            .map(|p| summary::read_history(&p).map(|h| (h, p.display().to_string())))
            .transpose()
            .map_err(refused)?;
        let loaded = self.loaded.clone();
        let report = interruptible(py, move || {
            if let Some((h, path)) = history {
                summary::history(&loaded, &options, h, &path).and_then(|(r, _)| json_value(&r))
            } else if convergence {
                summary::convergence(&loaded, &options).and_then(|r| json_value(&r))
            } else {
                summary::run(&loaded, &options, &mut |_, _| {})
                    .and_then(|v| json_value(&summary::Report::new(&loaded, &v)))
            }
        })?
        .map_err(refused)?;
        to_python(py, &report)
    }

    /// The equivalent model against the nonlinear multibody hexapod (the paper's Section 4.4),
    /// as `hexaflex validate --json` with the same options: the linearisation, each Table A2
    /// impulse (`impulse`, N s or N m s; `input`: one case, `fx` .. `tz`) through the nonlinear
    /// model at `steps_per_period` of the highest mode or `dt` (s) over `duration` (s), checked
    /// at the relative `tolerance`; the strut-mass study at `leg_mass_ratio` (each in (0, 1]);
    /// with `amplitude_sweep`, where linearity ends (relative drift `sweep_tolerance`). A
    /// failed check does not raise: see `["pass"]`. Releases the GIL; Ctrl-C stops it.
    #[pyo3(signature = (
        input = None, impulse = None, tolerance = None, leg_mass_ratio = None,
        steps_per_period = None, dt = None, duration = None, amplitude_sweep = false,
        sweep_tolerance = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn validate<'py>(
        &self,
        py: Python<'py>,
        input: Option<String>,
        impulse: Option<f64>,
        tolerance: Option<f64>,
        leg_mass_ratio: Option<Vec<f64>>,
        steps_per_period: Option<f64>,
        dt: Option<f64>,
        duration: Option<f64>,
        amplitude_sweep: bool,
        sweep_tolerance: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use hexaflex::summary::validate::{self as summary, Options};
        let defaults = Options::default();
        if dt.is_some() && steps_per_period.is_some() {
            return Err(ModelError::new_err(
                "--dt: cannot be used with --steps-per-period (give the step one way)",
            ));
        }
        let options = Options {
            impulse: impulse.unwrap_or(defaults.impulse),
            input,
            tolerance: tolerance.unwrap_or(defaults.tolerance),
            leg_mass_ratio: leg_mass_ratio.unwrap_or(defaults.leg_mass_ratio),
            steps_per_period: steps_per_period.unwrap_or(defaults.steps_per_period),
            dt,
            duration,
            amplitude_sweep,
            sweep_tolerance: sweep_tolerance.unwrap_or(defaults.sweep_tolerance),
        };
        options.settings().map_err(refused)?;
        let loaded = self.loaded.clone();
        let report = interruptible(py, move || {
            summary::run(&loaded, &options)
                .and_then(|v| json_value(&summary::Report::new(&loaded, &v)))
        })?
        .map_err(refused)?;
        to_python(py, &report)
    }

    /// Writes the whole study as one self-contained HTML report, as `hexaflex report`:
    /// `out_dir/index.html` with its figures in `out_dir/figures/` (SVG). `out_dir` must not
    /// exist (its parent must), or be empty, or `force=True` given (then only the report's own
    /// files in it are replaced, all together). `figures`: also write every figure as
    /// `figures/NAME.svg` into that existing directory. `impulse`: of each Table A2 case (N s,
    /// N m s). Returns a dict: `index` (the page's path), `figures` (file names), `passed`,
    /// `failed`, `not_applicable` and `checks` (each with `section`, `name`, `outcome`,
    /// `value`, `relation`, `threshold` and, where it does not apply, `reason`). A failed check
    /// does not raise. Releases the GIL; Ctrl-C stops it and writes nothing.
    #[pyo3(signature = (out_dir, force = false, impulse = hexaflex::response::TABLE_A2_IMPULSE, figures = None))]
    fn report<'py>(
        &self,
        py: Python<'py>,
        out_dir: PathBuf,
        force: bool,
        impulse: f64,
        figures: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use hexaflex_report::report::{self, sections};
        if !(impulse.is_finite() && impulse > 0.0) {
            return Err(ModelError::new_err(format!(
                "--impulse {impulse}: must be a positive number"
            )));
        }
        if let Some(dir) = &figures
            && !dir.is_dir()
        {
            return Err(ModelError::new_err(format!(
                "--figures {}: not an existing directory",
                dir.display()
            )));
        }
        /// No progress display: the caller waits in Python.
        struct Silent;
        impl sections::Progress for Silent {
            fn step(&mut self, _: &str) {}
        }
        let loaded = self.loaded.clone();
        let summary = interruptible(py, move || -> anyhow::Result<report::Summary> {
            let inputs = sections::Inputs {
                loaded: &loaded,
                text: &loaded.text,
                impulse,
            };
            let built = report::build(&inputs, &mut Silent)?;
            hexaflex::cancel::check()?;
            report::write_dir(&built, &out_dir, force)?;
            if let Some(dir) = &figures {
                report::write_figures(&built, dir)?;
            }
            Ok(built.summary(&out_dir))
        })?
        .map_err(|e| refused(format!("{e:#}").replace('\n', " ")))?;
        to_python(py, &summary)
    }

    fn __repr__(&self) -> String {
        format!(
            "hexaflex.Model({:?}, source={:?})",
            self.loaded.model.name,
            self.loaded.origin()
        )
    }
}

/// The modal analysis of a model (`Model.analyze()`).
#[pyclass(module = "hexaflex", frozen)]
struct Analysis {
    analysis: RustAnalysis,
    report: Report,
}

#[pymethods]
impl Analysis {
    /// K at the reference point (6x6): N/m, N/rad and N m/m, N m/rad by block.
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.analysis.stiffness.matrix)
    }

    /// M at the reference point (6x6): kg, kg m, kg m^2 by block.
    #[getter]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.analysis.mass_matrix)
    }

    /// C at the reference point (6x6; N s/m, N s/rad, N m s/rad), or None for an undamped model.
    #[getter]
    fn damping_matrix<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.report
            .damping_matrix
            .as_ref()
            .map(|c| rows_array(py, c))
    }

    /// The natural frequencies (Hz), ascending: with a free base, the whole model's flexible
    /// modes (`to_dict()["held_base"]` has the hexapod's with its base held).
    #[getter]
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.report.frequencies_hz)
    }

    /// The mass-normalised mode shapes Phi (DOFs x modes) of `frequencies_hz`: column j is
    /// mode j in the order of `to_dict()["dofs"]` (the platform's six; with a free base the
    /// whole model's DOFs, its rigid-body modes left out), Phi^T M Phi = I.
    #[getter]
    fn mode_shapes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let shapes = &self.report.mode_shapes;
        let n = shapes.first().map_or(0, Vec::len);
        let phi = DMatrix::from_fn(n, shapes.len(), |i, j| shapes[j][i]);
        array2(py, &phi)
    }

    /// The whole analysis as `hexaflex analyze --json` prints it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.report)
    }

    fn __repr__(&self) -> String {
        let f: Vec<String> = self
            .report
            .frequencies_hz
            .iter()
            .map(|f| format!("{f:.4}"))
            .collect();
        format!("hexaflex.Analysis(frequencies_hz=[{}])", f.join(", "))
    }
}

/// A state-space model (A, B, C, D) with named states, inputs and outputs (SI units).
#[pyclass(module = "hexaflex", frozen)]
struct StateSpace {
    ss: RustStateSpace,
    modal: bool,
}

#[pymethods]
impl StateSpace {
    /// The state matrix.
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.ss.a)
    }

    /// The input matrix.
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.ss.b)
    }

    /// The output matrix.
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.ss.c)
    }

    /// The feedthrough matrix (zero).
    #[getter(D)]
    fn d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.ss.d)
    }

    /// The inputs' names (columns of B).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.ss.inputs.clone()
    }

    /// The outputs' names (rows of C).
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.ss.outputs.clone()
    }

    /// The states' names.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.ss.states.clone()
    }

    /// The inputs' units.
    #[getter]
    fn input_units(&self) -> Vec<&'static str> {
        self.ss.input_units.clone()
    }

    /// The outputs' units.
    #[getter]
    fn output_units(&self) -> Vec<&'static str> {
        self.ss.output_units.clone()
    }

    /// The states' units.
    #[getter]
    fn state_units(&self) -> Vec<&'static str> {
        self.ss.state_units.clone()
    }

    /// `modal` or `physical`.
    #[getter]
    fn realization(&self) -> &'static str {
        if self.modal { "modal" } else { "physical" }
    }

    /// The model as a python-control `StateSpace` with the state, input and output names.
    fn to_control<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let kwargs = PyDict::new(py);
        kwargs.set_item("states", PyList::new(py, &self.ss.states)?)?;
        kwargs.set_item("inputs", PyList::new(py, &self.ss.inputs)?)?;
        kwargs.set_item("outputs", PyList::new(py, &self.ss.outputs)?)?;
        py.import("control")?.getattr("StateSpace")?.call(
            (self.a(py), self.b(py), self.c(py), self.d(py)),
            Some(&kwargs),
        )
    }

    /// The model as a `scipy.signal.StateSpace` (continuous time; SciPy keeps no names).
    fn to_scipy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("scipy.signal")?.getattr("StateSpace")?.call1((
            self.a(py),
            self.b(py),
            self.c(py),
            self.d(py),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "hexaflex.StateSpace({} states, inputs={:?}, outputs={:?}, realization={:?})",
            self.ss.states.len(),
            self.ss.inputs,
            self.ss.outputs,
            self.realization()
        )
    }
}

/// The hexapod's two-port stiffness: the 12x12 `K` between the platform port and the base port.
#[pyclass(module = "hexaflex", frozen)]
struct TwoPort {
    t: TwoPortStiffness,
}

#[pymethods]
impl TwoPort {
    /// K (12x12; N/m, N/rad, N m/m, N m/rad by block), DOFs [x_P; x_B].
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, &self.t.matrix)
    }

    /// The DOF names: x .. rz, base_x .. base_rz.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.t.dofs.clone()
    }

    /// The platform port's reference point (m, platform frame).
    #[getter]
    fn platform_reference_point(&self) -> [f64; 3] {
        self.t.platform_reference_m.into()
    }

    /// The base port's reference point (m, platform frame).
    #[getter]
    fn base_reference_point(&self) -> [f64; 3] {
        self.t.base_reference_m.into()
    }
}

/// A Monte Carlo run (`Model.montecarlo()`).
#[pyclass(module = "hexaflex", frozen, get_all)]
struct MonteCarloResult {
    /// Every sample's frequencies (Hz), samples x modes, NaN where a sample failed.
    frequencies_hz: Py<PyArray2<f64>>,
    /// `hexaflex montecarlo --json`'s object.
    summary: Py<PyAny>,
}

/// The Python module `hexaflex._hexaflex`.
#[pymodule]
fn _hexaflex(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Model>()?;
    m.add_class::<Analysis>()?;
    m.add_class::<StateSpace>()?;
    m.add_class::<TwoPort>()?;
    m.add_class::<MonteCarloResult>()?;
    Ok(())
}
