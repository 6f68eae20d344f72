//! `hydroservo-cli`: the simulation core from the command line. SI units in and out.
//!
//! Every subcommand has `--help`; `--json` gives machine-readable output. Bad input is a
//! clear message on stderr and exit code 2. The binary (`src/bin/hydroservo-cli.rs`) only
//! calls [`main`]; [`run_args`] is the same without the process, for tests.

use std::io::Write as _;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use serde_json::{Value, json};

use crate::session::studies::{self, Table};
use crate::sim::{
    self, InitialBacklash, Method, Order, PhysicalParams, Plant, Rk4Backlash, Scenario, SimError,
    SimOptions,
    analysis::{self, CriticalReport},
    paper::{self, PaperValues, Reproduction},
};

#[derive(Parser)]
#[command(
    name = "hydroservo-cli",
    version,
    about = "Hydraulic positional servomechanism with hysteresis backlash and air-in-oil \
             compressibility: the paper's model, exact and RK4 integration, and its analyses. \
             SI units throughout (m, s, Pa)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The linear element at air ratio v: T2, ζ, K and the Hurwitz margin (Table 1 formulas).
    #[command(allow_negative_numbers = true)]
    Params {
        /// Air volume ratio v, a fraction in [0, 1) (0.02 is 2 %).
        #[arg(long)]
        v: f64,
        #[command(flatten)]
        phys: PhysArgs,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Table 1: the paper's printed rows beside the formulas, with relative errors.
    #[command(allow_negative_numbers = true)]
    Table1 {
        #[command(flatten)]
        phys: PhysArgs,
        #[arg(long)]
        json: bool,
    },
    /// The air ratio v* at which the loop without backlash loses stability (2ζ = K·T2).
    #[command(allow_negative_numbers = true)]
    Hurwitz {
        #[command(flatten)]
        phys: PhysArgs,
        #[arg(long)]
        json: bool,
    },
    /// Simulate one run and print its samples (CSV or JSON).
    #[command(allow_negative_numbers = true)]
    Simulate {
        #[command(flatten)]
        plant: PlantArgs,
        /// Backlash half-width h (m).
        #[arg(long, allow_hyphen_values = true)]
        h: f64,
        /// Initial displacement x0 (m).
        #[arg(long, allow_hyphen_values = true)]
        x0: f64,
        /// Initial backlash output x_k(0) (m); default x0 − h (arrived from below).
        #[arg(long, allow_hyphen_values = true)]
        xk0: Option<f64>,
        /// Simulated duration (s).
        #[arg(long)]
        t_end: f64,
        /// RK4 step (s), and the output interval unless --sample is given.
        /// Default: T/20 for RK4; output interval T/20 for the exact method.
        #[arg(long)]
        dt: Option<f64>,
        /// Output interval (s).
        #[arg(long)]
        sample: Option<f64>,
        #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
        method: MethodArg,
        /// How the backlash enters an RK4 step.
        #[arg(long, value_enum, default_value_t = Rk4Arg::Clamp)]
        rk4_backlash: Rk4Arg,
        #[arg(long, value_enum, default_value_t = Format::Csv)]
        format: Format,
    },
    /// The second-order limit cycle: amplitude (m), period (s), stability.
    #[command(allow_negative_numbers = true)]
    LimitCycle {
        #[command(flatten)]
        plant: PlantArgs,
        /// Backlash half-width h (m).
        #[arg(long, allow_hyphen_values = true)]
        h: f64,
        #[arg(long)]
        json: bool,
    },
    /// Third-order critical values: critical x0 and critical oscillation amplitude.
    #[command(allow_negative_numbers = true)]
    Critical {
        #[command(flatten)]
        plant: PlantArgs,
        /// Backlash half-width h (m).
        #[arg(long, allow_hyphen_values = true)]
        h: f64,
        /// Initial backlash state: arrived at x0 from below (x_k = x0 − h) or above.
        #[arg(long, value_enum, default_value_t = InitialArg::Below)]
        initial: InitialArg,
        #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
        method: MethodArg,
        /// RK4 step (s) for --method rk4; default T/20.
        #[arg(long)]
        dt: Option<f64>,
        /// Relative tolerance of x0_c.
        #[arg(long, default_value_t = 1e-9)]
        tol: f64,
        #[arg(long)]
        json: bool,
    },
    /// Every table of the paper (1, 3, 4, 5, 6) beside the model, with relative errors and
    /// the explanation of each gap.
    #[command(allow_negative_numbers = true)]
    Reproduce {
        /// Third-order parameters for Tables 4–6.
        #[arg(long, value_enum, default_value_t = ValuesArg::Runs)]
        values: ValuesArg,
        #[arg(long)]
        json: bool,
    },
    /// A sweep as CSV, the same table the app's Sweeps view exports: the second-order
    /// limit cycle over K·T, or the third-order critical values over v, each with the
    /// describing-function prediction.
    #[command(allow_negative_numbers = true)]
    Sweep {
        /// What to sweep.
        #[arg(long, value_enum)]
        over: SweepArg,
        /// First value (K·T, or v as a fraction).
        #[arg(long, allow_hyphen_values = true)]
        from: f64,
        /// Last value.
        #[arg(long, allow_hyphen_values = true)]
        to: f64,
        /// Number of values (2 to 10000).
        #[arg(long, default_value_t = 50)]
        n: usize,
        /// Space the values geometrically.
        #[arg(long)]
        log: bool,
        /// Initial backlash state (v sweep).
        #[arg(long, value_enum, default_value_t = InitialArg::Below)]
        initial: InitialArg,
        #[command(flatten)]
        phys: PhysArgs,
    },
    /// The stability map as CSV, the table the app's Stability map view exports: for each
    /// v, x0_c/h and the critical x0 (µm) at each h.
    #[command(allow_negative_numbers = true)]
    Map {
        /// Smallest v (fraction); default just above the Hurwitz boundary v*.
        #[arg(long, allow_hyphen_values = true)]
        v_from: Option<f64>,
        /// Largest v (fraction).
        #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
        v_to: f64,
        /// Number of v values (2 to 10000), geometrically spaced.
        #[arg(long, default_value_t = 50)]
        n: usize,
        /// Backlash half-widths h (m), comma-separated.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "1e-5,2e-5,3e-5,4e-5",
            allow_hyphen_values = true
        )]
        h: Vec<f64>,
        #[arg(long, value_enum, default_value_t = InitialArg::Below)]
        initial: InitialArg,
        #[command(flatten)]
        phys: PhysArgs,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum SweepArg {
    /// Second order: limit-cycle A/h and P/T over K·T.
    Kt,
    /// Third order: x0_c/h, A*/h over the air ratio v.
    V,
}

