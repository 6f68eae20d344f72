//! Analyses on the reversal section {ẋ = 0}.
//!
//! By the odd symmetry of the loop a half-cycle map suffices. A reversal at a maximum
//! x = A > 0, reached engaged from below, leaves the play open with x_k = A − h and the
//! acceleration ẍ = Z. The map carries it to the next engaged reversal, a minimum, read
//! back with the sign flipped:
//!
//! - third order: `P: (A, Z) → (−x_next, −ẍ_next)`, a map of the plane;
//! - second order: `A → A'` (ẍ at a reversal follows from A).
//!
//! Definitions (physics notes §4):
//! - a **limit cycle** of the second-order loop is a fixed point of A → A', stable iff
//!   |dA'/dA| < 1; its amplitude is |x| at the reversals;
//! - the **critical oscillation amplitude** A\* of the third-order loop is |x| at the
//!   reversals of the symmetric *unstable* periodic orbit, the fixed point of P with one
//!   multiplier > 1;
//! - the **critical initial displacement** x0_c: the run from (x0, 0, 0) with the
//!   scenario's initial backlash diverges for every x0 > x0_c and converges just below
//!   it. A run has diverged when |x| > 1e3·h and converged when |x_k| < 1e-4·h at a
//!   reversal. Where the outcome is monotone in x0 (at the default data for v up to
//!   about 5 %) x0_c = inf{x0 : the run diverges}, found by bisection. For strongly
//!   unstable loops (v ≳ 8 %) runs from x0 < h, which start engaged, diverge too: then
//!   the converging x0 form an island below x0_c, and [`CriticalReport::diverges_below`]
//!   says so.
//!
//! Every amplitude is proportional to h and every period independent of it (the model is
//! homogeneous in (x, x_k, h)), so the analyses run with h = 1 and scale the results.

use std::ops::ControlFlow;
use std::sync::OnceLock;

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::describing;
use super::engine::{Engine, Halt, HybridState, Loop, Memory, RawKind};
use super::exact::{ExactEngine, ExactPropagator};
use super::model::Mode;
use super::rk4::Rk4Engine;
use super::{InitialBacklash, Method, Order, Plant, Scenario, SimError};

/// |x| beyond which a run has diverged, in units of h.
pub const DIVERGED_FACTOR: f64 = 1e3;
/// |x_k| at a reversal below which a run has converged, in units of h.
pub const CONVERGED_FACTOR: f64 = 1e-4;
/// The longest half-cycle followed, in time constants T.
const HALF_CYCLE_HORIZON: f64 = 1e4;
/// Early classification: within this (relative) distance of the saddle orbit …
const EARLY_RADIUS: f64 = 1e-2;
/// … a run is decided once its unstable component exceeds this many times r².
const EARLY_MARGIN: f64 = 100.0;
/// Points of (0, x0_c) checked for divergence below the threshold.
const SCAN_BELOW: u32 = 8;
/// The most reversals a classification follows before calling the run undecided.
const MAX_REVERSALS: usize = 20_000;

/// The integrator an analysis runs on, in nondimensional form.
pub(crate) struct Flow {
    lp: Loop,
    kind: FlowKind,
}

enum FlowKind {
    Exact(Box<ExactPropagator>),
    Rk4 {
        dtau: f64,
        backlash: super::Rk4Backlash,
    },
}

impl Flow {
    /// The flow of `plant` with h = 1.
    pub fn new(plant: &Plant, method: Method) -> Result<Self, SimError> {
        let plant = plant.validated()?;
        let lp = Loop {
            order: plant.order,
            k: plant.kt(),
            two_zeta: plant.two_zeta(),
            h: 1.0,
        };
        let kind = match method {
            Method::Exact => FlowKind::Exact(Box::new(ExactPropagator::new(lp, None))),
            Method::Rk4 { dt, backlash } => {
                SimError::positive("RK4 step dt", dt)?;
                let dtau = dt / plant.time_constant;
                if dtau > 0.5 {
                    return Err(SimError::OutOfRange {
                        name: "RK4 step dt",
                        value: dt,
                        expected: "at most half the time constant T",
                    });
                }
                FlowKind::Rk4 { dtau, backlash }
            }
        };
        Ok(Self { lp, kind })
    }

