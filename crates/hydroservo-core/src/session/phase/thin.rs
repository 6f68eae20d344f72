//! The trajectory as drawn: split into solid (ẍ ≥ 0) and dashed (ẍ < 0) pieces exactly
//! at ẍ = 0, and thinned for drawing independently of the camera.

/// A piece of a trajectory drawn with one style.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// ẍ < 0 along the piece: drawn dashed.
    pub dashed: bool,
    /// The points, in order; the first and last may be interpolated split points.
    pub points: Vec<[f64; 3]>,
    /// For each point, the index of the sample it is, or the fractional position between
    /// two samples of a split point (for hover and time lookup).
    pub at: Vec<f64>,
}

/// Where ẍ = 0 between two samples whose ẍ, `a0` and `a1`, are of opposite signs: the
/// fraction s ∈ [0, 1] of the way from `p` to `q` and the point there, by linear
/// interpolation.
fn zero_crossing(p: [f64; 3], a0: f64, q: [f64; 3], a1: f64) -> (f64, [f64; 3]) {
    // a0 and a1 straddle zero, so a0 − a1 ≠ 0.
    let s = (a0 / (a0 - a1)).clamp(0.0, 1.0);
    (s, [0, 1, 2].map(|k| p[k] + s * (q[k] - p[k])))
}

/// Splits a polyline into maximal pieces of constant style: dashed where the acceleration
/// `accel` is negative, solid where it is ≥ 0. Where the sign changes between two
/// samples, the split point is placed at the linear interpolation of ẍ = 0 and ends one
/// piece and starts the next. Every segment of the input lies in exactly one piece.
pub fn split_dashed(points: &[[f64; 3]], accel: &[f64]) -> Vec<Piece> {
    let n = points.len().min(accel.len());
    let mut out: Vec<Piece> = Vec::new();
    if n == 0 {
        return out;
    }
    let neg = |a: f64| a < 0.0;
    let mut cur = Piece {
        dashed: neg(accel[0]),
        points: vec![points[0]],
        at: vec![0.0],
    };
    for i in 1..n {
        let (a0, a1) = (accel[i - 1], accel[i]);
        if neg(a0) != neg(a1) {
            let (s, split) = zero_crossing(points[i - 1], a0, points[i], a1);
            cur.points.push(split);
            cur.at.push(i as f64 - 1.0 + s);
            let next = Piece {
                dashed: neg(a1),
                points: vec![split],
                at: vec![i as f64 - 1.0 + s],
            };
            out.push(std::mem::replace(&mut cur, next));
        }
        cur.points.push(points[i]);
        cur.at.push(i as f64);
    }
    out.push(cur);
    out
}

/// A trajectory thinned for drawing, independently of the camera: the points are binned
/// into voxels of `quantum` (per axis, in the points' units), a point in the voxel of the
/// last kept point is dropped, and a segment is dropped too when the drawing already
/// covers the voxels of its ends and of points inside it at most two voxels apart, so
/// that a path retraced many times (a limit cycle, a slow spiral) is kept about once.
/// Split points at ẍ = 0 (as [`split_dashed`] places them) are always kept, so the
/// dashes switch exactly where they should.
///
/// Every covered voxel holds a point of the drawing, so no input point is farther than
/// one voxel diagonal d from it, and no point of an input segment farther than 2d; an
/// orthographic projection at s pixels per unit turns that into at most 2·s·d pixels,
/// whatever the rotation.
///
/// Samples can be added as a run grows ([`Thinned::extend`]); adding them in pieces gives
/// the same result as adding them at once.
#[derive(Debug, Clone)]
pub struct Thinned {
    quantum: [f64; 3],
    runs: Vec<Piece>,
    /// The last run ends at the last kept vertex (the next drawn segment continues it).
    open: bool,
    covered: rustc_hash::FxHashSet<[i64; 3]>,
    /// The last input sample: point, ẍ, position.
    prev: Option<([f64; 3], f64, f64)>,
    /// The last kept vertex.
    kept: Option<Kept>,
    /// The last input vertex when it was dropped (drawn as a short tail segment).
    tail: Option<([f64; 3], f64)>,
    consumed: usize,
}

