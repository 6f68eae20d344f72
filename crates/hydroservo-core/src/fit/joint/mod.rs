//! Several records of one servo fitted together: the plant's parameters (h, v, or K, T,
//! ζ) shared, each record's own release position x0 and, if asked, its sensor offset; a
//! window of each record; records named for validation predicted rather than fitted;
//! profile-likelihood intervals of the shared parameters.
//!
//! Each fitted record is first fitted alone ([`super::fit`]): its shared estimates are
//! the joint fit's starts, and its x0 the record's start. Levenberg–Marquardt then polishes
//! all the coordinates over every record at once, each record's residuals weighted by the
//! inverse of the noise it shows, from each start; the lowest cost wins. A record that
//! leaves h undetermined alone (it never closes the play) still gives the others its
//! information on v and x0, and a start from the others.
//!
//! The model of a record is released at the record's first sample whatever its window:
//! samples before the window's start are simulated and not compared, samples after its
//! end are left out.

mod assemble;
mod best_of;
mod job;
mod problem;
mod profiling;
mod search;
mod setup;

pub use job::{JointJob, fit_records, fit_records_from};

use serde::Serialize;

use super::profile::Profile;
use super::{Estimate, FitOptions, Key, Measured};
use hydroservo_sim::{Command, InitialBacklash, Scenario};

/// A record's part in a joint fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Its residuals are in the cost.
    Fitted,
    /// Predicted from the shared parameters of the fitted records (its own x0 and offset
    /// fitted with them held), and its residual reported.
    Validation,
}

/// The part of a record a fit uses, in s from the record's first sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FitWindow {
    /// The first time compared (s); `None`: from the first sample.
    pub from: Option<f64>,
    /// The last time compared (s); `None`: to the last sample.
    pub to: Option<f64>,
}

/// One record of a joint fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// What the record is called in notes and reports (its file's name).
    pub name: String,
    /// The samples.
    pub data: Measured,
    /// Fitted or validation.
    pub role: Role,
    /// The part compared.
    pub window: FitWindow,
    /// The command the record was made under.
    pub command: Command,
    /// The backlash's state at its release, when not the fit's
    /// ([`FitOptions::initial_backlash`]): from below, from above or centred.
    pub initial: Option<InitialBacklash>,
}

impl Record {
    /// A fitted release record, whole.
    pub fn new(name: impl Into<String>, data: Measured) -> Self {
        Self {
            name: name.into(),
            data,
            role: Role::Fitted,
            window: FitWindow::default(),
            command: Command::None,
            initial: None,
        }
    }
}

/// What a joint fit is asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointOptions {
    /// The parameter set, the backlash's initial state and the starts polished per
    /// record's own fit (its `command` is each record's own).
    pub fit: FitOptions,
    /// What each record has of its own beside x0: a sensor offset, a time delay.
    pub extras: RecordExtras,
    /// Profile-likelihood intervals of the shared parameters.
    pub profile: bool,
}

/// What each record of a joint fit has of its own beside its x0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordExtras {
    /// A constant sensor offset (m): the record reads x + offset.
    pub offset: bool,
    /// A time delay (s): the release is this long after the record's first sample,
    /// before which the servo rests at x0 (negative: the record began that long after
    /// the release, x0 being the position at the release).
    pub delay: bool,
}

impl RecordExtras {
    /// A record's own coordinates: x0, then the offset and the delay if fitted.
    fn keys(self) -> Vec<Key> {
        let mut k = vec![Key::X0];
        if self.offset {
            k.push(Key::Offset);
        }
        if self.delay {
            k.push(Key::Delay);
        }
        k
    }

    fn per(self) -> usize {
        self.keys().len()
    }

    /// A record's own coordinates' start beside its x0's: offset 0, delay 0.
    fn start(self, x0: f64) -> Vec<f64> {
        self.keys()
            .iter()
            .map(|k| match k {
                Key::X0 => x0,
                _ => 0.0,
            })
            .collect()
    }
}

/// What a joint fit says of one record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordFit {
    /// The record's name.
    pub name: String,
    /// Fitted or validation.
    pub role: Role,
    /// Its release position.
    pub x0: Estimate,
    /// Its sensor offset, when fitted (m).
    pub offset: Option<Estimate>,
    /// Its time delay, when fitted (s).
    pub delay: Option<Estimate>,
    /// The window's samples: first and one past the last.
    pub samples: (usize, usize),
    /// The window's times, from the record's first sample (s).
    pub times: Vec<f64>,
    /// Residual RMS over the window (m).
    pub rms: f64,
    /// The noise the record shows (m).
    pub noise: f64,
    /// The model's reading (x + offset) at each sample of the window (m).
    pub fitted: Vec<f64>,
    /// Record minus model over the window (m).
    pub residuals: Vec<f64>,
}

/// A joint fit's result.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFit {
    /// The fitted plant and h, with the first fitted record's x0.
    pub scenario: Scenario,
    /// The fitted air ratio, for the set by v.
    pub air_ratio: Option<f64>,
    /// The shared parameters (h, v or K, T, ζ).
    pub shared: Vec<Estimate>,
    /// Per record, in the order given.
    pub records: Vec<RecordFit>,
    /// The names of the fitted coordinates, in the correlation's order: the shared keys,
    /// then x0 (and offset, delay) per fitted record, "x0\[name\]".
    pub names: Vec<String>,
    /// The correlation matrix of the fitted coordinates.
    pub correlation: Vec<Vec<f64>>,
    /// The Fisher information of the shared parameters (SI, in the order of `shared`),
    /// the records' own x0 and offsets marginalised: what the records say of the plant,
    /// in every direction, determined or not (the experiment design adds a run's to it).
    pub information: Vec<Vec<f64>>,
    /// The shared parameters' profiles, when asked.
    pub profiles: Vec<Profile>,
    /// Residual RMS over the fitted records' windows (m).
    pub rms: f64,
    /// Residual RMS over the validation records (m), if any.
    pub validation_rms: Option<f64>,
    /// Every run of the model.
    pub evaluations: usize,
    /// Remarks in words.
    pub notes: Vec<String>,
}
