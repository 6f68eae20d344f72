//! Table 4 after its first minimum: the paper's output clock.
//!
//! Up to the first minimum (t ≤ 2.5 ms) Table 4 is the model at its labels to 0.03 µm; from
//! 3.00 ms on it departs by up to a few µm. The motion is the same: the lines were printed
//! at other times than their labels. The team's physics notes (section 5 of the reference
//! notes, 2026-12-17) read it so; this module emulates the paper's program to check that
//! reading rather than believe it:
//!
//! - the motion: the model's, integrated to a step end every [`PAPER_STEP`] = 0.005 ms
//!   (T2/109); the backlash's switchings are the model's own;
//! - the output clock: a line every [`PRINT_INTERVAL`] = 0.25 ms, counted from t = 0 and
//!   **restarted at each detected reversal**: at the end of the step in which ẋ changes
//!   sign while the play is closed (0–5 µs after the reversal); the table keeps about every
//!   second line;
//! - the labels: a line's time truncated to 0.01 ms ([`label_of`]).
//!
//! [`emulate`] prints the lines; [`match_rows`] finds the line each printed row is;
//! [`fit_clock`] fits K, 2ζ and T2 to the rows at their lines' instants; [`clock`] is
//! the table through the clock with the element that fit finds ([`CLOCK_ELEMENT`]).
//!
//! What the emulation confirms (each figure recomputed by the tests in
//! `tests/sim_paper.rs`, beside the notes' own in `tests/data/reference.json`):
//! - The fit from K = 1000, 2ζ = 0.483438, T2 = 5.467e-4 s (or from Table 1's printed row)
//!   ends at K = 999.309, 2ζ = 0.482503, T2 = 5.46618e-4 s (−0.069 %, −0.19 %, −0.015 %;
//!   the notes: 999.34, 0.482520, 5.46619e-4, the same optimum to 3e-5), with every row
//!   (the two x typos out) within 0.029 µm in x, 0.0053·10⁻² m/s in ẋ and 0.12 m/s² in ẍ
//!   (the notes: 0.027, 0.0051, 0.11). With the runs' values unchanged the rows at the print
//!   instants are within 0.65 µm; at their labels, with the fitted values, they are up to
//!   4.3 µm off, and no single offset of the labels brings them under 3.4 µm.
//! - With the fitted values x0_c/h = 5.5047 (the paper's Table 5: 5.505): Table 4's run,
//!   from 110.11 µm, is the paper's own critical run.
//! - From the second reversal (detected at 4.375 ms) on, every row's label is its line's
//!   time truncated (5.125 → "5.12", 12.135 → "12.13"), but for the typo "4.50" (the
//!   4.625 ms line): 30 of the 34 rows. The step is 0.005 ms: at 0.0025, 0.01 and
//!   0.025 ms the same rule puts 27, 15 and 9 rows at their labels.
//! - Not as the notes have it: the rows labelled 3.00, 3.50 and 4.00 are the lines printed
//!   at 3.030, 3.530 and 4.030 ms (the first reversal is detected at 2.530 ms), whose
//!   labels by the rule would be 3.03, 3.53 and 4.03: those three labels are not the lines'
//!   times (the labels before them, 0.00–2.50, are; perhaps the authors kept the 0.5 ms
//!   grid's labels until the clock's first restart showed in them).
//! - The motion is not a zero-order hold of the feedback over each step
//!   ([`crate::Rk4Backlash::Hold`]): with it the same rows are 1.4 µm off and only 19
//!   labels agree at the fitted values. RK4 at this step with the play operator at each
//!   stage gives the model's motion to 0.002 µm.
//! - The typos ([`TABLE4_TYPOS`]): x(5.12) is +20.62 µm (printed −20.63), x(13.13) is
//!   −32.17 µm (printed −3.21), and the label "4.50".
//!
//! Still unexplained: ẋ and ẍ are off the model by up to 4e-4 relative already in rows
//! 0.5–2.0 ms, at their labels (single precision would explain under a tenth of it);
//! Table 6's A*/h = 3.2575 against the 3.2459 the fitted values give (and the 3.243–3.249
//! of Table 4's own reversals); and the paper's stability boundary of 1.48 %, which a
//! program with this step and no held feedback does not give (v* = 1.5328 % by Table 1's
//! formulas).

mod clock_fit;
mod printing;

pub use clock_fit::{
    CLOCK_ELEMENT, ClockFit, LABELS_ELEMENT, SegmentLabels, clock, element, fit_at_labels,
    fit_clock, labels_by_segment,
};
pub use printing::{
    PrintedLine, RowLine, TABLE4_TYPOS, Typo, emulate, emulate_with_step, label_of, match_rows,
    print_lines, x_is_typo,
};

use std::sync::OnceLock;

use super::TABLE4;
use crate::{Method, Plant, Sample, Scenario, SimError, SimOptions, Trajectory, simulate};