fn voxel_of(q: [f64; 3], p: [f64; 3]) -> [i64; 3] {
    [0, 1, 2].map(|k| (p[k] / q[k]).floor() as i64)
}

/// Largest spacing, in voxels along any axis, of the points that test and mark the
/// inside of a segment.
const STRIDE: u64 = 2;

/// Most inner points tested in one segment.
const MAX_INNER: u64 = 256;

#[derive(Debug, Clone, Copy)]
struct Kept {
    point: [f64; 3],
    at: f64,
    voxel: [i64; 3],
    fresh: bool,
    /// Style of the segments after this vertex (ẍ < 0: dashed).
    dashed: bool,
}

impl Thinned {
    /// An empty thinned trajectory with voxels of `quantum` per axis (a non-positive or
    /// non-finite entry is taken as 1).
    pub fn new(quantum: [f64; 3]) -> Self {
        Self {
            quantum: quantum.map(|q| if q.is_finite() && q > 0.0 { q } else { 1.0 }),
            runs: Vec::new(),
            open: false,
            covered: rustc_hash::FxHashSet::default(),
            prev: None,
            kept: None,
            tail: None,
            consumed: 0,
        }
    }

    /// The voxel size per axis.
    pub fn quantum(&self) -> [f64; 3] {
        self.quantum
    }

    /// How many samples have been added.
    pub fn consumed(&self) -> usize {
        self.consumed
    }

    /// The drawn runs, in order; each is continuous and of one style. The last input
    /// point, when it was dropped, is in [`Thinned::tail`].
    pub fn runs(&self) -> &[Piece] {
        &self.runs
    }

    /// The segment from the last kept vertex to the last input point, when that point was
    /// dropped (so that a growing trail reaches its current point).
    pub fn tail(&self) -> Option<Piece> {
        let (k, (p, at)) = (self.kept?, self.tail?);
        Some(Piece {
            dashed: k.dashed,
            points: vec![k.point, p],
            at: vec![k.at, at],
        })
    }

    /// The drawn vertices, the tail's end included.
    pub fn vertex_count(&self) -> usize {
        self.runs.iter().map(|r| r.points.len()).sum::<usize>() + usize::from(self.tail.is_some())
    }

    fn voxel(&self, p: [f64; 3]) -> [i64; 3] {
        voxel_of(self.quantum, p)
    }

    /// Adds the next samples: points and their ẍ, in time order. A non-finite point
    /// breaks the trajectory there.
    pub fn extend(&mut self, samples: impl IntoIterator<Item = ([f64; 3], f64)>) {
        for (p, a) in samples {
            let at = self.consumed as f64;
            self.consumed += 1;
            if !(p.iter().all(|v| v.is_finite()) && a.is_finite()) {
                self.prev = None;
                self.kept = None;
                self.tail = None;
                self.open = false;
                continue;
            }
            let neg = a < 0.0;
            match self.prev {
                None => {
                    self.vertex(p, at, neg, neg, true);
                }
                Some((q, b, bt)) => {
                    if (b < 0.0) != neg {
                        let (s, split) = zero_crossing(q, b, p, a);
                        self.vertex(split, bt + s * (at - bt), b < 0.0, neg, true);
                    }
                    self.vertex(p, at, neg, neg, false);
                }
            }
            self.prev = Some((p, a, at));
        }
    }

    /// One vertex: `before` is the style of the segment reaching it, `after` of the next.
    /// Unless `keep`, a vertex in the voxel of the last kept one is dropped (it becomes
    /// the tail).
    fn vertex(&mut self, p: [f64; 3], at: f64, before: bool, after: bool, keep: bool) {
        let voxel = self.voxel(p);
        if !keep && self.kept.is_some_and(|k| k.voxel == voxel) {
            self.tail = Some((p, at));
            return;
        }
        self.tail = None;
        let fresh = self.covered.insert(voxel);
        match self.kept {
            None => self.open = false,
            Some(k) => self.segment(k, p, at, voxel, fresh, before),
        }
        self.kept = Some(Kept {
            point: p,
            at,
            voxel,
            fresh,
            dashed: after,
        });
    }

