//! The short lists the user picks from, shared by the link ([`super::link`]), the view
//! preferences ([`super::prefs`]) and the scenes ([`super::scene`]): the tab, the analysis
//! view, live or instant, the phase views' axes and the pace of the live run. Plain enums
//! with no behaviour of their own, in a module that names no other, so that each of those
//! can use them without using each other.

use serde::{Deserialize, Serialize};

/// What the central area shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Tab {
    /// The time plots beside the 3D phase-space view.
    #[default]
    Both,
    /// The time plots x(t), ẋ(t), ẍ(t).
    Time,
    /// The 3D phase-space view.
    Phase,
    /// The 2D projections y(x) and z(y).
    Projections,
    /// The analysis views: the paper's tables and figures, stability map, sweeps.
    Analysis,
    /// What explains the motion: the backlash's hysteresis loop, the return map and the
    /// event log.
    Motion,
}

/// Which analysis view is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum AnalysisView {
    /// The paper's tables and figures.
    #[default]
    Paper,
    /// The (h, x0) plane split by the critical line.
    Map,
    /// Limit cycle versus K·T, critical values versus v, with the DF prediction.
    Sweeps,
    /// The Nyquist curve and −1/N(A).
    Describing,
    /// The closed loop's frequency response to a sine command at several amplitudes,
    /// simulated, beside the linear loop and the describing function.
    Bode,
    /// Identification: h, v (or K, T, ζ) and x0 fitted to a measured response.
    Fit,
}

/// How the run is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ViewMode {
    /// Simulated time advances with the frames, slowed down by the speed factor.
    #[default]
    Live,
    /// The whole run is computed at once whenever a setting changes.
    Instant,
}

/// Which derivatives the phase views plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum PhaseAxes {
    /// The paper's (x, y, z) = (x, ẋ, ẍ).
    #[default]
    Paper,
    /// The literal reading of (x, ẏ, ż) = (x, ẍ, x⃛): the jerk x⃛ from the loop's equation.
    Literal,
}

/// The pace of the live run, PhET's three speeds, relative to the loop's own time scale
/// (see [`super::prefs::pace_speed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pace {
    /// A quarter of an oscillation a second.
    Slow,
    /// About one oscillation a second.
    Normal,
    /// About four oscillations a second.
    Fast,
}
