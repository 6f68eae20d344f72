//! Runs that follow a command, read as an engineer reads them: a step's settling into its
//! dead band and whether the loop hunts about the set point, a ramp's following error and
//! whether the motion sticks and slips, a sine's periodic steady state (the gain and
//! phase of its fundamental) or why it has none.
//!
//! A step of A is the release from x0 − A seen from A (the loop is the same under a shift
//! of x, x_k and x_a together), so whether it hunts is the release's fate: a limit cycle
//! (second order above K·T = 3.0448) hunts about A, a third-order loop from beyond its
//! critical displacement grows, the rest settles. At rest no error drives the piston, so
//! the backlash output equals A and x may sit anywhere within the play of it: the dead
//! band is A ± h. The loop gets there slowly: while x crosses the gap x_k stands still
//! and the error A − x_k moves x at K·(A − x_k); each crossing leaves a smaller error
//! and the next crossing is slower, so x_k reaches A only in the limit.
//!
//! A ramp of rate R is followed, once engaged, with x_k = x − h·sign R and the loop's
//! velocity error R/K: x_a − x = R/K − h·sign R.
//!
//! A sine's steady state is decided from the run: the last period is compared with the
//! one before (and with two and three before, for a sub-harmonic), up to a shift of the
//! whole period; when the largest difference, and what a dying transient has still to
//! go, are within a tolerance of the motion's size the run is periodic, and its
//! fundamental is the Fourier coefficient over that period. The shift is set aside
//! because a response smaller than the play never settles in its mean: x_k stands still,
//! x drifts at K·(mean x_a − x_k) until it touches the play's edge and nudges x_k, ever
//! more slowly, and that creep moves no harmonic.

use serde::{Deserialize, Serialize};

use super::{Fate, classify, limit_cycle};
use crate::{
    Command, Event, EventKind, Method, Order, Sample, Scenario, SimError, SimOptions, StopReason,
    Trajectory, simulate,
};

/// Whether a step's loop comes to rest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Hunting {
    /// It settles in the dead band.
    Settles,
    /// It hunts on a limit cycle about the set point, of this amplitude (m).
    Cycles {
        /// |x − A| at the cycle's reversals (m).
        amplitude: f64,
    },
    /// The oscillation about the set point grows.
    Grows,
    /// A third-order oscillation about the set point that neither dies out nor runs
    /// away within the classification's horizon.
    Sustained,
}

/// A step response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepResponse {
    /// The set point A (m).
    pub set_point: f64,
    /// The dead band's half-width h (m): x comes to rest within A ± h.
    pub band: f64,
    /// When x entered A ± h for good in the run (s): `None` where the loop hunts or
    /// grows, or the run ends outside the band.
    pub settling_time: Option<f64>,
    /// How far x went beyond A, away from where it started (m, ≥ 0).
    pub overshoot: f64,
    /// Whether the loop comes to rest.
    pub hunting: Hunting,
    /// A − x_k at the run's end (m). Where the loop settles, x_k reaches A only by
    /// crossings of the gap: the error K·(A − x_k) moves x through it at `creep`, and
    /// each crossing leaves a smaller error and a slower next crossing.
    pub residual_error: f64,
    /// K·|A − x_k| at the run's end (m/s): how fast x creeps while in the gap.
    pub creep: f64,
}

/// Whether a step on `scenario`'s loop comes to rest: the fate of the release it is
/// (exact method). A property of the settings; [`step_report`] reads the run.
pub fn hunting(scenario: &Scenario) -> Result<Hunting, SimError> {
    let Command::Step { amplitude } = scenario.command else {
        return Err(SimError::Invalid(
            "hunting is the question of a step command".into(),
        ));
    };
    let h = scenario.backlash;
    Ok(if h == 0.0 {
        // No play: the linear loop settles on A or grows.
        match scenario.plant.order {
            Order::Second => Hunting::Settles,
            Order::Third if scenario.plant.hurwitz_margin() > 0.0 => Hunting::Settles,
            Order::Third => Hunting::Grows,
        }
    } else {
        match scenario.plant.order {
            Order::Second => match limit_cycle(&scenario.plant, h, Method::Exact)?.cycle {
                Some(c) => Hunting::Cycles {
                    amplitude: c.amplitude,
                },
                None => Hunting::Settles,
            },
            Order::Third => {
                let release = Scenario {
                    x0: scenario.x0 - amplitude,
                    initial_backlash: crate::InitialBacklash::Output(
                        scenario.initial_output() - amplitude,
                    ),
                    command: Command::None,
                    ..*scenario
                };
                match classify(&release, Method::Exact)? {
                    Fate::Converged => Hunting::Settles,
                    Fate::Diverged => Hunting::Grows,
                    Fate::Undecided => Hunting::Sustained,
                }
            }
        }
    })
}

