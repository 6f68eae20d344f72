//! The hybrid system in nondimensional time, shared by both integrators.
//!
//! τ = t/T, state `s = (x, x_τ, x_ττ)` (the last unused for the second order), x in metres.
//! Third order: `x''' = −2ζx'' − x' + k·(x_a − x_k)`; second order:
//! `x'' = −x' + k·(x_a − x_k)`; k = K·T, x_a(τ) the command ([`super::command`]).
//! Every mode is linear with a constant forcing term `f` and the command's k·x_a(τ):
//! engaged modes have `−k·x` feedback and `f = ±k·h`, the gap has `f = −k·c`; a step
//! command adds its k·A to `f`.

use std::ops::ControlFlow;

use super::command::NdCommand;
use super::model::Mode;
use super::{Order, Scenario};

/// The nondimensional loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Loop {
    pub order: Order,
    /// k = K·T.
    pub k: f64,
    /// 2ζ (third order).
    pub two_zeta: f64,
    /// Backlash half-width h (m).
    pub h: f64,
    /// The command x_a(τ).
    pub cmd: NdCommand,
}

impl Loop {
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            order: scenario.plant.order,
            k: scenario.plant.kt(),
            two_zeta: scenario.plant.two_zeta(),
            h: scenario.backlash,
            cmd: scenario
                .command
                .nondimensional(scenario.plant.time_constant),
        }
    }

    /// The command's part of x''' (third order) or x'' (second) at τ: k·x_a(τ).
    #[inline]
    pub fn drive(&self, tau: f64) -> f64 {
        self.k * self.cmd.value(tau)
    }

    /// Number of continuous states (2 or 3).
    pub fn dim(&self) -> usize {
        match self.order {
            Order::Second => 2,
            Order::Third => 3,
        }
    }
}

/// The backlash memory: its mode and, in the gap, the held output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Memory {
    Up,
    Down,
    Gap(f64),
}

impl Memory {
    /// The backlash output x_k at position x, for a play of half-width h.
    #[inline(always)]
    #[allow(
        clippy::inline_always,
        reason = "in the RK4 stage loop; measured (hydroservo-core's benches/core.rs)"
    )]
    pub fn output(self, x: f64, h: f64) -> f64 {
        match self {
            Self::Up => x - h,
            Self::Down => x + h,
            Self::Gap(c) => c,
        }
    }

    pub fn mode(self) -> Mode {
        match self {
            Self::Up => Mode::Up,
            Self::Down => Mode::Down,
            Self::Gap(_) => Mode::Gap,
        }
    }
}

/// Continuous state plus backlash memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HybridState {
    /// (x, x_τ, x_ττ); the last is kept at 0 for the second order.
    pub s: [f64; 3],
    pub memory: Memory,
}

impl HybridState {
    pub fn x(&self) -> f64 {
        self.s[0]
    }

    pub fn v(&self) -> f64 {
        self.s[1]
    }

    /// Backlash output x_k.
    pub fn xk(&self, lp: &Loop) -> f64 {
        self.memory.output(self.s[0], lp.h)
    }

    /// x_ττ at τ: a state for the third order, derived from the ODE for the second.
    pub fn a(&self, lp: &Loop, tau: f64) -> f64 {
        match lp.order {
            Order::Third => self.s[2],
            Order::Second => -self.s[1] + lp.drive(tau) - lp.k * self.xk(lp),
        }
    }

    /// The highest derivative (x_τττ, or x_ττ for the second order) from the ODE at τ.
    pub fn top_derivative(&self, lp: &Loop, tau: f64) -> f64 {
        let input = lp.drive(tau) - lp.k * self.xk(lp);
        match lp.order {
            Order::Third => -lp.two_zeta * self.s[2] - self.s[1] + input,
            Order::Second => -self.s[1] + input,
        }
    }

    /// x_τττ at τ: the third derivative (for interpolation), given the mode's ẋ_k.
    pub fn jerk(&self, lp: &Loop, tau: f64) -> f64 {
        match lp.order {
            Order::Third => self.top_derivative(lp, tau),
            Order::Second => {
                let xk_rate = match self.memory {
                    Memory::Gap(_) => 0.0,
                    _ => self.s[1],
                };
                -self.a(lp, tau) - lp.k * xk_rate + lp.k * lp.cmd.rate(tau)
            }
        }
    }

    /// The constant forcing term of the current mode (a step command's k·A included).
    pub fn forcing(&self, lp: &Loop) -> f64 {
        let step = match lp.cmd {
            NdCommand::Step { a } => lp.k * a,
            _ => 0.0,
        };
        step + match self.memory {
            Memory::Up => lp.k * lp.h,
            Memory::Down => -lp.k * lp.h,
            Memory::Gap(c) => -lp.k * c,
        }
    }

