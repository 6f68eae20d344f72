//! The 3D phase-space widget: the trajectories in the axonometric view, dashed where
//! ẍ < 0, with shadows on the base planes, a depth cue, the live point, the cursor's
//! instant (dragged along the run, it scrubs time), the ghosts of replaced runs, the
//! switching surface ẋ = 0 with the points where the play closes, the hover readout, and
//! the camera moved by the pointer.

use crate::ui::theme;
use std::fmt::Write as _;

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Ui, vec2};

use super::axes::{legend_entry, legend_row, paint_frame};
use super::cache::{PhaseCache, SharedCache};
use super::screen::{CELL, Coverage, Projector, paint_piece, project_piece};
use super::{Coords, Curve};
use crate::session::PhaseOptions;
use crate::session::phase::{Bounds, Camera, Piece};
use crate::sim::Sample;

/// What hovering found: the trace and the sample nearest the pointer.
pub struct Hovered {
    /// Index of the trace.
    pub trace: usize,
    /// The sample.
    pub sample: Sample,
}

/// What the 3D view reports back.
pub struct ViewResponse {
    /// The response of the view's area.
    pub response: egui::Response,
    /// The legend entry clicked this frame (toggle that trace's visibility).
    pub legend_clicked: Option<usize>,
    /// The instant (s) the cursor was dragged to along the run, this frame.
    pub scrubbed: Option<f64>,
}

/// Everything the 3D view draws.
pub struct Drawing<'a> {
    /// The trajectories: the run shown first, then the pinned ones.
    pub traces: &'a [Curve<'a>],
    /// The live run's point now.
    pub current: Option<Sample>,
    /// The cursor's instant on the run shown, as a sample.
    pub cursor: Option<Sample>,
    /// Runs a slider drag replaced, oldest first, drawn fading.
    pub ghosts: &'a [Curve<'a>],
    /// Where the play closed in the run shown (drawn with the switching surface).
    pub closures: &'a [Sample],
}

impl<'a> Drawing<'a> {
    /// Just these trajectories, with the live point `current`.
    pub fn of(traces: &'a [Curve<'a>], current: Option<Sample>) -> Self {
        Self {
            traces,
            current,
            cursor: None,
            ghosts: &[],
            closures: &[],
        }
    }
}

/// Dragging closer than this (points) to the cursor's marker moves it along the run.
const GRAB: f32 = 12.0;

/// The screen cell (points) the ghosts are thinned to: twice the traces' [`CELL`], since
/// a ghost is a faint line of context. They are drawn solid, without the traces' dashes
/// where ẍ < 0: both halve what a ghost costs to draw (a frame of a slider drag draws
/// eight).
const GHOST_CELL: f32 = 2.0 * CELL;

