//! Runs one of the engine's speed cases (`hydroservo_sim::speed::cases`) a fixed number of
//! times and nothing else, for an instruction count under callgrind
//! (`scripts/instructions.py`): the count of [`measured`] alone is read, so the program's
//! start and the case's set-up are left out.
//!
//! ```sh
//! cargo run --release -p hydroservo-sim --example instructions -- "critical v=2% tol 1e-9" 3
//! ```
//!
//! With no case named it lists them.

use std::process::ExitCode;

use hydroservo_sim::speed::{Case, cases};

/// Runs `case` `runs` times: the part callgrind counts (`--toggle-collect`).
#[inline(never)]
fn measured(case: &Case, runs: u32) -> Result<(), hydroservo_sim::SimError> {
    for _ in 0..runs {
        case.run()?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cases = match cases() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut args = std::env::args().skip(1);
    let Some(name) = args.next() else {
        for c in &cases {
            println!("{}", c.name);
        }
        return ExitCode::SUCCESS;
    };
    let runs = match args.next().map(|r| r.parse::<u32>()) {
        None => 1,
        Some(Ok(r)) if r >= 1 => r,
        Some(_) => {
            eprintln!("error: the number of runs is a whole number from 1");
            return ExitCode::from(2);
        }
    };
    let Some(case) = cases.iter().find(|c| c.name == name) else {
        let names: Vec<&str> = cases.iter().map(|c| c.name).collect();
        eprintln!(
            "error: no case “{name}”; the cases are: {}",
            names.join(", ")
        );
        return ExitCode::from(2);
    };
    match measured(case, runs) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
