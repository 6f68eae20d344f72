//! The analysis shown beside the run: the linear element, the Hurwitz margin, the fate of
//! the run (or, for a run that follows a command, what the command is expected to do:
//! [`Expected`]), and the limit cycle (second order) or the critical values (third order).
//!
//! Always computed with the exact method (to 1e-6 relative), whatever integrator the run
//! uses: they are properties of the model, and the exact method is fast enough to redo at
//! every slider move (about 1.5 ms for the third-order critical values).

use std::fmt::Write as _;

use super::settings::Settings;
use hydroservo_sim::analysis::forced::{self, Fundamental, Hunting};
use hydroservo_sim::analysis::{self, Fate};
use hydroservo_sim::describing::{self, ForcedSolution};
use hydroservo_sim::{Command, Method, Order, Plant, SimError};

/// What the fate readout says when there is no backlash.
pub const NO_BACKLASH: &str = "no backlash: the loop is linear";

/// Relative tolerance of the critical x0 shown.
pub const CRITICAL_TOL: f64 = 1e-6;

/// What the readouts say for one set of settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Readouts {
    /// The linear element run.
    pub plant: Plant,
    /// 2ζ − K·T (third order): the loop without backlash is stable when positive.
    pub hurwitz_margin: Option<f64>,
    /// The air volume ratio v* (fraction) where the margin vanishes for the physical data.
    pub hurwitz_boundary: Option<f64>,
    /// The fate of the run from x0 (exact method), or why it cannot be classified;
    /// `None` without backlash (the loop is linear) or with a command.
    pub fate: Option<Result<Fate, SimError>>,
    /// The second-order limit cycle (exact method), when h > 0 and it exists.
    pub cycle: Option<analysis::LimitCycle>,
    /// The third-order critical values (exact method, to [`CRITICAL_TOL`]), when h > 0.
    pub critical: Option<analysis::CriticalReport>,
    /// What the loop is expected to do under its command, when it follows one (then
    /// there is no fate: the run is not a release).
    pub expected: Option<Expected>,
    /// The lines to show, each a value and a one-line explanation.
    pub lines: Vec<Line>,
}

/// One readout.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// What it is, with its unit.
    pub label: String,
    /// The value, formatted.
    pub value: String,
    /// One line of explanation.
    pub explain: String,
}

impl Line {
    /// A readout: its label (with the unit), value and explanation.
    pub fn new(label: &str, value: String, explain: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            value,
            explain: explain.into(),
        }
    }
}

fn line(label: &str, value: String, explain: impl Into<String>) -> Line {
    Line::new(label, value, explain)
}

impl Readouts {
    /// Computes the readouts; an invalid setting gives the error naming it.
    pub fn compute(settings: &Settings) -> Result<Self, SimError> {
        Self::of_plant(&Self::plant_key(settings))
            .or_else(|_| Self::of_plant(settings))?
            .with_fate(settings)
    }

    /// The settings the readouts other than the fate depend on: `settings` with x0 = 0 and
    /// the integrator and the duration set to the defaults. (They are properties of the
    /// loop, computed with the exact method: a drag of x0 or a change of the integrator
    /// needs only the fate again.) Should these settings be invalid where `settings` are
    /// not, [`Self::of_plant`] of `settings` themselves gives the same readouts.
    pub fn plant_key(settings: &Settings) -> Settings {
        let d = Settings::default();
        Settings {
            x0: 0.0,
            integrator: d.integrator,
            dt: d.dt,
            rk4_backlash: d.rk4_backlash,
            duration: d.duration,
            command: d.command,
            ..*settings
        }
    }

