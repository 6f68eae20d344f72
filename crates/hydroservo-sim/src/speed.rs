//! The core's speed, measured the same way natively and in WebAssembly: the CLI's `speed`
//! command and the page's `window.hydroservo.speed()` run these cases with their own
//! clock, so that the two sets of figures divide into a wasm/native ratio (the browser
//! tests print it; `scripts/speed.sh` builds the native side in release).
//!
//! The criterion benchmarks (`hydroservo-core's benches/core.rs`) run the same [`cases`] as the native
//! reference with their statistics; here they are timed by a plain median, which a
//! browser can run.

use serde::Serialize;

use super::{InitialBacklash, Method, Plant, Rk4Backlash, Scenario, SimError, SimOptions};
use super::{analysis, simulate};

/// One case's figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// The case, named as in `hydroservo-core's benches/core.rs`.
    pub name: &'static str,
    /// The median time of one run of the case (s).
    pub seconds: f64,
    /// How many runs were timed (in batches of about 10 ms, whose median is taken).
    pub runs: usize,
    /// Work per second where the case counts it (RK4 steps per second), else `None`.
    pub per_second: Option<f64>,
}

/// The paper's third-order loop at v = 2 % (K, T2, ζ of Table 1).
fn plant() -> Result<Plant, SimError> {
    Plant::third(997.55, 5.467e-4, 0.5 * 0.485438)
}

/// A case: its name, the work it counts per run (if any), and the run.
pub struct Case {
    /// Its name (the criterion benchmark's too).
    pub name: &'static str,
    /// The work one run counts (RK4 steps), if it counts any.
    pub work: Option<u32>,
    run: Box<dyn Fn() -> Result<(), SimError>>,
}

impl Case {
    /// Runs the case once.
    pub fn run(&self) -> Result<(), SimError> {
        (self.run)()
    }
}

/// The RK4 steps of the case `rk4 steps (T/20)`.
const RK4_STEPS: u32 = 200_000;

/// The cases, ready to run: `critical v=2% tol 1e-9`, `limit cycle K·T=20.14`,
/// `rk4 steps (T/20)` (200 000 steps) and `exact run, 20 periods`. The criterion
/// benchmarks (`hydroservo-core's benches/core.rs`) run these same cases.
pub fn cases() -> Result<Vec<Case>, SimError> {
    let p = plant()?;
    let second = Plant::second(20.14 / 1e-3, 1e-3)?;
    let dt = p.time_constant / 20.0;
    let below = Scenario::new(p, 20e-6, 100e-6);
    let rk4 = SimOptions {
        duration: dt * f64::from(RK4_STEPS),
        sample_interval: dt * 1000.0,
        method: Method::Rk4 {
            dt,
            backlash: Rk4Backlash::Clamp,
        },
        ..SimOptions::default()
    };
    // Twenty periods of the oscillation that decays from x0 = 5 h (the period is close to
    // the critical orbit's, 2π/ω ≈ 14 T2), sampled at T2/20.
    let periods = SimOptions {
        duration: 20.0 * 14.0 * p.time_constant,
        sample_interval: dt,
        method: Method::Exact,
        ..SimOptions::default()
    };
    Ok(vec![
        Case {
            name: "critical v=2% tol 1e-9",
            work: None,
            run: Box::new(move || {
                analysis::critical(&p, 20e-6, InitialBacklash::FromBelow, Method::Exact, 1e-9)
                    .map(drop)
            }),
        },
        Case {
            name: "limit cycle K·T=20.14",
            work: None,
            run: Box::new(move || analysis::limit_cycle(&second, 10e-6, Method::Exact).map(drop)),
        },
        Case {
            name: "rk4 steps (T/20)",
            work: Some(RK4_STEPS),
            run: Box::new(move || simulate(&below, &rk4).map(drop)),
        },
        Case {
            name: "exact run, 20 periods",
            work: None,
            run: Box::new(move || simulate(&below, &periods).map(drop)),
        },
    ])
}

/// Runs each of [`cases`] repeatedly for about `budget` seconds of `now` (a clock in
/// seconds) and returns per case the median over batches of a run's time. An error is a
/// case that failed to run.
pub fn measure(now: &dyn Fn() -> f64, budget: f64) -> Result<Vec<Figure>, SimError> {
    cases()?
        .iter()
        .map(|case| {
            // Runs are timed in batches of about 10 ms, since a browser's clock ticks
            // coarsely (every 0.1 ms without cross-origin isolation).
            let t0 = now();
            case.run()?;
            let once = now() - t0;
            let batch = (BATCH / once.max(1e-7)).ceil().clamp(1.0, 10_000.0) as usize;
            let mut times = Vec::new();
            let start = now();
            // At least five batches, and batches until the budget is spent.
            while times.len() < 5 || (now() - start < budget && times.len() < 1000) {
                let t0 = now();
                for _ in 0..batch {
                    case.run()?;
                }
                times.push((now() - t0) / batch as f64);
            }
            // Plain numbers: an unstable sort orders them as a stable one would.
            times.sort_unstable_by(f64::total_cmp);
            let seconds = times[times.len() / 2];
            Ok(Figure {
                name: case.name,
                seconds,
                runs: times.len() * batch,
                per_second: case
                    .work
                    .map(|w| f64::from(w) / seconds.max(f64::MIN_POSITIVE)),
            })
        })
        .collect()
}

/// The time of one timed batch of runs (s).
const BATCH: f64 = 0.01;

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: every case runs, a figure per case, each from at least five batches and
    /// positive on a clock that advances.
    #[test]
    fn every_case_is_measured() {
        let t = std::cell::Cell::new(0.0);
        let clock = || {
            t.set(t.get() + 1e-3);
            t.get()
        };
        let figures = measure(&clock, 0.0).expect("the cases run");
        assert_eq!(figures.len(), 4);
        for f in &figures {
            assert!(f.runs >= 5 && f.seconds > 0.0, "{f:?}");
        }
        assert!(figures[2].per_second.is_some_and(|s| s > 0.0));
    }
}
