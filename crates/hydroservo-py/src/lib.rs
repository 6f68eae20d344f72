//! The Python package `hydroservo`'s native part, `hydroservo._native` (PyO3).
//!
//! Each function here takes plain numbers (SI units) and strings, asks the engine or the
//! core, and returns what the command line's `--json` prints as Python objects (dicts,
//! lists, floats), built by the same code ([`hydroservo_cli::json`]): the Python results
//! carry the CLI's keys and its values to the last bit. Runs come back as numpy arrays.
//! The Python side (`python/hydroservo/__init__.py`) wraps them in `Plant`, `Run` and
//! `Result` objects.
//!
//! Errors are `ValueError` with the core's message; nothing here panics across the
//! boundary. The batch functions (`critical_many`, `limit_cycle_many`) release the GIL and
//! run on every core ([`hydroservo_core::parallel`]).

// PyO3 hands each argument over by value (a borrowed numpy array is a guard that lives
// for the call), whatever the function does with it.
#![allow(clippy::needless_pass_by_value)]

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Value, json};

use hydroservo_cli::json as cli_json;
use hydroservo_core::fit::{self, FitModel, FitOptions, JointOptions, Measured, Record, Role};
use hydroservo_core::parallel;
use hydroservo_sim::analysis::{self, forced};
use hydroservo_sim::{
    Command, InitialBacklash, Method, Order, PhysicalParams, Plant, Rk4Backlash, Scenario,
    SimOptions, StopReason, describing, paper,
};

/// A plant as the Python side passes it: (order, K, T, ζ); ζ is ignored for the second
/// order.
type PlantSpec = (u8, f64, f64, f64);

/// Most samples a `simulate` returns (the CLI's limit).
const MAX_SAMPLES: usize = 1_000_000;

/// Most sample points a `simulate` may evaluate (t_end / sample): beyond the samples it
/// keeps, a run thins them, but it still evaluates each, and 1e9 of them took minutes.
const MAX_POINTS: f64 = 1e7;

/// Most items a batch function takes.
const MAX_BATCH: usize = 10_000_000;

/// A `ValueError` with the message of `e`.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The plant of a spec, validated.
fn plant_of((order, k, t, zeta): PlantSpec) -> PyResult<Plant> {
    match Order::from_number(order).map_err(value_error)? {
        Order::Second => Plant::second(k, t),
        Order::Third => Plant::third(k, t, zeta),
    }
    .map_err(value_error)
}

/// The physical data: the defaults (Table 1's) with the keys given, under the CLI's flag
/// names (p0, area, mass, volume, beta0, friction, pa, overlap, speed_gain).
fn physical(given: Option<&Bound<'_, PyDict>>) -> PyResult<PhysicalParams> {
    let mut p = PhysicalParams::default();
    if let Some(given) = given {
        for (key, value) in given.iter() {
            let key: String = key.extract()?;
            let value: f64 = value.extract().map_err(|_| {
                PyValueError::new_err(format!("{key}: expected a number (SI units)"))
            })?;
            let field = match key.as_str() {
                "p0" => &mut p.supply_pressure,
                "area" => &mut p.piston_area,
                "mass" => &mut p.mass,
                "volume" => &mut p.cylinder_volume,
                "beta0" => &mut p.oil_compressibility,
                "friction" => &mut p.viscous_friction,
                "pa" => &mut p.atmospheric_pressure,
                "overlap" => &mut p.valve_overlap,
                "speed_gain" => &mut p.speed_gain,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "{other}: not a physical parameter (expected p0, area, mass, volume, \
                         beta0, friction, pa, overlap or speed_gain)"
                    )));
                }
            };
            *field = value;
        }
    }
    p.validated().map_err(value_error)
}

/// The backlash's initial state by name.
fn initial_of(name: &str) -> PyResult<InitialBacklash> {
    match name {
        "below" => Ok(InitialBacklash::FromBelow),
        "above" => Ok(InitialBacklash::FromAbove),
        "centred" | "centered" => Ok(InitialBacklash::Centred),
        other => Err(PyValueError::new_err(format!(
            "start = {other:?}: expected \"below\", \"above\" or \"centred\""
        ))),
    }
}

