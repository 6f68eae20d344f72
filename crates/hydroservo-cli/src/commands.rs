//! One function per subcommand: it reads the parsed flags, asks the core (or the session
//! layer's studies, for the tables the app exports), and returns a typed result. Nothing
//! here prints; [`super::output`] formats the results.

use super::CliError;
use super::args::{
    CriticalArgs, MapArgs, ParamsArgs, PhysJsonArgs, ReproduceArgs, Rk4Arg, SimulateArgs, SweepArg,
    SweepArgs, check_count, method,
};
use super::shard::Shard;
use hydroservo_core::session::settings::limits;
use hydroservo_core::session::studies::{self, Sweep, spaced, spec};
use hydroservo_core::session::table::Table;
use hydroservo_sim::analysis::forced::{self, BodeRow};
use hydroservo_sim::analysis::{self, CriticalReport, LimitCycleReport};
use hydroservo_sim::paper::{self, Reproduction};
use hydroservo_sim::{
    InitialBacklash, Method, PhysicalParams, Plant, Scenario, SimOptions, Trajectory,
};

/// Most samples `simulate` prints.
const MAX_SAMPLES: usize = 1_000_000;

/// Most sample points `simulate` evaluates (--t-end / --sample).
const MAX_POINTS: f64 = 1e7;

/// `params`: the linear element at v.
pub(super) fn params(a: &ParamsArgs) -> Result<Plant, CliError> {
    Ok(a.phys.params()?.third_order(a.v)?)
}

/// `table1`: Table 1 beside the formulas.
pub(super) fn table1(a: &PhysJsonArgs) -> Result<Reproduction, CliError> {
    Ok(paper::table1(&a.phys.params()?)?)
}

/// `hurwitz`: the air ratio v* where the loop without backlash loses stability, if the
/// margin changes sign at all.
pub(super) fn hurwitz(a: &PhysJsonArgs) -> Result<Option<f64>, CliError> {
    Ok(a.phys.params()?.hurwitz_boundary()?)
}

/// A simulated run and what it was run with.
pub(super) struct Simulated {
    /// The linear element.
    pub plant: Plant,
    /// The scenario (h, x0, initial backlash).
    pub scenario: Scenario,
    /// The samples, events and how the run ended.
    pub run: Trajectory,
}

/// `simulate`: one run.
pub(super) fn simulate(a: &SimulateArgs) -> Result<Simulated, CliError> {
    let plant = a.plant.plant()?;
    let mut scenario = Scenario::new(plant, a.h, a.x0).with_command(a.command);
    if let Some(xk) = a.xk0 {
        scenario.initial_backlash = InitialBacklash::Output(xk);
    }
    let options = SimOptions {
        duration: a.t_end,
        sample_interval: a.sample.or(a.dt).unwrap_or(plant.time_constant / 20.0),
        method: method(a.method, a.dt, a.rk4_backlash, &plant),
        max_samples: MAX_SAMPLES,
        ..SimOptions::default()
    };
    // A run evaluates every sample even where it keeps only some: 1e9 of them took
    // minutes.
    let points = options.duration / options.sample_interval;
    if points > MAX_POINTS {
        return Err(CliError::Input(format!(
            "--t-end / --sample = {points:.3e} samples: at most 1e7 (a --sample of at least \
             {:.3e} s)",
            options.duration / MAX_POINTS
        )));
    }
    let run = hydroservo_sim::simulate(&scenario, &options)?;
    Ok(Simulated {
        plant,
        scenario,
        run,
    })
}

/// `limit-cycle`: the second-order limit cycle (exact method).
pub(super) fn limit_cycle(a: &super::args::LimitCycleArgs) -> Result<LimitCycleReport, CliError> {
    Ok(analysis::limit_cycle(
        &a.plant.plant()?,
        a.h,
        Method::Exact,
    )?)
}

/// `critical`: the third-order critical values.
pub(super) fn critical(a: &CriticalArgs) -> Result<CriticalReport, CliError> {
    let plant = a.plant.plant()?;
    let method = method(a.method, a.dt, Rk4Arg::Clamp, &plant);
    Ok(analysis::critical(
        &plant,
        a.h,
        a.initial.into(),
        method,
        a.tol,
    )?)
}

