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
//!   ([`crate::sim::Rk4Backlash::Hold`]): with it the same rows are 1.4 µm off and only 19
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

use std::sync::OnceLock;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

use super::TABLE4;
use crate::sim::{
    EventKind, Method, Mode, Order, Plant, Sample, Scenario, SimError, SimOptions, Trajectory,
    simulate,
};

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

/// A line the paper's program printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedLine {
    /// When it was printed (s): a step end.
    pub t: f64,
    /// That step end's index (t / [`PAPER_STEP`]).
    pub step: usize,
    /// The clock's segment: 0 from t = 0, j after the j-th detected reversal.
    pub segment: usize,
    /// Intervals since the segment began.
    pub count: usize,
    /// Its label: the time in ms truncated to 0.01 ms.
    pub label: f64,
    /// The state printed.
    pub sample: Sample,
}

/// A line's label: `t` (s) in ms truncated to 0.01 ms (with a margin of 1e-6 of the last
/// digit, for the binary representation of the step ends).
///
/// ```
/// # use hydroservo_sim::paper::table4::label_of;
/// assert_eq!(label_of(5.125e-3), 5.12);
/// assert_eq!(label_of(3.03e-3), 3.03);
/// assert_eq!(label_of(12.135e-3), 12.13);
/// ```
pub fn label_of(t: f64) -> f64 {
    (t * 1e5 + 1e-6).floor() / 100.0
}

/// Emulates the paper's program for the third-order element `plant` from x0 (m) with a
/// backlash of half-width h (m), x_k(0) = x0 − h, over `duration` (s): the lines it prints
/// (see the [module docs](self)).
pub fn emulate(
    plant: &Plant,
    h: f64,
    x0: f64,
    duration: f64,
) -> Result<Vec<PrintedLine>, SimError> {
    emulate_with_step(plant, h, x0, duration, PAPER_STEP)
}

/// [`emulate`] with another step (s; [`PRINT_INTERVAL`] a whole number of them): what
/// the clock would print had the program used it.
pub fn emulate_with_step(
    plant: &Plant,
    h: f64,
    x0: f64,
    duration: f64,
    step: f64,
) -> Result<Vec<PrintedLine>, SimError> {
    let per_line = (PRINT_INTERVAL / step).round().max(1.0) as usize;
    let run = simulate(
        &Scenario::new(plant.validated()?, h, x0),
        &SimOptions {
            duration,
            sample_interval: step,
            method: Method::Exact,
            ..SimOptions::default()
        },
    )?;
    Ok(print_lines(&run.samples, per_line))
}

/// The lines the paper's output clock prints of `samples` (one a step, from t = 0; see the
/// [module docs](self)): every `per_line` steps from t = 0, the count restarted at the end
/// of each step in which ẋ changes sign while the play is closed.
pub fn print_lines(s: &[Sample], per_line: usize) -> Vec<PrintedLine> {
    let mut lines = Vec::new();
    let (mut next, mut segment, mut count) = (0, 0, 0);
    for i in 0..s.len() {
        // A reversal detected at the end of step i (ẋ changed sign while the play was
        // closed): the clock restarts.
        let reversed = i > 0 && s[i - 1].mode != Mode::Gap && s[i - 1].v * s[i].v < 0.0;
        if reversed {
            next = i + per_line;
            segment += 1;
            count = 1;
        }
        if i == next {
            lines.push(PrintedLine {
                t: s[i].t,
                step: i,
                segment,
                count,
                label: label_of(s[i].t),
                sample: s[i],
            });
            next += per_line;
            count += 1;
        }
    }
    lines
}

/// A printed row of Table 4 and the line it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowLine {
    /// The row's index in [`TABLE4`].
    pub row: usize,
    /// The line (its instant, label and state).
    pub line: PrintedLine,
    /// The line's label is the row's.
    pub label_agrees: bool,
}

