//! The records read for a joint fit ([`Setup`]: windows, weights, the coordinates'
//! layout, the starts, a record's own coordinates with the shared ones held) and the
//! records' own single fits that give the starts ([`Singles`]).

use super::best_of::best_of;
use super::problem::{Joint, Prepared, window};
use super::{JointOptions, Record, RecordExtras, Role};
use crate::fit::judge::{Covariance, covariance};
use crate::fit::lm::Polished;
use crate::fit::model::{Layout, Times};
use crate::fit::start::Features;
use crate::fit::{Fit, FitError, FitOptions, Key, Measured, fit};

/// The records read for the objective: their windows, times, weights and the layout of
/// the coordinates.
#[derive(Clone)]
pub(super) struct Setup {
    pub(super) windows: Vec<(usize, usize)>,
    pub(super) prepared: Vec<Prepared>,
    pub(super) layout: Layout,
    /// The fitted records' indices.
    pub(super) fitted: Vec<usize>,
    /// What each record has of its own beside x0.
    pub(super) extras: RecordExtras,
}

impl Setup {
    pub(super) fn new(records: &[Record], options: &JointOptions) -> Result<Self, FitError> {
        if !records.iter().any(|r| r.role == Role::Fitted) {
            return Err(FitError::Options(
                "no record to fit: every record is for validation".into(),
            ));
        }
        let windows: Vec<(usize, usize)> = records.iter().map(window).collect::<Result<_, _>>()?;
        let mut prepared: Vec<Prepared> = records
            .iter()
            .zip(&windows)
            .map(|(rec, &(from, to))| {
                let times = Times::new(&rec.data.t).prefix(to);
                let x = rec.data.x[..to].to_vec();
                let error: Vec<f64> = (times.t.iter().zip(&x))
                    .map(|(&t, &x)| x - rec.command.at(t))
                    .collect();
                let f = Features::of(&times.t, &error);
                Prepared {
                    times,
                    x,
                    from,
                    command: rec.command,
                    initial: rec.initial.unwrap_or(options.fit.initial_backlash),
                    weight: 1.0,
                    noise: f.noise.max(1e-6 * f.scale),
                }
            })
            .collect();
        // Weights: the records' geometric mean noise over each one's.
        let mean_log = prepared.iter().map(|p| p.noise.ln()).sum::<f64>() / prepared.len() as f64;
        for p in &mut prepared {
            p.weight = mean_log.exp() / p.noise;
        }
        let scale = prepared
            .iter()
            .flat_map(|p| p.x.iter().map(|x| x.abs()))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let spacing = prepared
            .iter()
            .map(|p| p.times.t[p.times.t.len() - 1] / (p.times.t.len() - 1) as f64)
            .fold(f64::INFINITY, f64::min);
        let layout = Layout::new(
            options.fit.model,
            options.fit.initial_backlash,
            scale,
            spacing,
        );
        Ok(Self {
            windows,
            prepared,
            layout,
            fitted: (0..records.len())
                .filter(|&i| records[i].role == Role::Fitted)
                .collect(),
            extras: options.extras,
        })
    }

    /// Whether every fitted record's residual RMS at p is within three times its noise.
    pub(super) fn explains(&self, joint: &Joint<'_>, p: &[f64]) -> bool {
        (0..self.fitted.len()).all(|k| {
            let (q, extra) = joint.coordinates(p, k);
            let r = joint.record(k, &q, extra);
            let prep = &self.prepared[self.fitted[k]];
            let rms = r.norm() / (r.len().max(1) as f64).sqrt() * self.layout.scale / prep.weight;
            rms <= 3.0 * prep.noise
        })
    }

