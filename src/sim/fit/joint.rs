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

use std::cell::RefCell;

use nalgebra::DVector;
use serde::Serialize;

use super::judge::{Covariance, Objective, covariance, estimates};
use super::lm::{Polished, polish};
use super::model::{Layout, Times, delayed, respond};
use super::profile::{Optimum, Profile, profile};
use super::start::Features;
use super::{Estimate, Fit, FitError, FitOptions, Key, MIN_SAMPLES, Measured, fit};
use crate::sim::{Command, InitialBacklash, Scenario};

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

/// A record laid out for the objective.
struct Prepared {
    times: Times,
    x: Vec<f64>,
    from: usize,
    command: Command,
    /// The backlash's state at the release.
    initial: InitialBacklash,
    /// Residual weight: the noise of reference over the record's.
    weight: f64,
    noise: f64,
}

/// The objective over some records, with a cache of each record's last two runs (a
/// Jacobian's column of one record's x0 leaves the others' runs as they were).
struct Joint<'a> {
    layout: &'a Layout,
    records: Vec<&'a Prepared>,
    /// The shared coordinates held (a validation's), or `None`: they are in p.
    held: Option<Vec<f64>>,
    shared: usize,
    extras: RecordExtras,
    cache: RefCell<Vec<Vec<Cached>>>,
    runs: std::cell::Cell<usize>,
}

/// A record's run: its coordinates (shared, x0, offset) and its residuals.
type Cached = (Vec<f64>, DVector<f64>);

/// The residual of a scenario the model refuses (as a single fit's).
const FAR: f64 = 10.0;

impl<'a> Joint<'a> {
    fn new(
        layout: &'a Layout,
        records: Vec<&'a Prepared>,
        held: Option<Vec<f64>>,
        extras: RecordExtras,
    ) -> Self {
        let shared = layout.keys.len() - 1;
        let n = records.len();
        Self {
            layout,
            records,
            held,
            shared,
            extras,
            cache: RefCell::new(vec![Vec::new(); n]),
            runs: std::cell::Cell::new(0),
        }
    }

    /// Where record i's own coordinates start in p.
    fn own(&self, i: usize) -> usize {
        self.held.as_ref().map_or(self.shared, |_| 0) + i * self.extras.per()
    }

    /// Record i's residuals at its single-record coordinates q (shared, x0), its offset
    /// (coordinate) and its delay (s).
    fn record(&self, i: usize, q: &[f64], (offset, delay): (f64, f64)) -> DVector<f64> {
        let rec = self.records[i];
        let key: Vec<f64> = q.iter().copied().chain([offset, delay]).collect();
        if let Some((_, r)) = self.cache.borrow()[i].iter().find(|(k, _)| *k == key) {
            return r.clone();
        }
        let len = rec.x.len() - rec.from;
        self.layout.command.set(rec.command);
        self.layout.side.set(rec.initial);
        let scale = self.layout.scale;
        let r = match self.layout.scenario(q) {
            Ok((scenario, _)) => match respond(&scenario, &rec.times, &self.layout.tables) {
                Ok(resp) => {
                    let x = if delay == 0.0 {
                        resp.x
                    } else {
                        delayed(&resp, &rec.times.t, delay, scenario.x0)
                    };
                    DVector::from_iterator(
                        len,
                        x[rec.from..]
                            .iter()
                            .zip(&rec.x[rec.from..])
                            .map(|(m, d)| (m + offset * scale - d) / scale * rec.weight),
                    )
                }
                Err(_) => DVector::from_element(len, FAR),
            },
            Err(_) => DVector::from_element(len, FAR),
        };
        self.runs.set(self.runs.get() + 1);
        let mut cache = self.cache.borrow_mut();
        let entries = &mut cache[i];
        if entries.len() == 2 {
            entries.remove(0);
        }
        entries.push((key, r.clone()));
        r
    }

    /// Record i's single-record coordinates (shared, x0), its offset (coordinate) and its
    /// delay (s) at p.
    fn coordinates(&self, p: &[f64], i: usize) -> (Vec<f64>, (f64, f64)) {
        let shared = match &self.held {
            Some(held) => held.as_slice(),
            None => &p[..self.shared],
        };
        let own = self.own(i);
        let q: Vec<f64> = shared
            .iter()
            .copied()
            .chain(std::iter::once(p[own]))
            .collect();
        let mut j = own + 1;
        let mut next = |on: bool| {
            on.then(|| {
                j += 1;
                p[j - 1]
            })
        };
        let offset = next(self.extras.offset).unwrap_or(0.0);
        let delay = next(self.extras.delay).map_or(0.0, |c| self.layout.value(Key::Delay, c));
        (q, (offset, delay))
    }

