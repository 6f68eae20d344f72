//! `hydroservo-cli`: the simulation core from the command line. SI units in and out.
//!
//! Every subcommand has `--help`; `--json` gives machine-readable output. Bad input is a
//! clear message on stderr and exit code 2. The binary (`src/main.rs`) only calls
//! [`main`]; [`run`] and [`run_args`] are the same without the process, for tests.
//!
//! Layout: `args` is the command line as clap reads it, `commands` computes each
//! subcommand's typed result, `output` formats it (text, JSON, CSV). A new subcommand is
//! a variant of `args::Verb` with its flags, a function in each of the other two, and
//! an arm in `execute`.

use std::ffi::OsString;
use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser as _;

use hydroservo_sim::SimError;

mod args;
mod commands;
mod output;
mod shard;
mod wav;

/// The values of the `--json` outputs, for the Python package (`hydroservo-py`), whose
/// results carry the same keys as the command line's, computed by the same code.
pub mod json {
    pub use super::output::{
        bode_value, critical_value, fit_value, joint_fit_value, limit_cycle_value, plant_json,
    };
}

use args::{Cli, Format, Verb};

/// Why a command line gave no output.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The arguments do not parse (clap's message, with the usage), or `--help` and
    /// `--version`, whose text is the message.
    #[error("{0}")]
    Usage(String),
    /// The flags parse but do not make a request (a count out of range, flags that do not
    /// go together).
    #[error("{0}")]
    Input(String),
    /// The command was refused or failed in the core.
    #[error("{0}")]
    Sim(#[from] SimError),
    /// A fit was refused or failed (the file, the data, the model).
    #[error("{0}")]
    Fit(#[from] hydroservo_core::fit::FitError),
    /// One row of a sweep failed.
    #[error("at {at}: {source}")]
    Row {
        /// The swept value (K·T, or v) of the row.
        at: f64,
        /// Why it failed.
        source: SimError,
    },
}

/// What a command prints: its output for stdout, and a note for stderr.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Printed {
    /// The output (stdout).
    pub out: String,
    /// A remark on the output, for stderr (a simulated run that diverged).
    pub note: Option<String>,
}

impl From<String> for Printed {
    fn from(out: String) -> Self {
        Self { out, note: None }
    }
}

/// Runs one command line (`args` without the program name): what it prints.
pub fn run<I, T>(args: I) -> Result<Printed, CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let command_line =
        std::iter::once(OsString::from("hydroservo-cli")).chain(args.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(command_line).map_err(|e| CliError::Usage(e.to_string()))?;
    on_threads(&cli)
}

/// Executes the parsed command on the threads `--threads` asks for.
fn on_threads(cli: &Cli) -> Result<Printed, CliError> {
    hydroservo_core::parallel::with_threads(cli.threads, || execute(&cli.command))
        .map_err(|e| CliError::Input(format!("--{e}")))?
}

/// Runs one command line (`args` without the program name) and returns its stdout.
pub fn run_args<I, T>(args: I) -> Result<String, CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run(args).map(|p| p.out)
}

/// Computes a parsed command and formats its result.
fn execute(command: &Verb) -> Result<Printed, CliError> {
    Ok(match command {
        Verb::Params(a) => output::params(a.v, &commands::params(a)?, a.json).into(),
        Verb::Table1(a) => output::reproductions(&[commands::table1(a)?], a.json).into(),
        Verb::Hurwitz(a) => output::hurwitz(commands::hurwitz(a)?, a.json).into(),
        Verb::Simulate(a) => {
            let s = commands::simulate(a)?;
            let wav = wav::write(&a.wav, &s.scenario, a.t_end)?;
            let mut printed: Printed = match a.format {
                Format::Csv => {
                    let (out, note) = output::trajectory_csv(&s);
                    Printed { out, note }
                }
                Format::Json => output::trajectory_json(&s, a.plant.v).into(),
            };
            if let Some(wav) = wav {
                printed.note = Some(match printed.note {
                    Some(note) => format!("{note}\n{wav}"),
                    None => wav,
                });
            }
            printed
        }
        Verb::LimitCycle(a) => output::limit_cycle(&commands::limit_cycle(a)?, a.h, a.json).into(),
        Verb::Critical(a) => output::critical(&commands::critical(a)?, a.h, a.json).into(),
        Verb::Reproduce(a) => output::reproductions(&commands::reproduce(a)?, a.json).into(),
        Verb::Sweep(a) => sharded(&commands::sweep(a)?).into(),
        Verb::Map(a) => sharded(&commands::map(a)?).into(),
        Verb::Merge(a) => shard::merge(&a.files)?.to_csv().into(),
        Verb::Fit(a) => match commands::fit(a)? {
            commands::Fitted::One(fit) => output::fit(&fit, a.json).into(),
            commands::Fitted::Joint(fit) => output::joint_fit(&fit, a.json).into(),
        },
        Verb::Design(a) => output::design(&commands::design(a)?, a.fit.json).into(),
        Verb::Bode(a) => output::bode(&commands::bode(a)?, a.json).into(),
        Verb::Speed(a) => output::speed(&commands::speed(a)?, a.json).into(),
    })
}

/// A sweep's or a map's CSV, after the shard's first line when it is a shard.
fn sharded(rows: &commands::Rows) -> String {
    match rows.shard {
        None => rows.table.to_csv(),
        Some((shard, total)) => shard::line(shard, total) + &rows.table.to_csv(),
    }
}

/// The `hydroservo-cli` program: parses the process's arguments, prints the output (and
/// any note on stderr), and exits with 0, or 2 after a message on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match on_threads(&cli) {
        Ok(printed) => {
            if let Some(note) = &printed.note {
                eprintln!("{note}");
            }
            let mut stdout = std::io::stdout().lock();
            if stdout.write_all(printed.out.as_bytes()).is_err() {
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
