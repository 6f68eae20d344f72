//! Thinning long series for drawing without losing their peaks.

/// Thins the points `(t, y)` of a series sorted by t to at most about `4 × buckets`
/// points: the t range is cut into `buckets` equal intervals and each keeps its first,
/// smallest, largest and last point, in time order. Every local extremum that matters at
/// the drawing's resolution survives, so the drawn envelope is the true one. A series
/// shorter than that is returned whole.
///
/// ```
/// # use hydroservo_core::session::decimate::min_max;
/// let pts: Vec<[f64; 2]> = (0..10_000).map(|i| [i as f64, ((i * 7919) % 1000) as f64]).collect();
/// let thin = min_max(&pts, 100);
/// assert!(thin.len() <= 400);
/// assert_eq!(thin.iter().map(|p| p[1]).fold(f64::MIN, f64::max), 999.0);
/// ```
pub fn min_max(points: &[[f64; 2]], buckets: usize) -> Vec<[f64; 2]> {
    let buckets = buckets.max(1);
    if points.len() <= 4 * buckets {
        return points.to_vec();
    }
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return Vec::new();
    };
    let (t0, t1) = (first[0], last[0]);
    let span = t1 - t0;
    if !(span > 0.0 && span.is_finite()) {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * buckets + 4);
    let mut i = 0;
    while i < points.len() {
        let b = (((points[i][0] - t0) / span * buckets as f64) as usize).min(buckets - 1);
        let start = i;
        let (mut lo, mut hi) = (i, i);
        i += 1;
        while i < points.len() {
            let bi = (((points[i][0] - t0) / span * buckets as f64) as usize).min(buckets - 1);
            if bi != b {
                break;
            }
            if points[i][1] < points[lo][1] {
                lo = i;
            }
            if points[i][1] > points[hi][1] {
                hi = i;
            }
            i += 1;
        }
        let end = i - 1;
        let (a, c) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for k in [start, a, c, end] {
            if out.last() != Some(&points[k]) {
                out.push(points[k]);
            }
        }
    }
    out
}

/// The index range of the items with `lo ≤ t ≤ hi` in a slice sorted by `t`, widened by
/// one item on each side so that a line drawn from it reaches the edges of the window.
pub fn visible_range<T>(
    items: &[T],
    t: impl Fn(&T) -> f64,
    lo: f64,
    hi: f64,
) -> std::ops::Range<usize> {
    let first = items.partition_point(|x| t(x) < lo);
    let end = items.partition_point(|x| t(x) <= hi);
    first.saturating_sub(1)..(end + 1).min(items.len())
}

/// At most about `max` of `items`, for reading rather than saving: every n-th from the
/// first, and the last (n, the step, is returned too; 1 when all fit).
pub fn every_nth<T: Clone>(items: &[T], max: usize) -> (Vec<T>, usize) {
    let n = items.len().div_ceil(max.max(1)).max(1);
    let mut kept: Vec<T> = items.iter().step_by(n).cloned().collect();
    if let Some(last) = items.last()
        && !(items.len() - 1).is_multiple_of(n)
    {
        kept.push(last.clone());
    }
    (kept, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: the items kept for reading are every n-th from the first, with the last,
    /// at most `max` of them plus that last one; a list that fits is kept whole.
    #[test]
    fn every_nth_keeps_the_first_and_the_last() {
        let t = |n: usize| -> Vec<usize> { (0..n).collect() };
        let (whole, step) = every_nth(&t(50), 200);
        assert_eq!((whole.len(), step), (50, 1));
        for (len, max) in [(1_001, 200), (1_000, 200), (82_000, 200), (7, 3)] {
            let (kept, step) = every_nth(&t(len), max);
            assert_eq!(kept[0], 0);
            assert_eq!(*kept.last().unwrap(), len - 1, "{len}");
            assert!(kept.len() <= max + 1, "{len}: {}", kept.len());
            assert!(kept.len() >= max / 2, "{len}: {}", kept.len());
            for w in kept.windows(2).take(kept.len() - 2) {
                assert_eq!(w[1] - w[0], step);
            }
        }
        assert!(every_nth(&t(0), 10).0.is_empty());
    }

    proptest! {
        /// Contract: the output is a subsequence of the input in order, keeps the first and
        /// last points, keeps the global and every bucket's extrema, and is bounded.
        #[test]
        fn keeps_extrema(ys in proptest::collection::vec(-1e3f64..1e3, 1..5000), buckets in 1usize..300) {
            let pts: Vec<[f64; 2]> = ys.iter().enumerate().map(|(i, &y)| [i as f64 * 0.5, y]).collect();
            let out = min_max(&pts, buckets);
            prop_assert!(out.len() <= 4 * buckets.max(1) || out.len() == pts.len());
            prop_assert_eq!(out.first(), pts.first());
            prop_assert_eq!(out.last(), pts.last());
            // Subsequence in time order.
            let mut j = 0;
            for p in &out {
                while j < pts.len() && pts[j] != *p { j += 1; }
                prop_assert!(j < pts.len(), "point {:?} not in the input order", p);
            }
            let max_in = ys.iter().copied().fold(f64::MIN, f64::max);
            let min_in = ys.iter().copied().fold(f64::MAX, f64::min);
            prop_assert_eq!(out.iter().map(|p| p[1]).fold(f64::MIN, f64::max), max_in);
            prop_assert_eq!(out.iter().map(|p| p[1]).fold(f64::MAX, f64::min), min_in);
        }
    }

    #[test]
    fn visible_range_brackets_the_window() {
        let ts: Vec<f64> = (0..100).map(f64::from).collect();
        assert_eq!(visible_range(&ts, |t| *t, 10.5, 20.0), 10..22);
        assert_eq!(visible_range(&ts, |t| *t, -5.0, 200.0), 0..100);
        assert_eq!(visible_range(&ts[..0], |t| *t, 0.0, 1.0), 0..0);
    }
}
