//! Exact piecewise-linear propagation.
//!
//! Between switchings the loop is linear time-invariant with a constant forcing term and
//! the command's input k·x_a(τ). The command's response in the mode is a particular
//! solution p(τ) in closed form (`Particular`), and the rest, q = s − p, moves with the
//! constant forcing alone: over a time δ exactly as `q(δ) = Φ(δ)·q + γ(δ)·f`, where
//! `[[Φ, γ], [0, 1]] = exp(M·δ)` for the augmented matrix `M = [[A, e], [0, 0]]` (nalgebra's
//! matrix exponential). For each mode the propagator keeps a table of these maps for
//! δ_j = Δ/2^j, j = 0…52. One step Δ is then one matrix–vector product, and an event
//! (reversal x' = 0, play closure x − x_k = ±h) is located by a binary search down the
//! table: 53 products place the switching instant to the last bit of τ (without a varying
//! command, a level that lands past the event costs only the components the event
//! watches).
//!
//! The step Δ is a quarter radian of the fastest mode (`Δ ≤ 0.25/|λ|max`), so that an
//! event function cannot cross zero twice within one step unless the motion is smaller
//! than the rounding of its own derivative. With a sampling interval the step is shrunk so
//! that the samples fall on the step grid.
//!
//! The engine is generic over what the command adds (`Drive`): without a varying
//! command (none, or a step) it is `Constant`, and a step is one matrix-vector product
//! with nothing added, no check for a particular solution, x_a held for the divergence
//! guard, and the engine's state carried from one sampled call to the next
//! (`Resume`); a ramp or a sine takes the `Particular` engine. A sampled run goes
//! through all its samples in one call (`run_sampled`), without a call's set-up per
//! sample. The two give the same
//! numbers to the last bit as the one engine before them (the CLI's golden outputs), and
//! the first is as fast as the engine was before commands came
//! (`scripts/instructions.py` guards it).

use std::ops::ControlFlow;

use nalgebra::Matrix3;

mod drive;
mod sampled;
mod table;

pub(crate) use drive::{Constant, Drive, Resume};
use table::{GAP_DOUBLINGS, ModeTable};

use super::Order;
use super::command::{NdCommand, Particular};
use super::engine::{
    Engine, Halt, HybridState, Loop, Memory, RawEvent, RawKind, close_play, open_play, within,
};
use super::model::Mode;

/// The per-plant part of the exact method: the tables of both modes. Build once per
/// parameter set and share between runs.
#[derive(Debug, Clone)]
pub struct ExactPropagator {
    lp: Loop,
    engaged: ModeTable,
    gap: ModeTable,
    /// A constant command's x_a (0 without one or with a varying one), for the divergence
    /// guard.
    held: f64,
}

impl ExactPropagator {
    /// Tables for the loop of `scenario`. With `sample_interval` (nondimensional, τ units)
    /// the step is chosen so that the samples fall on the step grid.
    pub(crate) fn new(lp: Loop, sample_interval: Option<f64>) -> Self {
        let (a_engaged, a_gap, row) = matrices(&lp);
        let step = |a: &Matrix3<f64>| {
            // A quarter radian of the fastest mode, or of the command's sine.
            let rho = spectral_radius(a, lp.dim()).max(lp.cmd.omega()).max(1e-3);
            let mut base = (0.25 / rho).min(1.0);
            if let Some(dt) = sample_interval.filter(|dt| dt.is_finite() && *dt > 0.0) {
                base = dt / (dt / base).ceil();
            }
            base
        };
        Self {
            lp,
            engaged: ModeTable::new(&a_engaged, row, step(&a_engaged), 0),
            gap: ModeTable::new(&a_gap, row, step(&a_gap), GAP_DOUBLINGS),
            held: lp.cmd.held().unwrap_or(0.0),
        }
    }

    /// The same tables for a loop that differs at most in its backlash h (the tables
    /// hold only the linear element's maps, which h does not enter).
    pub(crate) fn for_loop(&self, lp: Loop) -> Option<Self> {
        let same = Loop { h: lp.h, ..self.lp } == lp;
        same.then(|| Self { lp, ..self.clone() })
    }

    fn table(&self, memory: Memory) -> &ModeTable {
        match memory {
            Memory::Gap(_) => &self.gap,
            Memory::Up | Memory::Down => &self.engaged,
        }
    }