/// The line each row of [`TABLE4`] is: the line of the same label; where no line has the
/// row's label, the line within 0.2 ms of it closest to the row's three printed values
/// (each column scaled by its largest printed magnitude), and the label does not agree.
/// A row with no line near it is left out.
pub fn match_rows(lines: &[PrintedLine]) -> Vec<RowLine> {
    let scale = [0, 1, 2].map(|k| TABLE4.iter().map(|r| r[k + 1].abs()).fold(0.0, f64::max));
    let values = |l: &PrintedLine| [l.sample.x * 1e6, l.sample.v * 1e2, l.sample.a];
    TABLE4
        .iter()
        .enumerate()
        .filter_map(|(row, r)| {
            if let Some(line) = lines.iter().find(|l| (l.label - r[0]).abs() < 1e-9) {
                return Some(RowLine {
                    row,
                    line: *line,
                    label_agrees: true,
                });
            }
            let distance = |l: &PrintedLine| {
                let v = values(l);
                (0..3)
                    .map(|k| ((v[k] - r[k + 1]) / scale[k]).powi(2))
                    .sum::<f64>()
            };
            lines
                .iter()
                .filter(|l| (l.t * 1e3 - r[0]).abs() <= 0.2)
                .min_by(|a, b| distance(a).total_cmp(&distance(b)))
                .map(|line| RowLine {
                    row,
                    line: *line,
                    label_agrees: false,
                })
        })
        .collect()
}

/// A printed value the paper got wrong, with the reason.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Typo {
    /// The row's label (ms).
    pub label: f64,
    /// What is wrong.
    pub what: &'static str,
}

/// Table 4's typos: two values of x and one label. The clock's reading names them; the
/// tests check each against the emulation (`tests/sim_paper.rs`).
pub const TABLE4_TYPOS: [Typo; 3] = [
    Typo {
        label: 4.50,
        what: "the label: the line is the 4.625 ms one, “4.62”",
    },
    Typo {
        label: 5.12,
        what: "x's sign: the line gives +20.63 µm (ẋ and ẍ are printed right)",
    },
    Typo {
        label: 13.13,
        what: "x's decimal point: the line gives −32.17 µm, printed −3.21",
    },
];

/// Whether row `row` of [`TABLE4`] has a typo in x (its x is left out of the fit).
pub fn x_is_typo(row: usize) -> bool {
    let label = TABLE4[row][0];
    TABLE4_TYPOS
        .iter()
        .any(|t| t.label == label && t.what.starts_with('x'))
}

/// K, 2ζ and T2 fitted to Table 4 at the paper's print instants.
#[derive(Debug, Clone, PartialEq)]
pub struct ClockFit {
    /// The fitted element.
    pub plant: Plant,
    /// The rows and their lines with the fitted element.
    pub rows: Vec<RowLine>,
    /// The largest |Δx| (µm) over the rows fitted (those without a typo in x).
    pub max_dx: f64,
    /// The largest |Δẋ| (10⁻² m/s) and |Δẍ| (m/s²) over every row.
    pub max_dv: f64,
    /// See [`Self::max_dv`].
    pub max_da: f64,
    /// The solver's evaluations.
    pub evaluations: usize,
}

impl ClockFit {
    /// The clock's rows with the element `plant` (from [`emulate`] and [`match_rows`]), and
    /// how close they come; `evaluations` says what finding `plant` cost.
    pub fn of(plant: &Plant, evaluations: usize) -> Result<Self, SimError> {
        let plant = plant.validated()?;
        let (h, x0) = TABLE4_RUN;
        let rows = match_rows(&emulate(&plant, h, x0, TABLE4_DURATION)?);
        // The largest difference of column k (x in µm, ẋ in 10⁻² m/s, ẍ in m/s²), the x
        // typos out of x's.
        let worst = |k: usize| {
            rows.iter()
                .filter(|m| k != 0 || !x_is_typo(m.row))
                .map(|m| {
                    let s = m.line.sample;
                    let model = [s.x * 1e6, s.v * 1e2, s.a][k];
                    (model - TABLE4[m.row][k + 1]).abs()
                })
                .fold(0.0, f64::max)
        };
        Ok(Self {
            plant,
            max_dx: worst(0),
            max_dv: worst(1),
            max_da: worst(2),
            rows,
            evaluations,
        })
    }

    /// The rows the emulation prints at their labels, of all the rows.
    pub fn labels_agree(&self) -> usize {
        self.rows.iter().filter(|m| m.label_agrees).count()
    }
}

