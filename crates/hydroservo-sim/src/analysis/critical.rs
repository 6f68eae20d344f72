//! The third-order critical values: the symmetric unstable periodic orbit (Newton's
//! method on the half-cycle map P from the describing-function prediction) and the
//! critical initial displacement x0_c (bisection on the fate of the run from x0).

use nalgebra::{Matrix2, Vector2};

use super::Trace;
use super::{
    CONVERGED_FACTOR, CriticalReport, DIVERGED_FACTOR, Fate, Flow, HalfCycle, MAX_REVERSALS,
    PeriodicOrbit, SCAN_BELOW, Saddle,
};
use crate::{InitialBacklash, Method, Order, Plant, SimError, describing};

impl Flow {
    /// P(a, z) as a vector, or None.
    fn map(&self, p: &Vector2<f64>) -> Option<(Vector2<f64>, f64)> {
        match self.half_cycle(p.x, p.y) {
            HalfCycle::Next { a, z, tau } => Some((Vector2::new(a, z), tau)),
            _ => None,
        }
    }

    /// Jacobian of P at p by central differences.
    fn jacobian(&self, p: &Vector2<f64>) -> Option<Matrix2<f64>> {
        let ea = 1e-7 * p.x.abs().max(1.0);
        let ez = 1e-7 * p.y.abs().max(1.0);
        let col = |d: Vector2<f64>, e: f64| -> Option<Vector2<f64>> {
            let (fp, _) = self.map(&(p + d))?;
            let (fm, _) = self.map(&(p - d))?;
            Some((fp - fm) / (2.0 * e))
        };
        let c0 = col(Vector2::new(ea, 0.0), ea)?;
        let c1 = col(Vector2::new(0.0, ez), ez)?;
        Some(Matrix2::from_columns(&[c0, c1]))
    }

    /// Newton's method on P(p) − p = 0 from `guess`.
    fn fixed_point(&self, guess: Vector2<f64>) -> Option<(Vector2<f64>, f64, Matrix2<f64>)> {
        let mut p = guess;
        for _ in 0..60 {
            let (fp, _) = self.map(&p)?;
            let r = fp - p;
            let j = self.jacobian(&p)?;
            let step = (j - Matrix2::identity()).lu().solve(&(-r))?;
            // Damped: never move more than a fifth of the amplitude at once.
            let limit = 0.2 * p.x.abs();
            let scale = if step.x.abs() > limit {
                limit / step.x.abs()
            } else {
                1.0
            };
            p += step * scale;
            if p.x <= 1.0 {
                return None;
            }
            if (step.x * scale).abs() < 1e-14 * p.x
                && (step.y * scale).abs() < 1e-12 * p.y.abs().max(1.0)
            {
                break;
            }
        }
        let (fp, tau) = self.map(&p)?;
        if (fp - p).x.abs() > 1e-9 * p.x {
            return None;
        }
        let j = self.jacobian(&p)?;
        Some((p, tau, j))
    }
}

/// Refuses a second-order plant and an h outside (0, 10 m].
fn check_third_order(plant: &Plant, h: f64) -> Result<(), SimError> {
    if plant.order != Order::Third {
        return Err(SimError::Invalid(
            "critical is the third-order analysis; use limit_cycle for the second order".into(),
        ));
    }
    // Bounded as in a scenario: h = 1e308 m made x0_c overflow to inf.
    SimError::check(
        "backlash h",
        h,
        |h| h > 0.0 && h <= crate::model::MAX_LENGTH,
        "0 < h ≤ 10 m",
    )?;
    Ok(())
}

/// The symmetric periodic orbit of the third-order loop with a backlash of half-width
/// `h` (m), whose amplitude is the critical oscillation amplitude A\*: the orbit of
/// [`critical`] without the search for x0_c. `None` when Newton's method from the
/// describing-function prediction finds no orbit.
pub fn critical_orbit(
    plant: &Plant,
    h: f64,
    method: Method,
) -> Result<Option<PeriodicOrbit>, SimError> {
    check_third_order(plant, h)?;
    let flow = Flow::new(plant, method)?;
    Ok(flow
        .saddle_orbit(plant)
        .map(|o| o.scaled(h, plant.time_constant)))
}

