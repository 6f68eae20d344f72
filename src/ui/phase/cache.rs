//! What the phase views keep between frames for each trace.

use crate::session::phase::{Bounds, Thinned};
use crate::sim::Sample;

/// What the view keeps between frames for each trace: its bounds and its thinned,
/// dash-split trajectory ([`Thinned`]). Neither depends on the rotation, so rotating only
/// re-projects the thinned points; a growing run only adds its new samples; the thinning
/// is redone when the zoom or the data range has changed it by more than 2×.
#[derive(Default)]
pub(super) struct PhaseCache {
    pub entries: Vec<Option<CacheEntry>>,
}

pub(super) struct CacheEntry {
    /// The first sample and the last one counted (to tell a grown trace from another).
    first: Sample,
    last: Sample,
    /// How many samples the bounds hold.
    counted: usize,
    /// The bounds of the samples counted.
    pub bounds: Option<Bounds>,
    thinned: Option<Thinned>,
}

fn same(a: &Sample, b: &Sample) -> bool {
    [a.t, a.x, a.v, a.a].map(f64::to_bits) == [b.t, b.x, b.v, b.a].map(f64::to_bits)
}

/// A sample as the point the views plot (SI): see [`super::Coords`].
pub(super) type PointOf<'a> = &'a dyn Fn(&Sample) -> [f64; 3];

impl CacheEntry {
    fn new(samples: &[Sample], point: PointOf<'_>) -> Option<Self> {
        Some(Self {
            first: *samples.first()?,
            last: *samples.last()?,
            counted: samples.len(),
            bounds: Bounds::of(samples.iter().map(point)),
            thinned: None,
        })
    }

    /// Whether `samples` are the ones counted, maybe grown.
    fn holds_prefix_of(&self, samples: &[Sample]) -> bool {
        samples.first().is_some_and(|s| same(s, &self.first))
            && samples
                .get(self.counted.wrapping_sub(1))
                .is_some_and(|s| same(s, &self.last))
    }

    /// Counts the samples added since.
    fn grow(&mut self, samples: &[Sample], point: PointOf<'_>) {
        if samples.len() > self.counted {
            if let Some(b) = Bounds::of(samples[self.counted..].iter().map(point)) {
                self.bounds = Some(self.bounds.map_or(b, |a| a.union(b)));
            }
            self.counted = samples.len();
            self.last = samples[samples.len() - 1];
        }
    }

    /// The thinned trajectory for voxels of at most `want` (SI per axis): the one kept,
    /// grown by the new samples, if its voxels are within [want/3, want]; else thinned
    /// anew at 2/3 of `want` (so that zooming in 1.5× or out 2× keeps it).
    pub(super) fn thinned(
        &mut self,
        samples: &[Sample],
        want: [f64; 3],
        point: impl Fn(&Sample) -> [f64; 3],
    ) -> &Thinned {
        let fits = |t: &Thinned| {
            let q = t.quantum();
            (0..3).all(|k| q[k] <= want[k] && 3.0 * q[k] >= want[k])
        };
        if !self.thinned.as_ref().is_some_and(fits) {
            self.thinned = None;
        }
        let t = self
            .thinned
            .get_or_insert_with(|| Thinned::new(want.map(|w| w * (2.0 / 3.0))));
        let n = t.consumed();
        if samples.len() > n {
            t.extend(samples[n..].iter().map(|s| (point(s), s.a)));
        }
        t
    }
}

impl PhaseCache {
    /// The entry of trace `i`, renewed unless it holds these samples or a prefix of them
    /// (then grown by the new ones), its points being `point` of the samples; `None` for
    /// no samples. A cache serves one choice of coordinates (the caller keeps one a
    /// choice).
    pub(super) fn entry(
        &mut self,
        i: usize,
        samples: &[Sample],
        point: PointOf<'_>,
    ) -> Option<&mut CacheEntry> {
        if self.entries.len() <= i {
            self.entries.resize_with(i + 1, || None);
        }
        let slot = &mut self.entries[i];
        match slot {
            Some(e) if e.holds_prefix_of(samples) => e.grow(samples, point),
            _ => *slot = CacheEntry::new(samples, point),
        }
        slot.as_mut()
    }

    /// Moves each kept entry to the index of the trace it holds (or a prefix of), so that
    /// traces that shift place (the ghosts of a drag, whose oldest is dropped as a new one
    /// comes) keep their thinning; entries no trace holds are dropped.
    pub(super) fn align<'s>(&mut self, traces: impl IntoIterator<Item = &'s [Sample]>) {
        let mut old = std::mem::take(&mut self.entries);
        self.entries = traces
            .into_iter()
            .map(|samples| {
                old.iter()
                    .position(|e| e.as_ref().is_some_and(|e| e.holds_prefix_of(samples)))
                    .and_then(|j| old[j].take())
            })
            .collect();
    }
}

/// The cache as kept in egui's memory, per view.
pub(super) type SharedCache = std::sync::Arc<egui::mutex::Mutex<PhaseCache>>;

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(x0: f64, n: usize) -> Vec<Sample> {
        (0..n)
            .map(|i| Sample {
                t: i as f64 * 1e-3,
                x: x0 * (1.0 - i as f64 / n as f64),
                v: -x0,
                a: 0.0,
                xk: 0.0,
                mode: crate::sim::Mode::Gap,
                xa: 0.0,
            })
            .collect()
    }

    /// Contract: after `align`, entry `i` is the one kept for trace `i` (with its
    /// thinning) when there was one, and none for a new trace; entries of traces gone
    /// are dropped.
    #[test]
    fn aligned_entries_follow_their_traces() {
        let point: PointOf<'_> = &|s: &Sample| [s.x, s.v, s.a];
        let [a, b, c, d] = [1.0, 2.0, 3.0, 4.0].map(|x0| trace(x0, 50));
        let mut cache = PhaseCache::default();
        for (i, t) in [&a, &b, &c].into_iter().enumerate() {
            let e = cache.entry(i, t, point).unwrap();
            e.thinned(t, [0.01; 3], |s| point(s));
        }
        cache.align([b.as_slice(), c.as_slice(), d.as_slice()]);
        assert_eq!(cache.entries.len(), 3);
        for (i, t) in [&b, &c].into_iter().enumerate() {
            let e = cache.entries[i].as_ref().unwrap();
            assert!(e.holds_prefix_of(t) && e.counted == t.len(), "entry {i}");
            assert!(e.thinned.is_some(), "entry {i} lost its thinning");
        }
        assert!(cache.entries[2].is_none());
        cache.align([a.as_slice()]);
        assert!(cache.entries[0].is_none(), "a's entry was dropped before");
    }
}