    /// Whether, in the gap with forcing f, x is certain to move monotonically towards the
    /// edge it is heading for from now on: the velocity transient (a damped oscillator
    /// around the terminal velocity f) is bounded by its envelope, and the bound is below
    /// |f|. Then the closure is the only event left and long steps are safe.
    fn gap_is_monotone(&self, s: &[f64; 3], f: f64) -> bool {
        if f == 0.0 {
            return false;
        }
        let alpha = s[1] - f;
        let limit = 0.9 * f.abs();
        match self.lp.order {
            // v' = −v + f: the transient decays monotonically.
            Order::Second => alpha.abs() < limit,
            // v'' + 2ζv' + v = f.
            Order::Third => {
                let zeta = 0.5 * self.lp.two_zeta;
                let a = s[2];
                if zeta < 1.0 - 1e-3 {
                    // The envelope √(α² + β²) < limit, compared squared: `hypot`, which
                    // guards against overflow this test does not need (a square that
                    // overflows says no), was a twentieth of a critical search's time.
                    let wd = (1.0 - zeta * zeta).sqrt();
                    let beta = (a + zeta * alpha) / wd;
                    alpha * alpha + beta * beta < limit * limit
                } else if zeta > 1.0 + 1e-3 {
                    let d = (zeta * zeta - 1.0).sqrt();
                    let (r1, r2) = (-zeta + d, -zeta - d);
                    let c1 = (a - r2 * alpha) / (r1 - r2);
                    c1.abs() + (alpha - c1).abs() < limit
                } else {
                    false
                }
            }
        }
    }
}

/// (A engaged, A gap, forcing row) of the nondimensional loop, padded to 3×3.
fn matrices(lp: &Loop) -> (Matrix3<f64>, Matrix3<f64>, usize) {
    match lp.order {
        Order::Third => {
            let a = |fb: f64| {
                Matrix3::new(
                    0.0,
                    1.0,
                    0.0, //
                    0.0,
                    0.0,
                    1.0, //
                    -fb,
                    -1.0,
                    -lp.two_zeta,
                )
            };
            (a(lp.k), a(0.0), 2)
        }
        Order::Second => {
            let a = |fb: f64| {
                Matrix3::new(
                    0.0, 1.0, 0.0, //
                    -fb, -1.0, 0.0, //
                    0.0, 0.0, 0.0,
                )
            };
            (a(lp.k), a(0.0), 1)
        }
    }
}

/// Largest eigenvalue modulus of the active `dim × dim` block.
fn spectral_radius(a: &Matrix3<f64>, dim: usize) -> f64 {
    if dim == 2 {
        let m = a.fixed_view::<2, 2>(0, 0).into_owned();
        m.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    } else {
        a.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }
}

/// A run of the exact method: a propagator and the current state, for a command of the
/// kind `D` ([`Constant`] without a varying command, else [`Particular`]; see
/// [`ExactPropagator::engine`]).
#[derive(Debug, Clone)]
pub(crate) struct ExactEngine<'a, D: Drive> {
    prop: &'a ExactPropagator,
    tau: f64,
    state: HybridState,
    /// Sign of x' in the gap (the direction of the last motion), for gap reversals.
    dir: f64,
    /// The command's particular solution in the current mode.
    part: D,
    /// The constant forcing of the current mode: the mode's, a step's, and a ramp's value
    /// at the mode's start (its growth from there is in `part`).
    f: f64,
}

impl ExactPropagator {
    /// An engine of the exact method from `state` at τ, of the kind the loop's command
    /// needs (see [`Drive`]).
    pub(crate) fn engine(&self, tau: f64, state: HybridState) -> Box<dyn Engine + '_> {
        if self.lp.cmd.varies() {
            Box::new(ExactEngine::<Particular>::new(self, tau, state))
        } else {
            Box::new(ExactEngine::<Constant>::new(self, tau, state))
        }
    }

    /// Runs an engine of the kind the loop's command needs from `at` as
    /// [`Engine::advance`] does, and moves `at` to where it ended: the sampled runs' way,
    /// which keep only this between calls. Without a varying command the engine goes on
    /// from `at` as it was (its direction in the gap kept); with one it is set up afresh
    /// at `at`'s τ, its particular solution rebased there.
    pub(crate) fn advance(
        &self,
        at: &mut Resume,
        target: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent) -> ControlFlow<()>,
    ) -> Halt {
        if self.lp.cmd.varies() {
            let mut engine = ExactEngine::<Particular>::new(self, at.tau, at.state);
            let halt = engine.advance(target, x_limit, on_event);
            *at = engine.resume();
            halt
        } else {
            let mut engine = ExactEngine::<Constant>::resumed(self, at);
            let halt = engine.advance(target, x_limit, on_event);
            *at = engine.resume();
            halt
        }
    }
}

