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

//!
//! Layout: this module holds the flow on the section and the classification of a run;
//! [`limit_cycle()`] (second order), [`critical()`] (third order) and [`return_map()`] (the
//! section map as a curve) are in their own files.

use std::ops::ControlFlow;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::engine::{Engine, Halt, HybridState, Loop, Memory, RawKind};
use super::exact::ExactPropagator;
use super::model::Mode;
use super::rk4::Rk4Engine;
use super::{InitialBacklash, Method, Order, Plant, Scenario, SimError};

mod critical;
pub mod forced;
mod limit_cycle;
mod return_map;

pub use critical::{critical, critical_orbit};
pub use limit_cycle::{limit_cycle, limit_cycle_threshold, limit_cycle_threshold_search};
pub use return_map::{ReturnMap, return_map};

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
            cmd: crate::command::NdCommand::None,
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
            FlowKind::Exact(prop) => prop.engine(0.0, state),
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
                z: -st.a(&self.lp, tau),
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

/// Where a run is at one of its reversals, seen from the saddle orbit (scaled section
/// coordinates): `u`, its component along the unstable direction (positive on the side
/// of `plus_fate`), and `r`, its distance.
#[derive(Debug, Clone, Copy)]
struct Approach {
    u: f64,
    r: f64,
}

impl Flow {
    /// Follows the run from x0 (h = 1) until its fate is known. With a saddle, a run that
    /// has come within 1e-2 of the orbit is decided by the side of its stable manifold it
    /// is on, once that side is clear of the linearisation error.
    fn classify(&self, x0: f64, init: InitialBacklash, saddle: Option<&Saddle>) -> Fate {
        self.follow(x0, init, saddle, None)
            .unwrap_or(Fate::Undecided)
    }

    /// [`Flow::classify`], and with a saddle and a `trace`, the run's approaches to the
    /// saddle at each of its reversals appended to the trace, which is what steers the
    /// search of [`critical`]: such a run is followed past its closest approach before
    /// it is decided early, and with a budget it is cut short (`None`) that many
    /// reversals after its closest approach.
    fn follow(
        &self,
        x0: f64,
        init: InitialBacklash,
        saddle: Option<&Saddle>,
        mut trace: Option<&mut Trace>,
    ) -> Option<Fate> {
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
            command: crate::Command::None,
        };
        let start = HybridState::initial(&plant_free);
        let mut engine = self.engine(start);
        let mut fate = None;
        let mut reversals = 0;
        let lp = self.lp;
        let x_limit = DIVERGED_FACTOR;
        let mut tau_end = 0.0;
        let mut cut = false;
        while fate.is_none() {
            if cut {
                return None;
            }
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
                        let p = Vector2::new(sign * e.state.x(), sign * e.state.a(&lp, e.tau));
                        let d = (p - sd.fixed).component_div(&sd.scale);
                        let u = sd.left.dot(&d);
                        let r = d.norm();
                        // A traced run is followed past its closest approach, which
                        // is what steers the search for x0_c.
                        let leaving = match trace.as_deref_mut() {
                            Some(t) => {
                                let leaving = t.approaches.last().is_none_or(|l| r >= l.r);
                                t.push(Approach { u, r });
                                if t.spent() {
                                    cut = true;
                                    return ControlFlow::Break(());
                                }
                                leaving
                            }
                            None => true,
                        };
                        // The linearisation error is O(r²): once the unstable component
                        // is well above it, its sign is the side of the stable manifold.
                        if leaving && r < EARLY_RADIUS && u.abs() > EARLY_MARGIN * r * r {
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
        fate
    }
}

/// A run's approaches to the saddle orbit, one per reversal, and how many reversals past
/// the closest one it may go on (`None`: to its fate).
#[derive(Debug, Default)]
struct Trace {
    approaches: Vec<Approach>,
    budget: Option<usize>,
    /// The reversal where the run came closest to the saddle, and its distance.
    closest: Option<(usize, f64)>,
}

impl Trace {
    /// A trace for a run cut short `budget` reversals past its closest approach.
    fn with_budget(budget: Option<usize>) -> Self {
        Self {
            budget,
            ..Self::default()
        }
    }

    fn push(&mut self, a: Approach) {
        if self.closest.is_none_or(|(_, r)| a.r < r) {
            self.closest = Some((self.approaches.len(), a.r));
        }
        self.approaches.push(a);
    }

    /// Has the run used up its budget past the closest approach?
    fn spent(&self) -> bool {
        match (self.budget, self.closest) {
            (Some(b), Some((i, _))) => self.approaches.len() - 1 - i > b,
            _ => false,
        }
    }
}

fn opposite(f: Fate) -> Fate {
    match f {
        Fate::Converged => Fate::Diverged,
        Fate::Diverged => Fate::Converged,
        Fate::Undecided => Fate::Undecided,
    }
}
