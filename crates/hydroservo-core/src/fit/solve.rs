//! The fit's three steps (screen, polish, judge) as a resumable [`Fitter`]; the judging
//! itself (deviations, undetermined parameters, notes) is in [`super::judge`].

use nalgebra::DVector;

use super::judge::{judge, notes};
use super::lm::polish;
use super::model::{Layout, Times, residuals};
use super::start::{self, Features, Start};
use super::{Fit, FitError, FitModel, FitOptions, MIN_SAMPLES, Measured};
use hydroservo_sim::InitialBacklash;

/// The first window of the polish, and the screening's, in periods of the record's
/// oscillation.
const FIRST_PERIODS: f64 = 1.5;

/// Starts screened per [`Fitter::step`].
const SCREEN_BATCH: usize = 8;

/// The screening subsample's size: every k-th sample so that about this many remain.
const COARSE_SAMPLES: usize = 300;

/// Residual evaluations a polish may make on one stage, per parameter + 1
/// (Levenberg–Marquardt's patience).
const PATIENCE: usize = 40;

/// The same, per step of the fit: a step is then a few runs of the model, however long
/// the record (the solver resumes from where it stopped).
const STEP_PATIENCE: usize = 2;

/// Where a fit is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// Costing the starts: done of total.
    Screening(usize, usize),
    /// Polishing the best starts: done of total.
    Polishing(usize, usize),
    /// Finished: call [`Fitter::finish`].
    Done,
}

impl Progress {
    /// The fraction done, 0–1 (screening counts as the first fifth).
    pub fn fraction(self) -> f64 {
        match self {
            Self::Screening(d, n) => 0.2 * d as f64 / n.max(1) as f64,
            Self::Polishing(d, n) => 0.2 + 0.8 * d as f64 / n.max(1) as f64,
            Self::Done => 1.0,
        }
    }
}

/// A start on its way through the polish.
#[derive(Debug, Clone)]
struct Candidate {
    p: Vec<f64>,
    /// Its cost at the last stage it was polished on (the screening's before).
    cost: f64,
    /// Levenberg–Marquardt's residual evaluations on it so far.
    iterations: usize,
}

/// Levenberg–Marquardt's relative tolerances (cost, step, gradient) on a part of the
/// record and on the whole of it.
const STAGE_TOL: f64 = 1e-6;
const FINAL_TOL: f64 = 1e-10;

/// After a stage, a candidate whose cost is this many times the best one's is left.
const ABANDON: f64 = 10.0;

/// How many candidates are polished on the whole record.
const FINALS: usize = 2;

/// A fit in progress: [`Fitter::step`] until it returns [`Progress::Done`], then
/// [`Fitter::finish`]. Each step is a bounded piece of work (eight screened starts, or a few
/// Levenberg–Marquardt evaluations of one candidate: a few runs of the model), so that a
/// UI can run the fit across frames and cancel it by dropping it.
pub struct Fitter {
    layout: Layout,
    times: Times,
    x: Vec<f64>,
    coarse: Times,
    coarse_x: Vec<f64>,
    /// The record's lengths (samples) the polish fits in turn, the whole record last.
    stages: Vec<usize>,
    features: Features,
    starts: Vec<Start>,
    screened: Vec<(f64, usize)>,
    /// The stage being polished on (0 until the screening is done).
    stage: usize,
    /// The candidates of this stage, and those already polished on it.
    round: Vec<Candidate>,
    done: Vec<Candidate>,
    /// The candidate being polished, with the evaluations it has spent on this stage.
    current: Option<(Candidate, usize)>,
    /// Polishes made, and an estimate of how many there will be in all.
    polishes: usize,
    polish_count: usize,
    /// Starts chosen for the polish.
    chosen: usize,
    runs: usize,
    finished: bool,
}

fn cost(r: &DVector<f64>) -> f64 {
    r.norm_squared()
}

