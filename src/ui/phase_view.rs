//! The phase-space view: trajectories in (x, y = ẋ, z = ẍ) drawn in an orthographic
//! axonometric projection (isometric by default), dashed where ẍ < 0, with shadows on
//! the base planes; and the 2D projections y(x) and z(y) with egui_plot.
//!
//! The geometry (camera, scaling, dash splitting) is in [`crate::session::phase`]; this
//! module only paints it and turns the pointer into camera moves.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Ui, Vec2, pos2, vec2};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use crate::session::phase::{Bounds, Camera, Piece, Plane, split_dashed};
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

/// The buttons above the view: camera snaps and drawing options.
pub fn toolbar(ui: &mut Ui, o: &mut Options) {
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
    });
}

/// The projection from normalised phase space to the screen, with the camera's rotation
/// computed once per frame (with nalgebra) and applied as plain scalars per point.
struct Projector {
    /// Rows of the rotation: screen right, screen up, towards the viewer; the first two
    /// scaled to pixels (up negated, since screen y grows downwards).
    right: [f64; 3],
    down: [f64; 3],
    towards: [f64; 3],
    centre: [f64; 2],
}

impl Projector {
    fn new(camera: Camera, centre: Pos2, scale: f32) -> Self {
        let m = camera.rotation();
        let m = m.matrix();
        let k = f64::from(scale) * camera.zoom;
        Self {
            right: [m[(0, 0)] * k, m[(0, 1)] * k, m[(0, 2)] * k],
            down: [-m[(1, 0)] * k, -m[(1, 1)] * k, -m[(1, 2)] * k],
            towards: [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            centre: [f64::from(centre.x), f64::from(centre.y)],
        }
    }

    #[inline]
    fn screen(&self, p: [f64; 3]) -> Pos2 {
        let dot = |r: &[f64; 3]| r[0] * p[0] + r[1] * p[1] + r[2] * p[2];
        pos2(
            (self.centre[0] + dot(&self.right)) as f32,
            (self.centre[1] + dot(&self.down)) as f32,
        )
    }

    #[inline]
    fn depth(&self, p: [f64; 3]) -> f64 {
        let r = &self.towards;
        r[0] * p[0] + r[1] * p[1] + r[2] * p[2]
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

    /// The cell of `p`, if on the grid.
    fn cell_of(&self, p: Pos2) -> Option<usize> {
        let x = (p.x - self.origin.x) / self.cell;
        let y = (p.y - self.origin.y) / self.cell;
        if x >= 0.0 && y >= 0.0 && (x as usize) < self.width && (y as usize) < self.height {
            Some(y as usize * self.width + x as usize)
        } else {
            None
        }
    }

    /// Marks a cell; true if it was not covered before (or is off the grid).
    fn mark(&mut self, cell: Option<usize>) -> bool {
        match cell {
            None => true,
            Some(i) => {
                let (w, b) = (i / 64, 1u64 << (i % 64));
                let fresh = self.bits[w] & b == 0;
                self.bits[w] |= b;
                fresh
            }
        }
    }
}

/// Most points of one trace that each shadow projects (the rest are skipped, except the
/// ends of every piece, so that the dashes still switch at ẍ = 0).
const SHADOW_POINTS: usize = 8_000;

/// Screen cell size (points) of the decimation.
const CELL: f32 = 1.5;

/// Projects a piece and decimates it in screen space: points in the cell of the last
/// kept point are dropped, and so are segments between two cells the trace had already
/// covered. The piece's end points are always kept, so that the dash boundaries (at
/// ẍ = 0) stay exact.
fn project_piece(
    piece: &Piece,
    pr: &Projector,
    cov: &mut Coverage,
    flat: Option<usize>,
    stride: usize,
) -> ScreenPiece {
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
    let mut last: Option<(Pos2, Option<usize>, bool)> = None;
    for (i, (&p, &a)) in piece.points.iter().zip(&piece.at).enumerate() {
        let end = i + 1 == n;
        if i % stride != 0 && !end && i != 0 {
            continue;
        }
        let mut p = p;
        if let Some(k) = flat {
            p[k] = -1.0;
        }
        let s = pr.screen(p);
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
            Some((prev, _, prev_fresh)) => {
                if fresh || prev_fresh {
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

/// What the view keeps between frames for each trace: its bounds and its normalised,
/// dash-split pieces. They depend on the samples and the common bounds, not on the
/// camera, so that rotating or zooming only re-projects.
#[derive(Default)]
struct PhaseCache {
    entries: Vec<CacheEntry>,
}

struct CacheEntry {
    key: (usize, usize),
    bounds: Option<Bounds>,
    pieces_for: Option<[u64; 6]>,
    pieces: std::sync::Arc<Vec<Piece>>,
}

fn trace_key(t: &Trace<'_>) -> (usize, usize) {
    (t.samples.as_ptr() as usize, t.samples.len())
}

fn bounds_key(b: &Bounds) -> [u64; 6] {
    [b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]].map(f64::to_bits)
}

impl PhaseCache {
    fn entry(&mut self, t: &Trace<'_>) -> &mut CacheEntry {
        let key = trace_key(t);
        let i = match self.entries.iter().position(|e| e.key == key) {
            Some(i) => i,
            None => {
                self.entries.push(CacheEntry {
                    key,
                    bounds: Bounds::of(t.samples.iter().map(|s| [s.x, s.v, s.a])),
                    pieces_for: None,
                    pieces: std::sync::Arc::new(Vec::new()),
                });
                self.entries.len() - 1
            }
        };
        &mut self.entries[i]
    }

    fn pieces(&mut self, t: &Trace<'_>, b: &Bounds) -> std::sync::Arc<Vec<Piece>> {
        let e = self.entry(t);
        let bk = bounds_key(b);
        if e.pieces_for != Some(bk) {
            let pts = normalised(t.samples, b);
            let accel: Vec<f64> = t.samples.iter().map(|s| s.a).collect();
            e.pieces = std::sync::Arc::new(split_dashed(&pts, &accel));
            e.pieces_for = Some(bk);
        }
        e.pieces.clone()
    }

    /// Keeps only the entries of these traces.
    fn retain(&mut self, traces: &[Trace<'_>]) {
        let keys: Vec<_> = traces.iter().map(trace_key).collect();
        self.entries.retain(|e| keys.contains(&e.key));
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

/// The normalised (x, ẋ, ẍ) of samples, SI in, with the data bounds.
fn normalised(samples: &[Sample], b: &Bounds) -> Vec<[f64; 3]> {
    samples
        .iter()
        .map(|s| b.normalise([s.x, s.v, s.a]))
        .collect()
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
    cache.retain(traces);
    let Some(bounds) = traces
        .iter()
        .filter(|t| t.visible)
        .filter_map(|t| cache.entry(t).bounds)
        .reduce(Bounds::union)
    else {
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
    let pr = Projector::new(
        o.camera,
        rect.center(),
        0.235 * rect.width().min(rect.height()),
    );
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
        let pieces = cache.pieces(t, &bounds);
        if o.shadows {
            let shadow = t.color.gamma_multiply(0.45);
            // The faint shadows use at most about SHADOW_POINTS points of each trace.
            let shadow_stride = t.samples.len().div_ceil(SHADOW_POINTS).max(1);
            for k in 0..3 {
                let mut cov = Coverage::new(rect, 2.0 * CELL);
                for piece in pieces.iter() {
                    let sp = project_piece(piece, &pr, &mut cov, Some(k), shadow_stride);
                    paint_piece(&mut shapes, &sp, Stroke::new(1.0, shadow));
                }
            }
        }
        let mut cov = Coverage::new(rect, CELL);
        for piece in pieces.iter() {
            let sp = project_piece(piece, &pr, &mut cov, None, 1);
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
        let p = pr.screen(bounds.normalise([c.x, c.v, c.a]));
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
        let p = pr.screen(bounds.normalise([h.sample.x, h.sample.v, h.sample.a]));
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
    if bbox {
        let c = |i: u32| [0, 1, 2].map(|k| if i >> k & 1 == 1 { 1.0 } else { -1.0 });
        for i in 0..8u32 {
            for k in 0..3 {
                let j = i | (1 << k);
                if j != i {
                    shapes.push(Shape::line_segment(
                        [pr.screen(c(i)), pr.screen(c(j))],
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
        let a = pr.screen(origin);
        let t = pr.screen(tip);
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
            let s = pr.screen(p);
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
/// traces (the 3D view's legend selects them).
pub fn projections(ui: &mut Ui, traces: &[Trace<'_>]) {
    let w = (ui.available_width() - 8.0) / 2.0;
    let h = ui.available_height().max(120.0);
    ui.horizontal(|ui| {
        for (name, (kx, ky)) in [("y(x)", (0usize, 1usize)), ("z(y)", (1, 2))] {
            ui.vertical(|ui| {
                ui.set_width(w);
                Plot::new(format!("projection {name}"))
                    .width(w)
                    .height(h)
                    .x_axis_label(LABELS[kx])
                    .y_axis_label(LABELS[ky])
                    .legend(Legend::default())
                    .y_axis_min_width(56.0)
                    .show(ui, |pu| {
                        for t in traces.iter().filter(|t| t.visible) {
                            let pts: Vec<[f64; 3]> = t
                                .samples
                                .iter()
                                .map(|s| [s.x * SCALE[0], s.v * SCALE[1], s.a * SCALE[2]])
                                .collect();
                            let accel: Vec<f64> = t.samples.iter().map(|s| s.a).collect();
                            for piece in split_dashed(&pts, &accel) {
                                let line: Vec<[f64; 2]> =
                                    piece.points.iter().map(|p| [p[kx], p[ky]]).collect();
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