/// The critical values of the third-order loop with a backlash of half-width `h` (m):
/// the symmetric unstable periodic orbit (critical oscillation amplitude A\*) and the
/// critical initial displacement x0_c for the initial backlash `init`.
///
/// The orbit is found by Newton's method on the half-cycle map P, started from the
/// describing-function prediction; x0_c by bisection on the fate of the run from x0, to
/// `rel_tol` relative.
pub fn critical(
    plant: &Plant,
    h: f64,
    init: InitialBacklash,
    method: Method,
    rel_tol: f64,
) -> Result<CriticalReport, SimError> {
    check_third_order(plant, h)?;
    SimError::check(
        "tolerance",
        rel_tol,
        |t| (1e-15..=0.1).contains(&t),
        "1e-15 ≤ tol ≤ 0.1",
    )?;
    let init = match init {
        InitialBacklash::Output(xk) => {
            SimError::check("x_k(0)", xk, |_| true, "")?;
            InitialBacklash::Output(xk / h)
        }
        other => other,
    };
    let flow = Flow::new(plant, method)?;
    let margin = plant.hurwitz_margin();
    let t = plant.time_constant;
    let orbit = flow.saddle_orbit(plant);
    let report_orbit = orbit.as_ref().map(|o| o.scaled(h, t));
    if margin > 0.0 {
        return Ok(CriticalReport {
            x0_critical: None,
            orbit: report_orbit,
            reason: format!(
                "the loop without backlash is stable (2ζ − K·T = {margin:.4} > 0): every x0 \
                 decays; the backlash cannot destabilise it"
            ),
            hurwitz_margin: margin,
            diverges_below: None,
        });
    }
    let saddle = orbit.as_ref().and_then(|o| o.saddle(&flow));
    let fate = |x0: f64| flow.classify(x0, init, saddle.as_ref());
    let traced = |x0: f64, trace: &mut Trace| flow.follow(x0, init, saddle.as_ref(), Some(trace));
    let start = orbit.as_ref().map_or(4.0, |o| o.p.x);
    let x0c = match bracket_divergence(&traced, start, rel_tol) {
        Ok(x0c) => x0c,
        Err(unbracketed) => {
            let (x0_critical, reason) = match unbracketed {
                Unbracketed::NoneDiverged => (None, "no run diverged up to x0 = 1e9·h"),
                Unbracketed::AllDiverge => (Some(0.0), "every run diverges, however small x0"),
            };
            return Ok(CriticalReport {
                x0_critical,
                orbit: report_orbit,
                reason: reason.into(),
                hurwitz_margin: margin,
                diverges_below: None,
            });
        }
    };
    // Is the converging set all of (0, x0_c)? Scan it.
    let diverges_below = (1..=SCAN_BELOW)
        .map(|i| x0c * f64::from(i) / f64::from(SCAN_BELOW + 1))
        .find(|&x0| fate(x0) == Fate::Diverged);
    let reason = match diverges_below {
        None => format!(
            "the loop without backlash is unstable (2ζ − K·T = {margin:.4} < 0); runs from \
             x0 below x0_c die out inside the play, runs above grow without bound"
        ),
        Some(x) => format!(
            "the loop without backlash is unstable (2ζ − K·T = {margin:.4} < 0); runs from \
             x0 above x0_c grow without bound, and so does the run from x0 = {x:.4}·h: only \
             an island of initial displacements below x0_c dies out"
        ),
    };
    Ok(CriticalReport {
        x0_critical: Some(x0c * h),
        orbit: report_orbit,
        reason,
        hurwitz_margin: margin,
        diverges_below: diverges_below.map(|x| x * h),
    })
}

/// Why no bracket of x0_c was found.
enum Unbracketed {
    /// No run diverged up to 2³⁰ × the first try.
    NoneDiverged,
    /// Runs diverged down to 2⁻⁶⁰ × the first diverging one.
    AllDiverge,
}

/// How many reversals past its closest approach to the saddle a steering run is followed
/// before it is cut short: a far-off run that diverges takes about a hundred reversals to
/// reach 1e3·h, and only its approach steers.
const STEER_BUDGET: usize = 4;