    fn engine(&self, state: HybridState) -> Box<dyn Engine + '_> {
        match &self.kind {
            FlowKind::Exact(prop) => Box::new(ExactEngine::new(prop, 0.0, state)),
            FlowKind::Rk4 { dtau, backlash } => {
                Box::new(Rk4Engine::new(self.lp, *backlash, *dtau, 0.0, state))
            }
        }
    }

    /// The section state at a maximum x = a, ẍ = z (h = 1), just after the play opened.
    fn section_state(&self, a: f64, z: f64) -> HybridState {
        let s = match self.lp.order {
            Order::Third => [a, 0.0, z],
            Order::Second => [a, 0.0, 0.0],
        };
        HybridState {
            s,
            memory: Memory::Gap(a - self.lp.h),
        }
    }

    /// One half-cycle from the maximum (a, z): the next engaged reversal.
    pub fn half_cycle(&self, a: f64, z: f64) -> HalfCycle {
        let mut engine = self.engine(self.section_state(a, z));
        let mut found = None;
        let halt = engine.advance(
            HALF_CYCLE_HORIZON,
            DIVERGED_FACTOR * a.abs().max(1.0) * 10.0,
            &mut |e| match e.kind {
                RawKind::Reversal { from } => {
                    found = Some((from, e.tau, e.state));
                    ControlFlow::Break(())
                }
                _ => ControlFlow::Continue(()),
            },
        );
        match (halt, found) {
            (_, Some((Mode::Down, tau, st))) => HalfCycle::Next {
                a: -st.x(),
                z: -st.a(&self.lp),
                tau,
            },
            (_, Some(_)) => HalfCycle::Creep,
            (Halt::Diverged, None) => HalfCycle::Diverged,
            _ => HalfCycle::NoReversal,
        }
    }
}

/// Where a half-cycle from a maximum ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum HalfCycle {
    /// At the next minimum, read as the maximum (a, z) after `tau` (τ units).
    Next { a: f64, z: f64, tau: f64 },
    /// x turned inside the play and came back up: no minimum was reached engaged.
    Creep,
    /// x did not turn within the horizon.
    NoReversal,
    /// |x| ran away.
    Diverged,
}

/// The fate of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fate {
    /// |x_k| fell below 1e-4·h at a reversal: the motion dies out inside the play.
    Converged,
    /// |x| exceeded 1e3·h.
    Diverged,
    /// Neither within the budget of reversals and time.
    Undecided,
}

/// A limit cycle of the second-order loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimitCycle {
    /// |x| at the reversals (m).
    pub amplitude: f64,
    /// Period (s).
    pub period: f64,
    /// dA'/dA at the fixed point of the half-cycle map.
    pub multiplier: f64,
    /// |multiplier| < 1: nearby oscillations tend to it.
    pub stable: bool,
}

/// The answer to "is there a limit cycle?", with the reason when there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitCycleReport {
    /// The attracting cycle, if there is one.
    pub cycle: Option<LimitCycle>,
    /// One line: why there is or is not a cycle.
    pub reason: String,
    /// The nondimensional gain K·T.
    pub kt: f64,
}

/// A symmetric periodic orbit of the third-order loop: a fixed point of P.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeriodicOrbit {
    /// |x| at the reversals (m).
    pub amplitude: f64,
    /// ẍ·sign(x) at the reversals (m/s²).
    pub reversal_acceleration: f64,
    /// Period (s).
    pub period: f64,
    /// Eigenvalues of the Jacobian of P, as (re, im).
    pub multipliers: [(f64, f64); 2],
    /// Both multipliers inside the unit circle.
    pub stable: bool,
}

