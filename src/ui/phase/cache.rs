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
}

/// The cache as kept in egui's memory, per view.
pub(super) type SharedCache = std::sync::Arc<egui::mutex::Mutex<PhaseCache>>;