/// The integrator by name: "exact", or "rk4" at `dt` (default T/20), the backlash
/// clamped.
fn method_of(name: &str, dt: Option<f64>, plant: &Plant) -> PyResult<Method> {
    match name {
        "exact" => Ok(Method::Exact),
        "rk4" => Ok(Method::Rk4 {
            dt: dt.unwrap_or(plant.time_constant / 20.0),
            backlash: Rk4Backlash::Clamp,
        }),
        other => Err(PyValueError::new_err(format!(
            "method = {other:?}: expected \"exact\" or \"rk4\""
        ))),
    }
}

/// A JSON value as Python objects.
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(value_error)
}

/// The plant K/(s(Ts+1)) or K/(s(T²s²+2ζTs+1)) as `params --json` describes it.
#[pyfunction]
#[pyo3(signature = (order, k, t, zeta))]
fn plant(
    py: Python<'_>,
    order: u8,
    k: f64,
    t: f64,
    zeta: Option<f64>,
) -> PyResult<Bound<'_, PyAny>> {
    let p = plant_of((order, k, t, zeta.unwrap_or(0.0)))?;
    if order == 2 && zeta.is_some() {
        return Err(PyValueError::new_err(
            "zeta is for the third order only (order = 2)",
        ));
    }
    if order == 3 && zeta.is_none() {
        return Err(PyValueError::new_err(
            "the third order needs zeta (or use Plant.from_air)",
        ));
    }
    to_py(py, &cli_json::plant_json(None, &p))
}

/// The plant at air ratio v from the physical data (Table 1's formulas), as
/// `params --json` describes it.
#[pyfunction]
#[pyo3(signature = (v, order, physical_data=None))]
fn plant_from_air<'py>(
    py: Python<'py>,
    v: f64,
    order: u8,
    physical_data: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let order = Order::from_number(order).map_err(value_error)?;
    let p = physical(physical_data)?
        .plant(order, v)
        .map_err(value_error)?;
    to_py(py, &cli_json::plant_json(Some(v), &p))
}

/// `critical --json`: the third-order critical x0 and amplitude.
#[pyfunction]
#[pyo3(signature = (plant, h, start="below", method="exact", dt=None, tol=1e-9))]
fn critical<'py>(
    py: Python<'py>,
    plant: PlantSpec,
    h: f64,
    start: &str,
    method: &str,
    dt: Option<f64>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let p = plant_of(plant)?;
    let (initial, method) = (initial_of(start)?, method_of(method, dt, &p)?);
    let report = py
        .detach(|| analysis::critical(&p, h, initial, method, tol))
        .map_err(value_error)?;
    to_py(py, &cli_json::critical_value(&report, h))
}