/// `reproduce`: every table of the paper beside the model.
pub(super) fn reproduce(a: &ReproduceArgs) -> Result<Vec<Reproduction>, CliError> {
    Ok(paper::reproduce_all(
        &PhysicalParams::default(),
        a.values.into(),
    )?)
}

/// A table of a sweep or a map, whole or one shard of its rows.
pub(super) struct Rows {
    /// The rows computed (the shard's, with `shard`).
    pub table: Table,
    /// The shard and how many rows the whole table has.
    pub shard: Option<(Shard, usize)>,
}

/// The values of `shard` (every one without): values `index`, `index` + `count`, ….
fn share(values: Vec<f64>, shard: Option<Shard>) -> (Vec<f64>, Option<(Shard, usize)>) {
    match shard {
        None => (values, None),
        Some(s) => {
            let total = values.len();
            let mine = values.into_iter().skip(s.index).step_by(s.count).collect();
            (mine, Some((s, total)))
        }
    }
}

/// `sweep`: the K·T or v sweep as the table the app's Sweeps view exports. Without a
/// range, the app's own ([`spec`]).
pub(super) fn sweep(a: &SweepArgs) -> Result<Rows, CliError> {
    let values = match (a.from, a.to) {
        (Some(from), Some(to)) => {
            let n = a.n.unwrap_or(50);
            check_count(n)?;
            let ok = |x: f64| x.is_finite() && (!a.log || x > 0.0);
            if !(ok(from) && ok(to)) {
                return Err(CliError::Input(format!(
                    "--from {from} --to {to}: expected finite values{}",
                    if a.log { ", positive with --log" } else { "" }
                )));
            }
            spaced(from, to, n, a.log)
        }
        _ => match a.over {
            SweepArg::Kt => {
                let n = a.n.unwrap_or(spec::KT_POINTS);
                check_count(n)?;
                let (lo, hi) = spec::kt_range();
                spaced(lo, hi, n, true)
            }
            SweepArg::V => {
                let n = a.n.unwrap_or(spec::V_POINTS);
                check_count(n)?;
                spec::v_values(&a.phys.params()?, None, None, n)?
            }
        },
    };
    let (values, shard) = share(values, a.shard);
    let table = match a.over {
        SweepArg::Kt => Table::of_kt_sweep(finished(studies::kt_sweep(values))?.results()),
        SweepArg::V => Table::of_v_sweep(
            finished(studies::v_sweep(a.phys.params()?, values, a.initial.into()))?.results(),
        ),
    };
    Ok(Rows { table, shard })
}

/// `map`: the stability map as the table the app's Stability map view exports.
pub(super) fn map(a: &MapArgs) -> Result<Rows, CliError> {
    check_count(a.n)?;
    let phys = a.phys.params()?;
    let vs = spec::v_values(&phys, a.v_from, a.v_to, a.n)?;
    let hs = a.h.clone().unwrap_or_else(|| spec::MAP_H.to_vec());
    // The app's range of h: the table is in µm, and h = 1e308 m made it print inf.
    let h_max = limits::H.1;
    if let Some(bad) = hs.iter().find(|h| !(**h > 0.0 && **h <= h_max)) {
        return Err(CliError::Input(format!(
            "--h {bad}: expected 0 < h ≤ {h_max} m"
        )));
    }
    let (vs, shard) = share(vs, a.shard);
    let job = finished(studies::v_sweep(phys, vs, a.initial.into()))?;
    Ok(Rows {
        table: Table::of_map(job.results(), &hs),
        shard,
    })
}

/// A sweep run to its end (on every thread of the pool); its first failed row is the
/// command's error.
fn finished<R: Send>(mut job: Sweep<R>) -> Result<Sweep<R>, CliError> {
    job.run_to_end_parallel();
    if let Some((at, e)) = job
        .results()
        .iter()
        .find_map(|(x, r)| r.as_ref().err().map(|e| (*x, e.clone())))
    {
        return Err(CliError::Row { at, source: e });
    }
    Ok(job)
}