/// The step response of a run's `samples` (of `scenario`, a step command; `completed`:
/// the run reached its duration): the dead band, settling and overshoot read off the
/// samples, `hunting` as [`hunting`] found it.
pub fn step_report(
    scenario: &Scenario,
    hunting: Hunting,
    samples: &[Sample],
    completed: bool,
) -> Result<StepResponse, SimError> {
    let Command::Step { amplitude } = scenario.command else {
        return Err(SimError::Invalid(
            "a step report needs a step command".into(),
        ));
    };
    let h = scenario.backlash;
    let start = scenario.x0;
    let away = (amplitude - start).signum();
    let overshoot = samples
        .iter()
        .map(|s| away * (s.x - amplitude))
        .fold(0.0, f64::max);
    // The last sample outside the band; settled from the next one on.
    let tol = 1e-9 * h.max(amplitude.abs());
    // A loop that hunts or grows leaves the band again whenever the run ends.
    let settling_time = match samples
        .iter()
        .rposition(|s| (s.x - amplitude).abs() > h + tol)
    {
        _ if hunting != Hunting::Settles || samples.is_empty() => None,
        None => Some(0.0),
        Some(i) if i + 1 < samples.len() && completed => Some(samples[i + 1].t),
        Some(_) => None,
    };
    let residual_error = samples.last().map_or(amplitude, |l| amplitude - l.xk);
    Ok(StepResponse {
        set_point: amplitude,
        band: h,
        settling_time,
        overshoot,
        hunting,
        residual_error,
        creep: scenario.plant.gain * residual_error.abs(),
    })
}

/// A ramp response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RampResponse {
    /// The rate R (m/s).
    pub rate: f64,
    /// The steady following error x_a − x of the engaged loop, R/K − h·sign R (m).
    pub expected_error: f64,
    /// The mean x_a − x over the last quarter of the run (m).
    pub error: f64,
    /// The loop's own part of it, R/K (m).
    pub velocity_error: f64,
    /// Reversals of x in the second half of the run: the motion stops and restarts
    /// (sticks and slips) while following the ramp.
    pub reversals: usize,
}

/// The ramp response of a run's `samples` and `events` (of `scenario`, a ramp command).
pub fn ramp_report(
    scenario: &Scenario,
    samples: &[Sample],
    events: &[Event],
) -> Result<RampResponse, SimError> {
    let Command::Ramp { rate } = scenario.command else {
        return Err(SimError::Invalid(
            "a ramp report needs a ramp command".into(),
        ));
    };
    let velocity_error = rate / scenario.plant.gain;
    let expected_error = velocity_error - scenario.backlash * rate.signum();
    let tail = &samples[samples.len() * 3 / 4..];
    let error = if tail.is_empty() {
        f64::NAN
    } else {
        tail.iter().map(|s| s.xa - s.x).sum::<f64>() / tail.len() as f64
    };
    let half = samples.last().map_or(0.0, |s| s.t) / 2.0;
    let reversals = events
        .iter()
        .filter(|e| {
            e.t > half && matches!(e.kind, EventKind::Reversal { .. } | EventKind::GapReversal)
        })
        .count();
    Ok(RampResponse {
        rate,
        expected_error,
        error,
        velocity_error,
        reversals,
    })
}

/// The fundamental of a periodic response: x ≈ gain·A·sin(2πft + phase) + …
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fundamental {
    /// Its amplitude over the command's (x/x_a).
    pub gain: f64,
    /// Its phase against the command (rad; negative: x lags), wrapped into (−300°, 60°]
    /// as [`crate::describing::wrap_phase`] does.
    pub phase: f64,
}

/// What a sine's run came to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SineSteady {
    /// Periodic with the command's period, its fundamental.
    Periodic(Fundamental),
    /// Periodic with a multiple of the command's period (a sub-harmonic): its fundamental
    /// at the command's frequency, and the multiple.
    Subharmonic {
        /// The response's fundamental at the command's frequency, over its whole period.
        fundamental: Fundamental,
        /// The response's period over the command's.
        multiple: usize,
    },
    /// Not periodic within the run (still settling, or not periodic at all).
    NotSettled {
        /// The largest difference between the last period and the one before, over the
        /// motion's size.
        change: f64,
    },
    /// The run diverged.
    Unstable,
}