/// `limit-cycle --json`: the second-order limit cycle (exact method).
#[pyfunction]
fn limit_cycle(py: Python<'_>, plant: PlantSpec, h: f64) -> PyResult<Bound<'_, PyAny>> {
    let p = plant_of(plant)?;
    let report = py
        .detach(|| analysis::limit_cycle(&p, h, Method::Exact))
        .map_err(value_error)?;
    to_py(py, &cli_json::limit_cycle_value(&report, h))
}

/// One run: its samples as arrays (t, x, y = ẋ, z = ẍ, x_k, x_a), its events and how it
/// ended, with `simulate --format json`'s keys.
#[pyfunction]
#[pyo3(signature = (plant, h, x0, t_end, sample, command=None, method="exact", dt=None, start="below", xk0=None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments
fn simulate<'py>(
    py: Python<'py>,
    plant: PlantSpec,
    h: f64,
    x0: f64,
    t_end: f64,
    sample: f64,
    command: Option<&str>,
    method: &str,
    dt: Option<f64>,
    start: &str,
    xk0: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = plant_of(plant)?;
    let command = command.map_or(Ok(Command::None), Command::parse);
    let command = command.map_err(|e| PyValueError::new_err(format!("command: {e}")))?;
    let mut scenario = Scenario::new(p, h, x0).with_command(command);
    scenario.initial_backlash = match xk0 {
        Some(xk) => InitialBacklash::Output(xk),
        None => initial_of(start)?,
    };
    let options = SimOptions {
        duration: t_end,
        sample_interval: sample,
        method: method_of(method, dt, &p)?,
        max_samples: MAX_SAMPLES,
        ..SimOptions::default()
    };
    if t_end / sample > MAX_POINTS {
        return Err(PyValueError::new_err(format!(
            "t_end / sample = {:.3e} samples: at most 1e7 (a sample of at least {:.3e} s)",
            t_end / sample,
            t_end / MAX_POINTS
        )));
    }
    let run = py
        .detach(|| hydroservo_sim::simulate(&scenario, &options))
        .map_err(value_error)?;
    let out = PyDict::new(py);
    let column =
        |f: fn(&hydroservo_sim::Sample) -> f64| -> Vec<f64> { run.samples.iter().map(f).collect() };
    out.set_item("t", PyArray1::from_vec(py, column(|s| s.t)))?;
    out.set_item("x", PyArray1::from_vec(py, column(|s| s.x)))?;
    out.set_item("y", PyArray1::from_vec(py, column(|s| s.v)))?;
    out.set_item("z", PyArray1::from_vec(py, column(|s| s.a)))?;
    out.set_item("xk", PyArray1::from_vec(py, column(|s| s.xk)))?;
    out.set_item("xa", PyArray1::from_vec(py, column(|s| s.xa)))?;
    // As the CLI's JSON writes them ("Up", "Down", "Gap").
    let modes = (run.samples.iter())
        .map(|s| serde_json::to_value(s.mode).map(|m| m.as_str().unwrap_or_default().to_owned()))
        .collect::<Result<Vec<String>, _>>()
        .map_err(value_error)?;
    out.set_item("mode", modes)?;
    let mut events = serde_json::to_value(&run.events).map_err(value_error)?;
    if let Value::Array(items) = &mut events {
        for (item, e) in items.iter_mut().zip(&run.events) {
            item["xa"] = json!(e.xa);
        }
    }
    out.set_item("events", to_py(py, &events)?)?;
    out.set_item("events_total", run.events_total)?;
    out.set_item("stop", run.stop.describe())?;
    out.set_item("diverged", matches!(run.stop, StopReason::Diverged { .. }))?;
    out.set_item("sample_interval", run.sample_interval)?;
    out.set_item("h", scenario.backlash)?;
    out.set_item("x0", scenario.x0)?;
    out.set_item("xk0", scenario.initial_output())?;
    out.set_item("command", scenario.command.spec())?;
    Ok(out)
}

/// `bode --json`'s rows at the frequencies given (Hz), the command's amplitude in m.
#[pyfunction]
#[pyo3(signature = (plant, h, amplitude, freqs, x0=0.0, start="below", threads=None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments
fn bode<'py>(
    py: Python<'py>,
    plant: PlantSpec,
    h: f64,
    amplitude: f64,
    freqs: PyReadonlyArray1<'py, f64>,
    x0: f64,
    start: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut scenario = Scenario::new(plant_of(plant)?, h, x0);
    scenario.initial_backlash = initial_of(start)?;
    let scenario = scenario.validated().map_err(value_error)?;
    if !(amplitude.is_finite() && amplitude > 0.0) {
        return Err(PyValueError::new_err(format!(
            "amplitude = {amplitude}: expected a positive amplitude in m"
        )));
    }
    let freqs = freqs.as_slice()?.to_vec();
    if let Some(f) = freqs.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(PyValueError::new_err(format!(
            "frequency {f}: expected positive frequencies in Hz"
        )));
    }
    let rows = py.detach(|| {
        parallel::with_threads(threads, || {
            parallel::map(&freqs, |&f| {
                forced::bode_row(&scenario, amplitude, f, Method::Exact)
            })
        })
    });
    let rows = rows
        .map_err(value_error)?
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .map_err(value_error)?;
    to_py(py, &cli_json::bode_value(&rows))
}

