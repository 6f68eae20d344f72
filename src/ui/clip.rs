//! Clipping polylines to a rectangle before they are dashed.
//!
//! A dashed line costs one shape a dash of its *whole* length, drawn or not: egui
//! (`Shape::dashed_line_many`) and egui_plot (`LineStyle::Dashed`) dash every segment
//! before the painter clips to the view. A trajectory that leaves the view far behind (a
//! plot zoomed in 10⁴×, the ghost of a run that diverged drawn at the scale of the run
//! that replaced it) is millions of pixels long, and its dashes exhaust the memory of a
//! 32-bit WebAssembly page. Clipped first, a line costs what it shows.

/// A rectangle `[min, max]` (any units) with `min ≤ max` on both axes; a side may be
/// infinite (no bound on that axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// The lower corner (least x, least y).
    pub min: [f64; 2],
    /// The upper corner (greatest x, greatest y).
    pub max: [f64; 2],
}

impl Window {
    /// The rectangle from its corners.
    pub fn new(min: [f64; 2], max: [f64; 2]) -> Self {
        Self { min, max }
    }

    /// The rectangle grown by `f` times its size on every side (`f` ≥ 0): the tests'
    /// allowance for rounding.
    #[cfg(test)]
    #[must_use]
    pub fn grown(self, f: f64) -> Self {
        let d = [0, 1].map(|k| f * (self.max[k] - self.min[k]));
        Self {
            min: [self.min[0] - d[0], self.min[1] - d[1]],
            max: [self.max[0] + d[0], self.max[1] + d[1]],
        }
    }

    /// Whether `p` lies in the closed rectangle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (0..2).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }
}

