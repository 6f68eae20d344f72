//! The command line as clap reads it: the subcommands, their flags (SI units) and the
//! conversions of the flags into the core's types.

use clap::{Args, Parser, Subcommand, ValueEnum};

use super::CliError;
use hydroservo_sim::paper::PaperValues;
use hydroservo_sim::{
    InitialBacklash, Method, Order, PhysicalParams, Plant, Rk4Backlash, SimError,
};

#[derive(Parser)]
#[command(
    name = "hydroservo-cli",
    version,
    about = "Hydraulic positional servomechanism with hysteresis backlash and air-in-oil \
             compressibility: the paper's model, exact and RK4 integration, and its analyses. \
             SI units throughout (m, s, Pa)."
)]
pub(super) struct Cli {
    /// Threads for the studies (sweep, map, bode, the design's candidates, the fit's
    /// profiles); default every core (or RAYON_NUM_THREADS). The output is the same on
    /// any number.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Verb,
}

#[derive(Subcommand)]
pub(super) enum Verb {
    /// The linear element at air ratio v: T2, ζ, K and the Hurwitz margin (Table 1 formulas).
    #[command(allow_negative_numbers = true)]
    Params(ParamsArgs),
    /// Table 1: the paper's printed rows beside the formulas, with relative errors.
    #[command(allow_negative_numbers = true)]
    Table1(PhysJsonArgs),
    /// The air ratio v* at which the loop without backlash loses stability (2ζ = K·T2).
    #[command(allow_negative_numbers = true)]
    Hurwitz(PhysJsonArgs),
    /// Simulate one run and print its samples (CSV or JSON).
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
    /// The second-order limit cycle: amplitude (m), period (s), stability.
    #[command(allow_negative_numbers = true)]
    LimitCycle(LimitCycleArgs),
    /// Third-order critical values: critical x0 and critical oscillation amplitude.
    #[command(allow_negative_numbers = true)]
    Critical(CriticalArgs),
    /// Every table of the paper (1, 3, 4, 5, 6) beside the model, with relative errors and
    /// the explanation of each gap.
    #[command(allow_negative_numbers = true)]
    Reproduce(ReproduceArgs),
    /// A sweep as CSV, the same table the app's Sweeps view exports: the second-order
    /// limit cycle over K·T, or the third-order critical values over v, each with the
    /// describing-function prediction. Without --from and --to it is the app's own sweep
    /// (K·T from just above the threshold 3.0448 to 1e4, 60 values; v from 1.02·v* to
    /// 5 %, 50 values; both geometric).
    #[command(allow_negative_numbers = true)]
    Sweep(SweepArgs),
    /// The stability map as CSV, the table the app's Stability map view exports: for each
    /// v, x0_c/h and the critical x0 (µm) at each h.
    #[command(allow_negative_numbers = true)]
    Map(MapArgs),
    /// Joins the shards of a `sweep` or `map` (written with --shard I/N, in any order)
    /// into the table the unsharded command prints.
    Merge(MergeArgs),
    /// Identification: fit h, v (or K, T, ζ) and x0 to a measured response x(t) read from
    /// a CSV file with a header (t, x in s and m, or unit-suffixed names such as t_s,
    /// x_m, "t (ms)", "x (um)"; the app's run export and `simulate`'s output read as they
    /// are). The release is the file's first sample, from rest.
    #[command(allow_negative_numbers = true)]
    Fit(FitArgs),
    /// Experiment design: the records fitted as `fit` fits them, then for each candidate
    /// next run (releases from x0 over --range, steps of a size over it, or sines of
    /// --amplitude at frequencies over it) the one-sigma deviations of h and v (or K, T,
    /// ζ) predicted after it from the Fisher information; the best for h is marked.
    #[command(allow_negative_numbers = true)]
    Design(DesignArgs),
    /// The closed loop's frequency response to a sine command of one amplitude: per
    /// frequency the simulated fundamental's gain and phase (a run from x0 at rest to a
    /// periodic steady state), the linear loop's (h = 0) and every describing-function
    /// solution. CSV, or JSON with --json.
    #[command(allow_negative_numbers = true)]
    Bode(BodeArgs),
    /// The core's speed: the median time of critical, a limit cycle, RK4 steps and a
    /// 20-period exact run, timed as the web page times them (its `speed()`), so that the
    /// two divide into a wasm/native ratio. Build with --release for figures that mean
    /// anything.
    Speed(SpeedArgs),
}