/// The least squares of x over the rows fitted, each row read at a step end held.
struct ClockProblem {
    base: [f64; 3],
    p: DVector<f64>,
    r: DVector<f64>,
    /// (row, step index of its instant).
    rows: Vec<(usize, usize)>,
    runs: usize,
}

/// The element of fit coordinates `p` (factors of `base`: K, 2ζ, T2).
fn scaled(base: [f64; 3], p: &DVector<f64>) -> Plant {
    Plant {
        order: Order::Third,
        gain: base[0] * p[0],
        zeta: 0.5 * base[1] * p[1],
        time_constant: base[2] * p[2],
    }
}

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

impl ClockProblem {
    /// (model − printed) / 0.01 µm at the rows' step ends.
    fn residuals(&self, p: &DVector<f64>) -> DVector<f64> {
        let far = DVector::from_element(self.rows.len(), 1e6);
        let Ok(run) = table4_run(&scaled(self.base, p)) else {
            return far;
        };
        DVector::from_iterator(
            self.rows.len(),
            self.rows.iter().map(|&(row, i)| {
                run.samples
                    .get(i)
                    .map_or(1e6, |s| (s.x * 1e6 - TABLE4[row][1]) / 0.01)
            }),
        )
    }

    fn cost(&self) -> f64 {
        self.r.norm_squared()
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for ClockProblem {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
        self.r = self.residuals(p);
        self.runs += 1;
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.r.clone())
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // Central differences over a step far below the optimum's precision: the
        // instants are held, so the residuals are smooth in the parameters.
        let d = 1e-6;
        let mut jac = DMatrix::zeros(self.rows.len(), 3);
        for j in 0..3 {
            let mut plus = self.p.clone();
            let mut minus = self.p.clone();
            plus[j] += d;
            minus[j] -= d;
            jac.set_column(
                j,
                &((self.residuals(&plus) - self.residuals(&minus)) / (2.0 * d)),
            );
        }
        Some(jac)
    }
}

/// Minimises the rows' x residuals from `p`, each row read at the step `rows` says;
/// returns the coordinates, the cost and the runs made.
fn polish(
    base: [f64; 3],
    p: &DVector<f64>,
    rows: Vec<(usize, usize)>,
) -> (DVector<f64>, f64, usize) {
    let mut problem = ClockProblem {
        base,
        p: p.clone(),
        r: DVector::zeros(rows.len()),
        rows,
        runs: 0,
    };
    problem.r = problem.residuals(p);
    let (problem, _report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .with_gtol(1e-12)
        .minimize(problem);
    (problem.p.clone(), problem.cost(), problem.runs)
}

/// What the printed labels say of one segment of the clock.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentLabels {
    /// The segment (1 after the first detected reversal, …).
    pub segment: usize,
    /// The restart steps every label of the segment agrees with, if the rule (a line's
    /// label is its time truncated to 0.01 ms) holds for it: one or two step ends.
    pub restarts: Vec<usize>,
    /// The rows whose labels agree with none of them (a label typo).
    pub odd_rows: Vec<usize>,
    /// The labels imply a restart more than two steps before the reversal the run has
    /// (impossible, whatever parameters near these move it by): the segment's labels are
    /// not its lines' times.
    pub before_reversal: bool,
}