/// Draws the 3D view in the space left in `ui`, handling drag (rotate, or scrub when it
/// starts at the cursor's marker), scroll or pinch (zoom) and double-click (back to
/// isometric). Clicking a legend entry reports it, so that the caller can hide or show
/// that trace in every phase view.
pub fn view_3d(ui: &mut Ui, o: &mut PhaseOptions, scene: &Drawing<'_>) -> ViewResponse {
    let traces = scene.traces;
    let coords = Coords(o.axes);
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
    super::super::hook::note_rect(ui.ctx(), "Phase space view", rect);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    // One cache a choice of coordinates.
    let cache: SharedCache = ui.data_mut(|d| {
        d.get_temp_mut_or_default::<SharedCache>(response.id.with(o.axes))
            .clone()
    });
    let mut cache = cache.lock();
    cache.entries.truncate(traces.len());
    let Some(bounds) = visible_bounds(&mut cache, traces, coords) else {
        move_camera(ui, &response, &mut o.camera);
        paint_empty(ui, &painter, rect, traces);
        return ViewResponse {
            response,
            legend_clicked,
            scrubbed: None,
        };
    };
    let scale = 0.235 * rect.width().min(rect.height());
    let pr = Projector::new(o.camera, &bounds, rect.center(), scale);
    let point_of =
        |s: &Sample| pr.screen(coords.point(s, traces.first().and_then(|t| t.plant.as_ref())));
    // A drag that starts at the cursor's marker (or the live point) scrubs; else rotates.
    let grabbed = scene.cursor.or(scene.current).map(|c| point_of(&c));
    let scrubbing = scrub_state(ui, &response, grabbed);
    if !scrubbing {
        move_camera(ui, &response, &mut o.camera);
    }
    let mut shapes = Vec::new();
    paint_frame(&mut shapes, ui, rect, &pr, &bounds, o.bounding_box, coords);
    if o.surface {
        paint_surface(
            &mut shapes,
            ui,
            &pr,
            &bounds,
            coords,
            scene.closures,
            traces,
        );
    }
    let frame = Frame {
        rect,
        pr: &pr,
        bounds: &bounds,
        options: o,
        coords,
        pointer: response.hover_pos(),
        scale,
    };
    let ghost_cache: SharedCache = ui.data_mut(|d| {
        d.get_temp_mut_or_default::<SharedCache>(response.id.with(("ghosts", o.axes)))
            .clone()
    });
    paint_ghosts(&mut shapes, &frame, &mut ghost_cache.lock(), scene.ghosts);
    let nearest = paint_traces(&mut shapes, ui, &frame, &mut cache, traces, scrubbing);
    paint_markers(&mut shapes, ui, scene, traces, point_of);
    painter.extend(shapes);
    let scrubbed = if scrubbing {
        nearest
            .filter(|(ti, _)| *ti == 0)
            .and_then(|(_, at)| time_at(traces[0].samples, at))
    } else {
        None
    };
    let hovered = nearest.filter(|_| !scrubbing).and_then(|(ti, at)| {
        let samples = traces[ti].samples;
        let i = (at.round() as usize).min(samples.len().saturating_sub(1));
        samples.get(i).map(|s| Hovered {
            trace: ti,
            sample: *s,
        })
    });
    let response = match hovered {
        Some(h) => hover_tip(&painter, response, &frame, traces, &h),
        None => response,
    };
    ViewResponse {
        response,
        legend_clicked,
        scrubbed,
    }
}

/// The view without a trajectory yet: a word, and the legend.
fn paint_empty(ui: &Ui, painter: &egui::Painter, rect: Rect, traces: &[Curve<'_>]) {
    painter.text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        "no trajectory yet",
        egui::FontId::proportional(14.0),
        ui.visuals().weak_text_color(),
    );
    let mut shapes = Vec::new();
    for (i, t) in traces.iter().enumerate() {
        legend_entry(&mut shapes, ui, rect, i, t);
    }
    painter.extend(shapes);
}

/// Whether the current drag scrubs the cursor: decided when it starts (at the marker
/// `grabbed`, if any), kept in the view's memory until it ends.
fn scrub_state(ui: &Ui, response: &egui::Response, grabbed: Option<Pos2>) -> bool {
    let id = response.id.with("scrubbing");
    if response.drag_started() {
        let start = response.interact_pointer_pos();
        let near = matches!((start, grabbed), (Some(p), Some(g)) if p.distance(g) <= GRAB);
        ui.data_mut(|d| d.insert_temp(id, near));
    }
    if !response.dragged() {
        ui.data_mut(|d| d.insert_temp(id, false));
        return false;
    }
    ui.data(|d| d.get_temp::<bool>(id)).unwrap_or(false)
}

/// The time (s) at the (fractional) sample position `at` of `samples`.
fn time_at(samples: &[Sample], at: f64) -> Option<f64> {
    let i = at.floor().max(0.0) as usize;
    let a = samples.get(i)?;
    let b = samples.get(i + 1).unwrap_or(a);
    Some(a.t + (at - at.floor()) * (b.t - a.t))
}

/// The pointer on the view moves the camera: drag rotates, scroll or pinch zooms,
/// double-click returns to the isometric view.
fn move_camera(ui: &Ui, response: &egui::Response, camera: &mut Camera) {
    if response.dragged() {
        let d = response.drag_delta();
        *camera = camera.dragged(f64::from(d.x), f64::from(d.y));
    }
    if response.double_clicked() {
        *camera = Camera::isometric();
    }
    if response.has_focus() {
        *camera = keyed_camera(ui, response.id, *camera);
    }
    if response.hovered() {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(pinch) * (f64::from(scroll) * 0.002).exp();
        if factor != 1.0 {
            *camera = camera.zoomed(factor);
        }
    }
}

