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
//! A step in which every stage stays in the same backlash mode is linear in the state, so
//! it is computed as the equivalent map `s ← P·s + q·f` (the same RK4, composed once per
//! parameter set from the stages applied to basis vectors), with the stage positions
//! checked against the mode; a step in which a stage would change mode is computed stage
//! by stage with the play operator.
//!
//! Events (reversals, closures) are detected from the mode at successive step ends and
//! placed inside the step by cubic Hermite interpolation, so that the analyses can read
//! reversal amplitudes between grid points.

#![allow(
    clippy::inline_always,
    reason = "the step loop's helpers are forced inline: measured faster (hydroservo-core's benches/core.rs, RK4)"
)]

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::Order;
use super::command::NdCommand;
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

/// One RK4 step of a mode that holds through all four stages: the new state `P·s + q·f`
/// and the positions of stages 2–4 as `rows·s + cols·f`.
#[derive(Debug, Clone, Copy)]
struct LinearStep {
    p: [[f64; 3]; 3],
    q: [f64; 3],
    x_rows: [[f64; 3]; 3],
    x_cols: [f64; 3],
}

impl LinearStep {
    /// Composes the RK4 stages of `ṡ = A·s + e·f` (A with feedback `fb` on x).
    fn new(lp: &Loop, fb: f64, dt: f64) -> Self {
        let third = lp.order == Order::Third;
        let deriv = |s: &[f64; 3], f: f64| {
            if third {
                [s[1], s[2], -lp.two_zeta * s[2] - s[1] - fb * s[0] + f]
            } else {
                [s[1], -s[1] - fb * s[0] + f, 0.0]
            }
        };
        let add = |a: &[f64; 3], b: &[f64; 3], w: f64| {
            [a[0] + w * b[0], a[1] + w * b[1], a[2] + w * b[2]]
        };
        // (new state, stage positions x2, x3, x4) for the input (s, f).
        let apply = |s: [f64; 3], f: f64| {
            let k1 = deriv(&s, f);
            let s2 = add(&s, &k1, 0.5 * dt);
            let k2 = deriv(&s2, f);
            let s3 = add(&s, &k2, 0.5 * dt);
            let k3 = deriv(&s3, f);
            let s4 = add(&s, &k3, dt);
            let k4 = deriv(&s4, f);
            let w = dt / 6.0;
            let new = [
                s[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                s[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
                s[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
            ];
            (new, [s2[0], s3[0], s4[0]])
        };
        let mut out = Self {
            p: [[0.0; 3]; 3],
            q: [0.0; 3],
            x_rows: [[0.0; 3]; 3],
            x_cols: [0.0; 3],
        };
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let (new, xs) = apply(e, 0.0);
            for i in 0..3 {
                out.p[i][j] = new[i];
                out.x_rows[i][j] = xs[i];
            }
        }
        let (new, xs) = apply([0.0; 3], 1.0);
        out.q = new;
        out.x_cols = xs;
        out
    }

    #[inline(always)]
    fn step(&self, s: &[f64; 3], f: f64) -> [f64; 3] {
        [
            dot(&self.p[0], s, self.q[0], f),
            dot(&self.p[1], s, self.q[1], f),
            dot(&self.p[2], s, self.q[2], f),
        ]
    }

    /// The lowest and highest stage position of the step.
    #[inline(always)]
    fn stage_range(&self, s: &[f64; 3], f: f64) -> (f64, f64) {
        let x = |i: usize| dot(&self.x_rows[i], s, self.x_cols[i], f);
        let (a, b, c) = (x(0), x(1), x(2));
        // Plain comparisons: the values are finite (the run stops before they are not).
        let lo = if a < b { a } else { b };
        let hi = if a < b { b } else { a };
        (if c < lo { c } else { lo }, if c > hi { c } else { hi })
    }
}

/// `r·s + c·f`, summed as a tree to keep the chain of dependent additions short (this is
/// on the critical path of every RK4 step).
#[inline(always)]
fn dot(r: &[f64; 3], s: &[f64; 3], c: f64, f: f64) -> f64 {
    (r[0] * s[0] + r[1] * s[1]) + (r[2] * s[2] + c * f)
}

/// A run of the RK4 method.
#[derive(Debug, Clone)]
pub(crate) struct Rk4Engine {
    lp: Loop,
    /// The step of an engaged mode (feedback on x) and of the play open (or held).
    engaged: LinearStep,
    open: LinearStep,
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
            engaged: LinearStep::new(&lp, lp.k, dt),
            open: LinearStep::new(&lp, 0.0, dt),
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

    /// The step (τ).
    pub fn dtau(&self) -> f64 {
        self.dt
    }

    /// One RK4 step from τ of the continuous state with the backlash memory `c` = x_k(n),
    /// the command taken at each stage's time; `THIRD` and `HOLD` select the model and the
    /// backlash variant at compile time.
    #[inline(always)]
    fn step<const THIRD: bool, const HOLD: bool>(
        &self,
        s: &[f64; 3],
        c: f64,
        tau: f64,
    ) -> [f64; 3] {
        let (k, tz, hw) = (self.lp.k, self.lp.two_zeta, self.lp.h);
        let xk = |x: f64| if HOLD { c } else { c.clamp(x - hw, x + hw) };
        let deriv = |s: &[f64; 3], drive: f64| {
            let f = drive - k * xk(s[0]);
            if THIRD {
                [s[1], s[2], -tz * s[2] - s[1] + f]
            } else {
                [s[1], -s[1] + f, 0.0]
            }
        };
        let h = self.dt;
        let add = |a: &[f64; 3], b: &[f64; 3], w: f64| {
            [a[0] + w * b[0], a[1] + w * b[1], a[2] + w * b[2]]
        };
        let lp = &self.lp;
        let (d0, d1) = (lp.drive(tau), lp.drive(tau + 0.5 * h));
        let k1 = deriv(s, d0);
        let k2 = deriv(&add(s, &k1, 0.5 * h), d1);
        let k3 = deriv(&add(s, &k2, 0.5 * h), d1);
        let k4 = deriv(&add(s, &k3, h), lp.drive(tau + h));
        let w = h / 6.0;
        [
            s[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            s[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            s[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        ]
    }

    /// One step by [`Self::step`] for the loop's order and backlash variant, chosen at run
    /// time: the varying commands' one loop.
    fn step_any(&self, s: &[f64; 3], c: f64, tau: f64) -> [f64; 3] {
        match (self.lp.order, self.variant) {
            (Order::Third, Rk4Backlash::Clamp) => self.step::<true, false>(s, c, tau),
            (Order::Third, Rk4Backlash::Hold) => self.step::<true, true>(s, c, tau),
            (Order::Second, Rk4Backlash::Clamp) => self.step::<false, false>(s, c, tau),
            (Order::Second, Rk4Backlash::Hold) => self.step::<false, true>(s, c, tau),
        }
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
                    let (theta, st) = self.hermite_root(&p, a, tau_a - self.dt, |s| s[1], 1);
                    (theta - 1.0, st)
                }
                _ => self.hermite_root(a, b, tau_a, |s| s[1], 1),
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
            let (theta, mut st) = self.hermite_root(a, b, tau_a, |s| s[0] - edge, 0);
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
            (Memory::Gap(_), Memory::Gap(_))
                if a.v() * b.v() < 0.0 || (a.v() != 0.0 && b.v() == 0.0) =>
            {
                out.push(self.gap_reversal(a, b));
            }
            _ => {}
        }
    }

    fn gap_reversal(&self, a: &HybridState, b: &HybridState) -> RawEvent {
        let (theta, mut st) = self.hermite_root(a, b, self.tau(), |s| s[1], 1);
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
        tau_a: f64,
        g: impl Fn(&[f64; 3]) -> f64,
        index: usize,
    ) -> (f64, HybridState) {
        let lp = &self.lp;
        let tau_b = tau_a + self.dt;
        let da = derivs(a, lp, tau_a);
        let db = derivs(b, lp, tau_b);
        let (ga, gb) = (g(&values(a, lp, tau_a)), g(&values(b, lp, tau_b)));
        let h = self.dt;
        let interp = |i: usize, t: f64, va: &[f64; 3], vb: &[f64; 3]| {
            hermite(va[i], da[i] * h, vb[i], db[i] * h, t)
        };
        let va = values(a, lp, tau_a);
        let vb = values(b, lp, tau_b);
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

/// (x, x', x'') of a state at τ, with x'' derived for the second order.
fn values(st: &HybridState, lp: &Loop, tau: f64) -> [f64; 3] {
    [st.s[0], st.s[1], st.a(lp, tau)]
}

/// (x', x'', x''') of a state at τ.
fn derivs(st: &HybridState, lp: &Loop, tau: f64) -> [f64; 3] {
    [st.s[1], st.a(lp, tau), st.jerk(lp, tau)]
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
        // Without a varying command (none, or a step) the forcing and x_a are the same at
        // every step and no stage needs its time: a loop for each order and variant pays
        // nothing for a command. Ramps and sines share one loop, whose step chooses the
        // order and variant as it goes (`step_any`): their stages evaluate the command
        // anyway, and one loop rather than four keeps the page smaller.
        if self.lp.cmd.varies() {
            return self.advance_impl::<true, false, true>(tau_target, x_limit, on_event);
        }
        match (self.lp.order, self.variant) {
            (Order::Third, Rk4Backlash::Clamp) => {
                self.advance_impl::<true, false, false>(tau_target, x_limit, on_event)
            }
            (Order::Third, Rk4Backlash::Hold) => {
                self.advance_impl::<true, true, false>(tau_target, x_limit, on_event)
            }
            (Order::Second, Rk4Backlash::Clamp) => {
                self.advance_impl::<false, false, false>(tau_target, x_limit, on_event)
            }
            (Order::Second, Rk4Backlash::Hold) => {
                self.advance_impl::<false, true, false>(tau_target, x_limit, on_event)
            }
        }
    }
}

impl Rk4Engine {
    /// What a command that does not vary adds at every step: the forcing k·a of a step
    /// (0 without a command) and its x_a, for the divergence guard; `None` for a ramp or a
    /// sine, which the stages evaluate at their times. Its own match rather than
    /// `NdCommand::held` and a product: written that way the step loop compiled to 7 %
    /// more instructions (scripts/instructions.py).
    fn constant_command(&self) -> Option<(f64, f64)> {
        match self.lp.cmd {
            NdCommand::None => Some((0.0, 0.0)),
            NdCommand::Step { a } => Some((self.lp.k * a, a)),
            NdCommand::Ramp { .. } | NdCommand::Sine { .. } => None,
        }
    }

    /// The step as one linear map, if every stage stays in the mode of the step start;
    /// `step` is a constant command's forcing k·a ([`Self::constant_command`]).
    #[inline(always)]
    fn fast_step<const HOLD: bool>(
        &self,
        s: &[f64; 3],
        memory: Memory,
        c: f64,
        step: f64,
    ) -> Option<[f64; 3]> {
        let (k, h) = (self.lp.k, self.lp.h);
        if HOLD {
            // The feedback is c at every stage: the open-play map with f = −k·c.
            return Some(self.open.step(s, step - k * c));
        }
        let x = s[0];
        let (map, f) = match memory {
            Memory::Up => (&self.engaged, step + k * h),
            Memory::Down => (&self.engaged, step - k * h),
            Memory::Gap(c) => (&self.open, step - k * c),
        };
        let (lo, hi) = map.stage_range(s, f);
        let holds = match memory {
            // Engaged from below while no stage is below the start, and vice versa.
            Memory::Up => lo >= x,
            Memory::Down => hi <= x,
            Memory::Gap(c) => lo >= c - h && hi <= c + h,
        };
        holds.then(|| map.step(s, f))
    }

    fn advance_impl<const THIRD: bool, const HOLD: bool, const VARIES: bool>(
        &mut self,
        tau_target: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent) -> ControlFlow<()>,
    ) -> Halt {
        let mut events = Vec::new();
        // Steps end on the grid τ0 + n·dt; stop at the first grid point ≥ target (up to
        // rounding of the target itself).
        let slack = 1e-9 * self.dt;
        let last_step = ((tau_target - slack - self.tau0) / self.dt).ceil().max(0.0) as u64;
        let lp = self.lp;
        if !within(&lp, &self.state, self.tau(), x_limit) {
            return Halt::Diverged;
        }
        // The state lives in plain locals inside the loop (the continuous state and the
        // backlash memory apart, and the state one step back likewise) and goes back to
        // `self` when an event needs it and at the end: copying whole `HybridState`s
        // through the stack every step stalled the loop on store forwarding.
        let mut s = self.state.s;
        let mut memory = self.state.memory;
        let mut steps = self.steps;
        let (mut prev_s, mut prev_memory, mut has_prev) = match self.prev {
            Some(p) => (p.s, p.memory, true),
            None => (s, memory, false),
        };
        // Found once, not at every step: without a varying command the forcing and x_a are
        // the same throughout, and no stage needs its time.
        let (step_forcing, held) = self.constant_command().unwrap_or_default();
        while steps < last_step {
            let (s0, m0) = (s, memory);
            let c = m0.output(s0[0], self.lp.h);
            let at = steps;
            let tau = || self.tau0 + self.dt * at as f64;
            let fast = if VARIES {
                None
            } else {
                self.fast_step::<HOLD>(&s0, m0, c, step_forcing)
            };
            s = match fast {
                Some(s) => s,
                None if VARIES => self.step_any(&s0, c, tau()),
                None => self.step::<THIRD, HOLD>(&s0, c, tau()),
            };
            memory = self.update_memory(m0, c, s[0], s[1]);
            if m0 != memory || s0[1] * s[1] <= 0.0 {
                let before = HybridState { s: s0, memory: m0 };
                let after = HybridState { s, memory };
                self.steps = steps;
                self.state = after;
                self.prev = has_prev.then_some(HybridState {
                    s: prev_s,
                    memory: prev_memory,
                });
                events.clear();
                self.events_in_step(&before, &after, &mut events);
                (prev_s, prev_memory, has_prev) = (s0, m0, true);
                self.prev = Some(before);
                steps += 1;
                self.steps = steps;
                for e in &events {
                    if on_event(e).is_break() {
                        return Halt::Stopped;
                    }
                }
            } else {
                (prev_s, prev_memory, has_prev) = (s0, m0, true);
                steps += 1;
            }
            // |x − x_a| within the limit (false for NaN too); v and a follow x in a linear
            // loop.
            let off = s[0]
                - if VARIES {
                    lp.cmd.value(tau() + self.dt)
                } else {
                    held
                };
            #[allow(
                clippy::neg_cmp_op_on_partial_ord,
                reason = "NaN is beyond the limit too"
            )]
            if !(off.abs() <= x_limit) {
                break;
            }
        }
        self.state = HybridState { s, memory };
        self.steps = steps;
        self.prev = has_prev.then_some(HybridState {
            s: prev_s,
            memory: prev_memory,
        });
        if within(&lp, &self.state, self.tau(), x_limit) {
            Halt::Reached
        } else {
            Halt::Diverged
        }
    }
}