/// The restart of each segment that the rows' labels imply, read under the rule that a
/// label is its line's time truncated to 0.01 ms: row r, `count` intervals into its
/// segment, was printed at a step end within [label, label + 0.01 ms), so the segment
/// restarted at one of the two step ends 50·count steps before those. The restart most
/// rows agree with is taken (both when two tie); rows that agree with none are named.
/// `earliest` is each segment's earliest possible restart: the first step end after its
/// reversal in the run.
pub fn labels_by_segment(rows: &[RowLine], earliest: &[usize]) -> Vec<SegmentLabels> {
    let segments = rows.iter().map(|m| m.line.segment).max().unwrap_or(0);
    (1..=segments)
        .map(|segment| {
            let here: Vec<&RowLine> = rows.iter().filter(|m| m.line.segment == segment).collect();
            let candidates = |m: &RowLine| -> [Option<usize>; 2] {
                let first = (TABLE4[m.row][0] * 1e-3 / PAPER_STEP).round() as usize;
                let back = STEPS_PER_LINE * m.line.count;
                [first.checked_sub(back), (first + 1).checked_sub(back)]
            };
            let mut votes: Vec<(usize, usize)> = Vec::new();
            for m in &here {
                for c in candidates(m).into_iter().flatten() {
                    match votes.iter_mut().find(|(s, _)| *s == c) {
                        Some((_, n)) => *n += 1,
                        None => votes.push((c, 1)),
                    }
                }
            }
            let most = votes.iter().map(|(_, n)| *n).max().unwrap_or(0);
            let mut restarts: Vec<usize> = votes
                .iter()
                .filter(|(_, n)| *n == most)
                .map(|(s, _)| *s)
                .collect();
            restarts.sort_unstable();
            let odd_rows = here
                .iter()
                .filter(|m| {
                    !candidates(m)
                        .into_iter()
                        .flatten()
                        .any(|c| restarts.contains(&c))
                })
                .map(|m| m.row)
                .collect();
            // More than two steps (10 µs) early: the parameters being fitted move a
            // reversal by a few µs, but not by that.
            let before_reversal = earliest
                .get(segment - 1)
                .is_some_and(|&e| restarts.iter().all(|&r| r + 2 < e));
            SegmentLabels {
                segment,
                restarts,
                odd_rows,
                before_reversal,
            }
        })
        .collect()
}

/// The first step end after each reversal of the play's closed motion in `run`: the
/// earliest a program testing at step ends can see it.
fn earliest_detections(run: &Trajectory) -> Vec<usize> {
    run.events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Reversal { .. }))
        .map(|e| (e.t / PAPER_STEP).ceil() as usize)
        .collect()
}

/// One round of [`fit_clock`] over the rows of segments up to `upto`: the rows' instants
/// at the coordinates `p` (from the labels where they are the clock's, else from the
/// emulated clock), and `p` polished with them unless they are `last`. Returns the rows'
/// instants and the runs made.
fn clock_round(
    base: [f64; 3],
    p: &mut DVector<f64>,
    upto: usize,
    last: &[(usize, usize)],
) -> Result<(Vec<(usize, usize)>, usize), SimError> {
    let run = table4_run(&scaled(base, p))?;
    let matched: Vec<RowLine> = match_rows(&print_lines(&run.samples, STEPS_PER_LINE))
        .into_iter()
        .filter(|m| m.line.segment <= upto)
        .collect();
    let segments = labels_by_segment(&matched, &earliest_detections(&run));
    // Where a fitted row is read, for a choice of restart in each segment.
    let instant = |m: &RowLine, choice: &[usize]| -> usize {
        match segments.iter().position(|s| s.segment == m.line.segment) {
            Some(k) if !segments[k].before_reversal && !segments[k].odd_rows.contains(&m.row) => {
                choice[k] + STEPS_PER_LINE * m.line.count
            }
            _ => m.line.step,
        }
    };
    let rows_of = |choice: &[usize]| -> Vec<(usize, usize)> {
        matched
            .iter()
            .filter(|m| !x_is_typo(m.row))
            .map(|m| (m.row, instant(m, choice)))
            .collect()
    };
    // The emulated clock's restart where the labels allow it, else the first they allow.
    let mut choice: Vec<usize> = segments
        .iter()
        .map(|s| {
            let emulated = matched
                .iter()
                .find(|m| m.line.segment == s.segment)
                .map(|m| m.line.step - STEPS_PER_LINE * m.line.count);
            match emulated {
                Some(e) if s.restarts.contains(&e) => e,
                _ => s.restarts.first().copied().unwrap_or(0),
            }
        })
        .collect();
    if rows_of(&choice) == last {
        return Ok((last.to_vec(), 0));
    }
    let (mut q, mut cost, mut runs) = polish(base, p, rows_of(&choice));
    // Of two restarts the labels allow, the one that fits better.
    for k in 0..choice.len() {
        for &other in &segments[k].restarts {
            if other == choice[k] {
                continue;
            }
            let mut tried = choice.clone();
            tried[k] = other;
            let (q2, cost2, more) = polish(base, &q, rows_of(&tried));
            runs += more;
            if cost2 < cost {
                (q, cost, choice) = (q2, cost2, tried);
            }
        }
    }
    *p = q;
    Ok((rows_of(&choice), runs))
}

