//! What a run is asked for and what it gives: the integration method and the options, the
//! samples (SI units), the switching events, why the run stopped, and the whole
//! trajectory. Plain data; [`super::simulate()`] produces it.

use serde::{Deserialize, Serialize};

use super::model::Mode;
use super::rk4::Rk4Backlash;
use super::{Order, Plant, SimError};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Method {
    /// Exact piecewise-linear propagation with located switchings (the reference).
    Exact,
    /// The paper's fixed-step RK4 with step `dt` (s).
    Rk4 {
        /// Step (s).
        dt: f64,
        /// How the backlash enters a step.
        backlash: Rk4Backlash,
    },
}

/// Options of a run. Times in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimOptions {
    /// Simulated duration (s).
    pub duration: f64,
    /// Output interval (s). For RK4 it is rounded to a whole number of steps.
    pub sample_interval: f64,
    /// The integrator.
    pub method: Method,
    /// The run stops as diverged when |x| exceeds this factor × max(h, |x0|).
    pub divergence_factor: f64,
    /// Most samples kept by [`simulate`](super::simulate()): beyond it every other sample is dropped and the
    /// interval doubled, so that memory stays bounded for any duration.
    pub max_samples: usize,
    /// Most events kept by [`simulate`](super::simulate()) (the latest ones; the total is counted).
    pub max_events: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            duration: 0.02,
            sample_interval: 1e-5,
            method: Method::Exact,
            divergence_factor: 1e3,
            max_samples: 100_000,
            max_events: 10_000,
        }
    }
}

/// The largest number of RK4 steps or output samples one run may ask for.
pub const MAX_STEPS: f64 = 1e9;

/// The longest run, in time constants T: the exact method needs about four steps per T,
/// so this bounds the work of one run to a few seconds.
pub const MAX_DURATION: f64 = 1e8;

impl SimOptions {
    /// Checks the options against the scenario's time constant `t` (s).
    pub fn validated(self, t: f64) -> Result<Self, SimError> {
        SimError::check("duration", self.duration, |d| d >= 0.0, "must be ≥ 0 s")?;
        SimError::positive("sample interval", self.sample_interval)?;
        SimError::check(
            "divergence factor",
            self.divergence_factor,
            |f| f > 1.0,
            "must be > 1",
        )?;
        if self.max_samples < 2 {
            return Err(SimError::Invalid("max_samples must be at least 2".into()));
        }
        if let Method::Rk4 { dt, .. } = self.method {
            SimError::positive("RK4 step dt", dt)?;
            if dt > 0.5 * t {
                return Err(SimError::OutOfRange {
                    name: "RK4 step dt",
                    value: dt,
                    expected: "at most half the time constant T (RK4 is unstable beyond)",
                });
            }
            if self.duration / dt > MAX_STEPS {
                return Err(SimError::Invalid(format!(
                    "duration {} s with dt {} s needs more than {MAX_STEPS:e} RK4 steps",
                    self.duration, dt
                )));
            }
        }
        if self.duration / t > MAX_DURATION {
            return Err(SimError::Invalid(format!(
                "duration {} s is more than {MAX_DURATION:e} time constants T = {t} s",
                self.duration
            )));
        }
        if self.duration / self.sample_interval > MAX_STEPS {
            return Err(SimError::Invalid(format!(
                "duration {} s with sample interval {} s needs more than {MAX_STEPS:e} samples",
                self.duration, self.sample_interval
            )));
        }
        Ok(self)
    }
}

/// One output sample, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Position x (m).
    pub x: f64,
    /// Velocity ẋ (m/s).
    pub v: f64,
    /// Acceleration ẍ (m/s²).
    pub a: f64,
    /// Backlash output x_k (m).
    pub xk: f64,
    /// Backlash mode.
    pub mode: Mode,
    /// The command x_a (m) at t (0 without one). Left out of the JSON: the outputs that
    /// have a command add it themselves.
    #[serde(skip)]
    pub xa: f64,
}