    /// The closures of the play in the records' runs at p (none: the reason a plant's
    /// parameter goes undetermined).
    fn closures(&self, p: &[f64]) -> usize {
        (0..self.records.len())
            .map(|i| {
                let (q, _) = self.coordinates(p, i);
                self.layout.command.set(self.records[i].command);
                self.layout.side.set(self.records[i].initial);
                self.layout
                    .scenario(&q)
                    .ok()
                    .and_then(|(sc, _)| {
                        respond(&sc, &self.records[i].times, &self.layout.tables).ok()
                    })
                    .map_or(0, |r| r.closures)
            })
            .sum()
    }

    fn residuals(&self, p: &[f64]) -> DVector<f64> {
        let parts: Vec<DVector<f64>> = (0..self.records.len())
            .map(|i| {
                let (q, offset) = self.coordinates(p, i);
                self.record(i, &q, offset)
            })
            .collect();
        let len = parts.iter().map(DVector::len).sum();
        DVector::from_iterator(len, parts.iter().flat_map(|r| r.iter().copied()))
    }
}

/// Reads a record's window into sample indices.
fn window(rec: &Record) -> Result<(usize, usize), FitError> {
    let t0 = rec.data.t[0];
    let rel = |t: f64| t - t0;
    let n = rec.data.len();
    let bad = |what: String| FitError::Options(format!("record {}: {what}", rec.name));
    for (name, v) in [("from", rec.window.from), ("to", rec.window.to)] {
        if let Some(v) = v
            && (!v.is_finite() || v < 0.0)
        {
            return Err(bad(format!(
                "the window's {name} ({v}) must be a time ≥ 0 s from the record's first sample"
            )));
        }
    }
    let from = rec
        .window
        .from
        .map_or(0, |f| rec.data.t.partition_point(|&t| rel(t) < f));
    let to = rec
        .window
        .to
        .map_or(n, |e| rec.data.t.partition_point(|&t| rel(t) <= e));
    if to <= from || to - from < MIN_SAMPLES {
        return Err(bad(format!(
            "the window from {} s to {} holds {} of the record's {n} samples (0 to {:.4e} s): \
             a fit needs at least {MIN_SAMPLES}",
            rec.window.from.unwrap_or(0.0),
            rec.window
                .to
                .map_or_else(|| "its end".to_string(), |t| format!("{t} s")),
            to.saturating_sub(from),
            rel(rec.data.t[n - 1]),
        )));
    }
    Ok((from, to))
}

fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|e| e * e).sum::<f64>() / r.len().max(1) as f64).sqrt()
}

/// The records read for the objective: their windows, times, weights and the layout of
/// the coordinates.
struct Setup {
    windows: Vec<(usize, usize)>,
    prepared: Vec<Prepared>,
    layout: Layout,
    /// The fitted records' indices.
    fitted: Vec<usize>,
    /// What each record has of its own beside x0.
    extras: RecordExtras,
}

impl Setup {
    fn new(records: &[Record], options: &JointOptions) -> Result<Self, FitError> {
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
    fn explains(&self, joint: &Joint<'_>, p: &[f64]) -> bool {
        (0..self.fitted.len()).all(|k| {
            let (q, extra) = joint.coordinates(p, k);
            let r = joint.record(k, &q, extra);
            let prep = &self.prepared[self.fitted[k]];
            let rms = r.norm() / (r.len().max(1) as f64).sqrt() * self.layout.scale / prep.weight;
            rms <= 3.0 * prep.noise
        })
    }

    fn shared_keys(&self) -> &'static [Key] {
        &self.layout.keys[..self.layout.keys.len() - 1]
    }