fn check_count(n: usize) -> Result<(), SimError> {
    if (2..=10_000).contains(&n) {
        Ok(())
    } else {
        Err(SimError::Invalid(format!(
            "--n = {n}: expected 2 to 10000 values"
        )))
    }
}

fn initial(i: InitialArg) -> InitialBacklash {
    match i {
        InitialArg::Below => InitialBacklash::FromBelow,
        InitialArg::Above => InitialBacklash::FromAbove,
    }
}

/// Physical data; each flag overrides one default (the values that reproduce Table 1).
#[derive(Args, Clone, Copy)]
struct PhysArgs {
    /// Supply pressure p0 (Pa).
    #[arg(long)]
    p0: Option<f64>,
    /// Larger piston area A10 (m²).
    #[arg(long)]
    area: Option<f64>,
    /// Reduced mass m (kg).
    #[arg(long)]
    mass: Option<f64>,
    /// Cylinder volume V (m³).
    #[arg(long)]
    volume: Option<f64>,
    /// Pure-oil compressibility β0 (1/Pa).
    #[arg(long)]
    beta0: Option<f64>,
    /// Viscous friction B (N·s/m).
    #[arg(long)]
    friction: Option<f64>,
    /// Atmospheric pressure p_a (Pa).
    #[arg(long)]
    pa: Option<f64>,
    /// Valve negative overlap ε0 (m).
    #[arg(long)]
    overlap: Option<f64>,
    /// Valve speed amplification D0 (1/s).
    #[arg(long)]
    speed_gain: Option<f64>,
}