    /// Every readout but the fate (`fate` is `None`, and so is its line): what depends
    /// only on [`Self::plant_key`] of the settings.
    pub fn of_plant(settings: &Settings) -> Result<Self, SimError> {
        let scenario = settings.validated().and_then(|s| s.scenario())?;
        let plant = scenario.plant;
        let h = settings.h;
        let mut lines = Vec::new();
        let mut cycle = None;
        let mut critical = None;
        let hurwitz_boundary = if settings.manual_plant {
            None
        } else {
            settings.physical.hurwitz_boundary().ok().flatten()
        };
        let hurwitz_margin = (plant.order == Order::Third).then(|| plant.hurwitz_margin());
        if let Some(m) = hurwitz_margin {
            let verdict = if m > 0.0 { "stable" } else { "unstable" };
            let mut explain = format!("2ζ − K·T: without backlash the loop is {verdict} (Hurwitz)");
            if let Some(vs) = hurwitz_boundary {
                write!(explain, "; the boundary is v* = {:.4} %", vs * 100.0).ok();
            }
            lines.push(line("Hurwitz margin", format!("{m:+.5}"), explain));
        }
        if h > 0.0 {
            match plant.order {
                Order::Second => {
                    let r = analysis::limit_cycle(&plant, h, Method::Exact)?;
                    lines.extend(cycle_lines(&r, h, plant.time_constant));
                    cycle = r.cycle;
                }
                Order::Third => {
                    let r = analysis::critical(
                        &plant,
                        h,
                        settings.initial_backlash(),
                        Method::Exact,
                        CRITICAL_TOL,
                    )?;
                    lines.extend(critical_lines(&r, h, settings.start.rule()));
                    critical = Some(r);
                }
            }
        }
        Ok(Self {
            plant,
            hurwitz_margin,
            hurwitz_boundary,
            fate: None,
            cycle,
            critical,
            expected: None,
            lines,
        })
    }

    /// These readouts (of [`Self::plant_key`] of `settings`) with the fate of the run
    /// from `settings`' own x0 (the exact method), its line after the Hurwitz margin's.
    /// An invalid setting gives the error naming it.
    pub fn with_fate(mut self, settings: &Settings) -> Result<Self, SimError> {
        let scenario = settings.validated().and_then(|s| s.scenario())?;
        let at = usize::from(self.hurwitz_margin.is_some());
        // The fate is of a release; a run that follows a command has its own readouts.
        if let Some(expected) = Expected::of(settings)? {
            let lines = expected.lines(settings);
            self.lines.splice(at..at, lines);
            self.expected = Some(expected);
            return Ok(self);
        }
        let fate = (settings.h > 0.0).then(|| analysis::classify(&scenario, Method::Exact));
        self.lines.insert(at, fate_line(fate.as_ref()));
        self.fate = fate;
        Ok(self)
    }
}

/// What the run from x0 does, in a word and a line.
fn fate_line(fate: Option<&Result<Fate, SimError>>) -> Line {
    let (value, explain) = match fate {
        Some(Ok(Fate::Converged)) => ("decays", "the motion dies out inside the play ±h".into()),
        Some(Ok(Fate::Diverged)) => (
            "grows",
            "|x| runs past 1000·max(h, |x0|): unstable from this x0".into(),
        ),
        Some(Ok(Fate::Undecided)) => (
            "sustained",
            "neither decays nor runs away: an oscillation persists".into(),
        ),
        Some(Err(e)) => ("–", e.to_string()),
        None => ("–", NO_BACKLASH.to_owned()),
    };
    line("Run from x0", value.into(), explain)
}

/// The second-order limit cycle's amplitude and period, or why there is none.
fn cycle_lines(r: &analysis::LimitCycleReport, h: f64, t: f64) -> Vec<Line> {
    match r.cycle {
        Some(c) => vec![
            line(
                "Limit-cycle amplitude (µm)",
                format!("{:.3}", c.amplitude * 1e6),
                format!(
                    "|x| at the reversals, A/h = {:.4}; every motion tends to it",
                    c.amplitude / h
                ),
            ),
            line(
                "Limit-cycle period (ms)",
                format!("{:.4}", c.period * 1e3),
                format!("P/T = {:.4}", c.period / t),
            ),
        ],
        None => vec![line("Limit cycle", "none".into(), r.reason.clone())],
    }
}

