//! Trajectories: samples at a fixed output interval, the log of switching events, and a
//! divergence guard that stops an unstable run cleanly with its reason.
//!
//! What a run is asked for and what it gives (the method and options, samples, events,
//! why it stopped) is in [`super::trajectory`], re-exported here.
//!
//! [`Simulation`] advances step by step (the app drives it frame by frame); [`simulate`]
//! runs a whole trajectory at once. Both give samples and events in SI units and never
//! return NaN or infinite values: a run whose |x| exceeds the divergence limit stops
//! there with [`StopReason::Diverged`].

use std::collections::VecDeque;
use std::ops::ControlFlow;

use super::engine::{Engine, Halt, HybridState, Loop, RawEvent, RawKind};
use super::exact::{ExactPropagator, Resume};
use super::model::MAX_LENGTH;
use super::rk4::Rk4Engine;
use super::{Scenario, SimError};

pub use super::rk4::Rk4Backlash;
pub use super::trajectory::{
    Event, EventKind, MAX_DURATION, MAX_STEPS, Method, Sample, SimOptions, StopReason, Trajectory,
};

enum Runner {
    Exact {
        prop: Box<ExactPropagator>,
        at: Resume,
    },
    Rk4(Box<Rk4Engine>),
}

/// The exact method's tables of the last linear element run through
/// [`Simulation::with_tables`]: runs that differ only in h or x0 share them.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    kept: Option<(f64, ExactPropagator)>,
}

impl Tables {
    fn get(&mut self, lp: Loop, dtau: f64) -> ExactPropagator {
        if let Some((d, prop)) = &self.kept
            && d.to_bits() == dtau.to_bits()
            && let Some(p) = prop.for_loop(lp)
        {
            return p;
        }
        let prop = ExactPropagator::new(lp, Some(dtau));
        self.kept = Some((dtau, prop.clone()));
        prop
    }
}

/// A run in progress. Advance it with [`Simulation::advance_to`].
pub struct Simulation {
    scenario: Scenario,
    lp: Loop,
    /// The time constant T (s): t = τ·T.
    t_scale: f64,
    /// Sample interval in τ.
    dtau_out: f64,
    next_sample: u64,
    x_limit: f64,
    runner: Runner,
    stop: Option<StopReason>,
}

impl Simulation {
    /// Validates the scenario and options and prepares the run at t = 0. The sample at
    /// t = 0 is emitted by the first [`Self::advance_to`].
    pub fn new(scenario: Scenario, options: &SimOptions) -> Result<Self, SimError> {
        Self::start(scenario, options, None, None)
    }

    /// As [`Self::new`], keeping the exact method's tables in `tables` and reusing those
    /// kept there when the linear element and the output interval are the same (only h
    /// or x0 changed): the tables are most of the cost of a short run. Bit-identical to
    /// [`Self::new`].
    pub fn with_tables(
        scenario: Scenario,
        options: &SimOptions,
        tables: &mut Tables,
    ) -> Result<Self, SimError> {
        Self::start(scenario, options, None, Some(tables))
    }