impl PhysArgs {
    fn params(&self) -> Result<PhysicalParams, SimError> {
        let mut p = PhysicalParams::default();
        let set = |field: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *field = v;
            }
        };
        set(&mut p.supply_pressure, self.p0);
        set(&mut p.piston_area, self.area);
        set(&mut p.mass, self.mass);
        set(&mut p.cylinder_volume, self.volume);
        set(&mut p.oil_compressibility, self.beta0);
        set(&mut p.viscous_friction, self.friction);
        set(&mut p.atmospheric_pressure, self.pa);
        set(&mut p.valve_overlap, self.overlap);
        set(&mut p.speed_gain, self.speed_gain);
        p.validated()
    }
}

/// The linear element: from physical data at air ratio v, or K, T (and 2ζ) directly.
#[derive(Args, Clone, Copy)]
struct PlantArgs {
    /// 2 (incompressible) or 3 (compressible).
    #[arg(long, default_value_t = 3)]
    order: u8,
    /// Air volume ratio v (fraction); sets K, T, ζ from the physical data.
    #[arg(long, conflicts_with_all = ["k", "t"])]
    v: Option<f64>,
    /// Open-loop gain K (1/s).
    #[arg(long, requires = "t")]
    k: Option<f64>,
    /// Time constant T (s).
    #[arg(long, requires = "k")]
    t: Option<f64>,
    /// 2ζ (third order, with --k and --t).
    #[arg(long)]
    two_zeta: Option<f64>,
    #[command(flatten)]
    phys: PhysArgs,
}