    /// The segment from the last kept vertex `k` to `p` (in `voxel`, `fresh` if that was
    /// not covered), of style `dashed`: drawn, continuing the last run if it can, or
    /// dropped when the drawing already covers it.
    fn segment(
        &mut self,
        k: Kept,
        p: [f64; 3],
        at: f64,
        voxel: [i64; 3],
        fresh: bool,
        dashed: bool,
    ) {
        // Points inside the segment, at most STRIDE voxels apart: a segment with both
        // ends in covered voxels is dropped only if these are all covered too; a drawn
        // segment covers them.
        let span = (0..3)
            .map(|i| (voxel[i] - k.voxel[i]).unsigned_abs())
            .max()
            .unwrap_or(0);
        let m = span.div_ceil(STRIDE).max(1);
        // A segment across more than MAX_INNER·STRIDE voxels is drawn without looking
        // inside it (it is long on screen at any zoom that made the voxels this small).
        let long = m > MAX_INNER;
        let m = if long { 1 } else { m };
        let q = self.quantum;
        let inner = |j: u64| {
            let s = j as f64 / m as f64;
            voxel_of(q, [0, 1, 2].map(|i| k.point[i] + s * (p[i] - k.point[i])))
        };
        let draw = long || fresh || k.fresh || (1..m).any(|j| !self.covered.contains(&inner(j)));
        if !draw {
            self.open = false;
            return;
        }
        for j in 1..m {
            self.covered.insert(inner(j));
        }
        match self.runs.last_mut() {
            Some(run) if self.open && run.dashed == dashed => {
                run.points.push(p);
                run.at.push(at);
            }
            _ => self.runs.push(Piece {
                dashed,
                points: vec![k.point, p],
                at: vec![k.at, at],
            }),
        }
        self.open = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn lerp_accel(accel: &[f64], at: f64) -> f64 {
        let i = at.floor() as usize;
        let s = at - i as f64;
        if i + 1 >= accel.len() {
            return accel[accel.len() - 1];
        }
        accel[i] + s * (accel[i + 1] - accel[i])
    }

    fn segment_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
        let ab = [0, 1, 2].map(|k| b[k] - a[k]);
        let ap = [0, 1, 2].map(|k| p[k] - a[k]);
        let l2: f64 = ab.iter().map(|v| v * v).sum();
        let t = if l2 > 0.0 {
            ((0..3).map(|k| ab[k] * ap[k]).sum::<f64>() / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (0..3)
            .map(|k| (ap[k] - t * ab[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    fn thinned_of(points: &[[f64; 3]], accel: &[f64], q: f64) -> Thinned {
        let mut t = Thinned::new([q; 3]);
        t.extend(points.iter().copied().zip(accel.iter().copied()));
        t
    }

    /// Contract: a circle traced 50 times is kept about once (retraced segments dropped),
    /// and a single pass is thinned to about one vertex per voxel along its length.
    #[test]
    fn thinning_keeps_a_retraced_loop_once() {
        let turn = 2000;
        let (points, accel): (Vec<[f64; 3]>, Vec<f64>) = (0..50 * turn)
            .map(|i| {
                let w = 2.0 * std::f64::consts::PI * i as f64 / turn as f64;
                ([w.cos(), w.sin(), -w.cos()], -w.cos())
            })
            .unzip();
        let once = thinned_of(&points[..=turn], &accel[..=turn], 0.01);
        let many = thinned_of(&points, &accel, 0.01);
        let (n1, n50) = (once.vertex_count(), many.vertex_count());
        // The loop is 2π√1.5 ≈ 7.7 long: some hundreds of 0.01 voxels.
        assert!((300..2000).contains(&n1), "one pass: {n1} vertices");
        assert!(
            n50 < 2 * n1,
            "50 passes: {n50} vertices against {n1} for one"
        );
        // Sparse samples (47.3 per turn, a new phase each turn, as a run sampled at
        // intervals that do not divide the period): the chords are retraced too.
        let sparse: Vec<([f64; 3], f64)> = (0..4730)
            .map(|i| {
                let w = 2.0 * std::f64::consts::PI * f64::from(i) / 47.3;
                ([w.cos(), w.sin(), -w.cos()], -w.cos())
            })
            .collect();
        let mut t = Thinned::new([0.01; 3]);
        t.extend(sparse.iter().copied());
        let ns = t.vertex_count();
        assert!(ns < 2 * n1, "100 sparse passes: {ns} vertices against {n1}");
    }

    /// Contract: a long segment between two voxels that were both covered before (here
    /// the diagonal of a square already drawn) is still drawn.
    #[test]
    fn thinning_keeps_a_new_long_segment_between_covered_voxels() {
        let sq = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let points = [sq[0], sq[1], sq[2], sq[3], sq[0], sq[2]];
        let t = thinned_of(&points, &[1.0; 6], 0.1);
        let centre = [0.5, 0.5, 0.0];
        let d = t
            .runs()
            .iter()
            .flat_map(|r| r.points.windows(2))
            .map(|e| segment_distance(centre, e[0], e[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-12, "the diagonal is missing: {d}");
    }

    proptest! {
        /// Contract of the thinning: adding samples in two parts equals adding them at
        /// once; every input point lies within one voxel diagonal of the drawing, and
        /// every point of an input segment within two; each
        /// drawn run has one style, the style of every sample it spans (ẍ < 0: dashed),
        /// and its fractional vertices are split points where the interpolated ẍ = 0.
        #[test]
        fn thinning_is_faithful(
            samples in proptest::collection::vec(((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), prop_oneof![-1.0f64..1.0, Just(0.0)]), 1..150),
            q in 0.01f64..0.5,
            cut in 0usize..150,
            walk in any::<bool>(),
        ) {
            // A random walk, so that consecutive points are near (as samples are), or
            // jumps inside a small box, so that paths cross and revisit voxels.
            let mut pos = [0.0; 3];
            let points: Vec<[f64; 3]> = samples.iter().map(|((x, y, z), _)| {
                if walk {
                    pos = [pos[0] + 0.1 * x, pos[1] + 0.1 * y, pos[2] + 0.1 * z];
                    pos
                } else {
                    [0.1 * x, 0.1 * y, 0.1 * z]
                }
            }).collect();
            let accel: Vec<f64> = samples.iter().map(|(_, a)| *a).collect();
            let all = thinned_of(&points, &accel, q);
            let cut = cut.min(points.len());
            let mut parts = Thinned::new([q; 3]);
            parts.extend(points[..cut].iter().copied().zip(accel[..cut].iter().copied()));
            parts.extend(points[cut..].iter().copied().zip(accel[cut..].iter().copied()));
            prop_assert_eq!(all.runs(), parts.runs());
            prop_assert_eq!(all.tail(), parts.tail());
            prop_assert_eq!(all.consumed(), points.len());

            let drawn: Vec<Piece> = all.runs().iter().cloned().chain(all.tail()).collect();
            let vertices: Vec<[f64; 3]> = drawn.iter().flat_map(|r| r.points.iter().copied()).collect();
            let diagonal = q * 3f64.sqrt() * (1.0 + 1e-9);
            if points.len() >= 2 && vertices.is_empty() {
                // Everything in one voxel: only possible if the points are that close.
                for p in &points {
                    let d = (0..3).map(|k| (p[k] - points[0][k]).powi(2)).sum::<f64>().sqrt();
                    prop_assert!(d <= diagonal);
                }
            } else if points.len() >= 2 {
                let nearest = |p: [f64; 3]| drawn.iter().flat_map(|r| r.points.windows(2)).map(|e| segment_distance(p, e[0], e[1])).fold(f64::INFINITY, f64::min);
                for p in &points {
                    let d = nearest(*p);
                    prop_assert!(d <= diagonal, "point {:?} is {} from the drawing (q = {})", p, d, q);
                }
                // No segment is lost: points along every input segment are near what is
                // drawn (a dropped segment joins two adjacent voxels, inside a 2×2×2 box).
                for w in points.windows(2) {
                    let len = (0..3).map(|k| (w[1][k] - w[0][k]).powi(2)).sum::<f64>().sqrt();
                    let steps = (len / q).ceil() as usize + 1;
                    for j in 0..=steps {
                        let s = j as f64 / steps as f64;
                        let p = [0, 1, 2].map(|k| w[0][k] + s * (w[1][k] - w[0][k]));
                        let d = nearest(p);
                        prop_assert!(d <= 2.0 * diagonal, "a point of an input segment is {} from the drawing (q = {})", d, q);
                    }
                }
            }
            for run in &drawn {
                prop_assert!(run.points.len() >= 2);
                for w in run.at.windows(2) {
                    prop_assert!(w[1] >= w[0]);
                    let first = w[0].ceil() as usize;
                    let last = (w[1].floor() as usize).min(points.len() - 1);
                    for (i, &a) in accel.iter().enumerate().take(last + 1).skip(first) {
                        prop_assert!(a == 0.0 || (a < 0.0) == run.dashed, "sample {} ẍ {} in a run dashed = {}", i, a, run.dashed);
                    }
                }
                for &at in &run.at {
                    if at.fract() != 0.0 {
                        let a = lerp_accel(&accel, at);
                        prop_assert!(a.abs() <= 1e-9, "ẍ at split = {}", a);
                    }
                }
            }
        }
    }

    proptest! {
        /// Contract: pieces are dashed exactly where ẍ < 0; split points lie at the linear
        /// interpolation of ẍ = 0; no segment is lost or doubled (the pieces' positions
        /// cover [0, n − 1] once, in order, and their lengths add up to the polyline's).
        #[test]
        fn dash_split_is_exact(samples in proptest::collection::vec(((-1e3f64..1e3, -1e3f64..1e3, -1e3f64..1e3), prop_oneof![-1e2f64..1e2, Just(0.0)]), 1..200)) {
            let points: Vec<[f64; 3]> = samples.iter().map(|((x, y, z), _)| [*x, *y, *z]).collect();
            let accel: Vec<f64> = samples.iter().map(|(_, a)| *a).collect();
            let pieces = split_dashed(&points, &accel);
            let n = points.len();
            prop_assert!(!pieces.is_empty());
            prop_assert_eq!(pieces[0].at[0], 0.0);
            prop_assert_eq!(*pieces.last().unwrap().at.last().unwrap(), (n - 1) as f64);
            let len = |pts: &[[f64; 3]]| pts.windows(2).map(|w| {
                ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2) + (w[1][2] - w[0][2]).powi(2)).sqrt()
            }).sum::<f64>();
            let total: f64 = pieces.iter().map(|p| len(&p.points)).sum();
            prop_assert!((total - len(&points)).abs() <= 1e-9 * (1.0 + len(&points)));
            for (k, piece) in pieces.iter().enumerate() {
                prop_assert_eq!(piece.points.len(), piece.at.len());
                // Positions increase through the piece.
                for w in piece.at.windows(2) {
                    prop_assert!(w[1] >= w[0]);
                }
                // Every original sample inside the piece has the piece's sign.
                for &at in &piece.at {
                    if at.fract() == 0.0 && at > piece.at[0] && at < *piece.at.last().unwrap() {
                        prop_assert_eq!(accel[at as usize] < 0.0, piece.dashed);
                    }
                }
                // The midpoint of every segment of the piece has the piece's sign (or ẍ = 0).
                for w in piece.at.windows(2) {
                    if w[1] > w[0] {
                        let mid = lerp_accel(&accel, 0.5 * (w[0] + w[1]));
                        prop_assert!(mid == 0.0 || (mid < 0.0) == piece.dashed, "piece {} mid ẍ {}", k, mid);
                    }
                }
                // Consecutive pieces alternate and meet at a split point where ẍ = 0.
                if k + 1 < pieces.len() {
                    let next = &pieces[k + 1];
                    prop_assert_ne!(piece.dashed, next.dashed);
                    prop_assert_eq!(piece.points.last(), next.points.first());
                    let at = *piece.at.last().unwrap();
                    prop_assert_eq!(at, next.at[0]);
                    let a = lerp_accel(&accel, at);
                    let scale = accel.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    prop_assert!(a.abs() <= 1e-9 * scale.max(1.0), "ẍ at split = {}", a);
                    // The split point is the interpolated point of the polyline.
                    let i = at.floor() as usize;
                    let s = at - i as f64;
                    if i + 1 < n {
                        let got = piece.points.last().unwrap();
                        for (c, g) in got.iter().enumerate() {
                            let want = points[i][c] + s * (points[i + 1][c] - points[i][c]);
                            prop_assert!((g - want).abs() <= 1e-9 * (1.0 + want.abs()));
                        }
                    }
                }
            }
        }
    }
}