/// x at `t` between the samples around it (linear), or `None` outside the run.
fn x_at(samples: &[Sample], t: f64) -> Option<f64> {
    let i = samples.partition_point(|s| s.t <= t);
    let (a, b) = (samples.get(i.checked_sub(1)?)?, samples.get(i)?);
    let f = (t - a.t) / (b.t - a.t);
    Some(a.x + f * (b.x - a.x))
}

/// The sine steady state of a run's `samples` (taken every `sample_interval`, s; `diverged`:
/// the run stopped unstable), whose command is a sine of `amplitude` (m) and `frequency`
/// (Hz).
///
/// A transient that dies out by a factor ρ a period leaves, after a last difference c
/// between consecutive periods, c·ρ/(1 − ρ) still to go; ρ is measured from the same
/// difference four periods earlier. The run is periodic when what is left is at most
/// `tol` of the motion's size. A transient whose own period is a multiple of the
/// command's differs little from one such period to the next yet is not periodic with
/// it; the estimate sees it die out and keeps it "not settled". A sub-harmonic (two or
/// three of the command's periods) is a response that keeps its period-to-period
/// difference (ρ ≈ 1) and repeats every two or three periods to `tol`. The fundamental
/// is the Fourier coefficient at the command's frequency over the response's last period
/// (one of the command's, or m of them for a sub-harmonic: over one of its periods the
/// coefficient would depend on which ends the run; trapezoids over the samples). Needs
/// six periods in the run (seven and eight for the sub-harmonics).
pub fn sine_steady(
    samples: &[Sample],
    sample_interval: f64,
    diverged: bool,
    amplitude: f64,
    frequency: f64,
    tol: f64,
) -> SineSteady {
    if diverged {
        return SineSteady::Unstable;
    }
    let s = samples;
    let period = 1.0 / frequency;
    let Some(t_end) = s.last().map(|l| l.t) else {
        return SineSteady::NotSettled { change: f64::NAN };
    };
    // The samples of the period that ends `back` periods before the run's end.
    let window_at = |back: f64| -> Vec<&Sample> {
        let end = t_end - back * period;
        // Half an interval of slack so that the sample at the window's start is in.
        let slack = 0.5 * sample_interval.min(period / 8.0);
        s.iter()
            .filter(|p| p.t >= end - period - slack && p.t <= end + slack)
            .collect()
    };
    let window = window_at(0.0);
    if t_end < 6.0 * period || window.len() < 4 {
        return SineSteady::NotSettled { change: f64::NAN };
    }
    let mean = window.iter().map(|p| p.x).sum::<f64>() / window.len() as f64;
    let size = window
        .iter()
        .map(|p| (p.x - mean).abs())
        .fold(0.0, f64::max)
        .max(1e-15);
    // The largest difference between the period ending `back` periods before the end
    // and the one `n` periods before it, over the motion's size, the whole period's shift
    // set aside: in the play x_k stands still and the mean of x creeps, which moves no
    // harmonic.
    let change = |n: f64, back: f64| {
        let d: Vec<f64> = window_at(back)
            .iter()
            .filter_map(|p| x_at(s, p.t - n * period).map(|y| p.x - y))
            .collect();
        if d.is_empty() {
            return f64::INFINITY;
        }
        let shift = d.iter().sum::<f64>() / d.len() as f64;
        d.iter().map(|d| (d - shift).abs()).fold(0.0, f64::max) / size
    };
    // The difference still to come, from the last one and the one four periods before.
    let left = |n: f64| {
        let (now, then) = (change(n, 0.0), change(n, 4.0));
        if now <= 1e-3 * tol {
            return (now, 0.0);
        }
        let rho = (now / then).powf(0.25);
        let left = if rho < 1.0 {
            now * rho / (1.0 - rho)
        } else {
            f64::INFINITY
        };
        (now, left)
    };
    let fundamental = |m: f64| fundamental_of(s, sample_interval, amplitude, frequency, m);
    let (once, left_once) = left(1.0);
    if once <= tol && left_once <= tol {
        return SineSteady::Periodic(fundamental(1.0));
    }
    // A sub-harmonic of m periods keeps its period-to-period difference from one m
    // periods to the next (compared 2·m periods back, the same place in its cycle), and
    // repeats itself every m periods.
    if once > 100.0 * tol {
        for multiple in [2, 3] {
            let m = multiple as f64;
            if t_end < (2.0 * m + 2.0).max(m + 5.0) * period {
                continue;
            }
            let kept = (once - change(1.0, 2.0 * m)).abs() <= 0.01 * once;
            let (now, left_m) = left(m);
            if kept && now <= tol && left_m <= tol {
                return SineSteady::Subharmonic {
                    fundamental: fundamental(m),
                    multiple,
                };
            }
        }
    }
    SineSteady::NotSettled { change: once }
}