    /// The state the run starts from: (x0, 0, 0) and the backlash resolved from `x_k(0)`.
    /// An engaged start that moves away from its edge opens the gap at once.
    pub fn initial(scenario: &Scenario) -> Self {
        let lp = Loop::of(scenario);
        let x0 = scenario.x0;
        let xk0 = scenario.initial_output();
        let tol = 1e-12 * scenario.length_scale();
        // With x' = x'' = 0 the first nonzero derivative is k·(x_a − x_k): x moves towards
        // x_k = x_a(0); if x_a(0) = x_k, as the command moves (a ramp's or a sine's rate).
        let offset = lp.cmd.value(0.0) - xk0;
        let drive = if offset == 0.0 {
            lp.cmd.rate(0.0)
        } else {
            offset
        };
        let moves_up = drive > 0.0;
        let moves_down = drive < 0.0;
        let memory = if lp.h == 0.0 {
            if moves_down { Memory::Down } else { Memory::Up }
        } else if (xk0 - (x0 - lp.h)).abs() <= tol && !moves_down {
            Memory::Up
        } else if (xk0 - (x0 + lp.h)).abs() <= tol && !moves_up {
            Memory::Down
        } else {
            Memory::Gap(xk0)
        };
        Self {
            s: [x0, 0.0, 0.0],
            memory,
        }
    }

    /// A state carried over from another run: position `x`, derivatives in τ of this
    /// loop, and the backlash output `xk`. An output outside the play `[x − h, x + h]`
    /// (the play was narrowed) is clamped onto its nearest edge, which is then engaged;
    /// an output on an edge is engaged when x moves away from the play's centre.
    pub fn resumed(lp: &Loop, x: f64, x_tau: f64, x_tautau: f64, xk: f64) -> Self {
        let h = lp.h;
        let s = match lp.order {
            Order::Third => [x, x_tau, x_tautau],
            Order::Second => [x, x_tau, 0.0],
        };
        let tol = 1e-12 * (h + x.abs()).max(f64::MIN_POSITIVE);
        let memory = if h == 0.0 {
            if x_tau < 0.0 {
                Memory::Down
            } else {
                Memory::Up
            }
        } else if xk <= x - h + tol && x_tau >= 0.0 {
            Memory::Up
        } else if xk >= x + h - tol && x_tau <= 0.0 {
            Memory::Down
        } else {
            Memory::Gap(xk.clamp(x - h, x + h))
        };
        Self { s, memory }
    }
}

/// What an event is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RawKind {
    /// x' = 0 while engaged: the play opens (Up/Down → Gap), or with h = 0 the direction
    /// of the (then linear) feedback flips.
    Reversal { from: Mode },
    /// x' = 0 inside the gap: no switching.
    GapReversal,
    /// x − x_k reached ±h: the play closes (Gap → `to`).
    Closure { to: Mode },
}

/// An event located by an integrator, in nondimensional time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RawEvent {
    pub tau: f64,
    pub kind: RawKind,
    /// The state at the event, after the switching.
    pub state: HybridState,
}

/// Why an `advance` returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Halt {
    /// The target time was reached.
    Reached,
    /// The event callback asked to stop.
    Stopped,
    /// |x| exceeded the limit, or the state stopped being finite.
    Diverged,
}

/// An integrator of the hybrid system.
pub(crate) trait Engine {
    /// The current state and its time τ.
    fn current(&self) -> (f64, HybridState);

    /// Advances to `tau_target` (for fixed-step engines, the first step end at or after
    /// it), reporting events in order. Stops early if `on_event` breaks, right after that
    /// event (the exact engine then sits exactly at the event), or if |x| > `x_limit`.
    fn advance(
        &mut self,
        tau_target: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent) -> ControlFlow<()>,
    ) -> Halt;
}

/// Applies the switching of an engaged reversal: Up/Down → Gap with the output held
/// (or, with h = 0, Up ↔ Down directly). `v` is snapped to zero.
pub(crate) fn open_play(lp: &Loop, mut st: HybridState) -> HybridState {
    st.s[1] = 0.0;
    st.memory = match (st.memory, lp.h == 0.0) {
        (Memory::Up, true) => Memory::Down,
        (Memory::Down, true) => Memory::Up,
        (Memory::Up, false) => Memory::Gap(st.s[0] - lp.h),
        (Memory::Down, false) => Memory::Gap(st.s[0] + lp.h),
        (gap @ Memory::Gap(_), _) => gap,
    };
    st
}

/// Applies a closure of the play: Gap → Up (x = c + h) or Down (x = c − h), x snapped.
pub(crate) fn close_play(lp: &Loop, mut st: HybridState, to: Mode) -> HybridState {
    if let Memory::Gap(c) = st.memory {
        match to {
            Mode::Up => {
                st.s[0] = c + lp.h;
                st.memory = Memory::Up;
            }
            Mode::Down => {
                st.s[0] = c - lp.h;
                st.memory = Memory::Down;
            }
            Mode::Gap => {}
        }
    }
    st
}

/// Whether `st` at τ is finite and within the divergence limit: |x − x_a(τ)| ≤ `x_limit`
/// (without a command, |x|).
pub(crate) fn within(lp: &Loop, st: &HybridState, tau: f64, x_limit: f64) -> bool {
    st.s.iter().all(|v| v.is_finite()) && (st.s[0] - lp.cmd.value(tau)).abs() <= x_limit
}