/// The critical x0 (h = 1), to `rel_tol`: inside a bracket [lo, hi] where lo's run does
/// not diverge, hi's does, and hi − lo ≤ `rel_tol`·lo; the secant's root in it when the
/// saddle steers, else its midpoint. `fate(x0, trace)` follows the run
/// from x0 and records its approaches to the saddle orbit in `trace` (none without a
/// saddle), or cuts it short (`None`) when the trace's budget is spent.
///
/// The plain search is bisection's: `start` doubled until a run diverges, halved until
/// one does not, then the midpoint. Where the two runs that came closest to the saddle
/// have traces, the next x0 is instead where the unstable coordinate u at their common
/// closest approach crosses zero (a secant: near x0_c, u is linear in x0, so this
/// converges superlinearly), run on a budget and kept tol/2 inside a known bracket so
/// that the last steps close it. The midpoint comes back whenever three steps did not
/// halve the bracket, and after three steered runs in a row were cut short. About 10
/// runs instead of bisection's 30 for 1e-9, and no far-off run followed to its end.
fn bracket_divergence(
    fate: &impl Fn(f64, &mut Trace) -> Option<Fate>,
    start: f64,
    rel_tol: f64,
) -> Result<f64, Unbracketed> {
    // The largest x0 known not to diverge below hi, the smallest known to diverge.
    let (mut lo, mut hi): (Option<f64>, Option<f64>) = (None, None);
    let mut near: Vec<(f64, Trace)> = Vec::with_capacity(3);
    let mut widths = [f64::INFINITY; 3];
    let (mut doublings, mut halvings, mut steered, mut cut_streak) = (0, 0, 0, 0);
    let mut last_cut = None;
    loop {
        let bracket = lo.zip(hi);
        if let Some((l, h)) = bracket
            && h - l <= rel_tol * l
        {
            // The secant's root is far closer than the bracket's midpoint once it steers.
            let best = steer(&near).filter(|s| (l..=h).contains(s));
            return Ok(best.unwrap_or(0.5 * (l + h)));
        }
        let stalled = bracket.is_some_and(|(l, h)| h - l > 0.5 * widths[0]);
        let proposal = steer(&near).filter(|&s| {
            !stalled
                && cut_streak < 3
                && steered < 100
                && s > 0.0
                && lo.is_none_or(|l| s > l)
                && hi.is_none_or(|h| s < h)
        });
        let x = match (proposal, lo, hi) {
            (Some(s), Some(l), Some(h)) => s.clamp(l + 0.5 * rel_tol * l, h - 0.5 * rel_tol * l),
            (Some(s), _, _) => s,
            (None, Some(l), Some(h)) => 0.5 * (l + h),
            (None, Some(l), None) => 2.0 * l,
            (None, None, Some(h)) => 0.5 * h,
            (None, None, None) => start,
        };
        // A doubling or halving is tried on a budget first (its trace may steer), and
        // followed to its fate when it comes up again.
        let budget = if proposal.is_some() {
            steered += 1;
            Some(STEER_BUDGET)
        } else if bracket.is_none() && last_cut != Some(x) && !near.is_empty() {
            Some(STEER_BUDGET)
        } else {
            None
        };
        if proposal.is_none() && last_cut != Some(x) {
            match (lo, hi) {
                (Some(_), None) => doublings += 1,
                (None, Some(_)) => halvings += 1,
                _ => {}
            }
            if doublings > 30 {
                return Err(Unbracketed::NoneDiverged);
            }
            if halvings > 60 {
                return Err(Unbracketed::AllDiverge);
            }
        }
        if let Some((l, h)) = bracket {
            widths = [widths[1], widths[2], h - l];
        }
        let mut trace = Trace::with_budget(budget);
        match fate(x, &mut trace) {
            Some(Fate::Diverged) => {
                hi = Some(x);
                cut_streak = 0;
            }
            Some(_) => {
                lo = Some(x);
                cut_streak = 0;
            }
            None => {
                cut_streak += 1;
                last_cut = Some(x);
            }
        }
        keep_nearest(&mut near, x, trace);
    }
}

/// Keeps in `near` the two runs that came closest to the saddle.
fn keep_nearest(near: &mut Vec<(f64, Trace)>, x: f64, trace: Trace) {
    let depth = |t: &Trace| t.closest.map_or(f64::INFINITY, |c| c.1);
    near.push((x, trace));
    near.sort_by(|a, b| depth(&a.1).total_cmp(&depth(&b.1)));
    near.truncate(2);
}

/// The x0 where the unstable coordinate u crosses zero, by the secant through the two
/// runs in `near` at their common closest approach to the saddle, or None.
fn steer(near: &[(f64, Trace)]) -> Option<f64> {
    let [(x_a, a), (x_b, b)] = near else {
        return None;
    };
    let j = a.closest?.0.min(b.closest?.0);
    let (u_a, u_b) = (a.approaches[j].u, b.approaches[j].u);
    let s = x_a - u_a * (x_b - x_a) / (u_b - u_a);
    s.is_finite().then_some(s)
}

/// A fixed point of P in units of h = 1 and τ.
pub(super) struct Orbit {
    pub p: Vector2<f64>,
    pub tau_half: f64,
    pub jacobian: Matrix2<f64>,
}

