//! What a command adds to an exact run (`Drive`: nothing for none or a step, a particular
//! solution for a ramp or a sine), and where a sampled run stands between two calls
//! (`Resume`).

use crate::command::Particular;
use crate::engine::{HybridState, Loop};

/// What a command adds to an exact run's motion: nothing beyond the constant forcing for
/// none or a step ([`Constant`]), a particular solution for a ramp or a sine
/// ([`Particular`]). The engine is generic over it, so that a run without a varying
/// command pays nothing for one: no particular solution added at each product of the
/// tables, no check for one, and an engine the size of its state.
pub(crate) trait Drive: Copy + std::fmt::Debug {
    /// Whether the command varies (a particular solution is added to the motion).
    const VARIES: bool;
    /// The particular solution of the current mode from τ0 (see [`Particular::new`]).
    fn of(lp: &Loop, engaged: bool, tau0: f64) -> Self;
    /// The particular solution's state at τ.
    fn at(&self, tau: f64) -> [f64; 3];
}

/// No command, or a constant one (a step): the motion has no particular part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Constant;

impl Drive for Constant {
    const VARIES: bool = false;

    #[inline]
    fn of(_: &Loop, _: bool, _: f64) -> Self {
        Self
    }

    #[inline]
    fn at(&self, _: f64) -> [f64; 3] {
        [0.0; 3]
    }
}

impl Drive for Particular {
    const VARIES: bool = true;

    fn of(lp: &Loop, engaged: bool, tau0: f64) -> Self {
        Particular::new(lp.order, lp.k, lp.two_zeta, engaged, lp.cmd, tau0)
    }

    #[inline]
    fn at(&self, tau: f64) -> [f64; 3] {
        Particular::at(self, tau)
    }
}

/// Where an exact run stands between two calls of [`ExactPropagator::advance`]: τ, the
/// state, and (once an engine ran) the direction of the motion in the gap and the mode's
/// constant forcing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Resume {
    /// τ.
    pub tau: f64,
    /// The state at τ.
    pub state: HybridState,
    /// The sign of x' in the gap and the constant forcing of the mode (`None`: from the
    /// state, as a new engine takes them).
    pub(super) carried: Option<(f64, f64)>,
}

impl Resume {
    /// A run at `state` at τ, its direction taken from the state.
    pub fn at(tau: f64, state: HybridState) -> Self {
        Self {
            tau,
            state,
            carried: None,
        }
    }
}
