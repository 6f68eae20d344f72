//! A searched joint fit and its profiles made one at a time: what each profile starts
//! from (the setup, the optimum, its covariance) and the fit they are added to.

use super::JointFit;
use super::setup::Setup;
use crate::fit::Key;
use crate::fit::judge::Covariance;
use crate::fit::lm::Polished;
use crate::fit::profile::{Optimum, profile};

/// A searched joint fit and what its profiles start from.
pub(super) struct Profiling {
    pub(super) setup: Setup,
    pub(super) best: Polished,
    pub(super) cov: Covariance,
    pub(super) fit: JointFit,
    /// Profiles are asked for and can be made (the residuals are not at round-off).
    pub(super) wanted: bool,
    /// The shared parameter whose profile is next.
    pub(super) next: usize,
}

impl Profiling {
    /// Makes the next shared parameter's profile.
    pub(super) fn profile_next(&mut self) {
        let joint = self.setup.joint();
        let f = |p: &[f64]| joint.residuals(p);
        let opt = Optimum {
            f: &f,
            p: &self.best.p,
            cost: self.best.cost(),
            cov: &self.cov,
        };
        let j = self.next;
        let key = self.setup.shared_keys()[j];
        let value = |c: f64| self.setup.layout.value(key, c);
        let (pr, runs) = profile(&opt, j, key, &value, matches!(key, Key::H | Key::V));
        self.fit.evaluations += runs + joint.runs.get();
        self.fit.profiles.push(pr);
        self.next += 1;
    }
}