/// a − b, componentwise.
#[inline]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + b, componentwise.
#[inline]
fn add(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl<'a, D: Drive> ExactEngine<'a, D> {
    pub fn new(prop: &'a ExactPropagator, tau: f64, state: HybridState) -> Self {
        let lp = &prop.lp;
        let dir = if state.v() == 0.0 {
            // At rest in velocity: the motion starts in the direction of x'' or, if that is
            // zero too, of the next derivative.
            let a = state.a(lp, tau);
            if a == 0.0 {
                let j = state.jerk(lp, tau);
                if j == 0.0 { 0.0 } else { j.signum() }
            } else {
                a.signum()
            }
        } else {
            state.v().signum()
        };
        let mut engine = Self {
            prop,
            tau,
            state,
            dir,
            part: D::of(lp, true, tau),
            f: 0.0,
        };
        engine.rebase();
        engine
    }

    /// The engine going on from `at` (a run without a varying command, so nothing of the
    /// command's is rebased).
    #[inline]
    fn resumed(prop: &'a ExactPropagator, at: &Resume) -> Self {
        match at.carried {
            // Without a varying command nothing of the mode changes between events: the
            // forcing carried is the one a rebase would compute again.
            Some((dir, f)) if !D::VARIES => Self {
                prop,
                tau: at.tau,
                state: at.state,
                dir,
                part: D::of(&prop.lp, true, at.tau),
                f,
            },
            _ => Self::new(prop, at.tau, at.state),
        }
    }

    /// Where the engine stands, to go on from later.
    #[inline]
    fn resume(&self) -> Resume {
        Resume {
            tau: self.tau,
            state: self.state,
            carried: Some((self.dir, self.f)),
        }
    }

    /// Whether the state is finite and within the divergence limit (see [`within`]), x_a
    /// held without a varying command.
    #[inline]
    fn within(&self, x_limit: f64) -> bool {
        if D::VARIES {
            within(&self.prop.lp, &self.state, self.tau, x_limit)
        } else {
            let s = &self.state.s;
            s.iter().all(|v| v.is_finite()) && (s[0] - self.prop.held).abs() <= x_limit
        }
    }

    /// Sets the particular solution and the constant forcing of the current mode, from now.
    fn rebase(&mut self) {
        let lp = &self.prop.lp;
        let engaged = !matches!(self.state.memory, Memory::Gap(_));
        self.part = D::of(lp, engaged, self.tau);
        let ramp = match lp.cmd {
            NdCommand::Ramp { rho } => lp.k * rho * self.tau,
            _ => 0.0,
        };
        self.f = self.state.forcing(lp) + ramp;
    }

    /// The state δ after τ + `t` from the state `s` at τ + `t`, by table level `level`.
    #[inline]
    fn moved(&self, table: &ModeTable, level: usize, s: &[f64; 3], t: f64) -> [f64; 3] {
        if !D::VARIES {
            return table.apply(level, s, self.f);
        }
        let at = self.tau + t;
        let q = sub(s, &self.part.at(at));
        add(
            &table.apply(level, &q, self.f),
            &self.part.at(at + table.delta(level)),
        )
    }

    /// Which event, if any, `s` (in the current mode) is past.
    fn event_at(&self, s: &[f64; 3]) -> Option<RawKind> {
        let lp = &self.prop.lp;
        match self.state.memory {
            Memory::Up => (s[1] < 0.0).then_some(RawKind::Reversal { from: Mode::Up }),
            Memory::Down => (s[1] > 0.0).then_some(RawKind::Reversal { from: Mode::Down }),
            Memory::Gap(c) => {
                if s[0] > c + lp.h {
                    Some(RawKind::Closure { to: Mode::Up })
                } else if s[0] < c - lp.h {
                    Some(RawKind::Closure { to: Mode::Down })
                } else if s[1] * self.dir < 0.0 {
                    Some(RawKind::GapReversal)
                } else {
                    None
                }
            }
        }
    }

    /// The binary search down the table for the last state before the event within
    /// (τ, τ + span]: the state and its time from τ. The hot loop of every switching: a
    /// matrix-vector product per level (and, with a varying command, its particular
    /// solution twice). Without a varying command a level's product is computed first
    /// for the component the event watches (x' for a reversal, x and x' in the play),
    /// and whole only for a state before the event: about half the levels land past
    /// it, and this cut a fifth of a critical search's instructions.
    #[allow(
        clippy::neg_cmp_op_on_partial_ord,
        reason = "not past the event is the negation of event_at's test, NaN included"
    )]
    fn search(&self, table: &ModeTable, span: f64) -> ([f64; 3], f64) {
        if !D::VARIES {
            // A state past the event is known from the component(s) the event watches,
            // by `event_at`'s own comparisons (so a NaN is kept as it keeps it).
            let (f, s) = (self.f, &self.state.s);
            return match self.state.memory {
                Memory::Up => table.search(s, span, |m, s| {
                    let v = m.row(1, s, f);
                    (!(v < 0.0)).then(|| [m.row(0, s, f), v, m.row(2, s, f)])
                }),
                Memory::Down => table.search(s, span, |m, s| {
                    let v = m.row(1, s, f);
                    (!(v > 0.0)).then(|| [m.row(0, s, f), v, m.row(2, s, f)])
                }),
                Memory::Gap(c) => {
                    let (hi, lo, dir) = (c + self.prop.lp.h, c - self.prop.lp.h, self.dir);
                    table.search(s, span, |m, s| {
                        let x = m.row(0, s, f);
                        if x > hi || x < lo {
                            return None;
                        }
                        let v = m.row(1, s, f);
                        (!(v * dir < 0.0)).then(|| [x, v, m.row(2, s, f)])
                    })
                }
            };
        }
        self.search_plainly(table, span)
    }

    /// [`Self::search`] by whole products and `event_at`: the way of a run with a varying
    /// command, and for a constant one what its faster search must equal to the bit.
    fn search_plainly(&self, table: &ModeTable, span: f64) -> ([f64; 3], f64) {
        let mut s = self.state.s;
        let mut t = 0.0;
        for j in table.first_below(span)..table.levels() {
            let d = table.delta(j);
            if t + d < span {
                let cand = self.moved(table, j, &s, t);
                if self.event_at(&cand).is_none() {
                    s = cand;
                    t += d;
                }
            }
        }
        (s, t)
    }

    /// Having found an event within (τ, τ + span], locates it by binary search down the
    /// table and applies its switching.
    fn locate(&mut self, span: f64, seen: RawKind) -> RawEvent {
        let table = self.prop.table(self.state.memory);
        let (s, t) = self.search(table, span);
        // The first state past the event, a step of δ_52 beyond the last one before it.
        let last = table.levels() - 1;
        let past = self.moved(table, last, &s, t);
        let kind = self.event_at(&past).unwrap_or(seen);
        let lp = self.prop.lp;
        let at = HybridState {
            s: past,
            memory: self.state.memory,
        };
        let state = match kind {
            RawKind::Reversal { .. } => {
                self.dir = match self.state.memory {
                    Memory::Up => -1.0,
                    _ => 1.0,
                };
                open_play(&lp, at)
            }
            RawKind::Closure { to } => close_play(&lp, at, to),
            RawKind::GapReversal => {
                self.dir = -self.dir;
                let mut st = at;
                st.s[1] = 0.0;
                st
            }
        };
        self.tau += t + table.delta(last);
        self.state = state;
        self.rebase();
        RawEvent {
            tau: self.tau,
            kind,
            state,
        }
    }
}