impl Orbit {
    fn multipliers(&self) -> [(f64, f64); 2] {
        let ev = self.jacobian.complex_eigenvalues();
        [(ev[0].re, ev[0].im), (ev[1].re, ev[1].im)]
    }

    fn scaled(&self, h: f64, t: f64) -> PeriodicOrbit {
        let multipliers = self.multipliers();
        PeriodicOrbit {
            amplitude: self.p.x * h,
            reversal_acceleration: self.p.y * h / (t * t),
            period: 2.0 * self.tau_half * t,
            multipliers,
            stable: multipliers.iter().all(|(re, im)| re.hypot(*im) < 1.0),
        }
    }

    /// The saddle structure for early classification, if the orbit is a saddle.
    fn saddle(&self, flow: &Flow) -> Option<Saddle> {
        let scale = Vector2::new(self.p.x.abs(), self.p.y.abs().max(1e-12));
        // Jacobian in scaled coordinates.
        let s = Matrix2::from_diagonal(&scale);
        let s_inv = Matrix2::from_diagonal(&scale.map(|v| 1.0 / v));
        let j = s_inv * self.jacobian * s;
        let ev = j.complex_eigenvalues();
        if ev[0].im != 0.0 {
            return None;
        }
        let (lu, ls) = if ev[0].re.abs() > ev[1].re.abs() {
            (ev[0].re, ev[1].re)
        } else {
            (ev[1].re, ev[0].re)
        };
        // A positive unstable multiplier: the two branches of the unstable manifold keep
        // their sides, one growing and one decaying. (With lu < −1 they swap every half
        // cycle and the side says nothing.)
        if !(lu > 1.0 && ls.abs() < 1.0) {
            return None;
        }
        // Left and right eigenvectors of lu: (Jᵀ − lu I) ℓ = 0 and (J − lu I) r = 0.
        let left = null_vector(&(j.transpose() - Matrix2::identity() * lu));
        // The right one tells, by one probe, which side grows.
        let right = null_vector(&(j - Matrix2::identity() * lu));
        let right = if left.dot(&right) < 0.0 {
            -right
        } else {
            right
        };
        // One slow classification from just off the orbit along +right tells the side.
        let probe = self.p + (right * 1e-3).component_mul(&scale);
        let plus_fate = flow.classify_from_section(probe);
        if plus_fate == Fate::Undecided {
            return None;
        }
        Some(Saddle {
            fixed: self.p,
            left,
            scale,
            plus_fate,
        })
    }
}

/// A unit vector n with m·n ≈ 0, for a singular 2×2 matrix m (from its first row).
fn null_vector(m: &Matrix2<f64>) -> Vector2<f64> {
    if m[(0, 1)].abs() > m[(0, 0)].abs() {
        Vector2::new(1.0, -m[(0, 0)] / m[(0, 1)])
    } else if m[(0, 0)] != 0.0 {
        Vector2::new(-m[(0, 1)] / m[(0, 0)], 1.0)
    } else {
        Vector2::new(1.0, 0.0)
    }
    .normalize()
}

impl Flow {
    /// Fate of the run from the section point p (a maximum), followed by iterating P.
    fn classify_from_section(&self, p: Vector2<f64>) -> Fate {
        let mut p = p;
        for _ in 0..MAX_REVERSALS {
            match self.half_cycle(p.x, p.y) {
                HalfCycle::Next { a, z, .. } => {
                    if (a - 1.0).abs() < CONVERGED_FACTOR {
                        return Fate::Converged;
                    }
                    if a.abs() > DIVERGED_FACTOR {
                        return Fate::Diverged;
                    }
                    p = Vector2::new(a, z);
                }
                HalfCycle::Diverged => return Fate::Diverged,
                HalfCycle::Creep | HalfCycle::NoReversal => return Fate::Converged,
            }
        }
        Fate::Undecided
    }

    /// The symmetric periodic orbit of the third-order loop that the describing function
    /// points to (the one with the largest amplitude if it predicts several).
    pub(super) fn saddle_orbit(&self, plant: &Plant) -> Option<Orbit> {
        let predictions = describing::predict(plant).ok()?;
        let mut found: Option<Orbit> = None;
        for pr in predictions.iter().rev() {
            let omega = pr.omega_tau;
            let guess = Vector2::new(pr.amplitude_ratio, -omega * omega * pr.amplitude_ratio);
            if let Some((p, tau_half, jacobian)) = self.fixed_point(guess) {
                found = Some(Orbit {
                    p,
                    tau_half,
                    jacobian,
                });
                break;
            }
        }
        found
    }
}