/// The fundamental at `frequency` (Hz) of the last `m` periods of `s` (taken every
/// `sample_interval`, s), over the command's `amplitude` (m): over the response's whole
/// period, `m` of the command's (over one of a sub-harmonic's periods the coefficient
/// would depend on which one ends the run). The mean's creep (the shift the steady-state
/// test sets aside) is taken out first as a straight line through the window: left in, a
/// drift of c of the motion a period would add about c/π of it to the sine coefficient.
fn fundamental_of(
    s: &[Sample],
    sample_interval: f64,
    amplitude: f64,
    frequency: f64,
    m: f64,
) -> Fundamental {
    let period = 1.0 / frequency;
    let t_end = s.last().map_or(0.0, |l| l.t);
    let slack = 0.5 * sample_interval.min(period / 8.0);
    let window: Vec<&Sample> = s
        .iter()
        .filter(|p| p.t >= t_end - m * period - slack)
        .collect();
    let back: Vec<f64> = window
        .iter()
        .filter_map(|p| x_at(s, p.t - m * period).map(|y| p.x - y))
        .collect();
    let slope = if back.is_empty() {
        0.0
    } else {
        back.iter().sum::<f64>() / back.len() as f64 / (m * period)
    };
    // The caller has checked that the window holds samples (at least four).
    let t0 = window.first().map_or(t_end, |p| p.t);
    let mid = 0.5 * (t0 + t_end);
    let w = std::f64::consts::TAU * frequency;
    let (mut sn, mut cs) = (0.0, 0.0);
    for pair in window.windows(2) {
        let dt = pair[1].t - pair[0].t;
        for p in pair {
            let x = p.x - slope * (p.t - mid);
            sn += 0.5 * dt * x * (w * p.t).sin();
            cs += 0.5 * dt * x * (w * p.t).cos();
        }
    }
    let span = t_end - t0;
    let (b, a) = (2.0 * sn / span, 2.0 * cs / span);
    Fundamental {
        gain: b.hypot(a) / amplitude.abs(),
        phase: crate::describing::wrap_phase(
            a.atan2(b)
                + if amplitude < 0.0 {
                    std::f64::consts::PI
                } else {
                    0.0
                },
        ),
    }
}

/// A point of the closed loop's frequency response, computed by simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResponsePoint {
    /// The command's frequency (Hz).
    pub frequency: f64,
    /// What the run from rest came to.
    pub steady: SineSteady,
    /// Periods simulated.
    pub periods: usize,
}

/// Samples a period in [`frequency_response`]'s runs: the period is a whole number of
/// sample intervals, so that the steady-state test compares samples with samples.
pub const SAMPLES_PER_PERIOD: usize = 64;

/// The relative change of a period that counts as a periodic steady state.
pub const STEADY_TOL: f64 = 1e-6;

/// The most periods [`frequency_response`] simulates before it says "not settled".
pub const MAX_PERIODS: usize = 600;