/// The part of segment `a`–`b` inside `w`, if any (Liang–Barsky): its ends, and whether
/// each was moved onto the border. Segments with a non-finite end are outside.
fn clip_segment(a: [f64; 2], b: [f64; 2], w: &Window) -> Option<([f64; 2], [f64; 2], bool, bool)> {
    if !(a.iter().chain(&b).all(|v| v.is_finite())) {
        return None;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        for (p, q) in [(-d[k], a[k] - w.min[k]), (d[k], w.max[k] - a[k])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
    let start = if t0 > 0.0 { at(t0) } else { a };
    let end = if t1 < 1.0 { at(t1) } else { b };
    Some((start, end, t0 > 0.0, t1 < 1.0))
}

/// The parts of the polyline `points` inside `w`, each a polyline of at least two points,
/// in order. Inside points are kept exactly; where the line crosses the border it gets a
/// point on the border. A polyline wholly inside comes back whole.
pub fn clip_polyline(points: &[[f64; 2]], w: &Window) -> Vec<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    let mut cur: Vec<[f64; 2]> = Vec::new();
    let mut flush = |cur: &mut Vec<[f64; 2]>| {
        if cur.len() >= 2 {
            out.push(std::mem::take(cur));
        } else {
            cur.clear();
        }
    };
    for s in points.windows(2) {
        match clip_segment(s[0], s[1], w) {
            Some((a, b, entered, left)) => {
                if cur.is_empty() || entered {
                    flush(&mut cur);
                    cur.push(a);
                }
                cur.push(b);
                if left {
                    flush(&mut cur);
                }
            }
            None => flush(&mut cur),
        }
    }
    flush(&mut cur);
    out
}

/// A dashed plot line as egui_plot should get it: clipped, on each axis the user has
/// zoomed or panned (not fitted to the data: `auto` false), to three times the plot's
/// bounds `view` in the last frame (plot units); whole otherwise, so that a plot fitting
/// its bounds to the data still sees all of it.
pub fn for_dashing(
    line: Vec<[f64; 2]>,
    view: &egui_plot::PlotBounds,
    auto: egui::Vec2b,
) -> Vec<Vec<[f64; 2]>> {
    let (min, max) = (view.min(), view.max());
    let mut reach = Window::new([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]);
    for (k, fitted) in [auto.x, auto.y].into_iter().enumerate() {
        let usable = min[k].is_finite() && max[k].is_finite() && min[k] < max[k];
        if !fitted && usable {
            let d = max[k] - min[k];
            reach.min[k] = min[k] - d;
            reach.max[k] = max[k] + d;
        }
    }
    if line.iter().all(|p| reach.contains(*p)) {
        vec![line]
    } else {
        clip_polyline(&line, &reach)
    }
}

/// [`clip_polyline`] for screen points.
pub fn clip_screen(points: &[egui::Pos2], rect: egui::Rect) -> Vec<Vec<egui::Pos2>> {
    let w = Window::new(
        [f64::from(rect.min.x), f64::from(rect.min.y)],
        [f64::from(rect.max.x), f64::from(rect.max.y)],
    );
    let pts: Vec<[f64; 2]> = points
        .iter()
        .map(|p| [f64::from(p.x), f64::from(p.y)])
        .collect();
    clip_polyline(&pts, &w)
        .into_iter()
        .map(|run| {
            run.into_iter()
                .map(|[x, y]| egui::pos2(x as f32, y as f32))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn unit() -> Window {
        Window::new([0.0, 0.0], [1.0, 1.0])
    }

    /// Contract: a line wholly inside is returned unchanged, as one run.
    #[test]
    fn inside_is_unchanged() {
        let line = vec![[0.1, 0.1], [0.5, 0.9], [0.9, 0.2]];
        assert_eq!(clip_polyline(&line, &unit()), vec![line]);
    }

    /// Contract: a segment through the window is cut at both borders.
    #[test]
    fn a_crossing_segment_is_cut_at_the_borders() {
        let runs = clip_polyline(&[[-1.0, 0.5], [2.0, 0.5]], &unit());
        assert_eq!(runs, vec![vec![[0.0, 0.5], [1.0, 0.5]]]);
    }

    /// Contract: a line that leaves and comes back gives two runs; one wholly outside
    /// (or not finite) gives none.
    #[test]
    fn leaving_and_coming_back_splits_the_line() {
        let runs = clip_polyline(&[[0.5, 0.5], [0.5, 3.0], [0.7, 3.0], [0.7, 0.5]], &unit());
        assert_eq!(
            runs,
            vec![vec![[0.5, 0.5], [0.5, 1.0]], vec![[0.7, 1.0], [0.7, 0.5]]]
        );
        assert!(clip_polyline(&[[2.0, 2.0], [3.0, 5.0]], &unit()).is_empty());
        assert!(clip_polyline(&[[0.5, 0.5], [f64::NAN, 0.5]], &unit()).is_empty());
    }

    /// Contract: the length left to dash is at most the window's reach, however far the
    /// line runs outside: a spiral of radius up to 5·10⁵ clipped to a unit window keeps a
    /// length bounded by its turns across it.
    #[test]
    fn a_huge_line_costs_what_it_shows() {
        let spiral: Vec<[f64; 2]> = (0..5000)
            .map(|i| {
                let a = f64::from(i) * 0.1;
                let r = 1.004f64.powi(i) * 1e-3;
                [0.5 + r * a.cos(), 0.5 + r * a.sin()]
            })
            .collect();
        let raw: f64 = spiral.windows(2).map(|s| dist(s[0], s[1])).sum();
        let kept: f64 = clip_polyline(&spiral, &unit())
            .iter()
            .flat_map(|r| r.windows(2).map(|s| dist(s[0], s[1])))
            .sum();
        assert!(raw > 1e6, "raw length {raw}");
        // Each of the 5000 segments crosses the unit square at most once (≤ √2).
        assert!(kept < 5000.0 * 2f64.sqrt() && kept > 1.0, "kept {kept}");
    }

    /// Contract: a plot fitting its bounds to the data gets its lines whole, whatever its
    /// last bounds were (else it could never grow to fit them); a zoomed axis clips to
    /// three times the view.
    #[test]
    fn a_plot_clips_only_the_axes_it_does_not_fit() {
        let view = egui_plot::PlotBounds::from_min_max([-1.0, -1.0], [1.0, 1.0]);
        let line = vec![[0.0, 0.0], [100.0, 0.5], [0.5, 100.0]];
        assert_eq!(
            for_dashing(line.clone(), &view, egui::Vec2b::TRUE),
            vec![line.clone()]
        );
        let zoomed = for_dashing(line.clone(), &view, egui::Vec2b::FALSE);
        assert!(
            zoomed.iter().flatten().all(|p| p[0] <= 3.0 && p[1] <= 3.0),
            "{zoomed:?}"
        );
        // Zoomed in x only: the line may run far in y.
        let x_only = for_dashing(line, &view, egui::Vec2b::new(false, true));
        assert!(x_only.iter().flatten().all(|p| p[0] <= 3.0));
        assert!(x_only.iter().flatten().any(|p| p[1] > 50.0), "{x_only:?}");
    }

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    /// The distance from `p` to the segment `a`–`b`.
    fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let t = if l2 > 0.0 {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        dist(p, [a[0] + t * d[0], a[1] + t * d[1]])
    }

    proptest! {
        /// Contract: every point kept lies in the window (to rounding) and on the input
        /// line; every input point inside the window is kept.
        #[test]
        fn kept_points_are_inside_and_on_the_line(
            pts in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 2..40)
        ) {
            let line: Vec<[f64; 2]> = pts.iter().map(|&(x, y)| [x, y]).collect();
            let w = unit();
            let runs = clip_polyline(&line, &w);
            for p in runs.iter().flatten() {
                prop_assert!(w.grown(1e-12).contains(*p), "{p:?} outside");
                let d = line.windows(2).map(|s| to_segment(*p, s[0], s[1])).fold(f64::INFINITY, f64::min);
                prop_assert!(d < 1e-9, "{p:?} is {d} off the line");
            }
            for p in &line {
                let strictly_inside = (0..2).all(|k| p[k] > 1e-9 && p[k] < 1.0 - 1e-9);
                if strictly_inside {
                    prop_assert!(runs.iter().flatten().any(|q| q == p), "{p:?} dropped");
                }
            }
        }
    }
}
