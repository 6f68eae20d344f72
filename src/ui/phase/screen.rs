//! From phase space to the screen: the affine projection of SI points, and the
//! screen-space decimation that draws a path retraced many times once.

use egui::{Pos2, Rect, Shape, Stroke, pos2};

use super::{DASH, GAP};
use crate::session::phase::{Bounds, Camera, Piece};
use crate::ui::clip::clip_screen;

/// The projection from phase space (SI) to the screen: the normalisation to the data
/// bounds and the camera's rotation (computed once per frame with nalgebra) folded into
/// one affine map applied as plain scalars per point.
pub(super) struct Projector {
    /// Rows of the map: screen right and screen down in pixels (up negated, since screen
    /// y grows downwards), towards the viewer in normalised units; each with its offset.
    right: ([f64; 3], f64),
    down: ([f64; 3], f64),
    towards: ([f64; 3], f64),
}

impl Projector {
    pub(super) fn new(camera: Camera, bounds: &Bounds, centre: Pos2, scale: f32) -> Self {
        let m = camera.rotation();
        let m = m.matrix();
        let k = f64::from(scale) * camera.zoom;
        let row = |r: usize, f: f64, c: f64| {
            let w = [0, 1, 2].map(|j| m[(r, j)] * f / bounds.half_extent(j));
            let off = c - (0..3).map(|j| w[j] * bounds.centre(j)).sum::<f64>();
            (w, off)
        };
        Self {
            right: row(0, k, f64::from(centre.x)),
            down: row(1, -k, f64::from(centre.y)),
            towards: row(2, 1.0, 0.0),
        }
    }

    #[inline]
    fn apply(row: &([f64; 3], f64), p: [f64; 3]) -> f64 {
        let r = &row.0;
        row.1 + r[0] * p[0] + r[1] * p[1] + r[2] * p[2]
    }

    /// Screen position of a point of phase space (SI).
    #[inline]
    pub(super) fn screen(&self, p: [f64; 3]) -> Pos2 {
        pos2(
            Self::apply(&self.right, p) as f32,
            Self::apply(&self.down, p) as f32,
        )
    }

    /// Depth towards the viewer of a point (SI), in normalised units (within ±√3 in the
    /// data box).
    #[inline]
    fn depth(&self, p: [f64; 3]) -> f64 {
        Self::apply(&self.towards, p)
    }
}

/// A projected, screen-decimated piece ready to paint: the polylines that cover new
/// pixels, and the kept points with their sample positions (for hover).
pub(super) struct ScreenPiece {
    pub dashed: bool,
    runs: Vec<Vec<Pos2>>,
    /// The kept points on screen with their sample positions.
    pub kept: Vec<(Pos2, f64)>,
    /// Depth towards the viewer, normalised (within ±√3 in the data box).
    pub depth: f64,
}

/// Which screen cells a trace has already drawn over, so that a path retraced (a limit
/// cycle run for many periods, a slow spiral) is drawn once: a segment between two cells
/// that were both covered before is dropped.
pub struct Coverage {
    origin: Pos2,
    cell: f32,
    width: usize,
    height: usize,
    bits: Vec<u64>,
}

impl Coverage {
    /// An empty grid over `rect` with square cells of `cell` points.
    pub fn new(rect: Rect, cell: f32) -> Self {
        let width = (rect.width() / cell).ceil().max(1.0) as usize;
        let height = (rect.height() / cell).ceil().max(1.0) as usize;
        Self {
            origin: rect.min,
            cell,
            width,
            height,
            bits: vec![0; (width * height).div_ceil(64)],
        }
    }

    /// The cell (column, row) of `p`, if on the grid.
    fn cell_of(&self, p: Pos2) -> Cell {
        let x = (p.x - self.origin.x) / self.cell;
        let y = (p.y - self.origin.y) / self.cell;
        if x >= 0.0 && y >= 0.0 && (x as usize) < self.width && (y as usize) < self.height {
            Some((x as usize, y as usize))
        } else {
            None
        }
    }

    /// Whether a cell is covered (off the grid: no).
    fn covered(&self, cell: Cell) -> bool {
        cell.is_some_and(|(x, y)| {
            let i = y * self.width + x;
            self.bits[i / 64] & (1u64 << (i % 64)) != 0
        })
    }