/// Fits K, 2ζ and T2 of `start` to Table 4's x at the paper's print instants, the rows
/// with a typo in x left out.
///
/// The instants come from the labels where the rule holds ([`labels_by_segment`]): a
/// segment's restart is the step its labels agree on (of two that tie, the one that fits
/// better); in a segment whose labels cannot be its lines' times, and for a row whose
/// label is a typo, the instant is the emulated clock's. The parameters are then a smooth
/// least-squares problem (Levenberg–Marquardt), solved again with the emulated clock's
/// restarts of the fitted element in the segments that follow it, until they no longer
/// change. Whether the emulation at the fitted element then prints every labelled row
/// at its label is the test of the reading ([`ClockFit::labels_agree`]).
pub fn fit_clock(start: &Plant) -> Result<ClockFit, SimError> {
    let (h, x0) = TABLE4_RUN;
    let base = [start.gain, start.two_zeta(), start.time_constant];
    let mut p = DVector::from_element(3, 1.0);
    let mut evaluations = 0;
    // The segments fitted grow one at a time: far from the optimum the later reversals
    // are out of the steps their labels allow, and the earlier rows bring them in.
    let segments_in_table = match_rows(&emulate(start, h, x0, TABLE4_DURATION)?)
        .iter()
        .map(|m| m.line.segment)
        .max()
        .unwrap_or(0);
    for upto in 1..=segments_in_table {
        let mut last: Vec<(usize, usize)> = Vec::new();
        for _ in 0..4 {
            let (rows, runs) = clock_round(base, &mut p, upto, &last)?;
            evaluations += runs;
            if rows == last {
                break;
            }
            last = rows;
        }
    }
    ClockFit::of(&scaled(base, &p), evaluations)
}

/// K (1/s), 2ζ and T2 (s) that [`fit_clock`] finds from the values the paper's runs used
/// (and from Table 1's printed row): the element of [`clock`]. The fit takes about 0.4 s
/// natively, too long for a frame of the page, so its result is kept here;
/// `tests/sim_paper.rs` fits it again and holds it to this to 1e-9.
pub const CLOCK_ELEMENT: [f64; 3] = [999.309171743995, 0.4825027872791032, 5.466179757679117e-4];

/// K (1/s), 2ζ and T2 (s) that [`fit_at_labels`] finds from the runs' values: the best the
/// parameters alone do with the rows at their labels (kept for the same reason as
/// [`CLOCK_ELEMENT`], and checked the same way).
pub const LABELS_ELEMENT: [f64; 3] = [
    1001.8723804604466,
    0.48422473984957826,
    5.462322473408938e-4,
];

/// The third-order element of `[K, 2ζ, T2]`.
pub fn element([gain, two_zeta, time_constant]: [f64; 3]) -> Plant {
    Plant {
        order: Order::Third,
        gain,
        zeta: 0.5 * two_zeta,
        time_constant,
    }
}

/// Table 4 through the paper's output clock with [`CLOCK_ELEMENT`]: each row's line and
/// how close the rows come, computed once.
pub fn clock() -> Result<&'static ClockFit, SimError> {
    static CLOCK: OnceLock<Result<ClockFit, SimError>> = OnceLock::new();
    CLOCK
        .get_or_init(|| ClockFit::of(&element(CLOCK_ELEMENT), 0))
        .as_ref()
        .map_err(Clone::clone)
}

/// Fits K, 2ζ and T2 of `start` to Table 4's x with every row at its label (the x typos
/// out): what other parameters alone can do, without the clock.
pub fn fit_at_labels(start: &Plant) -> Result<Plant, SimError> {
    let base = [start.gain, start.two_zeta(), start.time_constant];
    let at_labels: Vec<(usize, usize)> = (0..TABLE4.len())
        .filter(|&r| !x_is_typo(r))
        .map(|r| (r, label_step(r)))
        .collect();
    let (p, _, _) = polish(base, &DVector::from_element(3, 1.0), at_labels);
    scaled(base, &p).validated()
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
            for backlash in [
                crate::sim::Rk4Backlash::Clamp,
                crate::sim::Rk4Backlash::Hold,
            ] {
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