/// Degrees the 3D view turns for a press of an arrow key (points of drag that make it).
const KEY_TURN: f64 = 20.0;

/// The camera moved by the keys pressed while the 3D view has the focus: the arrows
/// rotate it (Shift: five times as far), + and − zoom, Home goes back to isometric. The
/// view keeps the arrows (Tab still leaves it).
fn keyed_camera(ui: &Ui, id: egui::Id, camera: Camera) -> Camera {
    ui.memory_mut(|m| {
        m.set_focus_lock_filter(
            id,
            egui::EventFilter {
                horizontal_arrows: true,
                vertical_arrows: true,
                ..Default::default()
            },
        );
    });
    ui.input_mut(|i| {
        let mut c = camera;
        let turn = if i.modifiers.shift {
            5.0 * KEY_TURN
        } else {
            KEY_TURN
        };
        for (key, dx, dy) in [
            (egui::Key::ArrowLeft, -turn, 0.0),
            (egui::Key::ArrowRight, turn, 0.0),
            (egui::Key::ArrowUp, 0.0, -turn),
            (egui::Key::ArrowDown, 0.0, turn),
        ] {
            for _ in 0..presses(i, key) {
                c = c.dragged(dx, dy);
            }
        }
        for (key, factor) in [
            (egui::Key::Plus, 1.2),
            (egui::Key::Equals, 1.2),
            (egui::Key::Minus, 1.0 / 1.2),
        ] {
            for _ in 0..presses(i, key) {
                c = c.zoomed(factor);
            }
        }
        if i.consume_key(egui::Modifiers::NONE, egui::Key::Home) {
            c = Camera::isometric();
        }
        c
    })
}

/// How many times `key` was pressed this frame, with or without Shift (the presses are
/// taken: no one else sees them).
fn presses(i: &mut egui::InputState, key: egui::Key) -> usize {
    let mut n = 0;
    while i.consume_key(egui::Modifiers::NONE, key) || i.consume_key(egui::Modifiers::SHIFT, key) {
        n += 1;
    }
    n
}

/// The union of the visible traces' bounds (each trace's cache entry brought up to date).
fn visible_bounds(cache: &mut PhaseCache, traces: &[Curve<'_>], coords: Coords) -> Option<Bounds> {
    let mut bounds = None;
    for (i, t) in traces.iter().enumerate() {
        let point = |s: &Sample| coords.point(s, t.plant.as_ref());
        let b = cache.entry(i, t.samples, &point).and_then(|e| e.bounds);
        if t.visible
            && let Some(b) = b
        {
            bounds = Some(bounds.map_or(b, |a: Bounds| a.union(b)));
        }
    }
    bounds
}

/// What painting a frame's traces needs to know.
struct Frame<'a> {
    rect: Rect,
    pr: &'a Projector,
    bounds: &'a Bounds,
    options: &'a PhaseOptions,
    coords: Coords,
    pointer: Option<Pos2>,
    /// Pixels per normalised unit at zoom 1.
    scale: f32,
}