impl Fitter {
    /// Prepares a fit of `data` (checks the options, reads the record's features and
    /// lays out the starts). Fails when the record shows no motion to fit.
    pub fn new(data: &Measured, options: &FitOptions) -> Result<Self, FitError> {
        if matches!(options.initial_backlash, InitialBacklash::Output(_)) {
            return Err(FitError::Options(
                "the initial backlash must be from below, from above or centred: a given \
                 x_k(0) would not follow the fitted x0"
                    .into(),
            ));
        }
        if !(1..=20).contains(&options.polished) {
            return Err(FitError::Options(format!(
                "{} starts to polish: 1 to 20",
                options.polished
            )));
        }
        if let FitModel::ThirdByAir(phys) = options.model {
            phys.validated().map_err(FitError::Model)?;
        }
        let times = Times::new(&data.t);
        let error: Vec<f64> = (times.t.iter().zip(&data.x))
            .map(|(&t, &x)| x - options.command.at(t))
            .collect();
        let features = Features::of(&times.t, &error);
        let lo = data.x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = data.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let range = hi - lo;
        if range <= 0.0 || range <= 3.0 * features.noise {
            return Err(FitError::NoFit(format!(
                "the record does not move: x stays within {range:.3e} m of itself (noise \
                 {:.1e} m), so it says nothing about h, K, T or ζ",
                features.noise
            )));
        }
        let spacing = data.duration() / (data.len() - 1) as f64;
        let layout = Layout::new(
            options.model,
            options.initial_backlash,
            features.scale,
            spacing,
        );
        layout.command.set(options.command);
        // An oscillation's phase over many periods makes the cost ripple in the frequency:
        // the starts are costed over the first three periods, and each polish fits the
        // first three periods, then twice as much, and so on to the whole record, each
        // stage from the last one's optimum.
        let n = data.len();
        let first = features.period.map_or(n, |p| {
            times
                .t
                .partition_point(|&t| t <= FIRST_PERIODS * p)
                .clamp(MIN_SAMPLES.min(n), n)
        });
        let mut stages = vec![first];
        while stages[stages.len() - 1] < n {
            let next = (2 * stages[stages.len() - 1]).min(n);
            stages.push(if n - next < next / 4 { n } else { next });
        }
        let prefix = times.prefix(first);
        let stride = first.div_ceil(COARSE_SAMPLES).max(1);
        let coarse = prefix.every(stride);
        let coarse_x = data.x[..first].iter().copied().step_by(stride).collect();
        let starts = start::starts(&layout, &features);
        if starts.is_empty() {
            return Err(FitError::NoFit(
                "the record's oscillation gives no third-order element with positive K, T and ζ \
                 to start from"
                    .into(),
            ));
        }
        Ok(Self {
            layout,
            times,
            x: data.x.clone(),
            coarse,
            coarse_x,
            stages,
            features,
            starts,
            screened: Vec::new(),
            stage: 0,
            round: Vec::new(),
            done: Vec::new(),
            current: None,
            polishes: 0,
            polish_count: options.polished,
            chosen: 0,
            runs: 0,
            finished: false,
        })
    }

    /// The runs of the model made so far.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The most runs of the model one [`Self::step`] makes: eight screened starts, or
    /// Levenberg–Marquardt's 2·(n + 1) evaluations, each after a Jacobian
    /// of n runs.
    pub fn most_runs_per_step(&self) -> usize {
        let n = self.layout.keys.len();
        SCREEN_BATCH.max(STEP_PATIENCE * (n + 1) * (n + 1) + 1)
    }

    /// What the record showed before the fit.
    pub fn features(&self) -> &Features {
        &self.features
    }

    /// Where the fit is.
    pub fn progress(&self) -> Progress {
        if self.screened.len() < self.starts.len() {
            Progress::Screening(self.screened.len(), self.starts.len())
        } else if self.finished {
            Progress::Done
        } else {
            // Each stage polishes about half the candidates of the one before.
            let mut left = self.round.len() - self.done.len();
            let mut n = self.round.len();
            for _ in self.stage + 1..self.stages.len() {
                n = n
                    .div_ceil(2)
                    .min(if n == 1 { 1 } else { FINALS.max(n / 2) });
                left += n;
            }
            Progress::Polishing(self.polishes, self.polishes + left)
        }
    }