/// The third-order critical x0 (of the family of starts `family`, the run's own) and the
/// critical amplitude A*.
fn critical_lines(r: &analysis::CriticalReport, h: f64, family: &str) -> Vec<Line> {
    let mut lines = vec![match r.x0_critical {
        Some(x0c) => line(
            "Critical x0 (µm)",
            format!("{:.3}", x0c * 1e6),
            format!(
                "x0_c/h = {:.4} (starts with {family}): runs from x0 above it grow, below it decay",
                x0c / h
            ),
        ),
        None => line("Critical x0", "none".into(), r.reason.clone()),
    }];
    if let Some(o) = r.orbit {
        lines.push(line(
            "Critical amplitude A* (µm)",
            format!("{:.3}", o.amplitude * 1e6),
            format!(
                "A*/h = {:.4}, period {:.3} ms: the unstable cycle between decay and growth",
                o.amplitude / h,
                o.period * 1e3
            ),
        ));
    }
    lines
}

/// What the loop is expected to do under its command (exact method, or the harmonic
/// balance for a sine): a property of the settings.
#[derive(Debug, Clone, PartialEq)]
pub enum Expected {
    /// A step of `amplitude` (m).
    Step {
        /// A (m).
        amplitude: f64,
        /// Whether the loop comes to rest, or why that could not be found.
        hunting: Result<Hunting, SimError>,
    },
    /// A ramp.
    Ramp {
        /// R (m/s).
        rate: f64,
        /// R/K − h·sign R (m): what x_a − x comes to once the loop follows.
        following_error: f64,
        /// R/K (m): the loop's own part of it.
        velocity_error: f64,
    },
    /// A sine.
    Sine {
        /// A (m).
        amplitude: f64,
        /// f (Hz).
        frequency: f64,
        /// The loop without play, G/(1 + G).
        linear: Fundamental,
        /// The describing function's solutions, smallest first (several: the jump).
        df: Vec<ForcedSolution>,
    },
}

impl Expected {
    /// What `settings`' loop is expected to do under their command; `None` without one.
    pub fn of(settings: &Settings) -> Result<Option<Self>, SimError> {
        let scenario = settings.validated().and_then(|s| s.scenario())?;
        Ok(match scenario.command {
            Command::None => None,
            Command::Step { amplitude } => Some(Self::Step {
                amplitude,
                hunting: forced::hunting(&scenario),
            }),
            Command::Ramp { rate } => {
                let velocity_error = rate / scenario.plant.gain;
                Some(Self::Ramp {
                    rate,
                    following_error: velocity_error - settings.h * rate.signum(),
                    velocity_error,
                })
            }
            Command::Sine {
                amplitude,
                frequency,
            } => {
                let a = amplitude.abs();
                let linear = describing::forced(&scenario.plant, 0.0, a, frequency)?
                    .first()
                    .map(|s| Fundamental {
                        gain: s.gain,
                        phase: s.phase,
                    })
                    .ok_or_else(|| SimError::Invalid("the linear loop has no response".into()))?;
                Some(Self::Sine {
                    amplitude,
                    frequency,
                    linear,
                    df: describing::forced(&scenario.plant, settings.h, a, frequency)?,
                })
            }
        })
    }