    /// The objective over the fitted records, every coordinate free.
    fn joint(&self) -> Joint<'_> {
        Joint::new(
            &self.layout,
            self.fitted.iter().map(|&i| &self.prepared[i]).collect(),
            None,
            self.extras,
        )
    }

    /// The starts: each single fit's shared estimates with every record's own x0 (its
    /// single fit's, else its first sample), offsets 0.
    fn starts(&self, singles: &[Option<Fit>]) -> Vec<Vec<f64>> {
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
    fn own(&self, i: usize, shared: &[f64]) -> (Polished, Covariance, usize) {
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
struct Singles {
    /// Per record: tried, and its fit when it gave one.
    fits: Vec<(bool, Option<Fit>)>,
    notes: Vec<String>,
    runs: usize,
}

impl Singles {
    fn new(n: usize) -> Self {
        Self {
            fits: vec![(false, None); n],
            notes: Vec::new(),
            runs: 0,
        }
    }

    /// Fits the fitted records not yet tried alone, over their windows' ends: all of
    /// them, or (`first`) up to the first that gives a fit. Returns whether one did.
    fn fit(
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

    fn all(&self) -> Vec<Option<Fit>> {
        self.fits.iter().map(|(_, f)| f.clone()).collect()
    }
}

/// The best of Levenberg–Marquardt's polishes from `starts`, polished once more with
/// steps of its deviations' size (on a cost rough at small scales a tangent polish stops
/// in a dimple), and its covariance.
fn best_of(f: &Objective<'_>, starts: &[Vec<f64>]) -> Result<(Polished, Covariance), FitError> {
    let mut b = BestOf::new(starts.to_vec());
    loop {
        if let Some(done) = b.step(f)? {
            return Ok(done);
        }
    }
}

/// [`best_of`] a part a step: each start's polish, the covariance, the polish again with
/// its steps, the covariance there.
struct BestOf {
    starts: Vec<Vec<f64>>,
    /// The start to polish next.
    next: usize,
    best: Option<Polished>,
    cov: Option<Covariance>,
    again: Option<Polished>,
    /// The polish again was better, and this is it with its covariance.
    better: Option<(Polished, Covariance)>,
    /// The parts made.
    parts: usize,
}

impl BestOf {
    fn new(starts: Vec<Vec<f64>>) -> Self {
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
    fn step(&mut self, f: &Objective<'_>) -> Result<Option<(Polished, Covariance)>, FitError> {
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

/// The joint optimum, a part a step: the first record that fits alone gives the start;
/// the others are fitted alone (more starts) only when the joint fit from it leaves a
/// record unexplained. Ends with the optimum, its covariance and the records' own fits.
struct Searching {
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
    fn new(setup: Setup, records: &[Record], given: Vec<Option<Fit>>) -> Self {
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
    fn step(&mut self, records: &[Record], options: &JointOptions) -> Result<bool, FitError> {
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
    fn fraction(&self) -> f64 {
        let s = &self.state;
        let parts =
            s.polishing.as_ref().map_or(0, |b| b.parts) + usize::from(s.found.is_some()) * 4;
        (parts as f64 / 8.0).min(7.0 / 16.0)
    }

    /// The optimum found, its covariance and the records' own fits.
    fn found(self) -> Result<(Setup, Polished, Covariance, Singles, usize), FitError> {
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

/// Fits several records of one servo together: the plant shared, each record its own x0
/// (and offset, delay); the first record that fits alone gives the start, the others are
/// fitted alone only when the joint fit leaves one unexplained (the reasons are in
/// `src/sim/fit/joint.rs`).
///
/// ```
/// # use hydroservo_core::sim::fit::{fit_records, JointOptions, Key, Measured, Record};
/// # use hydroservo_core::sim::{simulate, PhysicalParams, Scenario, SimOptions};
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
/// a step at a time with [`super::Fitter`], and the rest with [`JointJob`].
pub fn fit_records_from(
    records: &[Record],
    options: &JointOptions,
    singles: Vec<Option<Fit>>,
) -> Result<JointFit, FitError> {
    JointJob::new(records.to_vec(), *options, singles).finish()
}

/// A joint fit made a part at a time, so that a UI can draw frames between the parts (as
/// it steps [`super::Fitter`]): first the search and each record's estimates, then one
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

/// A searched joint fit and what its profiles start from.
struct Profiling {
    setup: Setup,
    best: Polished,
    cov: Covariance,
    fit: JointFit,
    /// Profiles are asked for and can be made (the residuals are not at round-off).
    wanted: bool,
    /// The shared parameter whose profile is next.
    next: usize,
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
                pr.profile_next();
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
        while self.step() {}
        match self.stage {
            Stage::Done(result) => *result,
            Stage::Begin(_) | Stage::Search(_) | Stage::Profiles(_) => {
                unreachable!("step() ran to the end")
            }
        }
    }
}

impl Profiling {
    /// Makes the next shared parameter's profile.
    fn profile_next(&mut self) {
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

/// A joint fit's estimates from its search (`runs`: the search's runs), without the
/// profiles, with what the profiles start from.
fn assembled(
    records: &[Record],
    options: &JointOptions,
    (setup, best, cov, singles, runs): (Setup, Polished, Covariance, Singles, usize),
) -> Result<Profiling, FitError> {
    let joint = setup.joint();
    let mut notes = singles.notes.clone();
    let mut evaluations = singles.runs + runs;
    let keys = setup.shared_keys();
    let ns = keys.len();
    let p = &best.p;
    let q0: Vec<f64> = p[..=ns].to_vec();
    let (mut scenario, air_ratio) = setup.layout.scenario(&q0).map_err(|e| {
        FitError::NoFit(format!(
            "every start ended outside the model's range ({e}): check the records' units, \
             the order and the initial states of the backlash"
        ))
    })?;
    scenario.command = Command::None;
    let shared = estimates(&setup.layout, keys, p, &cov, joint.closures(p));
    let mut names: Vec<String> = keys.iter().map(|k| k.name().to_string()).collect();
    let mut out = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let one = if let Some(k) = setup.fitted.iter().position(|&j| j == i) {
            for key in setup.extras.keys() {
                names.push(format!("{}[{}]", key.name(), rec.name));
            }
            fitted_record(&setup, &joint, p, &cov, k)
        } else {
            let (one, runs) = validation_record(&setup, &p[..ns], i);
            evaluations += runs;
            one
        };
        notes.extend(record_notes(rec, &setup.prepared[i], &one));
        out.push(RecordFit {
            name: rec.name.clone(),
            role: rec.role,
            ..one
        });
    }
    let fitted_residuals: Vec<f64> = (out.iter())
        .filter(|r| r.role == Role::Fitted)
        .flat_map(|r| r.residuals.iter().copied())
        .collect();
    let validation: Vec<f64> = (out.iter())
        .filter(|r| r.role == Role::Validation)
        .flat_map(|r| r.residuals.iter().copied())
        .collect();
    let round_off = best.cost() <= ROUND_OFF * ROUND_OFF * best.r.len() as f64;
    if options.profile && round_off {
        notes.push(
            "the residuals are at round-off (a record without noise): no profile interval".into(),
        );
    }
    evaluations += joint.runs.get() + cov.runs;
    let fit = JointFit {
        scenario,
        air_ratio,
        shared,
        records: out,
        names,
        correlation: cov.correlation(),
        information: shared_information(&setup.layout, keys, p, &cov),
        profiles: Vec::new(),
        rms: rms(&fitted_residuals),
        validation_rms: (!validation.is_empty()).then(|| rms(&validation)),
        evaluations,
        notes,
    };
    Ok(Profiling {
        setup,
        best,
        cov,
        fit,
        wanted: options.profile && !round_off,
        next: 0,
    })
}

/// A residual (in units of the record's scale) this small is round-off.
const ROUND_OFF: f64 = 1e-12;

/// The estimate of a record's own coordinate j (x0, offset or delay, by the layout).
fn own_estimate(layout: &Layout, p: &[f64], cov: &Covariance, j: usize, key: Key) -> Estimate {
    let std = layout.derivative(key, p[j]).abs() * cov.sd(j);
    let undetermined = cov.null_of[j].then(|| {
        "it moves the response only together with others: the record does not tell them apart"
            .to_string()
    });
    Estimate {
        key,
        value: layout.value(key, p[j]),
        std: (undetermined.is_none() && std.is_finite()).then_some(std),
        undetermined,
    }
}

/// A record's own estimates at coordinates p from `own` on: x0, offset, delay.
fn own_estimates(
    setup: &Setup,
    p: &[f64],
    cov: &Covariance,
    own: usize,
) -> (Estimate, Option<Estimate>, Option<Estimate>) {
    let keys = setup.extras.keys();
    let at = |key: Key| {
        (keys.iter().position(|&k| k == key))
            .map(|i| own_estimate(&setup.layout, p, cov, own + i, key))
    };
    (
        own_estimate(&setup.layout, p, cov, own, Key::X0),
        at(Key::Offset),
        at(Key::Delay),
    )
}

/// A record's fit from its residuals (the objective's: weighted, in the scale's units).
fn record_fit(
    setup: &Setup,
    i: usize,
    r: &DVector<f64>,
    (x0, offset, delay): (Estimate, Option<Estimate>, Option<Estimate>),
) -> RecordFit {
    let prep = &setup.prepared[i];
    let (from, to) = setup.windows[i];
    let residuals: Vec<f64> = r
        .iter()
        .map(|e| -e * setup.layout.scale / prep.weight)
        .collect();
    let fitted = prep.x[from..to]
        .iter()
        .zip(&residuals)
        .map(|(d, e)| d - e)
        .collect();
    RecordFit {
        name: String::new(),
        role: Role::Fitted,
        x0,
        offset,
        delay,
        samples: (from, to),
        times: prep.times.t[from..to].to_vec(),
        rms: rms(&residuals),
        noise: prep.noise,
        fitted,
        residuals,
    }
}

/// Fitted record k (of the fitted ones) at the joint optimum.
fn fitted_record(
    setup: &Setup,
    joint: &Joint<'_>,
    p: &[f64],
    cov: &Covariance,
    k: usize,
) -> RecordFit {
    let (q, extra) = joint.coordinates(p, k);
    let r = joint.record(k, &q, extra);
    record_fit(
        setup,
        setup.fitted[k],
        &r,
        own_estimates(setup, p, cov, joint.own(k)),
    )
}

/// Validation record i: the shared coordinates held, its own x0 (from its first sample)
/// and offset polished. Returns its fit and the runs made.
fn validation_record(setup: &Setup, shared: &[f64], i: usize) -> (RecordFit, usize) {
    let (best, cov, runs) = setup.own(i, shared);
    let mut one = record_fit(setup, i, &best.r, own_estimates(setup, &best.p, &cov, 0));
    one.role = Role::Validation;
    (one, runs)
}

/// What to say of one record: residuals far above its noise, a growth by orders of
/// magnitude within its window.
fn record_notes(rec: &Record, prep: &Prepared, one: &RecordFit) -> Vec<String> {
    let mut notes = Vec::new();
    if one.rms > 3.0 * prep.noise {
        notes.push(format!(
            "record {}: its residual RMS ({:.3e} m) is {:.0} times its noise ({:.1e} m): the \
             model does not explain it (another servo, the other order, an offset of the \
             sensor, a disturbance: a window can leave a part out)",
            rec.name,
            one.rms,
            one.rms / prep.noise,
            prep.noise
        ));
    }
    let peak = |xs: &[f64]| xs.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let w = &prep.x[one.samples.0..one.samples.1];
    let tenth = (w.len() / 10).max(1);
    let (early, late) = (peak(&w[..tenth]), peak(&w[w.len() - tenth..]));
    if late > 100.0 * early.max(prep.noise) {
        notes.push(format!(
            "record {} grows {:.0}-fold within its window: a real servo would reach its stroke \
             or its pressure limit first; end the window before it does",
            rec.name,
            late / early.max(prep.noise)
        ));
    }
    notes
}

/// The information of the shared coordinates with the others marginalised (the Schur
/// complement, over the others' determined directions), in SI units.
fn shared_information(layout: &Layout, keys: &[Key], p: &[f64], cov: &Covariance) -> Vec<Vec<f64>> {
    let ns = keys.len();
    let n = cov.info.nrows();
    let ss = cov.info.view((0, 0), (ns, ns)).into_owned();
    let marginal = if n > ns {
        let sr = cov.info.view((0, ns), (ns, n - ns)).into_owned();
        let rr = cov.info.view((ns, ns), (n - ns, n - ns)).into_owned();
        let tol = 1e-12 * rr.norm();
        match rr.pseudo_inverse(tol) {
            Ok(rr_inv) => &ss - &sr * rr_inv * sr.transpose(),
            Err(_) => ss,
        }
    } else {
        ss
    };
    (0..ns)
        .map(|i| {
            (0..ns)
                .map(|j| {
                    let di = layout.derivative(keys[i], p[i]);
                    let dj = layout.derivative(keys[j], p[j]);
                    marginal[(i, j)] / (di * dj)
                })
                .collect()
        })
        .collect()
}
