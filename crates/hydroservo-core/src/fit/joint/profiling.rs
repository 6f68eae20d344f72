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
        let (pr, runs) = self.profile_of(self.next);
        self.fit.evaluations += runs;
        self.fit.profiles.push(pr);
        self.next += 1;
    }

    /// Makes every profile not yet made, each on its own objective as
    /// [`Profiling::profile_next`] makes it, on every core natively; the same profiles and
    /// counts, in order. Natively only: the page makes them one a step.
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn profile_rest(&mut self) {
        // Each profile gets its own copy of the records' layout, whose run tables are a
        // cache of the one thread that uses them.
        let left: Vec<(usize, Setup)> = (self.next..self.setup.shared_keys().len())
            .map(|j| (j, self.setup.clone()))
            .collect();
        let count = left.len();
        let (best, cov) = (&self.best, &self.cov);
        let made = crate::parallel::map_owned(left, |(j, setup)| profile_of(&setup, best, cov, j));
        for (pr, runs) in made {
            self.fit.evaluations += runs;
            self.fit.profiles.push(pr);
        }
        self.next += count;
    }

    /// The profile of shared parameter `j` and the runs of the objective it made.
    fn profile_of(&self, j: usize) -> (crate::fit::Profile, usize) {
        profile_of(&self.setup, &self.best, &self.cov, j)
    }
}

/// The profile of shared parameter `j` from the optimum `best` (covariance `cov`) of the
/// records `setup` lays out, on an objective of its own, and the runs it made.
fn profile_of(
    setup: &Setup,
    best: &Polished,
    cov: &Covariance,
    j: usize,
) -> (crate::fit::Profile, usize) {
    let joint = setup.joint();
    let f = |p: &[f64]| joint.residuals(p);
    let opt = Optimum {
        f: &f,
        p: &best.p,
        cost: best.cost(),
        cov,
    };
    let key = setup.shared_keys()[j];
    let value = |c: f64| setup.layout.value(key, c);
    let (pr, runs) = profile(&opt, j, key, &value, matches!(key, Key::H | Key::V));
    (pr, runs + joint.runs.get())
}
