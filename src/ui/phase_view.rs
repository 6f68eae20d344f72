//! The phase-space view: trajectories in (x, y = ẋ, z = ẍ) drawn in an orthographic
//! axonometric projection (isometric by default), dashed where ẍ < 0, with shadows on
//! the base planes; and the 2D projections y(x) and z(y) with egui_plot.
//!
//! The geometry (camera, scaling, dash splitting) is in [`crate::session::phase`]; this
//! module only paints it and turns the pointer into camera moves.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Ui, Vec2, pos2, vec2};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use crate::session::phase::{Bounds, Camera, Piece, Plane, Thinned};
use crate::sim::Sample;

/// Display units of the three axes (per SI unit) and their labels.
const SCALE: [f64; 3] = [1e6, 1e3, 1.0];
const LABELS: [&str; 3] = ["x (µm)", "y = dx/dt (mm/s)", "z = d²x/dt² (m/s²)"];

/// Dash and gap lengths on screen (points), whatever the zoom.
pub const DASH: f32 = 6.0;
/// Gap between dashes (points).
pub const GAP: f32 = 4.0;

/// One trajectory to draw.
pub struct Trace<'a> {
    /// Legend name.
    pub name: &'a str,
    /// Line colour.
    pub color: Color32,
    /// The samples, in time order.
    pub samples: &'a [Sample],
    /// Drawn (hidden traces keep their legend entry, faint, to be shown again).
    pub visible: bool,
}

/// The view's options, kept by the app.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Options {
    /// The camera.
    pub camera: Camera,
    /// Draw the trajectories' shadows on the three base planes.
    pub shadows: bool,
    /// Draw the bounding box.
    pub bounding_box: bool,
    /// Fade the far pieces.
    pub depth_cue: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            camera: Camera::isometric(),
            shadows: true,
            bounding_box: true,
            depth_cue: true,
        }
    }
}

/// The buttons above the view: camera snaps, drawing options and PNG export; true when
/// a PNG of the view is asked for.
pub fn toolbar(ui: &mut Ui, o: &mut Options) -> bool {
    let mut png = false;
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Isometric")
            .on_hover_text("The paper's isometric view (also: double-click the view)")
            .clicked()
        {
            o.camera = Camera::isometric();
        }
        for (label, plane, tip) in [
            (
                "x–y plane",
                Plane::XY,
                "Look square on at the (x, y = dx/dt) plane",
            ),
            (
                "y–z plane",
                Plane::YZ,
                "Look square on at the (y = dx/dt, z = d²x/dt²) plane",
            ),
            (
                "x–z plane",
                Plane::XZ,
                "Look square on at the (x, z = d²x/dt²) plane",
            ),
        ] {
            if ui.button(label).on_hover_text(tip).clicked() {
                o.camera = o.camera.snapped(plane);
            }
        }
        ui.checkbox(&mut o.shadows, "Shadows").on_hover_text(
            "Projections of the trajectories onto the three base planes (Fig. 9 a', b', c')",
        );
        ui.checkbox(&mut o.bounding_box, "Box")
            .on_hover_text("The box of the data ranges");
        ui.checkbox(&mut o.depth_cue, "Depth cue")
            .on_hover_text("Far parts of the trajectories are drawn fainter");
        png = ui
            .button("PNG")
            .on_hover_text("Save the view as a PNG image (phase-space.png)")
            .clicked();
    });
    png
}

/// The projection from phase space (SI) to the screen: the normalisation to the data
/// bounds and the camera's rotation (computed once per frame with nalgebra) folded into
/// one affine map applied as plain scalars per point.
struct Projector {
    /// Rows of the map: screen right and screen down in pixels (up negated, since screen
    /// y grows downwards), towards the viewer in normalised units; each with its offset.
    right: ([f64; 3], f64),
    down: ([f64; 3], f64),
    towards: ([f64; 3], f64),
}

