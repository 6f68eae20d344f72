//! One optimum from several starts, a part a step: Levenberg–Marquardt's polish of each
//! start, the covariance of the best, the polish again with steps of its deviations' size,
//! and the covariance there ([`BestOf`]; [`best_of`] at once).

use crate::fit::FitError;
use crate::fit::judge::{Covariance, Objective, covariance};
use crate::fit::lm::{Polished, polish};

/// The best of Levenberg–Marquardt's polishes from `starts`, polished once more with
/// steps of its deviations' size (on a cost rough at small scales a tangent polish stops
/// in a dimple), and its covariance.
pub(super) fn best_of(
    f: &Objective<'_>,
    starts: &[Vec<f64>],
) -> Result<(Polished, Covariance), FitError> {
    let mut b = BestOf::new(starts.to_vec());
    loop {
        if let Some(done) = b.step(f)? {
            return Ok(done);
        }
    }
}

/// [`best_of`] a part a step: each start's polish, the covariance, the polish again with
/// its steps, the covariance there.
pub(super) struct BestOf {
    starts: Vec<Vec<f64>>,
    /// The start to polish next.
    next: usize,
    best: Option<Polished>,
    cov: Option<Covariance>,
    again: Option<Polished>,
    /// The polish again was better, and this is it with its covariance.
    better: Option<(Polished, Covariance)>,
    /// The parts made.
    pub(super) parts: usize,
}

impl BestOf {
    pub(super) fn new(starts: Vec<Vec<f64>>) -> Self {
        Self {
            starts,
            next: 0,
            best: None,
            cov: None,
            again: None,
            better: None,
            parts: 0,
        }
    }

    /// Makes the next part; the best and its covariance once all are made.
    pub(super) fn step(
        &mut self,
        f: &Objective<'_>,
    ) -> Result<Option<(Polished, Covariance)>, FitError> {
        if let Some(better) = self.better.take() {
            return Ok(Some(better));
        }
        self.parts += 1;
        if let Some(p) = self.starts.get(self.next) {
            self.next += 1;
            let free: Vec<usize> = (0..p.len()).collect();
            let steps: Vec<f64> = p.iter().map(|c| 1e-6 * c.abs().max(1.0)).collect();
            let polished = polish(f, p, &free, &steps, 40, 1e-10);
            if self
                .best
                .as_ref()
                .is_none_or(|b| polished.cost() < b.cost())
            {
                self.best = Some(polished);
            }
            return Ok(None);
        }
        let best = (self.best.take())
            .ok_or_else(|| FitError::NoFit("no start could be polished".into()))?;
        let Some(cov) = self.cov.take() else {
            self.cov = Some(covariance(f, &best.p, &best.r));
            self.best = Some(best);
            return Ok(None);
        };
        let Some(again) = self.again.take() else {
            let free: Vec<usize> = (0..best.p.len()).collect();
            let steps: Vec<f64> = (0..best.p.len())
                .map(|j| (0.3 * cov.sd(j)).max(1e-6 * best.p[j].abs().max(1.0)))
                .collect();
            self.again = Some(polish(f, &best.p, &free, &steps, 20, 1e-10));
            self.best = Some(best);
            self.cov = Some(cov);
            return Ok(None);
        };
        if again.cost() < best.cost() {
            // Its covariance is a part of its own, as long as the first.
            let cov = covariance(f, &again.p, &again.r);
            self.better = Some((again, cov));
            Ok(None)
        } else {
            Ok(Some((best, cov)))
        }
    }
}