    /// The readout lines.
    pub fn lines(&self, settings: &Settings) -> Vec<Line> {
        let h = settings.h;
        match self {
            Self::Step { amplitude, hunting } => vec![
                Line::new(
                    "Step A (µm)",
                    format!("{:.3}", amplitude * 1e6),
                    "x_a jumps from 0 to A at t = 0",
                ),
                Line::new(
                    "Dead band (µm)",
                    format!(
                        "{:.3} … {:.3}",
                        (amplitude - h) * 1e6,
                        (amplitude + h) * 1e6
                    ),
                    "A ± h: at rest no error drives the piston, so x_k = A and x may rest \
                     anywhere within the play of it",
                ),
                hunting_line(hunting, h, settings),
            ],
            Self::Ramp {
                rate,
                following_error,
                velocity_error,
            } => vec![
                Line::new(
                    "Ramp rate (mm/s)",
                    format!("{:.4}", rate * 1e3),
                    "x_a = R·t",
                ),
                Line::new(
                    "Expected following error (µm)",
                    format!("{:+.3}", following_error * 1e6),
                    format!(
                        "x_a − x once the loop follows: the velocity error R/K = {:+.3} µm \
                         less the play's lag h·sign R = {:.3} µm (x_k = x − h·sign R)",
                        velocity_error * 1e6,
                        h * 1e6
                    ),
                ),
            ],
            Self::Sine {
                amplitude,
                frequency,
                linear,
                df,
            } => {
                let mut lines = vec![
                    Line::new(
                        "Sine (µm, Hz)",
                        format!("{:.3} at {:.4}", amplitude * 1e6, frequency),
                        "x_a = A·sin(2πf·t)",
                    ),
                    Line::new(
                        "Linear loop (h = 0)",
                        gain_phase(linear),
                        "the closed loop G/(1 + G) without play: x's amplitude over A, and \
                         its phase",
                    ),
                ];
                if h > 0.0 {
                    lines.push(df_line(df));
                }
                lines
            }
        }
    }
}

/// Gain and phase, as a readout writes them: "×1.2345, −12.3°".
pub fn gain_phase(f: &Fundamental) -> String {
    format!("×{:.4}, {:+.1}°", f.gain, f.phase.to_degrees())
}

/// Whether the step's loop comes to rest.
fn hunting_line(hunting: &Result<Hunting, SimError>, h: f64, settings: &Settings) -> Line {
    let threshold = "the second-order loop hunts above K·T = 3.0448";
    match hunting {
        Ok(Hunting::Settles) => Line::new(
            "Hunting",
            "settles".into(),
            match settings.order {
                Order::Second => format!("no limit cycle about A: {threshold}"),
                Order::Third => {
                    "the release from x0 − A dies out: x comes to rest in the dead band".into()
                }
            },
        ),
        Ok(Hunting::Cycles { amplitude }) => Line::new(
            "Hunting (µm)",
            format!("± {:.3}", amplitude * 1e6),
            format!(
                "a limit cycle about A of amplitude {:.3}·h: {threshold}",
                amplitude / h
            ),
        ),
        Ok(Hunting::Grows) => Line::new(
            "Hunting",
            "grows".into(),
            "the oscillation about A grows: the release from x0 − A is beyond the critical \
             displacement",
        ),
        Ok(Hunting::Sustained) => Line::new(
            "Hunting",
            "sustained".into(),
            "the oscillation about A neither dies out nor runs away",
        ),
        Err(e) => Line::new("Hunting", "–".into(), e.to_string()),
    }
}

/// The describing function's prediction: one solution, or the jump's several.
fn df_line(df: &[ForcedSolution]) -> Line {
    match df {
        [] => Line::new(
            "Describing function",
            "no solution".into(),
            "the harmonic balance X·|1 + G·N(X/h)| = |G|·A has no root",
        ),
        [one] => Line::new(
            "Describing function",
            gain_phase(&Fundamental {
                gain: one.gain,
                phase: one.phase,
            }),
            "the harmonic balance X·|1 + G·N(X/h)| = |G|·A: x's fundamental predicted",
        ),
        several => Line::new(
            "Describing function",
            several
                .iter()
                .map(|s| format!("×{:.3}{}", s.gain, if s.stable { "" } else { " (unseen)" }))
                .collect::<Vec<_>>()
                .join(" | "),
            format!(
                "{} solutions: the jump. Which response the loop takes depends on where it \
                 starts; the one marked unseen lies between them and repels",
                several.len()
            ),
        ),
    }
}
