//! The paper's integrator: classic fixed-step fourth-order Runge–Kutta.
//!
//! The backlash is not smooth, so how it enters a step must be stated. Both variants
//! keep the backlash memory `x_k(n)` fixed during a step and update it at the step end
//! with the play operator `x_k(n+1) = clamp(x_k(n), x(n+1) − h, x(n+1) + h)`:
//!
//! - [`Rk4Backlash::Clamp`] (default): each of the four stages sees the play operator
//!   applied to its own position, `x_k = clamp(x_k(n), x − h, x + h)`. An engaged stage
//!   feels the feedback move with x, so the local error stays small except in the one
//!   step that contains a switching.
//! - [`Rk4Backlash::Hold`]: every stage sees `x_k(n)`: the feedback is a zero-order hold
//!   over the step, as a program that updates the nonlinearity once per step would do.
//!   This delays the feedback by about half a step, which is destabilising: at the
//!   paper-like step of 0.03 ms it moves the Hurwitz boundary from v* = 1.533 % to about
//!   the paper's 1.48 %.
//!
//! Events (reversals, closures) are detected from the mode at successive step ends and
//! placed inside the step by cubic Hermite interpolation, so that the analyses can read
//! reversal amplitudes between grid points.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::Order;
use super::engine::{Engine, Halt, HybridState, Loop, Memory, RawEvent, RawKind, within};
use super::model::Mode;

/// How the backlash enters an RK4 step (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Rk4Backlash {
    /// Play operator applied at every stage, memory frozen at the step start.
    #[default]
    Clamp,
    /// Feedback held constant over the step (zero-order hold).
    Hold,
}

/// A run of the RK4 method.
#[derive(Debug, Clone)]
pub(crate) struct Rk4Engine {
    lp: Loop,
    variant: Rk4Backlash,
    /// Step in τ units.
    dt: f64,
    tau0: f64,
    steps: u64,
    state: HybridState,
    /// The state one step back: the play opens by position (x falls below its value at
    /// the step start), which can happen one step after ẋ changed sign.
    prev: Option<HybridState>,
}

impl Rk4Engine {
    pub fn new(lp: Loop, variant: Rk4Backlash, dt: f64, tau0: f64, state: HybridState) -> Self {
        Self {
            lp,
            variant,
            dt,
            tau0,
            steps: 0,
            state,
            prev: None,
        }
    }

    fn tau(&self) -> f64 {
        self.tau0 + self.dt * self.steps as f64
    }

    #[inline]
    fn deriv(&self, s: &[f64; 3], xk: f64) -> [f64; 3] {
        let lp = &self.lp;
        match lp.order {
            Order::Third => [s[1], s[2], -lp.two_zeta * s[2] - s[1] - lp.k * xk],
            Order::Second => [s[1], -s[1] - lp.k * xk, 0.0],
        }
    }

    #[inline]
    fn stage_xk(&self, x: f64, c: f64) -> f64 {
        match self.variant {
            Rk4Backlash::Hold => c,
            Rk4Backlash::Clamp => c.clamp(x - self.lp.h, x + self.lp.h),
        }
    }

