//! The answer key: the model's answer to a question of a scene for the scenario shown
//! ([`truth`]), and a student's answer held against it ([`judge`]).
//!
//! The answers are never written in the lessons: each is computed from the model for the
//! scenario the student is looking at (the readouts' fate, limit cycle and critical
//! values), so that a lesson stays right for any scenario it is given.

use crate::session::readouts::{Expected, Readouts};
use crate::session::scene::{Ask, Cause, Finding, Overlay, Quantity};
use crate::session::settings::{Integrator, Settings};
use hydroservo_sim::analysis::{self, Fate};
use hydroservo_sim::paper::table4;
use hydroservo_sim::{Order, Rk4Backlash, SimError};

/// The three fates a run can have, as a student names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The motion dies out inside the play.
    DiesOut,
    /// The motion settles on a sustained oscillation (a limit cycle).
    Cycle,
    /// The motion grows without bound.
    Grows,
}

impl Outcome {
    /// All three, in the order offered.
    pub const ALL: [Self; 3] = [Self::DiesOut, Self::Cycle, Self::Grows];

    /// The words for it.
    pub fn label(self) -> &'static str {
        match self {
            Self::DiesOut => "dies out",
            Self::Cycle => "settles on a cycle",
            Self::Grows => "grows",
        }
    }
}

/// An answer to a question: what a student committed to, or the model's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Answer {
    /// The run's fate.
    Fate(Outcome),
    /// A number, in the question's unit.
    Number(f64),
    /// Where the boundary between decay and growth is: an x0 (m).
    Boundary(f64),
    /// What causes a finding.
    Cause(Cause),
}

/// The model's answer to a question, with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// The answer.
    pub value: Answer,
    /// One line on why.
    pub why: String,
}

/// A student's answer held against the model's.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// What the student answered.
    pub answer: Answer,
    /// The model's answer.
    pub truth: Truth,
    /// Right (a number or a boundary within [`NUMBER_TOLERANCE`] of the answer).
    pub right: bool,
    /// "You said …; the model: …".
    pub line: String,
}