    fn start(
        scenario: Scenario,
        options: &SimOptions,
        from: Option<&Sample>,
        tables: Option<&mut Tables>,
    ) -> Result<Self, SimError> {
        let scenario = scenario.validated()?;
        let t_scale = scenario.plant.time_constant;
        let options = options.validated(t_scale)?;
        if let crate::Command::Sine { frequency, .. } = scenario.command
            && options.sample_interval * frequency > 0.25
        {
            return Err(SimError::Invalid(format!(
                "a sine command of {frequency} Hz needs at least four samples a period: a \
                 sample interval of at most {:.3e} s, not {:.3e} s",
                0.25 / frequency,
                options.sample_interval
            )));
        }
        let lp = Loop::of(&scenario);
        let state = match from {
            None => HybridState::initial(&scenario),
            Some(s) => HybridState::resumed(&lp, s.x, s.v * t_scale, s.a * t_scale * t_scale, s.xk),
        };
        let x_limit = options.divergence_factor * scenario.length_scale();
        let (runner, dtau_out) = match options.method {
            Method::Exact => {
                let dtau = options.sample_interval / t_scale;
                let prop = Box::new(match tables {
                    Some(kept) => kept.get(lp, dtau),
                    None => ExactPropagator::new(lp, Some(dtau)),
                });
                (
                    Runner::Exact {
                        prop,
                        at: Resume::at(0.0, state),
                    },
                    dtau,
                )
            }
            Method::Rk4 { dt, backlash } => {
                let dtau = dt / t_scale;
                let stride = (options.sample_interval / dt).round().max(1.0);
                (
                    Runner::Rk4(Box::new(Rk4Engine::new(lp, backlash, dtau, 0.0, state))),
                    stride * dtau,
                )
            }
        };
        Ok(Self {
            scenario,
            lp,
            t_scale,
            dtau_out,
            next_sample: 0,
            x_limit,
            runner,
            stop: None,
        })
    }