impl<D: Drive> Engine for ExactEngine<'_, D> {
    fn current(&self) -> (f64, HybridState) {
        (self.tau, self.state)
    }

    fn advance(
        &mut self,
        tau_target: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent) -> ControlFlow<()>,
    ) -> Halt {
        if !self.within(x_limit) {
            return Halt::Diverged;
        }
        while self.tau < tau_target {
            let table = self.prop.table(self.state.memory);
            let f = self.f;
            let left = tau_target - self.tau;
            // A varying command is a forcing that changes: no long monotone steps then.
            let creeping = table.up > 0
                && left > 2.0 * table.base
                && !D::VARIES
                && self.prop.gap_is_monotone(&self.state.s, f);
            // A full step, unless the target is nearer (then land on it exactly); while x
            // creeps monotonically across the play, the longest doubling that fits.
            let (next, span) = if creeping {
                let level = (0..table.up)
                    .find(|&i| table.delta(i) <= left)
                    .unwrap_or(table.up);
                (table.apply(level, &self.state.s, f), table.delta(level))
            } else if left >= table.base * (1.0 - 1e-12) {
                (self.moved(table, table.up, &self.state.s, 0.0), table.base)
            } else if !D::VARIES {
                (table.advance(&self.state.s, f, left), left)
            } else {
                let q = sub(&self.state.s, &self.part.at(self.tau));
                (
                    add(&table.advance(&q, f, left), &self.part.at(self.tau + left)),
                    left,
                )
            };
            if let Some(seen) = self.event_at(&next) {
                let event = self.locate(span, seen);
                if !self.within(x_limit) {
                    return Halt::Diverged;
                }
                if on_event(&event).is_break() {
                    return Halt::Stopped;
                }
                continue;
            }
            self.state.s = next;
            if self.dir == 0.0 && next[1] != 0.0 {
                self.dir = next[1].signum();
            }
            self.tau = if span == left {
                tau_target
            } else {
                self.tau + span
            };
            if !self.within(x_limit) {
                return Halt::Diverged;
            }
        }
        Halt::Reached
    }
}

#[cfg(test)]
mod tests;