/// Why a question has no answer for a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unanswerable {
    /// The scenario has no such thing to measure ("limit cycle", "critical x0",
    /// "critical amplitude").
    #[error("this scenario has no {0}")]
    NoSuch(&'static str),
    /// Without the play the loop is linear: there is no fate of the play to predict.
    #[error("with no play (h = 0) the loop is linear")]
    Linear,
    /// The model could not compute the answer (invalid settings, a run that failed).
    #[error("{0}")]
    Sim(#[from] SimError),
}

/// How close (relative) a number or a boundary must be to count as right.
pub const NUMBER_TOLERANCE: f64 = 0.1;

/// A length in µm and in units of h, as the lessons write it.
fn length(x: f64, h: f64) -> String {
    format!("{:.1} µm ({:.2}·h)", x * 1e6, x / h)
}

/// The model's answer to `ask` for `settings` (whose readouts are `r`), or why there is
/// none (a scenario for which the question has no answer: no limit cycle to measure, no
/// critical x0). The fate is the run's with the settings' integrator; where that differs
/// from the exact solution's, the reason says so.
pub fn truth(ask: Ask, settings: &Settings, r: &Readouts) -> Result<Truth, Unanswerable> {
    match ask {
        Ask::Fate => fate_truth(settings, r),
        Ask::Number { quantity } => number_truth(quantity, settings, r),
        Ask::Cause { finding } => cause_truth(finding),
        Ask::Boundary => {
            let x0c = r
                .critical
                .as_ref()
                .and_then(|c| c.x0_critical)
                .ok_or(Unanswerable::NoSuch("critical x0"))?;
            Ok(Truth {
                value: Answer::Boundary(x0c),
                why: format!(
                    "the critical x0 is {}: the line x0 = {:.3}·h splits the (h, x0) plane",
                    length(x0c, settings.h),
                    x0c / settings.h
                ),
            })
        }
    }
}

/// The run's fate, with the settings' integrator.
fn fate_truth(settings: &Settings, r: &Readouts) -> Result<Truth, Unanswerable> {
    let exact = r.fate.clone().ok_or(Unanswerable::Linear)??;
    let fate = match settings.integrator {
        Integrator::Exact => exact,
        Integrator::Rk4 => settings
            .scenario()
            .and_then(|s| analysis::classify(&s, settings.method()))?,
    };
    let why = if fate == exact {
        why_fate(settings, r)
    } else {
        format!(
            "RK4 with a {:.0} µs step ({}) makes it {}, where the exact solution {}: the \
             difference is the integrator's, not the loop's",
            settings.dt * 1e6,
            match settings.rk4_backlash {
                Rk4Backlash::Hold => "the feedback held over each step",
                Rk4Backlash::Clamp => "the feedback clamped at each stage",
            },
            outcome(fate).label(),
            outcome(exact).label()
        )
    };
    Ok(Truth {
        value: Answer::Fate(outcome(fate)),
        why,
    })
}

/// Why the exact run has its fate: the limit cycle's threshold (second order), the
/// Hurwitz margin and the critical x0 (third order).
fn why_fate(settings: &Settings, r: &Readouts) -> String {
    let h = settings.h;
    let kt = r.plant.kt();
    match r.plant.order {
        Order::Second => match r.cycle {
            Some(c) => format!(
                "K·T = {kt:.4} is above the threshold 3.0448: every motion tends to the limit \
                 cycle of amplitude {:.3}·h",
                c.amplitude / h
            ),
            None => format!(
                "K·T = {kt:.4} is below the threshold 3.0448: there is no limit cycle, and \
                 every oscillation decays into the play"
            ),
        },
        Order::Third => {
            let margin = r.hurwitz_margin.unwrap_or(0.0);
            match r.critical.as_ref().and_then(|c| c.x0_critical) {
                _ if margin > 0.0 => format!(
                    "2ζ − K·T = {margin:+.4} > 0: without the play the loop is stable, and the \
                     play cannot make it unstable: every x0 decays"
                ),
                Some(x0c) => format!(
                    "x0 = {} is {} the critical x0 = {}: runs from below it die out, from above \
                     it grow",
                    length(settings.x0.abs(), h),
                    if settings.x0.abs() < x0c {
                        "below"
                    } else {
                        "above"
                    },
                    length(x0c, h)
                ),
                None => {
                    format!("2ζ − K·T = {margin:+.4} < 0: without the play the loop is unstable")
                }
            }
        }
    }
}

/// A number the model gives, in the quantity's unit.
fn number_truth(
    quantity: Quantity,
    settings: &Settings,
    r: &Readouts,
) -> Result<Truth, Unanswerable> {
    let h = settings.h;
    let kt = r.plant.kt();
    let cycle = r.cycle.ok_or(Unanswerable::NoSuch("limit cycle"));
    let critical = r.critical.as_ref();
    let (v, why) = match quantity {
        Quantity::CycleAmplitude => {
            let v = cycle?.amplitude / h;
            (
                v,
                format!(
                    "the amplitude is proportional to h: A/h = {v:.3} at K·T = {kt:.4}, whatever h is"
                ),
            )
        }
        Quantity::CyclePeriod => (
            cycle?.period * 1e3,
            format!("the limit cycle's period at K·T = {kt:.4}"),
        ),
        Quantity::CriticalAmplitude => {
            let a = critical
                .and_then(|c| c.orbit)
                .ok_or(Unanswerable::NoSuch("critical amplitude"))?
                .amplitude;
            let v = a / h;
            (
                v,
                format!("A*/h = {v:.3} depends only on the linear element (K, T, ζ), not on h"),
            )
        }
        Quantity::CriticalX0 => {
            let v = critical
                .and_then(|c| c.x0_critical)
                .ok_or(Unanswerable::NoSuch("critical x0"))?
                / h;
            (
                v,
                format!("x0_c/h = {v:.3} depends only on the linear element (K, T, ζ), not on h"),
            )
        }
        Quantity::FollowingError => {
            let Some(Expected::Ramp {
                following_error,
                velocity_error,
                ..
            }) = r.expected
            else {
                return Err(Unanswerable::NoSuch("ramp command"));
            };
            (
                following_error * 1e6,
                format!(
                    "x_a − x = R/K − h·sign R: the velocity error R/K = {:+.3} µm of the loop \
                     without play, less h·sign R = {:+.3} µm (the feedback x_k trails x by the \
                     play, x_k = x − h·sign R)",
                    velocity_error * 1e6,
                    (following_error - velocity_error) * -1e6
                ),
            )
        }
    };
    Ok(Truth {
        value: Answer::Number(v),
        why,
    })
}

/// The cause of a finding: of the causes offered, the one whose model leaves the
/// finding's data closest (the paper's rows, for Table 4), with the figures of each. It
/// does not depend on the scenario shown.
fn cause_truth(finding: Finding) -> Result<Truth, Unanswerable> {
    match finding {
        Finding::Table4AfterMinimum => {
            let e = table4::explanations()?;
            let figures = [
                (Cause::Parameters, e.parameters),
                (Cause::Integrator, e.integrator),
                (Cause::OutputClock, e.clock),
            ];
            let (cause, _) = figures
                .iter()
                .copied()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap_or((Cause::OutputClock, e.clock));
            Ok(Truth {
                value: Answer::Cause(cause),
                why: format!(
                    "the rows from 3 ms on stay up to {:.2} µm off at their labels with K, ζ and \
                     T2 fitted to them, and {:.2} µm with RK4 at the paper's step; printed where \
                     the paper's clock printed them (a line every 0.25 ms, restarted at each \
                     reversal) they agree to {:.3} µm",
                    e.parameters, e.integrator, e.clock
                ),
            })
        }
    }
}

/// A fate as the student names it.
fn outcome(fate: Fate) -> Outcome {
    match fate {
        Fate::Converged => Outcome::DiesOut,
        Fate::Diverged => Outcome::Grows,
        Fate::Undecided => Outcome::Cycle,
    }
}

/// Holds `answer` against the model's `truth` (`h` in m, for the words).
pub fn judge(answer: Answer, truth: Truth, h: f64) -> Verdict {
    let close = |p: f64, t: f64| (p - t).abs() <= NUMBER_TOLERANCE * t.abs();
    let off = |p: f64, t: f64| {
        if t == 0.0 {
            String::new()
        } else {
            format!(" ({:+.0} %)", 100.0 * (p - t) / t)
        }
    };
    let (right, line) = match (answer, &truth.value) {
        (Answer::Fate(p), Answer::Fate(t)) => (
            p == *t,
            format!("You said it {}; it {}.", p.label(), t.label()),
        ),
        (Answer::Number(p), Answer::Number(t)) => (
            close(p, *t),
            format!("You said {p:.3}; the model gives {t:.3}{}.", off(p, *t)),
        ),
        (Answer::Cause(p), Answer::Cause(t)) => (
            p == *t,
            format!(
                "You said {}; the model says {}.",
                lower_first(p.label()),
                lower_first(t.label())
            ),
        ),
        (Answer::Boundary(p), Answer::Boundary(t)) => (
            close(p, *t),
            format!(
                "You put the boundary at {}; it is at {}{}.",
                length(p, h),
                length(*t, h),
                off(p, *t)
            ),
        ),
        _ => (
            false,
            "The answer is of another kind than the question.".into(),
        ),
    };
    Verdict {
        answer,
        truth,
        right,
        line,
    }
}

/// `text` with its first letter in lower case.
fn lower_first(text: &str) -> String {
    let mut c = text.chars();
    c.next()
        .map(|f| f.to_lowercase().chain(c).collect())
        .unwrap_or_default()
}

/// A mark the x(t) plot draws at ±value (m) after a question is answered: the student's
/// answer and the model's, when they are lengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// The legend's words.
    pub name: &'static str,
    /// The level (m), drawn at ±value.
    pub value: f64,
    /// The model's answer (else the student's).
    pub truth: bool,
}