impl PlantArgs {
    fn plant(&self) -> Result<Plant, SimError> {
        let order = Order::from_number(self.order)?;
        match (self.v, self.k, self.t) {
            (Some(v), _, _) => self.phys.params()?.plant(order, v),
            (None, Some(k), Some(t)) => match order {
                Order::Second => {
                    if self.two_zeta.is_some() {
                        return Err(SimError::Invalid(
                            "--two-zeta is for the third order only".into(),
                        ));
                    }
                    Plant::second(k, t)
                }
                Order::Third => {
                    let Some(tz) = self.two_zeta else {
                        return Err(SimError::Invalid(
                            "the third order with --k and --t needs --two-zeta".into(),
                        ));
                    };
                    Plant::third(k, t, 0.5 * tz)
                }
            },
            _ => Err(SimError::Invalid(
                "give either --v V, or --k K and --t T (and --two-zeta Z for order 3)".into(),
            )),
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Exact,
    Rk4,
}

#[derive(Clone, Copy, ValueEnum)]
enum Rk4Arg {
    Clamp,
    Hold,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Csv,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum InitialArg {
    Below,
    Above,
}

#[derive(Clone, Copy, ValueEnum)]
enum ValuesArg {
    /// K = 1000, 2ζ = 0.483438 (what the paper's runs used).
    Runs,
    /// The printed Table 1 row at v = 2 %.
    Table1,
}

fn method(arg: MethodArg, dt: Option<f64>, backlash: Rk4Arg, plant: &Plant) -> Method {
    match arg {
        MethodArg::Exact => Method::Exact,
        MethodArg::Rk4 => Method::Rk4 {
            dt: dt.unwrap_or(plant.time_constant / 20.0),
            backlash: match backlash {
                Rk4Arg::Clamp => Rk4Backlash::Clamp,
                Rk4Arg::Hold => Rk4Backlash::Hold,
            },
        },
    }
}

/// Why a command line gave no output.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The arguments do not parse (clap's message, with the usage), or `--help` and
    /// `--version`, whose text is the message.
    #[error("{0}")]
    Usage(String),
    /// The command was refused or failed in the core.
    #[error("{0}")]
    Sim(#[from] SimError),
}

/// Runs one command line (`args` without the program name) and returns what it prints.
pub fn run_args<I, T>(args: I) -> Result<String, CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let argv = std::iter::once(std::ffi::OsString::from("hydroservo-cli"))
        .chain(args.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(argv).map_err(|e| CliError::Usage(e.to_string()))?;
    let mut out = String::new();
    run(cli.command, &mut out)?;
    Ok(out)
}

/// The `hydroservo-cli` program: parses the process's arguments, prints the output, and
/// exits with 0, or 2 after a message on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut out = String::new();
    match run(cli.command, &mut out) {
        Ok(()) => {
            let mut stdout = std::io::stdout().lock();
            if stdout.write_all(out.as_bytes()).is_err() {
                return ExitCode::from(1);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn push_json(out: &mut String, v: &Value) {
    out.push_str(&serde_json::to_string_pretty(v).unwrap_or_default());
    out.push('\n');
}

fn plant_json(v: Option<f64>, p: &Plant) -> Value {
    json!({
        "v": v,
        "order": p.order.number(),
        "T": p.time_constant,
        "zeta": if p.order == Order::Third { Some(p.zeta) } else { None },
        "two_zeta": if p.order == Order::Third { Some(p.two_zeta()) } else { None },
        "K": p.gain,
        "KT": p.kt(),
        "hurwitz_margin": if p.order == Order::Third { Some(p.hurwitz_margin()) } else { None },
        "stable": p.is_hurwitz_stable(),
    })
}

fn run(command: Command, out: &mut String) -> Result<(), SimError> {
    use std::fmt::Write as _;
    match command {
        Command::Params { v, phys, json } => {
            let p = phys.params()?.third_order(v)?;
            if json {
                push_json(out, &plant_json(Some(v), &p));
            } else {
                writeln!(
                    out,
                    "v = {:.4} %: T2 = {:.6e} s, ζ = {:.6}, 2ζ = {:.6}, K = {:.4} 1/s, K·T2 = {:.6}\n\
                     Hurwitz margin 2ζ − K·T2 = {:+.6}: the loop without backlash is {}",
                    v * 100.0,
                    p.time_constant,
                    p.zeta,
                    p.two_zeta(),
                    p.gain,
                    p.kt(),
                    p.hurwitz_margin(),
                    if p.is_hurwitz_stable() { "stable" } else { "unstable" }
                )
                .ok();
            }
        }
        Command::Table1 { phys, json } => {
            let r = paper::table1(&phys.params()?)?;
            write_reproductions(out, &[r], json);
        }
        Command::Hurwitz { phys, json } => {
            let v = phys.params()?.hurwitz_boundary()?;
            if json {
                push_json(
                    out,
                    &json!({ "v_critical": v, "paper_v_critical": paper::PAPER_V_CRITICAL }),
                );
            } else {
                match v {
                    Some(v) => writeln!(
                        out,
                        "v* = {v:.8} ({:.4} %): 2ζ = K·T2 there; below it the loop without \
                         backlash is stable (the paper states 1.48 %)",
                        v * 100.0
                    ),
                    None => writeln!(out, "the Hurwitz margin keeps its sign for 0 ≤ v ≤ 0.999"),
                }
                .ok();
            }
        }
        Command::Simulate {
            plant,
            h,
            x0,
            xk0,
            t_end,
            dt,
            sample,
            method: m,
            rk4_backlash,
            format,
        } => {
            let p = plant.plant()?;
            let mut scenario = Scenario::new(p, h, x0);
            if let Some(xk) = xk0 {
                scenario.initial_backlash = InitialBacklash::Output(xk);
            }
            let method = method(m, dt, rk4_backlash, &p);
            let sample_interval = sample.or(dt).unwrap_or(p.time_constant / 20.0);
            let options = SimOptions {
                duration: t_end,
                sample_interval,
                method,
                max_samples: 1_000_000,
                ..SimOptions::default()
            };
            let run = sim::simulate(&scenario, &options)?;
            match format {
                Format::Csv => {
                    out.push_str("t_s,x_m,v_m_per_s,a_m_per_s2,xk_m,mode\n");
                    for s in &run.samples {
                        writeln!(
                            out,
                            "{:e},{:e},{:e},{:e},{:e},{}",
                            s.t,
                            s.x,
                            s.v,
                            s.a,
                            s.xk,
                            s.mode.name()
                        )
                        .ok();
                    }
                    if let sim::StopReason::Diverged { .. } = run.stop {
                        eprintln!("note: {}", run.stop.describe());
                    }
                }
                Format::Json => push_json(
                    out,
                    &json!({
                        "plant": plant_json(plant.v, &p),
                        "h": h, "x0": x0, "xk0": scenario.initial_output(),
                        "sample_interval": run.sample_interval,
                        "stop": run.stop.describe(),
                        "diverged": matches!(run.stop, sim::StopReason::Diverged { .. }),
                        "events_total": run.events_total,
                        "events": run.events,
                        "samples": run.samples,
                    }),
                ),
            }
        }
        Command::LimitCycle { plant, h, json } => {
            let p = plant.plant()?;
            let r = analysis::limit_cycle(&p, h, Method::Exact)?;
            if json {
                push_json(
                    out,
                    &json!({
                        "amplitude": r.cycle.map(|c| c.amplitude),
                        "period": r.cycle.map(|c| c.period),
                        "stable": r.cycle.map(|c| c.stable),
                        "multiplier": r.cycle.map(|c| c.multiplier),
                        "amplitude_ratio": r.cycle.map(|c| c.amplitude / h),
                        "KT": r.kt,
                        "reason": r.reason,
                    }),
                );
            } else {
                match r.cycle {
                    Some(c) => writeln!(
                        out,
                        "limit cycle: amplitude {:.6e} m (A/h = {:.6}), period {:.6e} s, {} \
                         (dA'/dA = {:.4}); K·T = {:.4}",
                        c.amplitude,
                        c.amplitude / h,
                        c.period,
                        if c.stable { "stable" } else { "unstable" },
                        c.multiplier,
                        r.kt
                    ),
                    None => writeln!(out, "{}", r.reason),
                }
                .ok();
            }
        }
        Command::Critical {
            plant,
            h,
            initial,
            method: m,
            dt,
            tol,
            json,
        } => {
            let p = plant.plant()?;
            let init = match initial {
                InitialArg::Below => InitialBacklash::FromBelow,
                InitialArg::Above => InitialBacklash::FromAbove,
            };
            let method = method(m, dt, Rk4Arg::Clamp, &p);
            let r = analysis::critical(&p, h, init, method, tol)?;
            write_critical(out, &r, h, json);
        }
        Command::Reproduce { values, json } => {
            let values = match values {
                ValuesArg::Runs => PaperValues::Runs,
                ValuesArg::Table1 => PaperValues::Table1,
            };
            let all = paper::reproduce_all(&PhysicalParams::default(), values)?;
            write_reproductions(out, &all, json);
        }
        Command::Sweep {
            over,
            from,
            to,
            n,
            log,
            initial: init,
            phys,
        } => {
            check_count(n)?;
            let ok = |x: f64| x.is_finite() && (!log || x > 0.0);
            if !(ok(from) && ok(to)) {
                return Err(SimError::Invalid(format!(
                    "--from {from} --to {to}: expected finite values{}",
                    if log { ", positive with --log" } else { "" }
                )));
            }
            let values = studies::spaced(from, to, n, log);
            let table = match over {
                SweepArg::Kt => {
                    let mut job = studies::kt_sweep(values);
                    job.run_to_end();
                    first_error(job.results())?;
                    Table::of_kt_sweep(job.results())
                }
                SweepArg::V => {
                    let mut job = studies::v_sweep(phys.params()?, values, initial(init));
                    job.run_to_end();
                    first_error(job.results())?;
                    Table::of_v_sweep(job.results())
                }
            };
            out.push_str(&table.to_csv());
        }
        Command::Map {
            v_from,
            v_to,
            n,
            h,
            initial: init,
            phys,
        } => {
            check_count(n)?;
            let phys = phys.params()?;
            let lo = match v_from {
                Some(v) => v,
                None => phys.hurwitz_boundary()?.map_or(0.001, |v| v * 1.02),
            };
            if !(lo > 0.0 && v_to > lo && v_to < 1.0) {
                return Err(SimError::Invalid(format!(
                    "v from {lo} to {v_to}: expected 0 < from < to < 1"
                )));
            }
            // The app's range of h: the table is in µm, and h = 1e308 m made it print inf.
            let h_max = crate::session::settings::limits::H.1;
            if let Some(bad) = h.iter().find(|h| !(**h > 0.0 && **h <= h_max)) {
                return Err(SimError::Invalid(format!(
                    "--h {bad}: expected 0 < h ≤ {h_max} m"
                )));
            }
            let mut job = studies::v_sweep(phys, studies::spaced(lo, v_to, n, true), initial(init));
            job.run_to_end();
            first_error(job.results())?;
            out.push_str(&Table::of_map(job.results(), &h).to_csv());
        }
    }
    Ok(())
}

/// The first failed row of a sweep, as the command's error.
fn first_error<R>(rows: &[(f64, Result<R, String>)]) -> Result<(), SimError> {
    match rows
        .iter()
        .find_map(|(x, r)| r.as_ref().err().map(|e| (x, e)))
    {
        Some((x, e)) => Err(SimError::Invalid(format!("at {x}: {e}"))),
        None => Ok(()),
    }
}

fn write_critical(out: &mut String, r: &CriticalReport, h: f64, json: bool) {
    use std::fmt::Write as _;
    if json {
        push_json(
            out,
            &json!({
                "x0_critical": r.x0_critical,
                "amplitude_critical": r.orbit.map(|o| o.amplitude),
                "period": r.orbit.map(|o| o.period),
                "x0_critical_ratio": r.x0_critical.map(|x| x / h),
                "amplitude_ratio": r.orbit.map(|o| o.amplitude / h),
                "orbit": r.orbit,
                "hurwitz_margin": r.hurwitz_margin,
                "diverges_below": r.diverges_below,
                "reason": r.reason,
            }),
        );
        return;
    }
    if let Some(x0) = r.x0_critical {
        writeln!(
            out,
            "critical initial displacement x0_c = {x0:.9e} m (x0_c/h = {:.7})",
            x0 / h
        )
        .ok();
    }
    if let Some(o) = r.orbit {
        writeln!(
            out,
            "{} periodic orbit: amplitude {:.9e} m (A/h = {:.7}), period {:.6e} s, multipliers {:?}",
            if o.stable { "stable" } else { "unstable" },
            o.amplitude,
            o.amplitude / h,
            o.period,
            o.multipliers
        )
        .ok();
    }
    writeln!(out, "{}", r.reason).ok();
}

fn write_reproductions(out: &mut String, tables: &[Reproduction], json: bool) {
    use std::fmt::Write as _;
    if json {
        push_json(out, &serde_json::to_value(tables).unwrap_or(Value::Null));
        return;
    }
    for t in tables {
        writeln!(out, "\n== {}", t.title).ok();
        write!(out, "{:>10}", t.key_label).ok();
        for l in &t.value_labels {
            write!(
                out,
                " | {:>12} {:>12} {:>9}",
                format!("{l} paper"),
                "computed",
                "rel.err"
            )
            .ok();
        }
        out.push('\n');
        for row in &t.rows {
            write!(out, "{:>10.3}", row.key).ok();
            for c in &row.values {
                let comp = c.computed.map_or("none".to_owned(), |v| format!("{v:.6}"));
                let err = c.rel_error().map_or("-".to_owned(), |e| format!("{e:.2e}"));
                write!(out, " | {:>12.6} {:>12} {:>9}", c.paper, comp, err).ok();
            }
            if let Some(n) = &row.note {
                write!(out, "  ({n})").ok();
            }
            out.push('\n');
        }
        writeln!(
            out,
            "max relative error (rows without a note): {:.2e}",
            t.max_rel_error()
        )
        .ok();
        for n in &t.notes {
            writeln!(out, "note: {n}").ok();
        }
    }
}