/// The paper's RK4 step (s): 0.005 ms, T2/109.
pub const PAPER_STEP: f64 = 5e-6;

/// The paper's output interval (s): a line every 0.25 ms.
pub const PRINT_INTERVAL: f64 = 2.5e-4;

/// Steps per output interval.
const STEPS_PER_LINE: usize = 50;

/// Table 4's run: h = 20 µm, x0 = 110.11 µm, x_k(0) = x0 − h (m).
pub const TABLE4_RUN: (f64, f64) = (20e-6, 110.11e-6);

/// How long Table 4's run is emulated (s): past its last row, 17.76 ms.
pub const TABLE4_DURATION: f64 = 0.018;

/// Table 4's run of `plant` by the exact method, sampled at every step end.
fn table4_run(plant: &Plant) -> Result<Trajectory, SimError> {
    table4_run_by(plant, Method::Exact)
}

/// Table 4's run of `plant` by `method`, sampled at every step end of the paper's step
/// (for RK4, a step of the paper's length gives a sample a step).
pub fn table4_run_by(plant: &Plant, method: Method) -> Result<Trajectory, SimError> {
    let (h, x0) = TABLE4_RUN;
    simulate(
        &Scenario::new(plant.validated()?, h, x0),
        &SimOptions {
            duration: TABLE4_DURATION,
            sample_interval: PAPER_STEP,
            method,
            ..SimOptions::default()
        },
    )
}

/// How far three explanations of Table 4 after its first minimum leave its rows: the
/// largest |Δx| (µm) over the rows from 3.00 ms on (the two x typos out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Explanations {
    /// Other parameters: K, 2ζ and T2 fitted to the rows at their labels (exact method,
    /// [`LABELS_ELEMENT`]).
    pub parameters: f64,
    /// The integrator: RK4 at the paper's 0.005 ms step, the rows at their labels, with
    /// the runs' values (the better of the two ways of applying the backlash).
    pub integrator: f64,
    /// The output clock: the rows at the instants the paper's program printed them, with
    /// K, 2ζ and T2 fitted ([`clock`]).
    pub clock: f64,
}

/// The rows fitted by the explanations: those from 3.00 ms on without a typo in x.
fn after_minimum(row: usize) -> bool {
    TABLE4[row][0] > 2.6 && !x_is_typo(row)
}

/// The step end of a row's label.
fn label_step(row: usize) -> usize {
    (TABLE4[row][0] * 1e-3 / PAPER_STEP).round() as usize
}

/// Each explanation's figure (see [`Explanations`]), computed once.
pub fn explanations() -> Result<&'static Explanations, SimError> {
    static FIGURES: OnceLock<Result<Explanations, SimError>> = OnceLock::new();
    FIGURES
        .get_or_init(|| {
            let runs = super::PaperValues::Runs.plant();
            let worst = |samples: &[Sample]| {
                (0..TABLE4.len())
                    .filter(|&r| after_minimum(r))
                    .filter_map(|r| {
                        samples
                            .get(label_step(r))
                            .map(|s| (s.x * 1e6 - TABLE4[r][1]).abs())
                    })
                    .fold(0.0, f64::max)
            };
            let parameters = worst(&table4_run(&element(LABELS_ELEMENT))?.samples);
            let mut integrator = f64::INFINITY;
            for backlash in [crate::Rk4Backlash::Clamp, crate::Rk4Backlash::Hold] {
                let method = Method::Rk4 {
                    dt: PAPER_STEP,
                    backlash,
                };
                let run = table4_run_by(&runs, method)?;
                integrator = integrator.min(worst(&run.samples));
            }
            let fit = clock()?;
            let clock = fit
                .rows
                .iter()
                .filter(|m| after_minimum(m.row))
                .map(|m| (m.line.sample.x * 1e6 - TABLE4[m.row][1]).abs())
                .fold(0.0, f64::max);
            Ok(Explanations {
                parameters,
                integrator,
                clock,
            })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Points of a plot: (t in s, x in m).
pub type TimePoints = Vec<[f64; 2]>;

/// Table 4's rows as points: at their labels, and at the instants the paper's program
/// printed them ([`clock`]), the x typos corrected (the sign of x(5.12), the decimal
/// point of x(13.13)) so that they show where they belong.
pub fn table4_points() -> Result<(TimePoints, TimePoints), SimError> {
    let fit = clock()?;
    let x_of = |row: usize| {
        let [t, x, ..] = TABLE4[row];
        let meant = if t == 5.12 {
            -x
        } else if t == 13.13 {
            10.0 * x
        } else {
            x
        };
        meant * 1e-6
    };
    let labels = (0..TABLE4.len())
        .map(|r| [TABLE4[r][0] * 1e-3, x_of(r)])
        .collect();
    let printed = fit.rows.iter().map(|m| [m.line.t, x_of(m.row)]).collect();
    Ok((labels, printed))
}
