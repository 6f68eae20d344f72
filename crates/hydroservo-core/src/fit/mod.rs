//! Identification from a measured response: the backlash h, the air ratio v (or K, T, ζ)
//! and the release position x0 fitted to a recorded x(t) by least squares over the exact
//! simulation.
//!
//! The model is the loop of [`hydroservo_sim::model`] released at t = 0 (the record's first
//! sample) from x0 at rest, with the backlash's initial state given
//! ([`FitOptions::initial_backlash`]). Three parameter sets ([`FitModel`]): third order
//! by v (h, v, x0, with K, T2, ζ from v and the physical data through Table 1), third
//! order by hand (h, K, T, ζ, x0) and second order by hand (h, K, T, x0).
//!
//! The cost is the sum of squared differences between the record and the model at the
//! record's times. It is continuous in every parameter but not smooth in h where a
//! switching of the backlash appears or vanishes, and it has local minima (a start 10–20 %
//! off can end in a wrong one), so the fit is global first and local after:
//!
//! 1. **Screen** ([`start`]): starting values from the record (x0 from the first sample;
//!    the closed loop's poles from the crossings and the peaks, which fix a one-parameter
//!    family of (K, T, ζ); a geometric grid of h), each start costed on a subsample of
//!    the record.
//! 2. **Polish**: Levenberg–Marquardt (the `levenberg-marquardt` crate, on nalgebra) from
//!    the best starts of different families, over the whole record, with a
//!    finite-difference Jacobian of the exact simulation. The lowest cost wins.
//! 3. **Judge**: one-sigma deviations from a secant Jacobian at the optimum (central
//!    differences over the range where the estimate can lie: the `judge` module says
//!    why), scaled by the residual variance, `σ² (JᵀJ)⁻¹`; a parameter the record
//!    cannot determine (a direction of JᵀJ with no curvature, or σ larger than the value)
//!    is named with the reason instead, for example h and K when the record never closes
//!    the play.
//!
//! The deviations are linearised over a few deviations about the optimum (the secant),
//! so a cost that is rough at the nanometre scale of a grazing switching does not shrink
//! them; the profile intervals ([`Profile`]) also follow a curved or one-sided cost.
//!
//! Several records of one servo are fitted together by [`fit_records`] (shared plant,
//! each record's x0, offset, command and window; validation records; profile-likelihood
//! intervals), and [`design()`] predicts the deviations after a candidate next run.
//!
//! [`Fitter`] runs these steps a piece at a time (a few runs of the model each, for a
//! progress bar and a cancel; the solver resumes where it stopped);
//! [`fit`] runs them to the end.

mod data;
mod design;
mod joint;
mod judge;
mod lm;
mod model;
mod profile;
mod solve;
pub mod start;

pub use data::{DataError, MAX_SAMPLES, MIN_SAMPLES, Measured, decode_text};
pub use design::{Candidate, Design, Predicted, RunKind, design};
pub use joint::{
    FitWindow, JointFit, JointJob, JointOptions, Record, RecordExtras, RecordFit, Role,
    fit_records, fit_records_from,
};
pub use profile::{LEVEL_68, LEVEL_95, Profile};
pub use solve::{Fitter, Progress, fit};
pub use start::Features;

use serde::{Deserialize, Serialize};

use hydroservo_sim::{Command, InitialBacklash, PhysicalParams, Scenario, SimError};

/// Which parameters are fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FitModel {
    /// Third order, h, v and x0, with K, T2 and ζ from v and these physical data.
    ThirdByAir(PhysicalParams),
    /// Third order, h, K, T, ζ and x0.
    ThirdByHand,
    /// Second order, h, K, T and x0.
    SecondByHand,
}

/// A fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Key {
    /// Backlash half-width h (m).
    H,
    /// Air volume ratio v (fraction).
    V,
    /// Open-loop gain K (1/s).
    K,
    /// Time constant T (s).
    T,
    /// Damping ratio ζ.
    Zeta,
    /// Release position x0 (m).
    X0,
    /// A record's sensor offset (m): it reads x + offset.
    Offset,
    /// A record's time delay (s): the release is this long after its first sample.
    Delay,
}

impl Key {
    /// The key's name in the CLI's JSON: "h", "v", "K", "T", "zeta", "x0", "offset",
    /// "delay".
    pub fn name(self) -> &'static str {
        match self {
            Self::H => "h",
            Self::V => "v",
            Self::K => "K",
            Self::T => "T",
            Self::Zeta => "zeta",
            Self::X0 => "x0",
            Self::Offset => "offset",
            Self::Delay => "delay",
        }
    }

    /// The SI unit of the value, "" for a pure number.
    pub fn unit(self) -> &'static str {
        match self {
            Self::H | Self::X0 | Self::Offset => "m",
            Self::K => "1/s",
            Self::T | Self::Delay => "s",
            Self::V | Self::Zeta => "",
        }
    }
}

/// What a fit is asked to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The parameter set.
    pub model: FitModel,
    /// The backlash's state at the release: from below (the paper's), from above or
    /// centred. A given x_k(0) is refused (it would not follow a fitted x0).
    pub initial_backlash: InitialBacklash,
    /// How many of the screened starts are polished (1–20).
    pub polished: usize,
    /// The command the record was made under (none: a release from x0). Its features
    /// (crossings, peaks) are read from x − x_a(t), the error the loop acts on.
    pub command: Command,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            model: FitModel::ThirdByAir(PhysicalParams::default()),
            initial_backlash: InitialBacklash::FromBelow,
            polished: 5,
            command: Command::None,
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Which.
    pub key: Key,
    /// The estimate (SI).
    pub value: f64,
    /// Its one-sigma standard deviation (SI), when the record determines it.
    pub std: Option<f64>,
    /// Why the record does not determine it.
    pub undetermined: Option<String>,
}

/// A fit's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted scenario (its plant: K, T, ζ, whichever set was fitted).
    pub scenario: Scenario,
    /// The fitted air ratio, for the set by v.
    pub air_ratio: Option<f64>,
    /// The fitted parameters, in the order of the set.
    pub estimates: Vec<Estimate>,
    /// Root mean square of the residuals (m).
    pub rms: f64,
    /// The measurement noise estimated from the record alone (m), for comparison.
    pub noise: f64,
    /// The winning polish's residual evaluations (Levenberg–Marquardt's count).
    pub iterations: usize,
    /// Every run of the model the fit made (screening, Jacobians, polishing).
    pub evaluations: usize,
    /// Starts screened and starts polished.
    pub starts: (usize, usize),
    /// The model's x at each time of the record (m).
    pub fitted: Vec<f64>,
    /// Record minus model at each time (m).
    pub residuals: Vec<f64>,
    /// Remarks on the fit in words (a residual far above the noise, a parameter at the
    /// edge of its range).
    pub notes: Vec<String>,
    /// The estimates' correlation matrix, in the order of `estimates` (rows and columns
    /// of an undetermined parameter are those of its determined part).
    pub correlation: Vec<Vec<f64>>,
}

impl Fit {
    /// The estimate of one parameter, if it was fitted.
    pub fn estimate(&self, key: Key) -> Option<&Estimate> {
        self.estimates.iter().find(|e| e.key == key)
    }
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The record was refused.
    #[error(transparent)]
    Data(#[from] DataError),
    /// The options or the physical data were refused.
    #[error("{0}")]
    Model(SimError),
    /// The options are inconsistent.
    #[error("{0}")]
    Options(String),
    /// The record shows no motion to fit, or every start failed.
    #[error("{0}")]
    NoFit(String),
    /// The fit was cancelled.
    #[error("the fit was cancelled")]
    Cancelled,
}