// `fit`.
#[derive(Args)]
pub(super) struct FitArgs {
    /// A measured response (CSV). Given more than once, the records are fitted together:
    /// h, v (or K, T, ζ) shared, each record's own x0.
    #[arg(long, required = true)]
    pub data: Vec<std::path::PathBuf>,
    #[command(flatten)]
    pub joint: JointArgs,
    /// 2 (incompressible) or 3 (compressible).
    #[arg(long, default_value_t = 3)]
    pub order: u8,
    /// Fit K, T (and ζ, third order) directly instead of v through the physical data.
    /// The second order is always fitted by hand.
    #[arg(long)]
    pub by_hand: bool,
    /// The backlash's state at the release.
    #[arg(long, value_enum, default_value_t = InitialArg::Below)]
    pub initial: InitialArg,
    /// How many of the screened starts are polished (1–20).
    #[arg(long, default_value_t = 5)]
    pub starts: usize,
    #[command(flatten)]
    pub phys: PhysArgs,
    #[arg(long)]
    pub json: bool,
}

// `design`.
#[derive(Args)]
pub(super) struct DesignArgs {
    #[command(flatten)]
    pub fit: FitArgs,
    /// The candidate runs.
    #[arg(long, value_enum, default_value_t = KindArg::Release)]
    pub kind: KindArg,
    /// LO:HI: x0 (m) of a release, the size (m) of a step, the frequency (Hz) of a sine.
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Candidates over the range (linear; geometric for frequencies), 1–200.
    #[arg(long, default_value_t = 20)]
    pub points: usize,
    /// A sine's amplitude (m).
    #[arg(long)]
    pub amplitude: Option<f64>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum KindArg {
    Release,
    Step,
    Sine,
}

/// `fit`'s flags of a joint fit: with any of them (or a second --data) the records are
/// fitted together and the output has records, profile, correlation and validation_rms.
#[derive(Args)]
pub(super) struct JointArgs {
    /// A record of the same servo predicted from the fitted ones (its own x0 and offset
    /// fitted, the plant held), its residual RMS reported: validation. May be repeated.
    #[arg(long)]
    pub validate: Vec<std::path::PathBuf>,
    /// The command a record was made under, FILE=SPEC (SPEC as `simulate --command`:
    /// step:A, ramp:R, sine:A:F in SI units). May be repeated; the others are releases.
    #[arg(long, value_name = "FILE=SPEC")]
    pub command_of: Vec<String>,
    /// The backlash's state at a record's release, FILE=below|above|centred (the others:
    /// --initial). May be repeated.
    #[arg(long, value_name = "FILE=STATE")]
    pub initial_of: Vec<String>,
    /// Fit a constant sensor offset per record (m).
    #[arg(long)]
    pub offset: bool,
    /// Fit a time delay per record (s): its release that long after its first sample.
    #[arg(long)]
    pub delay: bool,
    /// Compare each record from this time on (s from its first sample; the model is
    /// still released at the first sample).
    #[arg(long)]
    pub from: Option<f64>,
    /// Compare each record up to this time (s from its first sample).
    #[arg(long)]
    pub to: Option<f64>,
    /// Profile-likelihood intervals (68 % and 95 %) of h and v (or K, T, ζ).
    #[arg(long)]
    pub profile: bool,
}

impl JointArgs {
    /// Whether any flag of the joint fit is given.
    pub fn any(&self) -> bool {
        !self.validate.is_empty()
            || !self.command_of.is_empty()
            || !self.initial_of.is_empty()
            || self.offset
            || self.delay
            || self.from.is_some()
            || self.to.is_some()
            || self.profile
    }
}

// `params`.
#[derive(Args)]
pub(super) struct ParamsArgs {
    /// Air volume ratio v, a fraction in [0, 1) (0.02 is 2 %).
    #[arg(long)]
    pub v: f64,
    #[command(flatten)]
    pub phys: PhysArgs,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

// `table1` and `hurwitz`: the physical data only.
#[derive(Args)]
pub(super) struct PhysJsonArgs {
    #[command(flatten)]
    pub phys: PhysArgs,
    #[arg(long)]
    pub json: bool,
}

// `simulate`.
#[derive(Args)]
pub(super) struct SimulateArgs {
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Backlash half-width h (m).
    #[arg(long, allow_hyphen_values = true)]
    pub h: f64,
    /// Initial displacement x0 (m).
    #[arg(long, allow_hyphen_values = true)]
    pub x0: f64,
    /// Initial backlash output x_k(0) (m); default x0 − h (arrived from below).
    #[arg(long, allow_hyphen_values = true)]
    pub xk0: Option<f64>,
    /// Simulated duration (s).
    #[arg(long)]
    pub t_end: f64,
    /// RK4 step (s), and the output interval unless --sample is given.
    /// Default: T/20 for RK4; output interval T/20 for the exact method.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Output interval (s).
    #[arg(long)]
    pub sample: Option<f64>,
    #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
    pub method: MethodArg,
    /// How the backlash enters an RK4 step.
    #[arg(long, value_enum, default_value_t = Rk4Arg::Clamp)]
    pub rk4_backlash: Rk4Arg,
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// The command x_a(t) to follow: none, step:A, ramp:R or sine:A:F (A in m, R in m/s,
    /// F in Hz), as the app's links write it. With one, the CSV has an xa_m column and the
    /// JSON an xa key.
    #[arg(long, value_parser = hydroservo_sim::Command::parse, default_value = "none", allow_hyphen_values = true)]
    pub command: hydroservo_sim::Command,
    #[command(flatten)]
    pub wav: super::wav::WavArgs,
}

// `bode`.
#[derive(Args)]
pub(super) struct BodeArgs {
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Backlash half-width h (m).
    #[arg(long, allow_hyphen_values = true)]
    pub h: f64,
    /// The command's amplitude A (m).
    #[arg(long, allow_hyphen_values = true)]
    pub amplitude: f64,
    /// The lowest frequency (Hz).
    #[arg(long)]
    pub from: f64,
    /// The highest frequency (Hz).
    #[arg(long)]
    pub to: f64,
    /// How many frequencies, log-spaced from --from to --to.
    #[arg(long, default_value_t = 30)]
    pub points: usize,
    /// The run's initial displacement x0 (m); the backlash starts as --initial says.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub x0: f64,
    /// The backlash's state at the start.
    #[arg(long, value_enum, default_value_t = InitialArg::Below)]
    pub initial: InitialArg,
    #[arg(long)]
    pub json: bool,
}

// `limit-cycle`.
#[derive(Args)]
pub(super) struct LimitCycleArgs {
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Backlash half-width h (m).
    #[arg(long, allow_hyphen_values = true)]
    pub h: f64,
    #[arg(long)]
    pub json: bool,
}

// `critical`.
#[derive(Args)]
pub(super) struct CriticalArgs {
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Backlash half-width h (m).
    #[arg(long, allow_hyphen_values = true)]
    pub h: f64,
    /// Initial backlash state: arrived at x0 from below (x_k = x0 − h) or above.
    #[arg(long, value_enum, default_value_t = InitialArg::Below)]
    pub initial: InitialArg,
    #[arg(long, value_enum, default_value_t = MethodArg::Exact)]
    pub method: MethodArg,
    /// RK4 step (s) for --method rk4; default T/20.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Relative tolerance of x0_c.
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    #[arg(long)]
    pub json: bool,
}

// `reproduce`.
#[derive(Args)]
pub(super) struct ReproduceArgs {
    /// Third-order parameters for Tables 4–6.
    #[arg(long, value_enum, default_value_t = ValuesArg::Runs)]
    pub values: ValuesArg,
    #[arg(long)]
    pub json: bool,
}

// `sweep`.
#[derive(Args)]
pub(super) struct SweepArgs {
    /// What to sweep.
    #[arg(long, value_enum)]
    pub over: SweepArg,
    /// First value (K·T, or v as a fraction).
    #[arg(long, allow_hyphen_values = true, requires = "to")]
    pub from: Option<f64>,
    /// Last value.
    #[arg(long, allow_hyphen_values = true, requires = "from")]
    pub to: Option<f64>,
    /// Number of values (2 to 10000); default 50, or the app's count without a range.
    #[arg(long)]
    pub n: Option<usize>,
    /// Space the values geometrically (the app's sweeps always are).
    #[arg(long)]
    pub log: bool,
    /// Initial backlash state (v sweep).
    #[arg(long, value_enum, default_value_t = InitialArg::Below)]
    pub initial: InitialArg,
    /// Only this share of the rows, I of N (1 ≤ I ≤ N): rows I, I + N, I + 2N, … of the
    /// table, after a first line `# hydroservo shard I/N of M rows` that `merge` reads.
    #[arg(long, value_parser = super::shard::parse)]
    pub shard: Option<super::shard::Shard>,
    #[command(flatten)]
    pub phys: PhysArgs,
}

// `speed`.
#[derive(Args)]
pub(super) struct SpeedArgs {
    /// Seconds spent on each case (at least five runs each).
    #[arg(long, default_value_t = 1.0)]
    pub budget: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

// `map`.
#[derive(Args)]
pub(super) struct MapArgs {
    /// Smallest v (fraction); default just above the Hurwitz boundary v*.
    #[arg(long, allow_hyphen_values = true)]
    pub v_from: Option<f64>,
    /// Largest v (fraction); default 0.05 (or 1.5 × the smallest v when that is more).
    #[arg(long, allow_hyphen_values = true)]
    pub v_to: Option<f64>,
    /// Number of v values (2 to 10000), geometrically spaced.
    #[arg(long, default_value_t = hydroservo_core::session::studies::spec::V_POINTS)]
    pub n: usize,
    /// Backlash half-widths h (m), comma-separated; default 1e-5,2e-5,3e-5,4e-5.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub h: Option<Vec<f64>>,
    #[arg(long, value_enum, default_value_t = InitialArg::Below)]
    pub initial: InitialArg,
    /// Only this share of the rows, I of N (1 ≤ I ≤ N): rows I, I + N, I + 2N, … of the
    /// table, after a first line `# hydroservo shard I/N of M rows` that `merge` reads.
    #[arg(long, value_parser = super::shard::parse)]
    pub shard: Option<super::shard::Shard>,
    #[command(flatten)]
    pub phys: PhysArgs,
}

// `merge`.
#[derive(Args)]
pub(super) struct MergeArgs {
    /// The shards' files, every one of I = 1..N once, in any order.
    #[arg(required = true)]
    pub files: Vec<std::path::PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum SweepArg {
    /// Second order: limit-cycle A/h and P/T over K·T.
    Kt,
    /// Third order: x0_c/h, A*/h over the air ratio v.
    V,
}

/// Checks a `--n` count of values.
pub(super) fn check_count(n: usize) -> Result<(), CliError> {
    if (2..=10_000).contains(&n) {
        Ok(())
    } else {
        Err(CliError::Input(format!(
            "--n = {n}: expected 2 to 10000 values"
        )))
    }
}

/// Physical data; each flag overrides one default (the values that reproduce Table 1).
#[derive(Args, Clone, Copy)]
pub(super) struct PhysArgs {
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
    /// The physical data: the defaults with the flags given.
    pub(super) fn params(&self) -> Result<PhysicalParams, SimError> {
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
pub(super) struct PlantArgs {
    /// 2 (incompressible) or 3 (compressible).
    #[arg(long, default_value_t = 3)]
    order: u8,
    /// Air volume ratio v (fraction); sets K, T, ζ from the physical data.
    #[arg(long, conflicts_with_all = ["k", "t"])]
    pub v: Option<f64>,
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
    /// The linear element the flags describe.
    pub(super) fn plant(&self) -> Result<Plant, CliError> {
        let order = Order::from_number(self.order)?;
        match (self.v, self.k, self.t) {
            (Some(v), _, _) => Ok(self.phys.params()?.plant(order, v)?),
            (None, Some(k), Some(t)) => match order {
                Order::Second => {
                    if self.two_zeta.is_some() {
                        return Err(CliError::Input(
                            "--two-zeta is for the third order only".into(),
                        ));
                    }
                    Ok(Plant::second(k, t)?)
                }
                Order::Third => {
                    let Some(tz) = self.two_zeta else {
                        return Err(CliError::Input(
                            "the third order with --k and --t needs --two-zeta".into(),
                        ));
                    };
                    Ok(Plant::third(k, t, 0.5 * tz)?)
                }
            },
            _ => Err(CliError::Input(
                "give either --v V, or --k K and --t T (and --two-zeta Z for order 3)".into(),
            )),
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum MethodArg {
    Exact,
    Rk4,
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum Rk4Arg {
    Clamp,
    Hold,
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum Format {
    Csv,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum InitialArg {
    Below,
    Above,
    /// The play centred on x0 (x_k = x0).
    Centred,
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum ValuesArg {
    /// K = 1000, 2ζ = 0.483438 (what the paper's runs used).
    Runs,
    /// The printed Table 1 row at v = 2 %.
    Table1,
}

/// The integrator: exact, or RK4 at `dt` (default T/20).
pub(super) fn method(arg: MethodArg, dt: Option<f64>, backlash: Rk4Arg, plant: &Plant) -> Method {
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

impl From<InitialArg> for InitialBacklash {
    fn from(i: InitialArg) -> Self {
        match i {
            InitialArg::Below => Self::FromBelow,
            InitialArg::Above => Self::FromAbove,
            InitialArg::Centred => Self::Centred,
        }
    }
}

impl From<ValuesArg> for PaperValues {
    fn from(v: ValuesArg) -> Self {
        match v {
            ValuesArg::Runs => Self::Runs,
            ValuesArg::Table1 => Self::Table1,
        }
    }
}
