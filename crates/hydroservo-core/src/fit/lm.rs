//! Levenberg–Marquardt over some of the coordinates of an [`Objective`], the others held:
//! the polish of a profile's point, of a joint fit and of a validation record's own
//! parameters. Its Jacobian is a forward difference with a step per coordinate, which the
//! callers set from the coordinates' deviations where the cost is rough (see `judge`).

use std::cell::Cell;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

use super::judge::Objective;

/// A polish's end.
#[derive(Debug, Clone)]
pub(super) struct Polished {
    /// All the coordinates, the held ones as they were.
    pub p: Vec<f64>,
    /// The residuals there.
    pub r: DVector<f64>,
    /// Runs of the objective made.
    pub runs: usize,
    /// Levenberg–Marquardt's residual evaluations.
    pub evaluations: usize,
    /// Whether it stopped of itself (converged, or could go no further) rather than for
    /// its patience.
    pub stopped: bool,
}

impl Polished {
    /// The cost, the sum of squared residuals.
    pub fn cost(&self) -> f64 {
        self.r.norm_squared()
    }
}

struct Sub<'a, 'f> {
    f: &'a Objective<'f>,
    full: Vec<f64>,
    free: &'a [usize],
    steps: &'a [f64],
    q: DVector<f64>,
    r: DVector<f64>,
    runs: Cell<usize>,
}

impl Sub<'_, '_> {
    fn at(&self, q: &DVector<f64>) -> Vec<f64> {
        let mut p = self.full.clone();
        for (k, &j) in self.free.iter().enumerate() {
            p[j] = q[k];
        }
        p
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Sub<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, q: &DVector<f64>) {
        self.q.copy_from(q);
        self.r = (self.f)(&self.at(q));
        self.runs.set(self.runs.get() + 1);
    }

    fn params(&self) -> DVector<f64> {
        self.q.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.r.clone())
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.q.len();
        let mut jac = DMatrix::zeros(self.r.len(), n);
        for k in 0..n {
            let mut q = self.q.clone();
            let d = self.steps[k];
            q[k] += d;
            jac.set_column(k, &(((self.f)(&self.at(&q)) - &self.r) / d));
        }
        self.runs.set(self.runs.get() + n);
        Some(jac)
    }
}

/// Polishes the coordinates `free` of `start` (the others held) with Levenberg–Marquardt,
/// a forward-difference step `steps[k]` for `free[k]`, for at most `patience`·(n + 1)
/// evaluations and to relative tolerance `tol`. With nothing free, the objective at
/// `start`.
pub(super) fn polish(
    f: &Objective<'_>,
    start: &[f64],
    free: &[usize],
    steps: &[f64],
    patience: usize,
    tol: f64,
) -> Polished {
    let r = f(start);
    if free.is_empty() {
        return Polished {
            p: start.to_vec(),
            r,
            runs: 1,
            evaluations: 0,
            stopped: true,
        };
    }
    let problem = Sub {
        f,
        full: start.to_vec(),
        free,
        steps,
        q: DVector::from_iterator(free.len(), free.iter().map(|&j| start[j])),
        r,
        runs: Cell::new(1),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(patience)
        .with_ftol(tol)
        .with_xtol(tol)
        .with_gtol(tol)
        .minimize(problem);
    let p = problem.at(&problem.q);
    Polished {
        p,
        r: problem.r,
        runs: problem.runs.get(),
        evaluations: report.number_of_evaluations,
        stopped: report.termination != TerminationReason::LostPatience,
    }
}