/// A record read from its file.
fn read(path: &std::path::Path) -> Result<hydroservo_core::fit::Measured, CliError> {
    let bytes = std::fs::read(path)
        .map_err(|e| CliError::Input(format!("cannot read {}: {e}", path.display())))?;
    hydroservo_core::fit::Measured::from_bytes(&bytes)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// The fit's options from `fit`'s flags.
fn fit_options(a: &super::args::FitArgs) -> Result<hydroservo_core::fit::FitOptions, CliError> {
    use hydroservo_core::fit::{FitModel, FitOptions};
    let model = match (a.order, a.by_hand) {
        (2, _) => FitModel::SecondByHand,
        (3, true) => FitModel::ThirdByHand,
        (3, false) => FitModel::ThirdByAir(a.phys.params()?),
        (n, _) => {
            return Err(CliError::Input(format!("--order {n}: expected 2 or 3")));
        }
    };
    Ok(FitOptions {
        model,
        initial_backlash: a.initial.into(),
        polished: a.starts,
        ..FitOptions::default()
    })
}

/// What `fit` made: one record fitted alone (the original output), or records together.
pub(super) enum Fitted {
    One(hydroservo_core::fit::Fit),
    Joint(hydroservo_core::fit::JointFit),
}

/// `fit`: the measured responses read from their files and fitted, alone when there is
/// one and no flag of the joint fit, together otherwise.
pub(super) fn fit(a: &super::args::FitArgs) -> Result<Fitted, CliError> {
    use hydroservo_core::fit;
    let options = fit_options(a)?;
    let j = &a.joint;
    if a.data.len() == 1 && !j.any() {
        return Ok(Fitted::One(fit::fit(&read(&a.data[0])?, &options)?));
    }
    let (records, joint) = records_of(a, options)?;
    Ok(Fitted::Joint(fit::fit_records(&records, &joint)?))
}

/// The records `fit`'s flags name (fitted, then validation), with their commands and
/// window, and the joint fit's options.
fn records_of(
    a: &super::args::FitArgs,
    options: hydroservo_core::fit::FitOptions,
) -> Result<
    (
        Vec<hydroservo_core::fit::Record>,
        hydroservo_core::fit::JointOptions,
    ),
    CliError,
> {
    use hydroservo_core::fit::{FitWindow, JointOptions, Record, Role};
    let j = &a.joint;
    let paths: Vec<(&std::path::PathBuf, Role)> = a
        .data
        .iter()
        .map(|p| (p, Role::Fitted))
        .chain(j.validate.iter().map(|p| (p, Role::Validation)))
        .collect();
    // FILE=SPEC flags, each naming one of the records.
    let per_file = |flag: &str, specs: &[String], example: &str| {
        specs
            .iter()
            .map(|spec| {
                let (file, value) = spec.rsplit_once('=').ok_or_else(|| {
                    CliError::Input(format!(
                        "--{flag} {spec}: expected FILE=SPEC, such as {example}"
                    ))
                })?;
                if !paths.iter().any(|(p, _)| p.as_os_str() == file) {
                    return Err(CliError::Input(format!(
                        "--{flag} {spec}: {file} is not one of the records (--data, --validate)"
                    )));
                }
                Ok((spec.clone(), file.to_owned(), value.to_owned()))
            })
            .collect::<Result<Vec<_>, CliError>>()
    };
    let commands = per_file("command-of", &j.command_of, "B.csv=step:1e-4")?
        .into_iter()
        .map(|(spec, file, value)| {
            hydroservo_sim::Command::parse(&value)
                .map(|c| (file, c))
                .map_err(|e| CliError::Input(format!("--command-of {spec}: {e}")))
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let initials = per_file("initial-of", &j.initial_of, "B.csv=above")?
        .into_iter()
        .map(|(spec, file, value)| {
            use clap::ValueEnum as _;
            super::args::InitialArg::from_str(&value, true)
                .map(|i| (file, hydroservo_sim::InitialBacklash::from(i)))
                .map_err(|_| {
                    CliError::Input(format!(
                        "--initial-of {spec}: expected below, above or centred"
                    ))
                })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let window = FitWindow {
        from: j.from,
        to: j.to,
    };
    let mut records = Vec::new();
    for (path, role) in paths {
        let name = path.display().to_string();
        let command = commands
            .iter()
            .rev()
            .find(|(f, _)| *f == name)
            .map_or(hydroservo_sim::Command::None, |(_, c)| *c);
        let initial = initials
            .iter()
            .rev()
            .find(|(f, _)| *f == name)
            .map(|(_, i)| *i);
        records.push(Record {
            name,
            data: read(path)?,
            role,
            window,
            command,
            initial,
        });
    }
    let joint = JointOptions {
        fit: options,
        extras: hydroservo_core::fit::RecordExtras {
            offset: j.offset,
            delay: j.delay,
        },
        profile: j.profile,
    };
    Ok((records, joint))
}

/// `design`: the records fitted together, then the predicted deviations after each
/// candidate run.
pub(super) fn design(
    a: &super::args::DesignArgs,
) -> Result<hydroservo_core::fit::Design, CliError> {
    use hydroservo_core::fit::{RunKind, design, fit_records};
    if !(1..=200).contains(&a.points) {
        return Err(CliError::Input(format!(
            "--points {}: expected 1 to 200 candidates",
            a.points
        )));
    }
    let (lo, hi) = a
        .range
        .split_once(':')
        .and_then(|(l, h)| Some((l.trim().parse::<f64>().ok()?, h.trim().parse::<f64>().ok()?)))
        .filter(|(l, h)| l.is_finite() && h.is_finite())
        .ok_or_else(|| {
            CliError::Input(format!("--range {}: expected LO:HI, two numbers", a.range))
        })?;
    let kind = match a.kind {
        super::args::KindArg::Release => RunKind::Release,
        super::args::KindArg::Step => RunKind::Step,
        super::args::KindArg::Sine => RunKind::Sine,
    };
    if kind == RunKind::Sine && !(lo > 0.0 && hi > 0.0) {
        return Err(CliError::Input(format!(
            "--range {}: sine frequencies must be above 0 Hz",
            a.range
        )));
    }
    let n = a.points;
    let values: Vec<f64> = (0..n)
        .map(|i| {
            let w = if n == 1 {
                0.0
            } else {
                i as f64 / (n - 1) as f64
            };
            if kind == RunKind::Sine {
                lo * (hi / lo).powf(w)
            } else {
                lo + w * (hi - lo)
            }
        })
        .collect();
    let amplitude = a.amplitude.unwrap_or(1e-4);
    let candidates = kind.candidates(&values, amplitude);
    for c in &candidates {
        c.command
            .validated()
            .map_err(|e| CliError::Input(format!("--range {}: {e}", a.range)))?;
    }
    let options = fit_options(&a.fit)?;
    let (records, joint) = records_of(&a.fit, options)?;
    let f = fit_records(&records, &joint)?;
    let pairs: Vec<_> = values.into_iter().zip(candidates).collect();
    Ok(design(&f, options.model, options.initial_backlash, &pairs)?)
}

/// `bode`: the frequency response at one amplitude, one row per frequency.
pub(super) fn bode(a: &super::args::BodeArgs) -> Result<Vec<BodeRow>, CliError> {
    if !(2..=10_000).contains(&a.points) {
        return Err(CliError::Input(format!(
            "--points {}: expected 2 to 10000 frequencies",
            a.points
        )));
    }
    let plant = a.plant.plant()?;
    let mut scenario = Scenario::new(plant, a.h, a.x0);
    scenario.initial_backlash = a.initial.into();
    let scenario = scenario.validated()?;
    if !(a.amplitude.is_finite() && a.amplitude > 0.0) {
        return Err(CliError::Input(format!(
            "--amplitude {}: expected a positive amplitude in m",
            a.amplitude
        )));
    }
    let frequencies = forced::log_frequencies(a.from, a.to, a.points)?;
    hydroservo_core::parallel::map(&frequencies, |&f| {
        forced::bode_row(&scenario, a.amplitude, f, Method::Exact)
    })
    .into_iter()
    .map(|row| Ok(row?))
    .collect()
}

/// `speed`: the core's cases timed by the process's clock.
pub(super) fn speed(
    a: &super::args::SpeedArgs,
) -> Result<Vec<hydroservo_sim::speed::Figure>, CliError> {
    if !(a.budget.is_finite() && (0.0..=600.0).contains(&a.budget)) {
        return Err(CliError::Input(format!(
            "--budget {}: expected 0 to 600 seconds",
            a.budget
        )));
    }
    let start = std::time::Instant::now();
    let now = || start.elapsed().as_secs_f64();
    Ok(hydroservo_sim::speed::measure(&now, a.budget)?)
}