impl Sample {
    /// The jerk x⃛ (m/s³) of the loop at this sample, from its equation in the sample's
    /// mode (exact, not differenced), without a varying command. Third order:
    /// T²·x⃛ + 2ζT·ẍ + ẋ = K·(x_a − x_k). Second order, the equation differentiated:
    /// T·x⃛ + ẍ = K·(ẋ_a − ẋ_k), with ẋ_k = ẋ while engaged and 0 in the play, and ẋ_a = 0
    /// (see [`Self::jerk_driven`] for a ramp or a sine).
    ///
    /// ```
    /// # use hydroservo_sim::{Mode, Plant, Sample};
    /// let p = Plant::third(1000.0, 5e-4, 0.25).unwrap();
    /// let s = Sample { t: 0.0, x: 1e-4, v: 0.0, a: 0.0, xk: 8e-5, mode: Mode::Up, xa: 0.0 };
    /// // At rest, the jerk is −K·x_k/T².
    /// assert!((s.jerk(&p) + 1000.0 * 8e-5 / 2.5e-7).abs() < 1e-6);
    /// ```
    pub fn jerk(&self, plant: &Plant) -> f64 {
        self.jerk_driven(plant, 0.0)
    }

    /// [`Self::jerk`] with the command's rate ẋ_a (m/s) at this sample.
    pub fn jerk_driven(&self, plant: &Plant, command_rate: f64) -> f64 {
        let (k, t) = (plant.gain, plant.time_constant);
        match plant.order {
            Order::Third => {
                -(plant.two_zeta() * t * self.a + self.v + k * (self.xk - self.xa)) / (t * t)
            }
            Order::Second => {
                let xk_rate = if self.mode == Mode::Gap { 0.0 } else { self.v };
                -(self.a + k * (xk_rate - command_rate)) / t
            }
        }
    }
}

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// ẋ = 0 while engaged: the play opens (`from` → gap). With h = 0 the feedback simply
    /// changes direction.
    Reversal {
        /// The engaged mode that ended.
        from: Mode,
    },
    /// ẋ = 0 inside the play: x turns without touching its edges.
    GapReversal,
    /// x − x_k reached ±h: the play closes (gap → `to`).
    Closure {
        /// The engaged mode that began.
        to: Mode,
    },
}

/// A switching (or a reversal in the gap), SI units, state after the switching.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time (s).
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// Position x (m).
    pub x: f64,
    /// Velocity ẋ (m/s).
    pub v: f64,
    /// Acceleration ẍ (m/s²).
    pub a: f64,
    /// Backlash output x_k (m) after the event.
    pub xk: f64,
    /// The command x_a (m) at t (0 without one; left out of the JSON, as the sample's).
    #[serde(skip)]
    pub xa: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum StopReason {
    /// The requested duration was simulated.
    Completed,
    /// |x| exceeded the divergence limit: the loop is unstable from this initial state.
    Diverged {
        /// Time (s) at which it was detected.
        t: f64,
        /// The position then (m), finite.
        x: f64,
        /// The limit (m).
        limit: f64,
    },
}

impl StopReason {
    /// A one-line explanation for people.
    pub fn describe(&self) -> String {
        match self {
            Self::Completed => "completed".to_owned(),
            Self::Diverged { t, x, limit } => format!(
                "diverged: |x| = {:.3e} m exceeded the limit {:.3e} m at t = {:.6e} s",
                x.abs(),
                limit,
                t
            ),
        }
    }
}

/// A whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Samples at `sample_interval`, starting at t = 0.
    pub samples: Vec<Sample>,
    /// The actual output interval (s): the requested one, rounded for RK4, and doubled
    /// each time the sample buffer was thinned.
    pub sample_interval: f64,
    /// The latest events (at most `max_events`).
    pub events: Vec<Event>,
    /// How many events happened in all.
    pub events_total: u64,
    /// Why the run ended.
    pub stop: StopReason,
}
