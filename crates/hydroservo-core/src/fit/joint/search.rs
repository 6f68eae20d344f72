//! The search for a joint fit's optimum, a part a step: more starts from the records' own
//! fits while a record is left unexplained ([`Searching`]), each search from its starts
//! made by [`BestOf`].

use super::best_of::BestOf;
use super::problem::Joint;
use super::setup::{Setup, Singles};
use super::{JointOptions, Record};
use crate::fit::judge::{Covariance, Objective};
use crate::fit::lm::Polished;
use crate::fit::{Fit, FitError};

/// The joint optimum, a part a step: the first record that fits alone gives the start;
/// the others are fitted alone (more starts) only when the joint fit from it leaves a
/// record unexplained. Ends with the optimum, its covariance and the records' own fits.
pub(super) struct Searching {
    setup: Setup,
    state: SearchState,
    /// The records' own fits are to be made first (none was given).
    first_singles: bool,
    /// The objective's runs so far (each part's objective counts its own).
    runs: usize,
}

/// What a search has made so far.
struct SearchState {
    singles: Singles,
    /// The starts polished so far.
    tried: Vec<Vec<f64>>,
    found: Option<(Polished, Covariance)>,
    /// The polish of the starts under way.
    polishing: Option<BestOf>,
}

impl Searching {
    pub(super) fn new(setup: Setup, records: &[Record], given: Vec<Option<Fit>>) -> Self {
        let mut singles = Singles::new(records.len());
        for (i, g) in given.into_iter().enumerate().take(records.len()) {
            if g.is_some() {
                singles.fits[i] = (true, g);
            }
        }
        let first_singles = singles.fits.iter().all(|(_, f)| f.is_none());
        Self {
            setup,
            state: SearchState {
                singles,
                tried: Vec::new(),
                found: None,
                polishing: None,
            },
            first_singles,
            runs: 0,
        }
    }

    /// Makes the next part (the records' own fits, a polish or a covariance); whether the
    /// search has ended.
    pub(super) fn step(
        &mut self,
        records: &[Record],
        options: &JointOptions,
    ) -> Result<bool, FitError> {
        if std::mem::take(&mut self.first_singles) {
            (self.state.singles).fit(records, &self.setup.windows, options, true)?;
            return Ok(false);
        }
        let joint = self.setup.joint();
        let f = |p: &[f64]| joint.residuals(p);
        let ended = self.state.part(&self.setup, &f, &joint, records, options);
        self.runs += joint.runs.get();
        ended
    }
}

impl SearchState {
    /// One part of the search over `setup`'s records with objective `f` (`joint`'s).
    fn part(
        &mut self,
        setup: &Setup,
        f: &Objective<'_>,
        joint: &Joint<'_>,
        records: &[Record],
        options: &JointOptions,
    ) -> Result<bool, FitError> {
        if let Some(b) = &mut self.polishing {
            let Some((best, cov)) = b.step(f)? else {
                return Ok(false);
            };
            self.polishing = None;
            if (self.found)
                .as_ref()
                .is_none_or(|(b, _): &(Polished, Covariance)| best.cost() < b.cost())
            {
                self.found = Some((best, cov));
            }
        } else {
            let starts: Vec<Vec<f64>> = (setup.starts(&self.singles.all()).into_iter())
                .filter(|s| !self.tried.contains(s))
                .collect();
            if !starts.is_empty() {
                self.tried.extend(starts.iter().cloned());
                self.polishing = Some(BestOf::new(starts));
                return Ok(false);
            }
        }
        let explained = (self.found)
            .as_ref()
            .is_some_and(|(best, _)| setup.explains(joint, &best.p));
        Ok(explained || !(self.singles).fit(records, &setup.windows, options, false)?)
    }
}

impl Searching {
    /// The fraction of the search done, up to 1/2: an eighth a part made, never more than
    /// 7/16 (a search of more starts has more parts).
    pub(super) fn fraction(&self) -> f64 {
        let s = &self.state;
        let parts =
            s.polishing.as_ref().map_or(0, |b| b.parts) + usize::from(s.found.is_some()) * 4;
        (parts as f64 / 8.0).min(7.0 / 16.0)
    }

    /// The optimum found, its covariance and the records' own fits.
    pub(super) fn found(self) -> Result<(Setup, Polished, Covariance, Singles, usize), FitError> {
        let SearchState { singles, found, .. } = self.state;
        let (best, cov) = found.ok_or_else(|| {
            FitError::NoFit(format!(
                "no fitted record could be fitted alone, so the joint fit has no start: {}",
                singles.notes.join("; ")
            ))
        })?;
        Ok((self.setup, best, cov, singles, self.runs))
    }
}
