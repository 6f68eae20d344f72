//! A sampled run in one call: the exact engine going on from sample to sample.

use super::{Constant, Drive, ExactEngine, ExactPropagator, Resume};
use crate::command::Particular;
use crate::engine::{Engine, Halt, HybridState, RawEvent};
use std::ops::ControlFlow;

impl ExactPropagator {
    /// A sampled run's stretch from `at`, sample after sample: the samples
    /// n = `*next`, n + 1, … at τ = n·`dtau` that fall at or before `tau_end`, and then
    /// `tau_end` itself. At each sample reached, `on_sample(τ, state, τ_n)` (the engine's
    /// τ and state there, and the sample's own τ_n); every event, in order, to
    /// `on_event`. Returns [`Halt::Diverged`] if the run diverged (`at` is where), else
    /// [`Halt::Reached`].
    ///
    /// It computes what calling [`Self::advance`] once per sample computes, to the bit:
    /// without a varying command one engine goes on through every sample (a new one per
    /// call took up the state it left, so nothing differs), with one the engine is set up
    /// afresh at each sample as a call would set it up. What it saves is the call's
    /// set-up for each sample: most of the time of a long run sampled at its steps.
    #[allow(
        clippy::too_many_arguments,
        reason = "the sampled loop's state (where, which sample, its interval, the end and the limit) and its two outputs"
    )]
    pub(crate) fn run_sampled(
        &self,
        at: &mut Resume,
        next: &mut u64,
        dtau: f64,
        tau_end: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent),
        on_sample: &mut dyn FnMut(f64, &HybridState, f64),
    ) -> Halt {
        if self.lp.cmd.varies() {
            self.sampled::<Particular>(at, next, dtau, tau_end, x_limit, on_event, on_sample)
        } else {
            self.sampled::<Constant>(at, next, dtau, tau_end, x_limit, on_event, on_sample)
        }
    }

    /// [`Self::run_sampled`] by the engine of kind `D`.
    #[allow(
        clippy::too_many_arguments,
        reason = "run_sampled's arguments, passed on"
    )]
    #[allow(
        clippy::cast_precision_loss,
        reason = "a sample's index times the interval, as the sampled runs compute τ_n"
    )]
    fn sampled<D: Drive>(
        &self,
        at: &mut Resume,
        next: &mut u64,
        dtau: f64,
        tau_end: f64,
        x_limit: f64,
        on_event: &mut dyn FnMut(&RawEvent),
        on_sample: &mut dyn FnMut(f64, &HybridState, f64),
    ) -> Halt {
        let mut engine = ExactEngine::<D>::resumed(self, at);
        let mut events = |e: &RawEvent| {
            on_event(e);
            ControlFlow::Continue(())
        };
        let halt = loop {
            let tau_sample = *next as f64 * dtau;
            let target = tau_sample.min(tau_end);
            if engine.tau >= target && target < tau_sample {
                break Halt::Reached;
            }
            if engine.advance(target, x_limit, &mut events) == Halt::Diverged {
                break Halt::Diverged;
            }
            if target == tau_sample {
                on_sample(engine.tau, &engine.state, tau_sample);
                *next += 1;
            }
            if target == tau_end {
                break Halt::Reached;
            }
            if D::VARIES {
                // As a call of `advance` from here would begin: the particular solution
                // rebased at the sample.
                engine = ExactEngine::new(self, engine.tau, engine.state);
            }
        };
        *at = engine.resume();
        halt
    }
}