/// Paints the legend and the visible traces (with their shadows); returns the trace and
/// sample position nearest the pointer: within 12 points, or on the run shown wherever
/// the pointer is when `scrubbing`.
fn paint_traces(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    f: &Frame<'_>,
    cache: &mut PhaseCache,
    traces: &[Curve<'_>],
    scrubbing: bool,
) -> Option<(usize, f64)> {
    // Voxels of the thinning: one voxel diagonal is at most CELL on screen.
    let q_norm = f64::from(CELL) / (3f64.sqrt() * f64::from(f.scale) * f.options.camera.zoom);
    let want = [0, 1, 2].map(|k| q_norm * f.bounds.half_extent(k));
    let mut best: Option<(f32, usize, f64)> = None;
    for (ti, t) in traces.iter().enumerate() {
        legend_entry(shapes, ui, f.rect, ti, t);
        if !t.visible {
            continue;
        }
        let Some(entry) = cache.entries.get_mut(ti).and_then(Option::as_mut) else {
            continue;
        };
        let point = |s: &Sample| f.coords.point(s, t.plant.as_ref());
        let thinned = entry.thinned(t.samples, want, point);
        let tail = thinned.tail();
        let pieces: Vec<&Piece> = thinned.runs().iter().chain(tail.as_ref()).collect();
        if f.options.shadows {
            paint_shadows(shapes, f, &pieces, t.color);
        }
        let reach = if scrubbing && ti == 0 {
            f32::INFINITY
        } else {
            12.0
        };
        let mut cov = Coverage::new(f.rect, CELL);
        for piece in pieces {
            let sp = project_piece(piece, f.pr, &mut cov, None);
            let alpha = if f.options.depth_cue {
                // Depth in [−√3, √3]: far pieces down to 45 % opacity.
                (0.725 + 0.275 * (sp.depth / 3f64.sqrt())) as f32
            } else {
                1.0
            };
            paint_piece(
                shapes,
                &sp,
                Stroke::new(theme::line(ui.ctx(), 1.8), t.color.gamma_multiply(alpha)),
                f.rect,
            );
            if let Some(p) = f.pointer.or_else(|| ui.ctx().pointer_latest_pos()) {
                for (q, a) in &sp.kept {
                    let d = q.distance(p);
                    if d < reach && best.is_none_or(|(bd, _, _)| d < bd) {
                        best = Some((d, ti, *a));
                    }
                }
            }
        }
    }
    best.map(|(_, ti, at)| (ti, at))
}

/// The trace's shadows on the three base planes (Fig. 9 a', b', c').
fn paint_shadows(shapes: &mut Vec<Shape>, f: &Frame<'_>, pieces: &[&Piece], color: Color32) {
    let shadow = Stroke::new(1.0, color.gamma_multiply(0.45));
    for k in 0..3 {
        let mut cov = Coverage::new(f.rect, 2.0 * CELL);
        let flat = Some((k, f.bounds.value(k, -1.0)));
        for piece in pieces {
            let sp = project_piece(piece, f.pr, &mut cov, flat);
            paint_piece(shapes, &sp, shadow, f.rect);
        }
    }
}

/// The ghosts, thin and fading with age (the oldest faintest), thinned as the traces are
/// (their own cache: a ghost does not change, so it is thinned once, and keeps its
/// thinning as it moves down the list).
fn paint_ghosts(
    shapes: &mut Vec<Shape>,
    f: &Frame<'_>,
    cache: &mut PhaseCache,
    ghosts: &[Curve<'_>],
) {
    let q_norm = f64::from(GHOST_CELL) / (3f64.sqrt() * f64::from(f.scale) * f.options.camera.zoom);
    cache.align(ghosts.iter().map(|g| g.samples));
    let n = ghosts.len();
    for (i, g) in ghosts.iter().enumerate() {
        let alpha = 0.12 + 0.38 * (i + 1) as f32 / n as f32;
        let stroke = Stroke::new(1.0, g.color.gamma_multiply(alpha));
        let point = |s: &Sample| f.coords.point(s, g.plant.as_ref());
        let Some(entry) = cache.entry(i, g.samples, &point) else {
            continue;
        };
        let want = ghost_voxels(q_norm, f.bounds, entry.bounds);
        let thinned = entry.thinned(g.samples, want, point);
        let tail = thinned.tail();
        let mut cov = Coverage::new(f.rect, GHOST_CELL);
        for piece in thinned.runs().iter().chain(tail.as_ref()) {
            let mut sp = project_piece(piece, f.pr, &mut cov, None);
            sp.dashed = false;
            paint_piece(shapes, &sp, stroke, f.rect);
        }
    }
}

/// A ghost's level of detail: its voxels (SI per axis) are the traces' (`q_norm` of the
/// view's half extents), or, for a ghost larger than [`GHOST_REACH`] times the view, those
/// that cover the ghost's own extent with as many voxels as that reach would: a ghost
/// 1,000× the view (a drag that went far) is thinned as coarsely as one 4× it, not with
/// the millions of voxels the view's own resolution would mark over it. Its part inside
/// the view is drawn coarser then, a faint line of context.
fn ghost_voxels(q_norm: f64, view: &Bounds, ghost: Option<Bounds>) -> [f64; 3] {
    [0, 1, 2].map(|k| {
        let own = ghost.map_or(0.0, |g| g.half_extent(k) / GHOST_REACH);
        q_norm * view.half_extent(k).max(own)
    })
}

/// How much larger than the view (per axis) a ghost is thinned at the view's own
/// resolution: see [`ghost_voxels`].
const GHOST_REACH: f64 = 4.0;

/// The live point and the cursor's marker (a ring, grabbable).
fn paint_markers(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    scene: &Drawing<'_>,
    traces: &[Curve<'_>],
    point_of: impl Fn(&Sample) -> Pos2,
) {
    if !traces.first().is_some_and(|t| t.visible) {
        return;
    }
    let visuals = ui.visuals();
    if let Some(c) = scene.current {
        let p = point_of(&c);
        shapes.push(Shape::circle_filled(p, 4.5, visuals.hyperlink_color));
        shapes.push(Shape::circle_stroke(
            p,
            6.5,
            Stroke::new(1.0, visuals.text_color()),
        ));
    }
    if let Some(c) = scene.cursor {
        let p = point_of(&c);
        let ring = visuals.warn_fg_color;
        shapes.push(Shape::circle_stroke(p, 7.0, Stroke::new(2.0, ring)));
        shapes.push(Shape::circle_filled(p, 2.5, ring));
        super::super::hook::note_rect(
            ui.ctx(),
            "Phase space cursor",
            Rect::from_center_size(p, vec2(14.0, 14.0)),
        );
    }
}

/// The switching surface ẋ = 0 (where an engaged motion lets go), translucent across the
/// box, and the points where the play closed, marked.
fn paint_surface(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    pr: &Projector,
    b: &Bounds,
    coords: Coords,
    closures: &[Sample],
    traces: &[Curve<'_>],
) {
    let fill = ui.visuals().selection.bg_fill.gamma_multiply(0.25);
    let edge = ui.visuals().selection.bg_fill.gamma_multiply(0.7);
    // ẋ is the paper's y axis; on the literal axes it is no axis: the surface is then
    // drawn only as the closure points.
    if coords.0 == crate::session::PhaseAxes::Paper {
        let u = (0.0 - b.centre(1)) / b.half_extent(1);
        if (-1.0..=1.0).contains(&u) {
            let at = |x: f64, z: f64| pr.screen([0, 1, 2].map(|k| b.value(k, [x, u, z][k])));
            let quad = vec![at(-1.0, -1.0), at(1.0, -1.0), at(1.0, 1.0), at(-1.0, 1.0)];
            shapes.push(Shape::convex_polygon(quad, fill, Stroke::new(1.0, edge)));
        }
    }
    let plant = traces.first().and_then(|t| t.plant.as_ref());
    for s in closures {
        let p = pr.screen(coords.point(s, plant));
        shapes.push(Shape::circle_filled(p, 3.0, edge));
        shapes.push(Shape::circle_stroke(
            p,
            3.0,
            Stroke::new(1.0, ui.visuals().text_color()),
        ));
    }
}

/// Rings the hovered sample and shows its values at the pointer.
fn hover_tip(
    painter: &egui::Painter,
    response: egui::Response,
    f: &Frame<'_>,
    traces: &[Curve<'_>],
    h: &Hovered,
) -> egui::Response {
    let t = &traces[h.trace];
    let point = f.coords.point(&h.sample, t.plant.as_ref());
    painter.circle_stroke(f.pr.screen(point), 5.0, Stroke::new(1.5, t.color));
    let name = t.name.to_owned();
    let labels = f.coords.labels();
    let scale = f.coords.scale();
    let time = h.sample.t;
    response.on_hover_ui_at_pointer(move |ui| {
        ui.label(name);
        let mut text = format!("t = {:.4} ms", time * 1e3);
        for k in 0..3 {
            write!(text, "\n{} = {:.4}", labels[k], point[k] * scale[k]).ok();
        }
        ui.label(text);
    })
}
