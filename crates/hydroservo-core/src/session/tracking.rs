//! What a run that follows a command shows beside it: what the run shown did, read off its
//! samples as they come (so the live run's readouts fill in while it plays), beside what
//! the loop is expected to do ([`Expected`], a property of the settings, in the readouts).
//!
//! - step: the dead band A ± h and why, whether the loop hunts; from the run the
//!   settling time into the band, the overshoot and how far x_k still is from A;
//! - ramp: the following error R/K − h·sign R expected; from the run the error measured
//!   and whether x sticks and slips (reverses while following);
//! - sine: the describing function's prediction (every solution: the jump) and the
//!   linear loop's; from the run its periodic steady state's gain and phase, or why it
//!   has none.

use super::readouts::{Expected, Line, gain_phase};
use super::run::{Run, Status};
use hydroservo_sim::analysis::forced::{
    self, Hunting, RampResponse, STEADY_TOL, SineSteady, StepResponse,
};

/// What the run shown did under its command, read off its samples.
#[derive(Debug, Clone, PartialEq)]
pub enum Tracked {
    /// A step's settling, overshoot and residual error.
    Step(StepResponse),
    /// A ramp's following error and reversals.
    Ramp(RampResponse),
    /// A sine's steady state.
    Sine(SineSteady),
}

/// The run's measured part and its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// The numbers.
    pub measured: Tracked,
    /// The lines to show.
    pub lines: Vec<Line>,
}

impl Tracking {
    /// What `run` did so far under its command, given what was `expected` of its
    /// settings. `None` without a command or when the settings cannot run.
    pub fn of(run: &Run, expected: &Expected) -> Option<Self> {
        let settings = run.settings();
        let scenario = settings.validated().and_then(|s| s.scenario()).ok()?;
        let status = run.status();
        let completed = status == Status::Completed;
        let diverged = matches!(status, Status::Diverged(_));
        match expected {
            Expected::Step { hunting, .. } => {
                let hunting = hunting.clone().unwrap_or(Hunting::Sustained);
                let r = forced::step_report(&scenario, hunting, run.samples(), completed).ok()?;
                Some(Self {
                    lines: step_lines(&r, completed, diverged),
                    measured: Tracked::Step(r),
                })
            }
            Expected::Ramp { .. } => {
                let r = forced::ramp_report(&scenario, run.samples(), run.events()).ok()?;
                Some(Self {
                    lines: ramp_lines(&r, settings.h),
                    measured: Tracked::Ramp(r),
                })
            }
            Expected::Sine {
                amplitude,
                frequency,
                ..
            } => {
                let steady = forced::sine_steady(
                    run.samples(),
                    run.sample_interval()?,
                    diverged,
                    *amplitude,
                    *frequency,
                    STEADY_TOL,
                );
                Some(Self {
                    lines: vec![sine_line(steady)],
                    measured: Tracked::Sine(steady),
                })
            }
        }
    }
}

/// A step run's settling, overshoot and residual error.
fn step_lines(r: &StepResponse, completed: bool, diverged: bool) -> Vec<Line> {
    let settling = match r.settling_time {
        Some(t) => format!("{:.3}", t * 1e3),
        None if !diverged && !completed && r.hunting == Hunting::Settles => "not yet".into(),
        None => "never".into(),
    };
    vec![
        Line::new(
            "Settling time (ms)",
            settling,
            "when x entered A ± h for good in this run",
        ),
        Line::new(
            "Overshoot (µm)",
            format!("{:.3}", r.overshoot * 1e6),
            "how far x went past A, away from where it started",
        ),
        Line::new(
            "A − x_k (µm)",
            format!("{:+.4}", r.residual_error * 1e6),
            format!(
                "x_k reaches A only by crossings of the gap: in it x creeps at K·|A − x_k| = \
                 {:.3} µm/s, each crossing leaving a smaller error",
                r.creep * 1e6
            ),
        ),
    ]
}

/// A ramp run's following error and stick-slip.
fn ramp_lines(r: &RampResponse, h: f64) -> Vec<Line> {
    let error = if r.error.is_finite() {
        format!("{:+.3}", r.error * 1e6)
    } else {
        "–".into()
    };
    let (slip, explain) = if r.reversals == 0 {
        (
            "none".to_owned(),
            "x moves on with the ramp without stopping (second half of the run)".to_owned(),
        )
    } else {
        (
            format!("{} reversals", r.reversals),
            format!(
                "x stops and turns back {} times in the second half of the run: the loop hunts \
                 about the ramp within the play ±{:.3} µm",
                r.reversals,
                h * 1e6
            ),
        )
    };
    vec![
        Line::new(
            "Following error (µm)",
            error,
            "x_a − x, the mean over the last quarter of the run so far",
        ),
        Line::new("Stick-slip", slip, explain),
    ]
}

/// A sine run's steady state, or why it has none.
fn sine_line(steady: SineSteady) -> Line {
    let (value, explain) = match steady {
        SineSteady::Periodic(f) => (
            gain_phase(&f),
            "the periodic steady state's fundamental: x's amplitude over A, and its phase \
             (negative: x lags)"
                .to_owned(),
        ),
        SineSteady::Subharmonic {
            fundamental,
            multiple,
        } => (
            format!("{}, period ×{multiple}", gain_phase(&fundamental)),
            format!(
                "the response repeats every {multiple} of the command's periods (a \
                 sub-harmonic), which the describing function cannot show"
            ),
        ),
        SineSteady::NotSettled { change } => (
            "not settled".into(),
            if change.is_finite() {
                format!(
                    "the last period differs from the one before by {:.2} % of the motion: run \
                     longer, or the response is not periodic",
                    change * 100.0
                )
            } else {
                "fewer than six periods simulated so far".to_owned()
            },
        ),
        SineSteady::Unstable => (
            "unstable".into(),
            "the run diverged: no steady state".to_owned(),
        ),
    };
    Line::new("Steady state", value, explain)
}