/// The critical values of the third-order loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalReport {
    /// The critical initial displacement x0_c (m), if runs diverge beyond some x0.
    pub x0_critical: Option<f64>,
    /// The unstable periodic orbit whose amplitude is the critical oscillation amplitude.
    pub orbit: Option<PeriodicOrbit>,
    /// One line: what was found and why.
    pub reason: String,
    /// 2ζ − K·T of the loop without backlash.
    pub hurwitz_margin: f64,
    /// Some x0 < x0_c (m) whose run diverges as well, if a scan of (0, x0_c) found one:
    /// the converging initial displacements are then not all of (0, x0_c).
    pub diverges_below: Option<f64>,
}

/// Classifies the run of `scenario`: converged, diverged or undecided.
pub fn classify(scenario: &Scenario, method: Method) -> Result<Fate, SimError> {
    let scenario = scenario.validated()?;
    let h = scenario.backlash;
    if h == 0.0 {
        return Err(SimError::Invalid(
            "classification needs a backlash h > 0 (its thresholds are multiples of h)".into(),
        ));
    }
    let flow = Flow::new(&scenario.plant, method)?;
    let x0 = scenario.x0 / h;
    let xk0 = scenario.initial_output() / h;
    Ok(flow.classify(x0, InitialBacklash::Output(xk0), None))
}

/// What the early classification knows of the saddle: its fixed point and the left
/// eigenvector of its unstable multiplier, oriented so that a positive component means
/// `plus_fate`.
struct Saddle {
    fixed: Vector2<f64>,
    left: Vector2<f64>,
    scale: Vector2<f64>,
    plus_fate: Fate,
}

