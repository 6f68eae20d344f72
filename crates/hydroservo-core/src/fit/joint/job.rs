//! A joint fit as a whole ([`fit_records`], [`fit_records_from`]) and made a part at a
//! time ([`JointJob`]): the setup, the search, then one shared parameter's profile a step.

use super::assemble::assembled;
use super::profiling::Profiling;
use super::search::Searching;
use super::setup::Setup;
use super::{JointFit, JointOptions, Record};
use crate::fit::{Fit, FitError};

/// Fits several records of one servo together: the plant shared, each record its own x0
/// (and offset, delay); the first record that fits alone gives the start, the others are
/// fitted alone only when the joint fit leaves one unexplained (the reasons are in the
/// joint module's docs, `fit/joint/mod.rs`).
///
/// ```
/// # use hydroservo_core::fit::{fit_records, JointOptions, Key, Measured, Record};
/// # use hydroservo_sim::{simulate, PhysicalParams, Scenario, SimOptions};
/// let plant = PhysicalParams::default().third_order(0.012).unwrap();
/// let record = |x0: f64| {
///     let run = simulate(
///         &Scenario::new(plant, 20e-6, x0),
///         &SimOptions { duration: 0.03, sample_interval: 5e-5, ..SimOptions::default() },
///     )
///     .unwrap();
///     Measured::new(run.samples.iter().map(|s| s.t).collect(), run.samples.iter().map(|s| s.x).collect())
///         .unwrap()
/// };
/// let records = [Record::new("a", record(100e-6)), Record::new("b", record(-60e-6))];
/// let joint = fit_records(&records, &JointOptions::default()).unwrap();
/// let h = joint.shared.iter().find(|e| e.key == Key::H).unwrap().value;
/// assert!((h / 20e-6 - 1.0).abs() < 1e-4, "h = {h}");
/// assert!((joint.records[1].x0.value / -60e-6 - 1.0).abs() < 1e-4);
/// ```
pub fn fit_records(records: &[Record], options: &JointOptions) -> Result<JointFit, FitError> {
    fit_records_from(records, options, Vec::new())
}

/// [`fit_records`] with some records' own fits already made (per record, in order;
/// `None` where not made): they are the starts, and are not made again. A UI makes them
/// a step at a time with [`crate::fit::Fitter`], and the rest with [`JointJob`].
pub fn fit_records_from(
    records: &[Record],
    options: &JointOptions,
    singles: Vec<Option<Fit>>,
) -> Result<JointFit, FitError> {
    JointJob::new(records.to_vec(), *options, singles).finish()
}

/// A joint fit made a part at a time, so that a UI can draw frames between the parts (as
/// it steps [`crate::fit::Fitter`]): first the search and each record's estimates, then one
/// shared parameter's profile a step. Its result is [`fit_records_from`]'s.
pub struct JointJob {
    records: Vec<Record>,
    options: JointOptions,
    stage: Stage,
}

/// Where a [`JointJob`] is.
enum Stage {
    /// To begin, from these records' own fits.
    Begin(Vec<Option<Fit>>),
    /// Searching for the optimum.
    Search(Box<Searching>),
    /// Searched; the profiles to make.
    Profiles(Box<Profiling>),
    Done(Box<Result<JointFit, FitError>>),
}

impl JointJob {
    /// A joint fit of `records` (see [`fit_records_from`] for `singles`), not yet begun.
    pub fn new(records: Vec<Record>, options: JointOptions, singles: Vec<Option<Fit>>) -> Self {
        Self {
            records,
            options,
            stage: Stage::Begin(singles),
        }
    }

    /// Makes the next part (the setup, the records' own fits, a polish or a covariance of
    /// the search, or one profile); whether there is more to do.
    pub fn step(&mut self) -> bool {
        let stage = std::mem::replace(
            &mut self.stage,
            Stage::Done(Box::new(Err(FitError::Cancelled))),
        );
        self.stage = match stage {
            Stage::Begin(singles) => match Setup::new(&self.records, &self.options) {
                Ok(setup) => Stage::Search(Box::new(Searching::new(setup, &self.records, singles))),
                Err(e) => Stage::Done(Box::new(Err(e))),
            },
            Stage::Search(mut search) => match search.step(&self.records, &self.options) {
                Ok(false) => Stage::Search(search),
                Ok(true) => {
                    let assembled = (search.found())
                        .and_then(|found| assembled(&self.records, &self.options, found));
                    match assembled {
                        Ok(pr) if pr.wanted => Stage::Profiles(Box::new(pr)),
                        Ok(pr) => Stage::Done(Box::new(Ok(pr.fit))),
                        Err(e) => Stage::Done(Box::new(Err(e))),
                    }
                }
                Err(e) => Stage::Done(Box::new(Err(e))),
            },
            Stage::Profiles(mut pr) => {
                if pr.next < pr.setup.shared_keys().len() {
                    pr.profile_next();
                }
                if pr.next == pr.setup.shared_keys().len() {
                    Stage::Done(Box::new(Ok(pr.fit)))
                } else {
                    Stage::Profiles(pr)
                }
            }
            done @ Stage::Done(_) => done,
        };
        !matches!(self.stage, Stage::Done(_))
    }

    /// The fraction done (0–1): the search counts as much as all the profiles, each of
    /// its polishes and covariances (usually four) an eighth.
    pub fn fraction(&self) -> f64 {
        match &self.stage {
            Stage::Begin(_) => 0.0,
            Stage::Search(search) => search.fraction(),
            Stage::Profiles(pr) => {
                let n = pr.setup.shared_keys().len() as f64;
                0.5 + 0.5 * pr.next as f64 / n
            }
            Stage::Done(_) => 1.0,
        }
    }

    /// The result, the parts not yet made made now.
    ///
    /// # Errors
    /// As [`fit_records`].
    pub fn finish(mut self) -> Result<JointFit, FitError> {
        loop {
            // The profiles left, all at once on every core ([`crate::parallel`]); the
            // page makes them one a step.
            #[cfg(not(target_arch = "wasm32"))]
            if let Stage::Profiles(pr) = &mut self.stage {
                pr.profile_rest();
            }
            if !self.step() {
                break;
            }
        }
        match self.stage {
            Stage::Done(result) => *result,
            Stage::Begin(_) | Stage::Search(_) | Stage::Profiles(_) => {
                unreachable!("step() ran to the end")
            }
        }
    }
}
