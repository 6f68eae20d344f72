//! The analysis shown beside the run: the linear element, the Hurwitz margin, the fate of
//! the run, and the limit cycle (second order) or the critical values (third order).
//!
//! Always computed with the exact method (to 1e-6 relative), whatever integrator the run
//! uses: they are properties of the model, and the exact method is fast enough to redo at
//! every slider move (about 1.5 ms for the third-order critical values).

use std::fmt::Write as _;

use super::settings::Settings;
use crate::sim::analysis::{self, Fate};
use crate::sim::{Method, Order, Plant, SimError};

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
    /// `None` without backlash (the loop is linear).
    pub fate: Option<Result<Fate, SimError>>,
    /// The second-order limit cycle (exact method), when h > 0 and it exists.
    pub cycle: Option<analysis::LimitCycle>,
    /// The third-order critical values (exact method, to [`CRITICAL_TOL`]), when h > 0.
    pub critical: Option<analysis::CriticalReport>,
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

fn line(label: &str, value: String, explain: impl Into<String>) -> Line {
    Line {
        label: label.into(),
        value,
        explain: explain.into(),
    }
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
            lines,
        })
    }

    /// These readouts (of [`Self::plant_key`] of `settings`) with the fate of the run
    /// from `settings`' own x0 (the exact method), its line after the Hurwitz margin's.
    /// An invalid setting gives the error naming it.
    pub fn with_fate(mut self, settings: &Settings) -> Result<Self, SimError> {
        let scenario = settings.validated().and_then(|s| s.scenario())?;
        // The fate is of a release; a run that follows a command has its own readouts.
        let release = settings.command == crate::sim::Command::None;
        let fate =
            (settings.h > 0.0 && release).then(|| analysis::classify(&scenario, Method::Exact));
        let at = usize::from(self.hurwitz_margin.is_some());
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
