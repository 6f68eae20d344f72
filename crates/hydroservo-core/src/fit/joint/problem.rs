//! The objective of a joint fit: each record laid out for it ([`Prepared`]), the
//! weighted residuals of the records at a point of the coordinates ([`Joint`]), a record's
//! window as sample indices, and the RMS of residuals (m).

use std::cell::RefCell;

use nalgebra::DVector;

use super::{Record, RecordExtras};
use crate::fit::model::{Layout, Times, delayed, respond};
use crate::fit::{FitError, Key, MIN_SAMPLES};
use hydroservo_sim::{Command, InitialBacklash};

/// A record laid out for the objective.
#[derive(Clone)]
pub(super) struct Prepared {
    pub(super) times: Times,
    pub(super) x: Vec<f64>,
    pub(super) from: usize,
    pub(super) command: Command,
    /// The backlash's state at the release.
    pub(super) initial: InitialBacklash,
    /// Residual weight: the noise of reference over the record's.
    pub(super) weight: f64,
    pub(super) noise: f64,
}

/// The objective over some records, with a cache of each record's last two runs (a
/// Jacobian's column of one record's x0 leaves the others' runs as they were).
pub(super) struct Joint<'a> {
    layout: &'a Layout,
    records: Vec<&'a Prepared>,
    /// The shared coordinates held (a validation's), or `None`: they are in p.
    held: Option<Vec<f64>>,
    shared: usize,
    extras: RecordExtras,
    cache: RefCell<Vec<Vec<Cached>>>,
    pub(super) runs: std::cell::Cell<usize>,
}

/// A record's run: its coordinates (shared, x0, offset) and its residuals.
type Cached = (Vec<f64>, DVector<f64>);

/// The residual of a scenario the model refuses (as a single fit's).
const FAR: f64 = 10.0;

impl<'a> Joint<'a> {
    pub(super) fn new(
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
    pub(super) fn own(&self, i: usize) -> usize {
        self.held.as_ref().map_or(self.shared, |_| 0) + i * self.extras.per()
    }

    /// Record i's residuals at its single-record coordinates q (shared, x0), its offset
    /// (coordinate) and its delay (s).
    pub(super) fn record(&self, i: usize, q: &[f64], (offset, delay): (f64, f64)) -> DVector<f64> {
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
    pub(super) fn coordinates(&self, p: &[f64], i: usize) -> (Vec<f64>, (f64, f64)) {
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
    pub(super) fn closures(&self, p: &[f64]) -> usize {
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

    pub(super) fn residuals(&self, p: &[f64]) -> DVector<f64> {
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
pub(super) fn window(rec: &Record) -> Result<(usize, usize), FitError> {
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

pub(super) fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|e| e * e).sum::<f64>() / r.len().max(1) as f64).sqrt()
}