    /// One RK4 step of the continuous state with the backlash memory `c` = x_k(n).
    #[inline]
    fn step(&self, s: &[f64; 3], c: f64) -> [f64; 3] {
        let h = self.dt;
        let add = |a: &[f64; 3], b: &[f64; 3], w: f64| {
            [a[0] + w * b[0], a[1] + w * b[1], a[2] + w * b[2]]
        };
        let k1 = self.deriv(s, self.stage_xk(s[0], c));
        let s2 = add(s, &k1, 0.5 * h);
        let k2 = self.deriv(&s2, self.stage_xk(s2[0], c));
        let s3 = add(s, &k2, 0.5 * h);
        let k3 = self.deriv(&s3, self.stage_xk(s3[0], c));
        let s4 = add(s, &k3, h);
        let k4 = self.deriv(&s4, self.stage_xk(s4[0], c));
        let w = h / 6.0;
        [
            s[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            s[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            s[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        ]
    }

    /// The backlash memory after a step that ends at x, from `before`.
    fn update_memory(&self, before: Memory, c: f64, x: f64, v: f64) -> Memory {
        let h = self.lp.h;
        if h == 0.0 {
            // No play: the output follows x; the "mode" records the direction of motion.
            return match before {
                Memory::Up if v < 0.0 => Memory::Down,
                Memory::Down if v > 0.0 => Memory::Up,
                m => m,
            };
        }
        if x - h > c {
            Memory::Up
        } else if x + h < c {
            Memory::Down
        } else {
            Memory::Gap(c)
        }
    }

    /// Events between the step-start state `a` and the step-end state `b`, in order.
    fn events_in_step(&self, a: &HybridState, b: &HybridState, out: &mut Vec<RawEvent>) {
        let lp = &self.lp;
        let tau_a = self.tau();
        let reversal = |from: Mode| -> RawEvent {
            // ẋ changed sign in this step or, if not, in the one before.
            let (theta, st) = match self.prev {
                Some(p) if a.v() * b.v() > 0.0 && p.v() * a.v() <= 0.0 => {
                    let (theta, st) = self.hermite_root(&p, a, |s| s[1], 1);
                    (theta - 1.0, st)
                }
                _ => self.hermite_root(a, b, |s| s[1], 1),
            };
            let mut st = st;
            st.s[1] = 0.0;
            st.memory = match (from, lp.h == 0.0) {
                (Mode::Up, true) => Memory::Down,
                (Mode::Down, true) => Memory::Up,
                (Mode::Up, false) => Memory::Gap(st.s[0] - lp.h),
                _ => Memory::Gap(st.s[0] + lp.h),
            };
            RawEvent {
                tau: tau_a + theta * self.dt,
                kind: RawKind::Reversal { from },
                state: st,
            }
        };
        let closure = |c: f64, to: Mode| -> RawEvent {
            let edge = if to == Mode::Up { c + lp.h } else { c - lp.h };
            let (theta, mut st) = self.hermite_root(a, b, |s| s[0] - edge, 0);
            st.s[0] = edge;
            st.memory = if to == Mode::Up {
                Memory::Up
            } else {
                Memory::Down
            };
            RawEvent {
                tau: tau_a + theta * self.dt,
                kind: RawKind::Closure { to },
                state: st,
            }
        };
        match (a.memory, b.memory) {
            (Memory::Up, Memory::Gap(_)) => out.push(reversal(Mode::Up)),
            (Memory::Down, Memory::Gap(_)) => out.push(reversal(Mode::Down)),
            (Memory::Up, Memory::Down) => {
                let r = reversal(Mode::Up);
                out.push(r);
                if let Memory::Gap(c) = r.state.memory {
                    out.push(closure(c, Mode::Down));
                }
            }
            (Memory::Down, Memory::Up) => {
                let r = reversal(Mode::Down);
                out.push(r);
                if let Memory::Gap(c) = r.state.memory {
                    out.push(closure(c, Mode::Up));
                }
            }
            (Memory::Gap(c), Memory::Up) => {
                if a.v() < 0.0 && b.v() > 0.0 {
                    out.push(self.gap_reversal(a, b));
                }
                out.push(closure(c, Mode::Up));
            }
            (Memory::Gap(c), Memory::Down) => {
                if a.v() > 0.0 && b.v() < 0.0 {
                    out.push(self.gap_reversal(a, b));
                }
                out.push(closure(c, Mode::Down));
            }
            (Memory::Gap(_), Memory::Gap(_)) => {
                if a.v() * b.v() < 0.0 || (a.v() != 0.0 && b.v() == 0.0) {
                    out.push(self.gap_reversal(a, b));
                }
            }
            _ => {}
        }
    }

    fn gap_reversal(&self, a: &HybridState, b: &HybridState) -> RawEvent {
        let (theta, mut st) = self.hermite_root(a, b, |s| s[1], 1);
        st.s[1] = 0.0;
        st.memory = a.memory;
        RawEvent {
            tau: self.tau() + theta * self.dt,
            kind: RawKind::GapReversal,
            state: st,
        }
    }

    /// The fraction θ ∈ [0, 1] of the step where `g` (a component `index` of the state,
    /// shifted) crosses zero on the cubic Hermite interpolant, and the interpolated state.
    fn hermite_root(
        &self,
        a: &HybridState,
        b: &HybridState,
        g: impl Fn(&[f64; 3]) -> f64,
        index: usize,
    ) -> (f64, HybridState) {
        let lp = &self.lp;
        let da = derivs(a, lp);
        let db = derivs(b, lp);
        let (ga, gb) = (g(&values(a, lp)), g(&values(b, lp)));
        let h = self.dt;
        let interp = |i: usize, t: f64, va: &[f64; 3], vb: &[f64; 3]| {
            hermite(va[i], da[i] * h, vb[i], db[i] * h, t)
        };
        let va = values(a, lp);
        let vb = values(b, lp);
        let shift = ga - va[index];
        let f = |t: f64| interp(index, t, &va, &vb) + shift;
        let theta = if ga == 0.0 {
            0.0
        } else if ga.signum() == gb.signum() {
            1.0
        } else {
            super::roots::brent(f, 0.0, 1.0, 1e-14, 100).unwrap_or(0.5)
        };
        let s = [
            interp(0, theta, &va, &vb),
            interp(1, theta, &va, &vb),
            if lp.order == Order::Third {
                interp(2, theta, &va, &vb)
            } else {
                0.0
            },
        ];
        (
            theta,
            HybridState {
                s,
                memory: a.memory,
            },
        )
    }
}

/// (x, x', x'') of a state, with x'' derived for the second order.
fn values(st: &HybridState, lp: &Loop) -> [f64; 3] {
    [st.s[0], st.s[1], st.a(lp)]
}

/// (x', x'', x''') of a state.
fn derivs(st: &HybridState, lp: &Loop) -> [f64; 3] {
    [st.s[1], st.a(lp), st.jerk(lp)]
}

/// Cubic Hermite interpolation on [0, 1] with end values and (scaled) slopes.
fn hermite(p0: f64, m0: f64, p1: f64, m1: f64, t: f64) -> f64 {
    let t2 = t * t;
    let t3 = t2 * t;
    (2.0 * t3 - 3.0 * t2 + 1.0) * p0
        + (t3 - 2.0 * t2 + t) * m0
        + (-2.0 * t3 + 3.0 * t2) * p1
        + (t3 - t2) * m1
}

impl Engine for Rk4Engine {
    fn current(&self) -> (f64, HybridState) {
        (self.tau(), self.state)
    }

    fn advance(
        &mut self,
        tau_target: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent) -> ControlFlow<()>,
    ) -> Halt {
        let mut events = Vec::new();
        // Steps end on the grid τ0 + n·dt; stop at the first grid point ≥ target (up to
        // rounding of the target itself).
        let slack = 1e-9 * self.dt;
        while self.tau() < tau_target - slack {
            if !within(&self.state, x_limit) {
                return Halt::Diverged;
            }
            let before = self.state;
            let c = before.xk(&self.lp);
            let s = self.step(&before.s, c);
            let memory = self.update_memory(before.memory, c, s[0], s[1]);
            let after = HybridState { s, memory };
            self.state = after;
            if before.memory != after.memory || before.v() * after.v() <= 0.0 {
                events.clear();
                self.events_in_step(&before, &after, &mut events);
                self.prev = Some(before);
                self.steps += 1;
                for e in &events {
                    if on_event(e).is_break() {
                        return Halt::Stopped;
                    }
                }
            } else {
                self.prev = Some(before);
                self.steps += 1;
            }
        }
        if within(&self.state, x_limit) {
            Halt::Reached
        } else {
            Halt::Diverged
        }
    }
}