    /// Continues a motion under a new scenario: the run starts at t = 0 from `state`
    /// (x, ẋ, ẍ and x_k of a sample of another run, SI units) instead of the scenario's
    /// rest state at x0. `scenario.x0` only sets the divergence scale. This is how a
    /// parameter change is applied to a motion in progress; an x_k outside the new play is
    /// clamped onto its edge.
    pub fn resume(
        scenario: Scenario,
        options: &SimOptions,
        state: &Sample,
    ) -> Result<Self, SimError> {
        for (name, value) in [
            ("x", state.x),
            ("ẋ", state.v),
            ("ẍ", state.a),
            ("x_k", state.xk),
        ] {
            SimError::check(
                name,
                value,
                |v| v.abs() <= MAX_LENGTH * 1e6,
                "|value| ≤ 1e7 (SI)",
            )?;
        }
        Self::start(scenario, options, Some(state), None)
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The output interval (s), after rounding to the RK4 step.
    pub fn sample_interval(&self) -> f64 {
        self.dtau_out * self.t_scale
    }

    /// The divergence limit on |x| (m).
    pub fn divergence_limit(&self) -> f64 {
        self.x_limit
    }

    /// Simulated time so far (s).
    pub fn time(&self) -> f64 {
        self.tau() * self.t_scale
    }

    fn tau(&self) -> f64 {
        match &self.runner {
            Runner::Exact { at, .. } => at.tau,
            Runner::Rk4(e) => e.current().0,
        }
    }

    /// The state now, as a sample.
    pub fn current(&self) -> Sample {
        let (tau, st) = match &self.runner {
            Runner::Exact { at, .. } => (at.tau, at.state),
            Runner::Rk4(e) => e.current(),
        };
        self.sample(tau, &st)
    }

    /// Why the run stopped, once it has.
    pub fn stopped(&self) -> Option<StopReason> {
        self.stop
    }

    fn sample(&self, tau: f64, st: &HybridState) -> Sample {
        sample_of(&self.lp, self.t_scale, tau, st)
    }

    fn event(&self, e: &RawEvent) -> Event {
        event_of(&self.lp, self.t_scale, e)
    }

    /// Advances to time `t_end` (s), calling `on_sample` at every output time reached
    /// (t = 0 included on the first call) and `on_event` at every event. Returns the stop
    /// reason once the run has diverged; `None` while it can go on.
    pub fn advance_to(
        &mut self,
        t_end: f64,
        on_sample: &mut dyn FnMut(Sample),
        on_event: &mut dyn FnMut(Event),
    ) -> Option<StopReason> {
        self.advance(t_end, false, on_sample, on_event).0
    }

    /// Advances as [`Self::advance_to`] does, but stops at the first event (a switching of
    /// the backlash or a reversal): with the exact method at the located instant of the
    /// event itself, with RK4 at the end of the step in which it falls. Returns that event,
    /// or `None` if `t_end` came first or the run diverged ([`Self::stopped`] says).
    pub fn advance_to_event(
        &mut self,
        t_end: f64,
        on_sample: &mut dyn FnMut(Sample),
        on_event: &mut dyn FnMut(Event),
    ) -> Option<Event> {
        self.advance(t_end, true, on_sample, on_event).1
    }

    /// The loop of [`Self::advance_to`] and [`Self::advance_to_event`].
    fn advance(
        &mut self,
        t_end: f64,
        at_event: bool,
        on_sample: &mut dyn FnMut(Sample),
        on_event: &mut dyn FnMut(Event),
    ) -> (Option<StopReason>, Option<Event>) {
        if let Some(stop) = self.stop {
            return (Some(stop), None);
        }
        let tau_end = if t_end.is_finite() {
            t_end / self.t_scale
        } else {
            return (None, None);
        };
        if self.next_sample == 0 {
            on_sample(self.current());
            self.next_sample = 1;
        }
        // The exact method's samples, in one call: its engine goes on from sample to
        // sample (the loop below, which calls it once per sample, gives the same numbers).
        if !at_event && let Runner::Exact { prop, at } = &mut self.runner {
            let (lp, t_scale) = (self.lp, self.t_scale);
            let halt = prop.run_sampled(
                at,
                &mut self.next_sample,
                self.dtau_out,
                tau_end,
                self.x_limit,
                &mut |e| on_event(event_of(&lp, t_scale, e)),
                &mut |tau, st, tau_sample| {
                    let mut s = sample_of(&lp, t_scale, tau, st);
                    s.t = tau_sample * t_scale;
                    on_sample(s);
                },
            );
            if halt == Halt::Diverged {
                return (Some(self.diverged()), None);
            }
            return (None, None);
        }
        loop {
            let tau_sample = self.next_sample as f64 * self.dtau_out;
            let target = tau_sample.min(tau_end);
            if self.tau() >= target && target < tau_sample {
                return (None, None);
            }
            // Looking for an event, RK4 goes a step at a time (it reports every event of a
            // step only if the step is not cut short), the exact engine stops at it.
            let step_target = match &self.runner {
                Runner::Rk4(e) if at_event => target.min(e.current().0 + e.dtau()),
                _ => target,
            };
            let mut raw = Vec::new();
            let halt = self.run_engine(step_target, &mut raw, at_event && self.is_exact());
            for e in &raw {
                on_event(self.event(e));
            }
            if halt == Halt::Diverged {
                return (Some(self.diverged()), None);
            }
            if at_event && let Some(e) = raw.last() {
                return (None, Some(self.event(e)));
            }
            if step_target < target {
                continue;
            }
            // Reached: the engine is at `target` as it defines it. RK4 stops on its grid, at
            // the first point ≥ target up to a rounding slack, so τ may end a hair below
            // the target; comparing τ with the target again would then loop forever
            // (a 10 s run at dt = 10 ns did, at t_end = 0.02 + 2e-18 s).
            if target == tau_sample {
                let mut s = self.current();
                s.t = tau_sample * self.t_scale;
                on_sample(s);
                self.next_sample += 1;
            }
            if target == tau_end {
                return (None, None);
            }
        }
    }

    /// Stops the run where it diverged, and says so.
    fn diverged(&mut self) -> StopReason {
        let now = self.current();
        let stop = StopReason::Diverged {
            t: now.t,
            x: if now.x.is_finite() {
                now.x
            } else {
                self.x_limit.copysign(now.x)
            },
            limit: self.x_limit,
        };
        self.stop = Some(stop);
        stop
    }

    /// The run is integrated by the exact propagator.
    fn is_exact(&self) -> bool {
        matches!(self.runner, Runner::Exact { .. })
    }

    /// Runs the engine to `target` (τ), collecting the events; with `stop`, it stops at
    /// the first event.
    fn run_engine(&mut self, target: f64, raw: &mut Vec<RawEvent>, stop: bool) -> Halt {
        let x_limit = self.x_limit;
        let mut push = |e: &RawEvent| {
            raw.push(*e);
            if stop {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        match &mut self.runner {
            Runner::Exact { prop, at } => prop.advance(at, target, x_limit, &mut push),
            Runner::Rk4(engine) => engine.advance(target, x_limit, &mut push),
        }
    }
}

/// The sample of the state `st` at τ, for a loop whose time constant is `t_scale` (s).
fn sample_of(lp: &Loop, t_scale: f64, tau: f64, st: &HybridState) -> Sample {
    let t = t_scale;
    Sample {
        t: tau * t,
        x: st.x(),
        v: st.v() / t,
        a: st.a(lp, tau) / (t * t),
        xk: st.xk(lp),
        mode: st.memory.mode(),
        xa: lp.cmd.value(tau),
    }
}

/// The event `e`, in SI units (see [`sample_of`]).
fn event_of(lp: &Loop, t_scale: f64, e: &RawEvent) -> Event {
    let s = sample_of(lp, t_scale, e.tau, &e.state);
    Event {
        t: s.t,
        kind: match e.kind {
            RawKind::Reversal { from } => EventKind::Reversal { from },
            RawKind::GapReversal => EventKind::GapReversal,
            RawKind::Closure { to } => EventKind::Closure { to },
        },
        x: s.x,
        v: s.v,
        a: s.a,
        xk: s.xk,
        xa: s.xa,
    }
}

/// Most samples [`simulate`] reserves room for before a run (64 MB); a longer run grows
/// its vector as it goes.
const RESERVED_SAMPLES: usize = 1 << 20;

/// Runs a whole trajectory.
///
/// ```
/// # use hydroservo_sim::{simulate, PhysicalParams, Scenario, SimOptions, StopReason};
/// let plant = PhysicalParams::default().third_order(0.02).unwrap();
/// let scenario = Scenario::new(plant, 20e-6, 100e-6); // h = 20 µm, x0 = 100 µm
/// let run = simulate(&scenario, &SimOptions::default()).unwrap();
/// assert_eq!(run.stop, StopReason::Completed);
/// assert!(run.samples.last().unwrap().x.abs() < 2.0 * 20e-6); // settled within the play
/// ```
pub fn simulate(scenario: &Scenario, options: &SimOptions) -> Result<Trajectory, SimError> {
    let mut sim = Simulation::new(*scenario, options)?;
    let max_samples = options.max_samples;
    // The samples a run to its end keeps, reserved at once (up to RESERVED_SAMPLES):
    // growing the vector copied every sample about twice, a tenth of a long exact run's
    // time.
    let expected = (options.duration / sim.sample_interval()).ceil() + 2.0;
    let mut samples = Vec::with_capacity(if expected.is_finite() {
        (expected as usize)
            .min(max_samples.saturating_add(1))
            .min(RESERVED_SAMPLES)
    } else {
        0
    });
    let mut stride = 1_u64;
    let mut seen = 0_u64;
    let mut events = VecDeque::new();
    let mut events_total = 0;
    let max_events = options.max_events;
    let stop = sim.advance_to(
        options.duration,
        &mut |s| {
            if seen.is_multiple_of(stride) {
                samples.push(s);
                if samples.len() > max_samples {
                    // Thin to every other sample and double the interval.
                    let mut i = 0;
                    samples.retain(|_| {
                        i += 1;
                        i % 2 == 1
                    });
                    stride *= 2;
                }
            }
            seen += 1;
        },
        &mut |e| {
            events_total += 1;
            if events.len() == max_events {
                events.pop_front();
            }
            if max_events > 0 {
                events.push_back(e);
            }
        },
    );
    // A run that stopped early (diverged) gives back what it reserved.
    if samples.capacity() > 2 * samples.len() {
        samples.shrink_to_fit();
    }
    Ok(Trajectory {
        samples,
        sample_interval: sim.sample_interval() * stride as f64,
        events: events.into(),
        events_total,
        stop: stop.unwrap_or(StopReason::Completed),
    })
}
