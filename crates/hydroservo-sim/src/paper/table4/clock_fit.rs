//! K, 2ζ and T2 fitted to Table 4's x at the paper's print instants by
//! Levenberg–Marquardt, the restarts of the clock its labels imply, and the elements that
//! fit finds (K in 1/s, T2 in s).

use std::sync::OnceLock;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

use super::{
    PAPER_STEP, RowLine, STEPS_PER_LINE, TABLE4_DURATION, TABLE4_RUN, emulate, label_step,
    match_rows, print_lines, table4_run, x_is_typo,
};
use crate::paper::TABLE4;
use crate::{EventKind, Order, Plant, SimError, Trajectory};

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