    /// Marks a cell; true if it was not covered before (or is off the grid).
    fn mark(&mut self, cell: Cell) -> bool {
        match cell {
            None => true,
            Some((x, y)) => {
                let i = y * self.width + x;
                let (w, b) = (i / 64, 1u64 << (i % 64));
                let fresh = self.bits[w] & b == 0;
                self.bits[w] |= b;
                fresh
            }
        }
    }
}

/// A cell (column, row) of a [`Coverage`] grid; `None` off the grid.
type Cell = Option<(usize, usize)>;

/// Screen cell size (points) of the decimation.
pub(super) const CELL: f32 = 1.5;

/// Projects a thinned piece and decimates it again in screen space: points in the cell of
/// the last kept point are dropped, and so are segments whose ends and inner points (at
/// most two cells apart) the trace had already covered (what the projection made
/// overlap). The piece's end points
/// are always kept, so that the dash boundaries (at ẍ = 0) stay exact. `flat` puts the
/// points on a base plane (axis, SI value) for the shadows.
pub(super) fn project_piece(
    piece: &Piece,
    pr: &Projector,
    cov: &mut Coverage,
    flat: Option<(usize, f64)>,
) -> ScreenPiece {
    let flatten = |mut p: [f64; 3]| {
        if let Some((k, v)) = flat {
            p[k] = v;
        }
        p
    };
    // The piece's depth (for the depth cue) from its two ends and its middle.
    let depth = match (
        piece.points.first(),
        piece.points.get(piece.points.len() / 2),
        piece.points.last(),
    ) {
        (Some(a), Some(b), Some(c)) => (pr.depth(*a) + pr.depth(*b) + pr.depth(*c)) / 3.0,
        _ => 0.0,
    };
    let want_kept = flat.is_none();
    let n = piece.points.len();
    let mut runs: Vec<Vec<Pos2>> = Vec::new();
    let mut cur: Vec<Pos2> = Vec::new();
    let mut kept = Vec::new();
    let mut last: Option<(Pos2, Cell, bool)> = None;
    for (i, (&p, &a)) in piece.points.iter().zip(&piece.at).enumerate() {
        let end = i + 1 == n;
        let s = pr.screen(flatten(p));
        let cell = cov.cell_of(s);
        if let Some((_, last_cell, _)) = last
            && cell.is_some()
            && cell == last_cell
            && !end
        {
            continue;
        }
        let fresh = cov.mark(cell);
        if want_kept {
            kept.push((s, a));
        }
        match last {
            None => cur.push(s),
            Some((prev, prev_cell, prev_fresh)) => {
                // Points inside the segment at most 2 cells apart: it is dropped only
                // if they are covered too, and they are covered once it is drawn.
                let span = match (cell, prev_cell) {
                    (Some((x, y)), Some((px, py))) => x.abs_diff(px).max(y.abs_diff(py)),
                    _ => 0,
                };
                let m = span.div_ceil(2).max(1);
                let inner = |j: usize| prev + (s - prev) * (j as f32 / m as f32);
                let draw = fresh
                    || prev_fresh
                    || cell.is_none()
                    || (1..m).any(|j| !cov.covered(cov.cell_of(inner(j))));
                if draw {
                    for j in 1..m {
                        let c = cov.cell_of(inner(j));
                        cov.mark(c);
                    }
                    if cur.is_empty() {
                        cur.push(prev);
                    }
                    cur.push(s);
                } else if cur.len() >= 2 {
                    runs.push(std::mem::take(&mut cur));
                } else {
                    cur.clear();
                }
            }
        }
        last = Some((s, cell, fresh));
    }
    if cur.len() >= 2 {
        runs.push(cur);
    }
    ScreenPiece {
        dashed: piece.dashed,
        runs,
        kept,
        depth,
    }
}

/// Paints a projected piece in `clip` (the view's rect): dashed pieces are clipped to it
/// first, so that a trajectory running far outside costs only what shows (see
/// [`crate::ui::clip`]).
pub(super) fn paint_piece(shapes: &mut Vec<Shape>, p: &ScreenPiece, stroke: Stroke, clip: Rect) {
    let clip = clip.expand(stroke.width + 1.0);
    for run in &p.runs {
        if p.dashed {
            if run.iter().all(|q| clip.contains(*q)) {
                Shape::dashed_line_many(run, stroke, DASH, GAP, shapes);
            } else {
                for part in clip_screen(run, clip) {
                    Shape::dashed_line_many(&part, stroke, DASH, GAP, shapes);
                }
            }
        } else {
            shapes.push(Shape::line(run.clone(), stroke));
        }
    }
}