/// `fit --json`: h, v (or K, T, ζ) and x0 fitted to a measured x(t). With a command, an
/// initial output or `profile`, the record is fitted as the CLI's joint fit of one record
/// (with the profile intervals); otherwise as `fit` alone.
#[pyfunction]
#[pyo3(signature = (t, x, order=3, by_hand=false, start="below", starts=5, command=None, profile=false, physical_data=None, threads=None, name="record"))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments
fn fit_record<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
    order: u8,
    by_hand: bool,
    start: &str,
    starts: usize,
    command: Option<&str>,
    profile: bool,
    physical_data: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let model = match (order, by_hand) {
        (2, _) => FitModel::SecondByHand,
        (3, true) => FitModel::ThirdByHand,
        (3, false) => FitModel::ThirdByAir(physical(physical_data)?),
        (n, _) => {
            return Err(PyValueError::new_err(format!(
                "order = {n}: expected 2 or 3"
            )));
        }
    };
    let options = FitOptions {
        model,
        initial_backlash: initial_of(start)?,
        polished: starts,
        ..FitOptions::default()
    };
    let data =
        Measured::new(t.as_slice()?.to_vec(), x.as_slice()?.to_vec()).map_err(value_error)?;
    let command = command.map_or(Ok(Command::None), Command::parse);
    let command = command.map_err(|e| PyValueError::new_err(format!("command: {e}")))?;
    let value = if command == Command::None && !profile {
        let f = py
            .detach(|| parallel::with_threads(threads, || fit::fit(&data, &options)))
            .map_err(value_error)?
            .map_err(value_error)?;
        cli_json::fit_value(&f)
    } else {
        let record = Record {
            name: name.to_owned(),
            data,
            role: Role::Fitted,
            window: fit::FitWindow::default(),
            command,
            initial: None,
        };
        let joint = JointOptions {
            fit: options,
            profile,
            ..JointOptions::default()
        };
        let f = py
            .detach(|| parallel::with_threads(threads, || fit::fit_records(&[record], &joint)))
            .map_err(value_error)?
            .map_err(value_error)?;
        cli_json::joint_fit_value(&f)
    };
    to_py(py, &value)
}

/// The backlash's describing function N(A) at amplitudes A/h (each above 1): (Re, Im)
/// per amplitude.
#[pyfunction]
fn describing_function(ratios: PyReadonlyArray1<'_, f64>) -> PyResult<Vec<(f64, f64)>> {
    ratios
        .as_slice()?
        .iter()
        .map(|&a| {
            if a.is_nan() || a < 0.0 {
                return Err(PyValueError::new_err(format!(
                    "A/h = {a}: expected an amplitude of at least 0"
                )));
            }
            if a <= 1.0 {
                return Ok((0.0, 0.0));
            }
            let n = describing::backlash_df(a);
            Ok((n.re, n.im))
        })
        .collect()
}

/// Every harmonic-balance solution of the loop (A/h, ω·T, period in s, stability).
#[pyfunction]
fn predict(py: Python<'_>, plant: PlantSpec) -> PyResult<Bound<'_, PyAny>> {
    let predictions = describing::predict(&plant_of(plant)?).map_err(value_error)?;
    to_py(py, &serde_json::to_value(predictions).map_err(value_error)?)
}

/// `reproduce --json`: every table of the paper beside the model ("runs" or "table1"
/// values for Tables 4–6).
#[pyfunction]
#[pyo3(signature = (values="runs"))]
fn tables<'py>(py: Python<'py>, values: &str) -> PyResult<Bound<'py, PyAny>> {
    let values = match values {
        "runs" => paper::PaperValues::Runs,
        "table1" => paper::PaperValues::Table1,
        other => {
            return Err(PyValueError::new_err(format!(
                "values = {other:?}: expected \"runs\" or \"table1\""
            )));
        }
    };
    let all = py
        .detach(|| paper::reproduce_all(&PhysicalParams::default(), values))
        .map_err(value_error)?;
    to_py(py, &serde_json::to_value(all).map_err(value_error)?)
}

/// A batch's lengths checked: equal, at most [`MAX_BATCH`].
fn check_batch(lengths: &[usize]) -> PyResult<usize> {
    let n = lengths[0];
    if lengths.iter().any(|&l| l != n) {
        return Err(PyValueError::new_err(format!(
            "the arrays have different lengths {lengths:?} (broadcast them first)"
        )));
    }
    if n > MAX_BATCH {
        return Err(PyValueError::new_err(format!(
            "{n} items: at most {MAX_BATCH} in one call"
        )));
    }
    Ok(n)
}

/// Columns of a batch's results: NaN where an item has no value, and its reason.
fn columns<'py, const N: usize>(
    py: Python<'py>,
    names: [&str; N],
    rows: Vec<([Option<f64>; N], String)>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, name) in names.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|(r, _)| r[k].unwrap_or(f64::NAN)).collect();
        out.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    let reasons: Vec<&str> = rows.iter().map(|(_, why)| why.as_str()).collect();
    out.set_item("reason", reasons)?;
    Ok(out)
}