/// The steady response of `scenario`'s loop to a sine of `amplitude` (m) at `frequency`
/// (Hz), from rest at x0: simulated 10 periods at a time until the last period repeats the
/// one before to [`STEADY_TOL`] ([`sine_steady`]), at most [`MAX_PERIODS`].
pub fn frequency_response(
    scenario: &Scenario,
    amplitude: f64,
    frequency: f64,
    method: Method,
) -> Result<ResponsePoint, SimError> {
    let command = Command::Sine {
        amplitude,
        frequency,
    }
    .validated()?;
    let scenario = scenario.with_command(command).validated()?;
    let period = 1.0 / frequency;
    let options = SimOptions {
        duration: MAX_PERIODS as f64 * period,
        sample_interval: period / SAMPLES_PER_PERIOD as f64,
        method,
        max_samples: MAX_PERIODS * SAMPLES_PER_PERIOD + 8,
        ..SimOptions::default()
    };
    let mut sim = crate::simulate::Simulation::new(scenario, &options)?;
    let mut samples = Vec::with_capacity(40 * SAMPLES_PER_PERIOD);
    let mut periods = 0;
    loop {
        periods = (periods + 10).min(MAX_PERIODS);
        let stop = sim.advance_to(
            periods as f64 * period,
            &mut |s| samples.push(s),
            &mut |_| {},
        );
        // Keep the last nine periods: what the test compares.
        let keep = 9 * SAMPLES_PER_PERIOD + 1;
        if samples.len() > 2 * keep {
            samples.drain(..samples.len() - keep);
        }
        let diverged = matches!(stop, Some(StopReason::Diverged { .. }));
        let steady = sine_steady(
            &samples,
            options.sample_interval,
            diverged,
            amplitude,
            frequency,
            STEADY_TOL,
        );
        let done = !matches!(steady, SineSteady::NotSettled { .. }) || periods >= MAX_PERIODS;
        if done {
            return Ok(ResponsePoint {
                frequency,
                steady,
                periods,
            });
        }
    }
}

/// [`frequency_response`]'s run as one trajectory (for a plot of the settled response).
pub fn settled_run(
    scenario: &Scenario,
    amplitude: f64,
    frequency: f64,
    periods: usize,
) -> Result<Trajectory, SimError> {
    let period = 1.0 / frequency;
    simulate(
        &scenario.with_command(Command::Sine {
            amplitude,
            frequency,
        }),
        &SimOptions {
            duration: periods as f64 * period,
            sample_interval: period / SAMPLES_PER_PERIOD as f64,
            max_samples: periods * SAMPLES_PER_PERIOD + 8,
            ..SimOptions::default()
        },
    )
}

/// One frequency of a Bode diagram: the simulated response beside the linear loop's
/// (h = 0) and every describing-function solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodeRow {
    /// The command's frequency (Hz).
    pub frequency: f64,
    /// The command's amplitude (m).
    pub amplitude: f64,
    /// The run from the scenario's initial state, to a periodic steady state or not.
    pub simulated: ResponsePoint,
    /// The closed loop without play, G/(1 + G).
    pub linear: Fundamental,
    /// The harmonic balance's solutions, smallest response first (several: the jump).
    pub df: Vec<crate::describing::ForcedSolution>,
}

impl BodeRow {
    /// The simulated fundamental, periodic or sub-harmonic; `None` when the run did not
    /// settle or diverged.
    pub fn fundamental(&self) -> Option<Fundamental> {
        match self.simulated.steady {
            SineSteady::Periodic(f) | SineSteady::Subharmonic { fundamental: f, .. } => Some(f),
            SineSteady::NotSettled { .. } | SineSteady::Unstable => None,
        }
    }
}

/// The Bode row of `scenario`'s loop at `frequency` (Hz) for a command of `amplitude` (m).
pub fn bode_row(
    scenario: &Scenario,
    amplitude: f64,
    frequency: f64,
    method: Method,
) -> Result<BodeRow, SimError> {
    use crate::describing::forced;
    let simulated = frequency_response(scenario, amplitude.abs(), frequency, method)?;
    let linear = forced(&scenario.plant, 0.0, amplitude.abs(), frequency)?
        .first()
        .map(|s| Fundamental {
            gain: s.gain,
            phase: s.phase,
        })
        .ok_or_else(|| SimError::Invalid("the linear loop has no response".into()))?;
    let df = forced(
        &scenario.plant,
        scenario.backlash,
        amplitude.abs(),
        frequency,
    )?;
    Ok(BodeRow {
        frequency,
        amplitude: amplitude.abs(),
        simulated,
        linear,
        df,
    })
}

/// `points` frequencies (Hz) spaced evenly in log from `from` to `to`, both included.
pub fn log_frequencies(from: f64, to: f64, points: usize) -> Result<Vec<f64>, SimError> {
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from) {
        return Err(SimError::Invalid(format!(
            "the frequencies must satisfy 0 < from < to (got {from} Hz to {to} Hz)"
        )));
    }
    if !(2..=10_000).contains(&points) {
        return Err(SimError::Invalid(format!(
            "the number of frequencies must be between 2 and 10000 (got {points})"
        )));
    }
    let step = (to / from).ln() / (points - 1) as f64;
    Ok((0..points)
        .map(|i| {
            if i + 1 == points {
                to
            } else {
                from * (step * i as f64).exp()
            }
        })
        .collect())
}