    pub(super) fn shared_keys(&self) -> &'static [Key] {
        &self.layout.keys[..self.layout.keys.len() - 1]
    }

    /// The objective over the fitted records, every coordinate free.
    pub(super) fn joint(&self) -> Joint<'_> {
        Joint::new(
            &self.layout,
            self.fitted.iter().map(|&i| &self.prepared[i]).collect(),
            None,
            self.extras,
        )
    }

    /// The starts: each single fit's shared estimates with every record's own x0 (its
    /// single fit's, else its first sample), offsets 0.
    pub(super) fn starts(&self, singles: &[Option<Fit>]) -> Vec<Vec<f64>> {
        singles
            .iter()
            .flatten()
            .map(|single| {
                let mut p: Vec<f64> = (self.shared_keys().iter())
                    .map(|&k| {
                        let v = match k {
                            Key::V => single.air_ratio.unwrap_or(0.0),
                            _ => single.estimate(k).map_or(0.0, |e| e.value),
                        };
                        self.layout.coordinate(k, v)
                    })
                    .collect();
                let shared = p.clone();
                for &i in &self.fitted {
                    match singles[i].as_ref().and_then(|s| s.estimate(Key::X0)) {
                        Some(e) => {
                            let mut own =
                                self.extras.start(self.layout.coordinate(Key::X0, e.value));
                            self.scan_delay(i, &shared, &mut own);
                            p.extend(own);
                        }
                        None => p.extend(self.own(i, &shared).0.p),
                    }
                }
                p
            })
            .collect()
    }

    /// Sets the delay among record i's own coordinates `own` (the shared ones held) to the
    /// best of a scan from 0 to the time the record leaves its first value by five times
    /// its noise: a delay's cost ripples with the oscillation, and a polish from half a
    /// sample does not get past the first ripple.
    fn scan_delay(&self, i: usize, shared: &[f64], own: &mut [f64]) {
        let Some(j) = self.extras.keys().iter().position(|&k| k == Key::Delay) else {
            return;
        };
        let prep = &self.prepared[i];
        let alone = Joint::new(&self.layout, vec![prep], Some(shared.to_vec()), self.extras);
        let leaves = prep
            .x
            .iter()
            .position(|x| (x - prep.x[0]).abs() > 5.0 * prep.noise)
            .map_or(0.0, |k| prep.times.t[k]);
        let most = self.layout.coordinate(Key::Delay, leaves) + 1.0;
        let best = (0..=24)
            .map(|k| f64::from(k) / 24.0 * most)
            .map(|c| {
                let mut q = own.to_vec();
                q[j] = c;
                (alone.residuals(&q).norm_squared(), q[j])
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, c)) = best {
            own[j] = c;
        }
    }

    /// Record i's own coordinates (x0, and its offset) with the shared ones held: a scan
    /// of x0 over its first sample ± 4 of its noise, then Levenberg–Marquardt, then once
    /// more with steps of the deviation's size (its cost is rough at the nanometre scale
    /// where a late engagement grazes the play, and a tangent polish from the first
    /// sample stops in a dimple). Returns the polish, its covariance and the runs.
    pub(super) fn own(&self, i: usize, shared: &[f64]) -> (Polished, Covariance, usize) {
        let prep = &self.prepared[i];
        let alone = Joint::new(&self.layout, vec![prep], Some(shared.to_vec()), self.extras);
        let g = |q: &[f64]| alone.residuals(q);
        let first = self.layout.coordinate(Key::X0, prep.x[0]);
        let spread = 4.0 * prep.noise / self.layout.scale;
        let with = |c: f64| self.extras.start(c);
        let start = (-8..=8)
            .map(|k| first + spread * f64::from(k) / 8.0)
            .map(|c| {
                let q = with(c);
                (g(&q).norm_squared(), q)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or_else(|| with(first), |(_, q)| q);
        let mut start = start;
        self.scan_delay(i, shared, &mut start);
        let (best, cov) = best_of(&g, &[start]).unwrap_or_else(|_| {
            let r = g(&with(first));
            let cov = covariance(&g, &with(first), &r);
            (
                Polished {
                    p: with(first),
                    r,
                    runs: 1,
                    evaluations: 0,
                    stopped: true,
                },
                cov,
            )
        });
        let runs = alone.runs.get() + cov.runs;
        (best, cov, runs)
    }
}

/// The records' own fits, made as the joint fit needs them: the joint fit's starts.
pub(super) struct Singles {
    /// Per record: tried, and its fit when it gave one.
    pub(super) fits: Vec<(bool, Option<Fit>)>,
    pub(super) notes: Vec<String>,
    pub(super) runs: usize,
}

impl Singles {
    pub(super) fn new(n: usize) -> Self {
        Self {
            fits: vec![(false, None); n],
            notes: Vec::new(),
            runs: 0,
        }
    }

    /// Fits the fitted records not yet tried alone, over their windows' ends: all of
    /// them, or (`first`) up to the first that gives a fit. Returns whether one did.
    pub(super) fn fit(
        &mut self,
        records: &[Record],
        windows: &[(usize, usize)],
        options: &JointOptions,
        first: bool,
    ) -> Result<bool, FitError> {
        let mut any = false;
        for (i, (rec, &(_, to))) in records.iter().zip(windows).enumerate() {
            if rec.role != Role::Fitted || self.fits[i].0 {
                continue;
            }
            self.fits[i].0 = true;
            let data = Measured::new(rec.data.t[..to].to_vec(), rec.data.x[..to].to_vec())?;
            let single = FitOptions {
                command: rec.command,
                initial_backlash: rec.initial.unwrap_or(options.fit.initial_backlash),
                ..options.fit
            };
            match fit(&data, &single) {
                Ok(f) => {
                    self.runs += f.evaluations;
                    self.fits[i].1 = Some(f);
                    any = true;
                    if first {
                        break;
                    }
                }
                Err(e @ (FitError::Options(_) | FitError::Model(_))) => return Err(e),
                Err(e) => self.notes.push(format!(
                    "record {} gives no start of its own: {e}",
                    rec.name
                )),
            }
        }
        Ok(any)
    }

    pub(super) fn all(&self) -> Vec<Option<Fit>> {
        self.fits.iter().map(|(_, f)| f.clone()).collect()
    }
}