/// The critical x0 and amplitude at each (v, h), third order from the physical data: the
/// GIL released, on every core (or `threads`). An item whose v or h is refused fails the
/// call; an item without a critical orbit is NaN with its reason.
#[pyfunction]
#[pyo3(signature = (vs, hs, start="below", tol=1e-9, physical_data=None, threads=None))]
fn critical_many<'py>(
    py: Python<'py>,
    vs: PyReadonlyArray1<'py, f64>,
    hs: PyReadonlyArray1<'py, f64>,
    start: &str,
    tol: f64,
    physical_data: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (vs, hs) = (vs.as_slice()?.to_vec(), hs.as_slice()?.to_vec());
    check_batch(&[vs.len(), hs.len()])?;
    let (phys, initial) = (physical(physical_data)?, initial_of(start)?);
    let items: Vec<(f64, f64)> = vs.into_iter().zip(hs).collect();
    let rows = py.detach(|| {
        parallel::with_threads(threads, || {
            parallel::map(&items, |&(v, h)| {
                let p = phys.third_order(v)?;
                analysis::critical(&p, h, initial, Method::Exact, tol)
            })
        })
    });
    let rows = rows.map_err(value_error)?;
    let rows = (rows.into_iter().zip(&items))
        .map(|(r, (v, h))| match r {
            Ok(r) => Ok((
                [
                    r.x0_critical,
                    r.orbit.map(|o| o.amplitude),
                    r.orbit.map(|o| o.period),
                ],
                r.reason,
            )),
            Err(e) => Err(PyValueError::new_err(format!("at v = {v}, h = {h}: {e}"))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    columns(py, ["x0_critical", "amplitude_critical", "period"], rows)
}

/// The second-order limit cycle at each (K, T, h): the GIL released, on every core (or
/// `threads`); NaN with its reason where there is none.
#[pyfunction]
#[pyo3(signature = (ks, ts, hs, threads=None))]
fn limit_cycle_many<'py>(
    py: Python<'py>,
    ks: PyReadonlyArray1<'py, f64>,
    ts: PyReadonlyArray1<'py, f64>,
    hs: PyReadonlyArray1<'py, f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (ks, ts, hs) = (
        ks.as_slice()?.to_vec(),
        ts.as_slice()?.to_vec(),
        hs.as_slice()?.to_vec(),
    );
    check_batch(&[ks.len(), ts.len(), hs.len()])?;
    let items: Vec<(f64, f64, f64)> = (ks.into_iter().zip(ts).zip(hs))
        .map(|((k, t), h)| (k, t, h))
        .collect();
    let rows = py.detach(|| {
        parallel::with_threads(threads, || {
            parallel::map(&items, |&(k, t, h)| {
                analysis::limit_cycle(&Plant::second(k, t)?, h, Method::Exact)
            })
        })
    });
    let rows = rows.map_err(value_error)?;
    let rows = (rows.into_iter().zip(&items))
        .map(|(r, (k, t, h))| match r {
            Ok(r) => Ok((
                [
                    r.cycle.map(|c| c.amplitude),
                    r.cycle.map(|c| c.period),
                    r.cycle.map(|c| c.multiplier),
                ],
                r.reason,
            )),
            Err(e) => Err(PyValueError::new_err(format!(
                "at K = {k}, T = {t}, h = {h}: {e}"
            ))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    columns(py, ["amplitude", "period", "multiplier"], rows)
}

/// The module `hydroservo._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plant, m)?)?;
    m.add_function(wrap_pyfunction!(plant_from_air, m)?)?;
    m.add_function(wrap_pyfunction!(critical, m)?)?;
    m.add_function(wrap_pyfunction!(limit_cycle, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(bode, m)?)?;
    m.add_function(wrap_pyfunction!(fit_record, m)?)?;
    m.add_function(wrap_pyfunction!(describing_function, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(tables, m)?)?;
    m.add_function(wrap_pyfunction!(critical_many, m)?)?;
    m.add_function(wrap_pyfunction!(limit_cycle_many, m)?)?;
    m.add("MAX_THREADS", parallel::MAX_THREADS)?;
    Ok(())
}