impl Projector {
    fn new(camera: Camera, bounds: &Bounds, centre: Pos2, scale: f32) -> Self {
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
    fn screen(&self, p: [f64; 3]) -> Pos2 {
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
struct ScreenPiece {
    dashed: bool,
    runs: Vec<Vec<Pos2>>,
    kept: Vec<(Pos2, f64)>,
    depth: f64,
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
const CELL: f32 = 1.5;

/// Projects a thinned piece and decimates it again in screen space: points in the cell of
/// the last kept point are dropped, and so are segments whose ends and inner points (at
/// most two cells apart) the trace had already covered (what the projection made
/// overlap). The piece's end points
/// are always kept, so that the dash boundaries (at ẍ = 0) stay exact. `flat` puts the
/// points on a base plane (axis, SI value) for the shadows.
fn project_piece(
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

fn paint_piece(shapes: &mut Vec<Shape>, p: &ScreenPiece, stroke: Stroke) {
    for run in &p.runs {
        if p.dashed {
            Shape::dashed_line_many(run, stroke, DASH, GAP, shapes);
        } else {
            shapes.push(Shape::line(run.clone(), stroke));
        }
    }
}

/// What the view keeps between frames for each trace: its bounds and its thinned,
/// dash-split trajectory ([`Thinned`]). Neither depends on the rotation, so rotating only
/// re-projects the thinned points; a growing run only adds its new samples; the thinning
/// is redone when the zoom or the data range has changed it by more than 2×.
#[derive(Default)]
struct PhaseCache {
    entries: Vec<Option<CacheEntry>>,
}

struct CacheEntry {
    /// The first sample and the last one counted (to tell a grown trace from another).
    first: Sample,
    last: Sample,
    /// How many samples the bounds hold.
    counted: usize,
    bounds: Option<Bounds>,
    thinned: Option<Thinned>,
}

fn same(a: &Sample, b: &Sample) -> bool {
    [a.t, a.x, a.v, a.a].map(f64::to_bits) == [b.t, b.x, b.v, b.a].map(f64::to_bits)
}

fn point(s: &Sample) -> [f64; 3] {
    [s.x, s.v, s.a]
}

impl CacheEntry {
    fn new(samples: &[Sample]) -> Option<Self> {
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
    fn grow(&mut self, samples: &[Sample]) {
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
    fn thinned(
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
    /// (then grown by the new ones); `None` for no samples.
    fn entry(&mut self, i: usize, samples: &[Sample]) -> Option<&mut CacheEntry> {
        if self.entries.len() <= i {
            self.entries.resize_with(i + 1, || None);
        }
        let slot = &mut self.entries[i];
        match slot {
            Some(e) if e.holds_prefix_of(samples) => e.grow(samples),
            _ => *slot = CacheEntry::new(samples),
        }
        slot.as_mut()
    }
}

type SharedCache = std::sync::Arc<egui::mutex::Mutex<PhaseCache>>;

/// A "nice" tick step (1, 2 or 5 × 10ⁿ) for about `n` ticks over `span`.
fn nice_step(span: f64, n: f64) -> f64 {
    let raw = span / n;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// What hovering found: the trace and the sample nearest the pointer.
pub struct Hovered {
    /// Index of the trace.
    pub trace: usize,
    /// The sample.
    pub sample: Sample,
}

/// The legend row of trace `i` in a view whose rect is `rect`.
fn legend_row(rect: Rect, i: usize) -> Rect {
    let y = rect.top() + 14.0 + 18.0 * i as f32;
    Rect::from_min_max(
        pos2(rect.left() + 6.0, y - 9.0),
        pos2(rect.left() + 200.0, y + 9.0),
    )
}

/// What the 3D view reports back.
pub struct ViewResponse {
    /// The response of the view's area.
    pub response: egui::Response,
    /// The legend entry clicked this frame (toggle that trace's visibility).
    pub legend_clicked: Option<usize>,
}

/// Draws the 3D view in the space left in `ui`, handling drag (rotate), scroll or pinch
/// (zoom) and double-click (back to isometric). `current` marks the live run's point.
/// Clicking a legend entry reports it, so that the caller can hide or show that trace in
/// every phase view.
pub fn view_3d(
    ui: &mut Ui,
    o: &mut Options,
    traces: &[Trace<'_>],
    current: Option<Sample>,
) -> ViewResponse {
    let size = ui.available_size().max(vec2(120.0, 120.0));
    let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
    let legend_clicked = if response.clicked() {
        response
            .interact_pointer_pos()
            .and_then(|p| (0..traces.len()).find(|&i| legend_row(rect, i).contains(p)))
    } else {
        None
    };
    response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "Phase space view"));
    super::hook::note_rect(ui.ctx(), "Phase space view", rect);
    if response.dragged() {
        let d = response.drag_delta();
        o.camera = o.camera.dragged(f64::from(d.x), f64::from(d.y));
    }
    if response.double_clicked() {
        o.camera = Camera::isometric();
    }
    if response.hovered() {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(pinch) * (f64::from(scroll) * 0.002).exp();
        if factor != 1.0 {
            o.camera = o.camera.zoomed(factor);
        }
    }
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 4.0, visuals.extreme_bg_color);
    let cache: SharedCache = ui.data_mut(|d| {
        d.get_temp_mut_or_default::<SharedCache>(response.id)
            .clone()
    });
    let mut cache = cache.lock();
    cache.entries.truncate(traces.len());
    let mut bounds = None;
    for (i, t) in traces.iter().enumerate() {
        let b = cache.entry(i, t.samples).and_then(|e| e.bounds);
        if t.visible
            && let Some(b) = b
        {
            bounds = Some(bounds.map_or(b, |a: Bounds| a.union(b)));
        }
    }
    let Some(bounds) = bounds else {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "no trajectory yet",
            egui::FontId::proportional(14.0),
            visuals.weak_text_color(),
        );
        for (i, t) in traces.iter().enumerate() {
            let mut shapes = Vec::new();
            legend_entry(&mut shapes, ui, rect, i, t);
            painter.extend(shapes);
        }
        return ViewResponse {
            response,
            legend_clicked,
        };
    };
    let scale = 0.235 * rect.width().min(rect.height());
    let pr = Projector::new(o.camera, &bounds, rect.center(), scale);
    // Voxels of the thinning: one voxel diagonal is at most CELL on screen.
    let q_norm = f64::from(CELL) / (3f64.sqrt() * f64::from(scale) * o.camera.zoom);
    let want = [0, 1, 2].map(|k| q_norm * bounds.half_extent(k));
    let mut shapes = Vec::new();
    let axis_color = visuals.text_color().gamma_multiply(0.8);
    let faint = visuals.weak_text_color().gamma_multiply(0.5);
    paint_frame(
        &mut shapes,
        ui,
        &pr,
        &bounds,
        o.bounding_box,
        axis_color,
        faint,
    );

    let mut hover_best: Option<(f32, usize, f64)> = None;
    let pointer = response.hover_pos();
    for (ti, t) in traces.iter().enumerate() {
        legend_entry(&mut shapes, ui, rect, ti, t);
        if !t.visible {
            continue;
        }
        let Some(entry) = cache.entries.get_mut(ti).and_then(Option::as_mut) else {
            continue;
        };
        let thinned = entry.thinned(t.samples, want, point);
        let pieces: Vec<&Piece> = thinned.runs().iter().collect();
        let tail = thinned.tail();
        let pieces = pieces.into_iter().chain(tail.as_ref());
        if o.shadows {
            let shadow = Stroke::new(1.0, t.color.gamma_multiply(0.45));
            for k in 0..3 {
                let mut cov = Coverage::new(rect, 2.0 * CELL);
                let flat = Some((k, bounds.value(k, -1.0)));
                for piece in pieces.clone() {
                    let sp = project_piece(piece, &pr, &mut cov, flat);
                    paint_piece(&mut shapes, &sp, shadow);
                }
            }
        }
        let mut cov = Coverage::new(rect, CELL);
        for piece in pieces {
            let sp = project_piece(piece, &pr, &mut cov, None);
            let alpha = if o.depth_cue {
                // Depth in [−√3, √3]: far pieces down to 45 % opacity.
                (0.725 + 0.275 * (sp.depth / 3f64.sqrt())) as f32
            } else {
                1.0
            };
            paint_piece(
                &mut shapes,
                &sp,
                Stroke::new(1.8, t.color.gamma_multiply(alpha)),
            );
            if let Some(p) = pointer {
                for (q, a) in &sp.kept {
                    let d = q.distance(p);
                    if d < 12.0 && hover_best.is_none_or(|(bd, _, _)| d < bd) {
                        hover_best = Some((d, ti, *a));
                    }
                }
            }
        }
    }
    if let Some(c) = current.filter(|_| traces.first().is_some_and(|t| t.visible)) {
        let p = pr.screen(point(&c));
        shapes.push(Shape::circle_filled(p, 4.5, visuals.hyperlink_color));
        shapes.push(Shape::circle_stroke(
            p,
            6.5,
            Stroke::new(1.0, visuals.text_color()),
        ));
    }
    painter.extend(shapes);
    let hovered = hover_best.and_then(|(_, ti, at)| {
        let samples = traces[ti].samples;
        let i = (at.round() as usize).min(samples.len().saturating_sub(1));
        samples.get(i).map(|s| Hovered {
            trace: ti,
            sample: *s,
        })
    });
    if let Some(h) = hovered {
        let p = pr.screen(point(&h.sample));
        painter.circle_stroke(p, 5.0, Stroke::new(1.5, traces[h.trace].color));
        let name = traces[h.trace].name.to_owned();
        let response = response.on_hover_ui_at_pointer(move |ui| {
            ui.label(name);
            ui.label(format!(
                "t = {:.4} ms\nx = {:.3} µm\ny = dx/dt = {:.3} mm/s\nz = d²x/dt² = {:.3} m/s²",
                h.sample.t * 1e3,
                h.sample.x * 1e6,
                h.sample.v * 1e3,
                h.sample.a
            ));
        });
        return ViewResponse {
            response,
            legend_clicked,
        };
    }
    ViewResponse {
        response,
        legend_clicked,
    }
}

fn legend_entry(shapes: &mut Vec<Shape>, ui: &Ui, rect: Rect, i: usize, t: &Trace<'_>) {
    let row = legend_row(rect, i);
    let (y, x) = (row.center().y, rect.left() + 12.0);
    let (color, text) = if t.visible {
        (t.color, ui.visuals().text_color())
    } else {
        (t.color.gamma_multiply(0.3), ui.visuals().weak_text_color())
    };
    shapes.push(Shape::line_segment(
        [pos2(x, y), pos2(x + 22.0, y)],
        Stroke::new(2.0, color),
    ));
    let galley =
        ui.painter()
            .layout_no_wrap(t.name.to_owned(), egui::FontId::proportional(13.0), text);
    shapes.push(Shape::galley(
        pos2(x + 28.0, y - galley.size().y / 2.0),
        galley,
        Color32::PLACEHOLDER,
    ));
}

/// The box, the axis triad from the box's minimum corner with arrowheads, ticks with
/// values and axis labels.
fn paint_frame(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    pr: &Projector,
    b: &Bounds,
    bbox: bool,
    axis_color: Color32,
    faint: Color32,
) {
    // A point of the normalised cube [−1, 1]³ on screen.
    let at = |u: [f64; 3]| pr.screen([0, 1, 2].map(|k| b.value(k, u[k])));
    if bbox {
        let c = |i: u32| [0, 1, 2].map(|k| if i >> k & 1 == 1 { 1.0 } else { -1.0 });
        for i in 0..8u32 {
            for k in 0..3 {
                let j = i | (1 << k);
                if j != i {
                    shapes.push(Shape::line_segment(
                        [at(c(i)), at(c(j))],
                        Stroke::new(1.0, faint),
                    ));
                }
            }
        }
    }
    let origin = [-1.0, -1.0, -1.0];
    let font = egui::FontId::proportional(11.0);
    for k in 0..3 {
        let mut tip = origin;
        tip[k] = 1.25;
        let a = at(origin);
        let t = at(tip);
        shapes.push(Shape::line_segment([a, t], Stroke::new(1.4, axis_color)));
        // Arrowhead.
        let dir = (t - a).normalized();
        if dir.length() > 0.5 {
            let side = vec2(-dir.y, dir.x);
            let head = [t, t - dir * 9.0 + side * 4.0, t - dir * 9.0 - side * 4.0];
            shapes.push(Shape::convex_polygon(
                head.to_vec(),
                axis_color,
                Stroke::NONE,
            ));
        }
        let label = ui
            .painter()
            .layout_no_wrap(LABELS[k].to_owned(), font.clone(), axis_color);
        let off = if dir.length() > 0.5 {
            dir * 10.0
        } else {
            Vec2::ZERO
        };
        shapes.push(Shape::galley(
            t + off - label.size() / 2.0,
            label,
            Color32::PLACEHOLDER,
        ));
        // Ticks at nice values of the axis, in display units.
        let (lo, hi) = (b.value(k, -1.0) * SCALE[k], b.value(k, 1.0) * SCALE[k]);
        let step = nice_step(hi - lo, 4.0);
        let mut v = (lo / step).ceil() * step;
        let mut n = 0;
        while v <= hi + 1e-9 * step && n < 12 {
            let u = (v / SCALE[k] - b.centre(k)) / b.half_extent(k);
            let mut p = origin;
            p[k] = u;
            let s = at(p);
            let normal = if dir.length() > 0.5 {
                vec2(-dir.y, dir.x)
            } else {
                vec2(0.0, 1.0)
            };
            shapes.push(Shape::line_segment(
                [s - normal * 3.0, s + normal * 3.0],
                Stroke::new(1.0, axis_color),
            ));
            let text = ui.painter().layout_no_wrap(
                format_tick(v, step),
                font.clone(),
                axis_color.gamma_multiply(0.85),
            );
            let place = s + normal * (6.0 + text.size().y * 0.6) - text.size() / 2.0;
            shapes.push(Shape::galley(place, text, Color32::PLACEHOLDER));
            v += step;
            n += 1;
        }
    }
}

fn format_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
    if v.abs() >= 1e5 || (v != 0.0 && v.abs() < 1e-3) {
        format!("{v:.1e}")
    } else {
        format!("{v:.decimals$}")
    }
}

/// The 2D projections y(x) and z(y) side by side, dashed where ẍ < 0, of the visible
/// traces (the 3D view's legend selects them). Each is thinned like the 3D view
/// ([`Thinned`]), to about a pixel of the plot's visible range, and kept between frames.
pub fn projections(ui: &mut Ui, traces: &[Trace<'_>]) {
    let w = (ui.available_width() - 8.0) / 2.0;
    let h = ui.available_height().max(120.0);
    ui.horizontal(|ui| {
        for (name, (kx, ky)) in [("y(x)", (0usize, 1usize)), ("z(y)", (1, 2))] {
            ui.vertical(|ui| {
                ui.set_width(w);
                let id = ui.scope_id().with(("projection cache", name));
                let cache: SharedCache =
                    ui.data_mut(|d| d.get_temp_mut_or_default::<SharedCache>(id).clone());
                let mut cache = cache.lock();
                cache.entries.truncate(traces.len());
                Plot::new(format!("projection {name}"))
                    .width(w)
                    .height(h)
                    .x_axis_label(LABELS[kx])
                    .y_axis_label(LABELS[ky])
                    .legend(Legend::default())
                    .y_axis_min_width(56.0)
                    .show(ui, |pu| {
                        let view = pu.plot_bounds();
                        let px = pu.transform().frame().size();
                        for (i, t) in traces.iter().enumerate() {
                            let Some(e) = cache.entry(i, t.samples) else {
                                continue;
                            };
                            if !t.visible {
                                continue;
                            }
                            let Some(b) = e.bounds else {
                                continue;
                            };
                            // About 0.7 pixel of the visible range (or of the data's, when
                            // zoomed out past it), in display units.
                            let q = |k: usize, range: f64, pixels: f32| {
                                let data = 2.0 * b.half_extent(k) * SCALE[k];
                                let range = if range.is_finite() && range > 0.0 {
                                    range.min(data)
                                } else {
                                    data
                                };
                                0.7 * range / f64::from(pixels.max(100.0))
                            };
                            let want = [q(kx, view.width(), px.x), q(ky, view.height(), px.y), 1.0];
                            let thinned = e.thinned(t.samples, want, |s| {
                                let p = [s.x * SCALE[0], s.v * SCALE[1], s.a * SCALE[2]];
                                [p[kx], p[ky], 0.0]
                            });
                            let tail = thinned.tail();
                            for piece in thinned.runs().iter().chain(tail.as_ref()) {
                                let line: Vec<[f64; 2]> =
                                    piece.points.iter().map(|p| [p[0], p[1]]).collect();
                                let style = if piece.dashed {
                                    LineStyle::Dashed { length: DASH }
                                } else {
                                    LineStyle::Solid
                                };
                                pu.add(
                                    Line::new(t.name.to_owned(), PlotPoints::from(line))
                                        .color(t.color)
                                        .style(style)
                                        .width(1.5),
                                );
                            }
                        }
                    });
            });
        }
    });
}