/// Points the x(t) plot marks over the run once a question is answered: a finding's data
/// where they belong (Table 4's rows at their labels and where they were printed).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkPoints {
    /// The legend's words.
    pub name: &'static str,
    /// (t in s, x in m).
    pub points: Vec<[f64; 2]>,
    /// Drawn filled (else hollow).
    pub filled: bool,
}

/// The points of an overlay (see [`MarkPoints`]), or none if they cannot be computed.
pub fn overlay_points(overlay: Overlay) -> Vec<MarkPoints> {
    match overlay {
        Overlay::Table4 => match table4::table4_points() {
            Ok((labels, printed)) => vec![
                MarkPoints {
                    name: "Table 4 at its labels",
                    points: labels,
                    filled: false,
                },
                MarkPoints {
                    name: "Table 4 where it was printed",
                    points: printed,
                    filled: true,
                },
            ],
            Err(_) => Vec::new(),
        },
    }
}

/// The marks of `verdict` on a question that asked `ask` (`h` in m): the two lengths, or
/// none when the answer is not a length.
pub fn marks(verdict: &Verdict, ask: Ask, h: f64) -> Vec<Level> {
    let lengths = |p: f64, t: f64, names: [&'static str; 2]| {
        vec![
            Level {
                name: names[0],
                value: p,
                truth: false,
            },
            Level {
                name: names[1],
                value: t,
                truth: true,
            },
        ]
    };
    let quantity = match ask {
        Ask::Number { quantity } => Some(quantity),
        _ => None,
    };
    match (verdict.answer, &verdict.truth.value, quantity) {
        (Answer::Boundary(p), Answer::Boundary(t), _) => {
            lengths(p, *t, ["your boundary", "critical x0"])
        }
        (Answer::Number(p), Answer::Number(t), Some(q)) => match q {
            Quantity::CycleAmplitude => lengths(p * h, t * h, ["your amplitude", "limit cycle"]),
            Quantity::CriticalAmplitude => {
                lengths(p * h, t * h, ["your amplitude", "critical amplitude A*"])
            }
            Quantity::CriticalX0 => lengths(p * h, t * h, ["your x0_c", "critical x0"]),
            // Not a level of x: x_a − x rides on the ramp.
            Quantity::CyclePeriod | Quantity::FollowingError => Vec::new(),
        },
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn second(kt: f64) -> Settings {
        Settings {
            order: Order::Second,
            manual_plant: true,
            gain: 1000.0,
            time_constant: kt / 1000.0,
            h: 1e-4,
            x0: 5e-4,
            ..Settings::default()
        }
    }

    /// Contract: the fate answer follows the model: no cycle below K·T = 3.0448, a cycle
    /// above; the third-order fate turns at the critical x0.
    #[test]
    fn fates_follow_the_model() {
        let fate = |s: &Settings| {
            truth(Ask::Fate, s, &Readouts::compute(s).unwrap())
                .unwrap()
                .value
        };
        assert_eq!(fate(&second(2.5)), Answer::Fate(Outcome::DiesOut));
        assert_eq!(fate(&second(10.0)), Answer::Fate(Outcome::Cycle));
        let third = Settings::default();
        let r = Readouts::compute(&third).unwrap();
        let Answer::Boundary(x0c) = truth(Ask::Boundary, &third, &r).unwrap().value else {
            panic!("no boundary");
        };
        let at = |x0: f64| fate(&Settings { x0, ..third });
        assert_eq!(at(0.9 * x0c), Answer::Fate(Outcome::DiesOut));
        assert_eq!(at(1.1 * x0c), Answer::Fate(Outcome::Grows));
    }

    /// Contract: A/h does not depend on h (the answer of the doubling question), and a
    /// question the scenario cannot answer says why, by kind.
    #[test]
    fn numbers_follow_the_model() {
        let q = Ask::Number {
            quantity: Quantity::CycleAmplitude,
        };
        let at = |s: Settings| truth(q, &s, &Readouts::compute(&s).unwrap());
        let a = |h: f64| match at(Settings { h, ..second(10.0) }).unwrap().value {
            Answer::Number(v) => v,
            other => panic!("{other:?}"),
        };
        assert!(
            (a(1e-4) - a(2e-4)).abs() < 1e-6 * a(1e-4),
            "{} {}",
            a(1e-4),
            a(2e-4)
        );
        let e = at(second(2.0)).unwrap_err();
        assert_eq!(e, Unanswerable::NoSuch("limit cycle"));
        assert_eq!(e.to_string(), "this scenario has no limit cycle");
        let linear = Settings {
            h: 0.0,
            ..second(10.0)
        };
        assert_eq!(
            truth(Ask::Fate, &linear, &Readouts::compute(&linear).unwrap()),
            Err(Unanswerable::Linear)
        );
    }

    /// Contract: within 10 % is right, beyond is wrong, and the line says both values.
    #[test]
    fn verdicts_compare_with_the_tolerance() {
        let t = Truth {
            value: Answer::Number(3.0),
            why: String::new(),
        };
        assert!(judge(Answer::Number(3.25), t.clone(), 1e-4).right);
        let v = judge(Answer::Number(3.5), t, 1e-4);
        assert!(!v.right);
        assert!(
            v.line.contains("3.500") && v.line.contains("3.000"),
            "{}",
            v.line
        );
        let b = Truth {
            value: Answer::Boundary(1e-4),
            why: String::new(),
        };
        assert!(!judge(Answer::Boundary(1.2e-4), b, 2e-5).right);
    }

    /// Contract: a length's marks are the student's and the model's, in m (a number in
    /// units of h times h); a period has none.
    #[test]
    fn marks_are_the_two_lengths() {
        let truth = Truth {
            value: Answer::Number(3.0),
            why: String::new(),
        };
        let v = judge(Answer::Number(2.0), truth, 1e-5);
        let amp = Ask::Number {
            quantity: Quantity::CycleAmplitude,
        };
        let m = marks(&v, amp, 1e-5);
        assert_eq!(m.len(), 2);
        assert!((m[0].value - 2e-5).abs() < 1e-18 && !m[0].truth);
        assert!((m[1].value - 3e-5).abs() < 1e-18 && m[1].truth);
        let period = Ask::Number {
            quantity: Quantity::CyclePeriod,
        };
        assert!(marks(&v, period, 1e-5).is_empty());
    }
}