    /// Does one piece of the fit and says where it is after it.
    pub fn step(&mut self) -> Progress {
        if self.screened.len() < self.starts.len() {
            let from = self.screened.len();
            let to = (from + SCREEN_BATCH).min(self.starts.len());
            for i in from..to {
                let (r, _) = residuals(
                    &self.layout,
                    &self.coarse,
                    &self.coarse_x,
                    &self.starts[i].p,
                );
                self.runs += 1;
                self.screened.push((cost(&r), i));
            }
            if self.screened.len() == self.starts.len() {
                self.round = self.choose();
                self.chosen = self.round.len();
            }
        } else if !self.finished {
            // A polish goes a few Levenberg–Marquardt evaluations per step, so that no
            // step is long; the candidate is done on this stage when the solver stops of
            // itself or has spent the stage's patience.
            let (c, spent) = self
                .current
                .take()
                .unwrap_or_else(|| (self.round[self.done.len()].clone(), 0));
            let len = self.stages[self.stage];
            let (polished, used, stopped) = self.polish(&c, len);
            let spent = spent + used;
            let n = self.layout.keys.len();
            if stopped || spent >= PATIENCE * (n + 1) {
                self.done.push(polished);
                self.polishes += 1;
                if self.done.len() == self.round.len() {
                    self.next_stage();
                }
            } else {
                self.current = Some((polished, spent));
            }
        }
        self.progress()
    }

    /// The starts to polish: the cheapest, at most two of one family, so that the polish
    /// also tries the other basins.
    fn choose(&self) -> Vec<Candidate> {
        let mut order = self.screened.clone();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut per_family = std::collections::HashMap::new();
        let mut chosen = Vec::new();
        for (c, i) in order {
            let count = per_family.entry(self.starts[i].family).or_insert(0);
            if *count < 2 {
                *count += 1;
                chosen.push(Candidate {
                    p: self.starts[i].p.clone(),
                    cost: c,
                    iterations: 0,
                });
            }
            if chosen.len() == self.polish_count {
                break;
            }
        }
        chosen
    }

    /// After a stage: the candidates that go on are the cheaper half of those that ended
    /// apart (candidates that found the same optimum go on once), none more than
    /// [`ABANDON`] times the best, and at most [`FINALS`] onto the whole record.
    fn next_stage(&mut self) {
        let mut done = std::mem::take(&mut self.done);
        done.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        self.stage += 1;
        if self.stage == self.stages.len() {
            self.round = done;
            self.finished = true;
            return;
        }
        let best = done[0].cost;
        let mut next: Vec<Candidate> = Vec::new();
        let keep = if self.stage + 1 == self.stages.len() {
            FINALS
        } else {
            done.len().div_ceil(2)
        };
        for c in done {
            let same = next.iter().any(|k| {
                k.p.iter()
                    .zip(&c.p)
                    .all(|(a, b)| (a - b).abs() <= 1e-4 * a.abs().max(1.0))
            });
            if !same && c.cost.is_finite() && c.cost <= ABANDON * best && next.len() < keep {
                next.push(c);
            }
        }
        if next.is_empty() {
            self.finished = true;
        }
        self.round = next;
    }