impl Flow {
    /// Follows the run from x0 (h = 1) until its fate is known. With a saddle, a run that
    /// has come within 1e-4 of the orbit is decided by the side of its stable manifold it
    /// is on, once that side is clear of the linearisation error.
    fn classify(&self, x0: f64, init: InitialBacklash, saddle: Option<&Saddle>) -> Fate {
        let plant_free = Scenario {
            plant: Plant {
                order: self.lp.order,
                gain: self.lp.k,
                time_constant: 1.0,
                zeta: 0.5 * self.lp.two_zeta,
            },
            backlash: 1.0,
            x0,
            initial_backlash: init,
        };
        let start = HybridState::initial(&plant_free);
        let mut engine = self.engine(start);
        let mut fate = None;
        let mut reversals = 0;
        let lp = self.lp;
        let x_limit = DIVERGED_FACTOR;
        let mut tau_end = 0.0;
        while fate.is_none() {
            tau_end += HALF_CYCLE_HORIZON;
            let halt = engine.advance(tau_end, x_limit, &mut |e| {
                if let RawKind::Reversal { from } = e.kind {
                    reversals += 1;
                    if e.state.xk(&lp).abs() < CONVERGED_FACTOR {
                        fate = Some(Fate::Converged);
                        return ControlFlow::Break(());
                    }
                    if let Some(sd) = saddle {
                        let sign = if from == Mode::Up { 1.0 } else { -1.0 };
                        let p = Vector2::new(sign * e.state.x(), sign * e.state.a(&lp));
                        let d = (p - sd.fixed).component_div(&sd.scale);
                        let u = sd.left.dot(&d);
                        let r = d.norm();
                        // The linearisation error is O(r²): once the unstable component
                        // is well above it, its sign is the side of the stable manifold.
                        if r < EARLY_RADIUS && u.abs() > EARLY_MARGIN * r * r {
                            fate = Some(if u > 0.0 {
                                sd.plus_fate
                            } else {
                                opposite(sd.plus_fate)
                            });
                            return ControlFlow::Break(());
                        }
                    }
                    if reversals >= MAX_REVERSALS {
                        fate = Some(Fate::Undecided);
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            });
            match halt {
                Halt::Diverged => fate = Some(Fate::Diverged),
                Halt::Reached if tau_end >= 20.0 * HALF_CYCLE_HORIZON => {
                    fate = Some(Fate::Undecided);
                }
                _ => {}
            }
        }
        fate.unwrap_or(Fate::Undecided)
    }
}

fn opposite(f: Fate) -> Fate {
    match f {
        Fate::Converged => Fate::Diverged,
        Fate::Diverged => Fate::Converged,
        Fate::Undecided => Fate::Undecided,
    }
}

/// The second-order limit cycle of K/(s(Ts+1)) with a backlash of half-width `h` (m).
///
/// ```
/// # use hydroservo::sim::{Plant, Method, analysis::limit_cycle};
/// let plant = Plant::second(20.14 / 1e-3, 1e-3).unwrap(); // K·T = 20.14
/// let r = limit_cycle(&plant, 10e-6, Method::Exact).unwrap();
/// let c = r.cycle.unwrap();
/// assert!((c.amplitude / 10e-6 - 4.817).abs() < 1e-3);   // A/h = 4.817
/// assert!(c.stable);
/// ```
pub fn limit_cycle(plant: &Plant, h: f64, method: Method) -> Result<LimitCycleReport, SimError> {
    if plant.order != Order::Second {
        return Err(SimError::Invalid(
            "limit_cycle is the second-order analysis; use critical for the third order".into(),
        ));
    }
    // Bounded as in a scenario: h = 1e308 m made the amplitude overflow to inf.
    SimError::check(
        "backlash h",
        h,
        |h| (0.0..=crate::sim::model::MAX_LENGTH).contains(&h),
        "0 ≤ h ≤ 10 m",
    )?;
    let flow = Flow::new(plant, method)?;
    let kt = plant.kt();
    if h == 0.0 {
        return Ok(LimitCycleReport {
            cycle: None,
            reason: "no backlash (h = 0): the second-order loop is linear and stable, every \
                     motion decays"
                .into(),
            kt,
        });
    }
    let t = plant.time_constant;
    Ok(match flow.second_order_cycle() {
        CycleSearch::Found {
            a,
            tau_half,
            multiplier,
        } => LimitCycleReport {
            cycle: Some(LimitCycle {
                amplitude: a * h,
                period: 2.0 * tau_half * t,
                multiplier,
                stable: multiplier.abs() < 1.0,
            }),
            reason: format!(
                "stable limit cycle: the half-cycle map A → A' has an attracting fixed point \
                 (dA'/dA = {multiplier:.4})"
            ),
            kt,
        },
        CycleSearch::NoReversal => LimitCycleReport {
            cycle: None,
            reason: format!(
                "no limit cycle: after crossing the play the motion does not reverse (the \
                 engaged loop is overdamped, K·T = {kt:.4} ≤ 1/4) and creeps to rest"
            ),
            kt,
        },
        CycleSearch::Decays => LimitCycleReport {
            cycle: None,
            reason: format!(
                "no limit cycle: A' < A for every amplitude, so every oscillation decays into \
                 the play (K·T = {kt:.4} is below the existence threshold K·T = {:.4})",
                limit_cycle_threshold()
            ),
            kt,
        },
    })
}

enum CycleSearch {
    Found {
        a: f64,
        tau_half: f64,
        multiplier: f64,
    },
    NoReversal,
    Decays,
}

impl Flow {
    /// A' (h = 1) for the second order, or None if the half-cycle does not end at a minimum.
    fn next_amplitude(&self, a: f64) -> Option<(f64, f64)> {
        match self.half_cycle(a, 0.0) {
            HalfCycle::Next { a, tau, .. } => Some((a, tau)),
            _ => None,
        }
    }

    fn second_order_cycle(&self) -> CycleSearch {
        // Scan a = A/h on a geometric grid; the attracting cycle is the largest a where
        // A' − A turns from positive to negative.
        let mut prev: Option<(f64, f64)> = None;
        let mut best = None;
        let mut any_reversal = false;
        let mut a = 1.0 + 1e-3;
        while a < 1e8 {
            if let Some((next, _)) = self.next_amplitude(a) {
                any_reversal = true;
                let g = next - a;
                if let Some((pa, pg)) = prev
                    && pg > 0.0
                    && g <= 0.0
                {
                    best = Some((pa, a));
                }
                prev = Some((a, g));
                // Far above the last crossing A'/A has settled below 1: stop the scan.
                if g < 0.0
                    && next / a < 0.999
                    && best.is_some()
                    && a > 64.0 * best.map_or(0.0, |b: (f64, f64)| b.1)
                {
                    break;
                }
            } else {
                prev = None;
            }
            a *= 1.25;
        }
        if !any_reversal {
            return CycleSearch::NoReversal;
        }
        let Some((lo, hi)) = best else {
            return CycleSearch::Decays;
        };
        let g = |a: f64| self.next_amplitude(a).map_or(f64::NAN, |(n, _)| n - a);
        let Ok(root) = super::roots::brent(g, lo, hi, 1e-14 * hi, 200) else {
            return CycleSearch::Decays;
        };
        let Some((_, tau_half)) = self.next_amplitude(root) else {
            return CycleSearch::Decays;
        };
        let eps = 1e-6 * root;
        let multiplier = match (
            self.next_amplitude(root + eps),
            self.next_amplitude(root - eps),
        ) {
            (Some((p, _)), Some((m, _))) => (p - m) / (2.0 * eps),
            _ => f64::NAN,
        };
        CycleSearch::Found {
            a: root,
            tau_half,
            multiplier,
        }
    }
}

/// The smallest K·T for which the second-order loop has a limit cycle (computed once by
/// bisection on the exact half-cycle map; 3.0448).
pub fn limit_cycle_threshold() -> f64 {
    static THRESHOLD: OnceLock<f64> = OnceLock::new();
    *THRESHOLD.get_or_init(|| {
        let has_cycle = |k: f64| {
            Plant::second(k, 1.0)
                .and_then(|p| Flow::new(&p, Method::Exact))
                .map(|f| matches!(f.second_order_cycle(), CycleSearch::Found { .. }))
                .unwrap_or(false)
        };
        let (mut lo, mut hi) = (1.0, 10.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if has_cycle(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    })
}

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
    if plant.order != Order::Third {
        return Err(SimError::Invalid(
            "critical is the third-order analysis; use limit_cycle for the second order".into(),
        ));
    }
    // Bounded as in a scenario: h = 1e308 m made x0_c overflow to inf.
    SimError::check(
        "backlash h",
        h,
        |h| h > 0.0 && h <= crate::sim::model::MAX_LENGTH,
        "0 < h ≤ 10 m",
    )?;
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
    // Bracket: diverging above, converging below.
    let start = orbit.as_ref().map_or(4.0, |o| o.p.x);
    let mut hi = start;
    let mut n = 0;
    while fate(hi) != Fate::Diverged {
        hi *= 2.0;
        n += 1;
        if n > 30 {
            return Ok(CriticalReport {
                x0_critical: None,
                orbit: report_orbit,
                reason: "no run diverged up to x0 = 1e9·h".into(),
                hurwitz_margin: margin,
                diverges_below: None,
            });
        }
    }
    let mut lo = hi;
    n = 0;
    loop {
        lo *= 0.5;
        n += 1;
        if fate(lo) != Fate::Diverged {
            break;
        }
        if n > 60 {
            return Ok(CriticalReport {
                x0_critical: Some(0.0),
                orbit: report_orbit,
                reason: "every run diverges, however small x0".into(),
                hurwitz_margin: margin,
                diverges_below: None,
            });
        }
    }
    hi = hi.min(lo * 2.0);
    while (hi - lo) > rel_tol * lo {
        let mid = 0.5 * (lo + hi);
        if fate(mid) == Fate::Diverged {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let x0c = 0.5 * (lo + hi);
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
             x0 above x0_c grow without bound, and so does the run from x0 = {:.4}·h: only \
             an island of initial displacements below x0_c dies out",
            x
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

/// A fixed point of P in units of h = 1 and τ.
struct Orbit {
    p: Vector2<f64>,
    tau_half: f64,
    jacobian: Matrix2<f64>,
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
    fn saddle_orbit(&self, plant: &Plant) -> Option<Orbit> {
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