    /// Levenberg–Marquardt from a candidate over the first `len` samples, for at most
    /// [`STEP_PATIENCE`]·(n + 1) residual evaluations: the candidate after it, the
    /// evaluations used, and whether the solver stopped of itself (converged or could go
    /// no further) rather than for the step's patience.
    fn polish(&mut self, c: &Candidate, len: usize) -> (Candidate, usize, bool) {
        let times = self.times.prefix(len);
        let x = &self.x[..len];
        let f = |p: &[f64]| residuals(&self.layout, &times, x, p).0;
        let free: Vec<usize> = (0..c.p.len()).collect();
        let steps: Vec<f64> = c.p.iter().map(|p| 1e-6 * p.abs().max(1.0)).collect();
        // The intermediate stages only lead the way to the next one: a loose tolerance.
        // The whole record's is tight, far below any deviation.
        let tol = if len == self.x.len() {
            FINAL_TOL
        } else {
            STAGE_TOL
        };
        let polished = polish(&f, &c.p, &free, &steps, STEP_PATIENCE, tol);
        self.runs += polished.runs;
        (
            Candidate {
                cost: polished.cost(),
                iterations: c.iterations + polished.evaluations,
                p: polished.p,
            },
            polished.evaluations,
            polished.stopped,
        )
    }

    /// Runs the fit to its end.
    pub fn run(mut self) -> Result<Fit, FitError> {
        while self.step() != Progress::Done {}
        self.finish()
    }

    /// The result: the best polish, judged. Call after [`Progress::Done`] (before, it
    /// finishes the remaining steps first).
    pub fn finish(mut self) -> Result<Fit, FitError> {
        while self.progress() != Progress::Done {
            self.step();
        }
        let best = self
            .round
            .iter()
            .filter(|p| p.cost.is_finite())
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .ok_or_else(|| FitError::NoFit("no start could be polished".into()))?;
        let (scenario, air_ratio) = self.layout.scenario(&best.p).map_err(|e| {
            let t = &self.times.t;
            let duration = t[t.len() - 1];
            let spacing = duration / (t.len() - 1).max(1) as f64;
            FitError::NoFit(format!(
                "every start ended outside the model's range ({e}): {}",
                self.features.advice(duration, spacing)
            ))
        })?;
        let (r, resp) = residuals(&self.layout, &self.times, &self.x, &best.p);
        let resp =
            resp.ok_or_else(|| FitError::NoFit("the best fit cannot be simulated".into()))?;
        self.runs += 1;
        let (estimates, cov) = judge(&self.layout, &self.times, &self.x, &best.p, &r, &resp);
        self.runs += cov.runs;
        let fitted = resp.x.clone();
        let residuals: Vec<f64> = self.x.iter().zip(&fitted).map(|(d, m)| d - m).collect();
        let rms = (residuals.iter().map(|e| e * e).sum::<f64>() / residuals.len() as f64).sqrt();
        let notes = notes(&self.features, rms, &scenario, air_ratio, &resp);
        Ok(Fit {
            scenario,
            air_ratio,
            estimates,
            rms,
            noise: self.features.noise,
            iterations: best.iterations,
            evaluations: self.runs,
            starts: (self.starts.len(), self.chosen),
            fitted,
            residuals,
            notes,
            correlation: cov.correlation(),
        })
    }
}

/// Fits a measured response (see the [module documentation](super)).
///
/// ```
/// # use hydroservo_core::fit::{fit, FitModel, FitOptions, Key, Measured};
/// # use hydroservo_sim::{simulate, PhysicalParams, Scenario, SimOptions};
/// let plant = PhysicalParams::default().third_order(0.012).unwrap();
/// let run = simulate(
///     &Scenario::new(plant, 20e-6, 100e-6),
///     &SimOptions { duration: 0.03, sample_interval: 5e-5, ..SimOptions::default() },
/// )
/// .unwrap();
/// let data = Measured::new(
///     run.samples.iter().map(|s| s.t).collect(),
///     run.samples.iter().map(|s| s.x).collect(),
/// )
/// .unwrap();
/// let result = fit(&data, &FitOptions::default()).unwrap();
/// let h = result.estimate(Key::H).unwrap().value;
/// assert!((h / 20e-6 - 1.0).abs() < 1e-4, "h = {h}");
/// ```
pub fn fit(data: &Measured, options: &FitOptions) -> Result<Fit, FitError> {
    Fitter::new(data, options)?.run()
}
