//! The 3D phase-space widget: the trajectories in the axonometric view, dashed where
//! ẍ < 0, with shadows on the base planes, a depth cue, the live point, hover readout and
//! the camera moved by the pointer.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Ui, vec2};

use super::Trace;
use super::axes::{legend_entry, legend_row, paint_frame};
use super::cache::{PhaseCache, SharedCache, point};
use super::screen::{CELL, Coverage, Projector, paint_piece, project_piece};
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
}

/// Draws the 3D view in the space left in `ui`, handling drag (rotate), scroll or pinch
/// (zoom) and double-click (back to isometric). `current` marks the live run's point.
/// Clicking a legend entry reports it, so that the caller can hide or show that trace in
/// every phase view.
pub fn view_3d(
    ui: &mut Ui,
    o: &mut PhaseOptions,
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
    super::super::hook::note_rect(ui.ctx(), "Phase space view", rect);
    move_camera(ui, &response, &mut o.camera);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    let cache: SharedCache = ui.data_mut(|d| {
        d.get_temp_mut_or_default::<SharedCache>(response.id)
            .clone()
    });
    let mut cache = cache.lock();
    cache.entries.truncate(traces.len());
    let Some(bounds) = visible_bounds(&mut cache, traces) else {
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
        return ViewResponse {
            response,
            legend_clicked,
        };
    };
    let scale = 0.235 * rect.width().min(rect.height());
    let pr = Projector::new(o.camera, &bounds, rect.center(), scale);
    let mut shapes = Vec::new();
    let visuals = ui.visuals();
    paint_frame(&mut shapes, ui, rect, &pr, &bounds, o.bounding_box);
    let frame = Frame {
        rect,
        pr: &pr,
        bounds: &bounds,
        options: o,
        pointer: response.hover_pos(),
        scale,
    };
    let nearest = paint_traces(&mut shapes, ui, &frame, &mut cache, traces);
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
    let hovered = nearest.and_then(|(ti, at)| {
        let samples = traces[ti].samples;
        let i = (at.round() as usize).min(samples.len().saturating_sub(1));
        samples.get(i).map(|s| Hovered {
            trace: ti,
            sample: *s,
        })
    });
    let response = match hovered {
        Some(h) => hover_tip(&painter, response, &pr, traces, &h),
        None => response,
    };
    ViewResponse {
        response,
        legend_clicked,
    }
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
    if response.hovered() {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(pinch) * (f64::from(scroll) * 0.002).exp();
        if factor != 1.0 {
            *camera = camera.zoomed(factor);
        }
    }
}

/// The union of the visible traces' bounds (each trace's cache entry brought up to date).
fn visible_bounds(cache: &mut PhaseCache, traces: &[Trace<'_>]) -> Option<Bounds> {
    let mut bounds = None;
    for (i, t) in traces.iter().enumerate() {
        let b = cache.entry(i, t.samples).and_then(|e| e.bounds);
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
    pointer: Option<Pos2>,
    /// Pixels per normalised unit at zoom 1.
    scale: f32,
}

/// Paints the legend and the visible traces (with their shadows); returns the trace and
/// sample position nearest the pointer, within 12 points.
fn paint_traces(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    f: &Frame<'_>,
    cache: &mut PhaseCache,
    traces: &[Trace<'_>],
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
        let thinned = entry.thinned(t.samples, want, point);
        let tail = thinned.tail();
        let pieces: Vec<&Piece> = thinned.runs().iter().chain(tail.as_ref()).collect();
        if f.options.shadows {
            paint_shadows(shapes, f, &pieces, t.color);
        }
        let mut cov = Coverage::new(f.rect, CELL);
        for piece in pieces {
            let sp = project_piece(piece, f.pr, &mut cov, None);
            let alpha = if f.options.depth_cue {
                // Depth in [−√3, √3]: far pieces down to 45 % opacity.
                (0.725 + 0.275 * (sp.depth / 3f64.sqrt())) as f32
            } else {
                1.0
            };
            paint_piece(shapes, &sp, Stroke::new(1.8, t.color.gamma_multiply(alpha)));
            if let Some(p) = f.pointer {
                for (q, a) in &sp.kept {
                    let d = q.distance(p);
                    if d < 12.0 && best.is_none_or(|(bd, _, _)| d < bd) {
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
            paint_piece(shapes, &sp, shadow);
        }
    }
}

/// Rings the hovered sample and shows its values at the pointer.
fn hover_tip(
    painter: &egui::Painter,
    response: egui::Response,
    pr: &Projector,
    traces: &[Trace<'_>],
    h: &Hovered,
) -> egui::Response {
    let p = pr.screen(point(&h.sample));
    painter.circle_stroke(p, 5.0, Stroke::new(1.5, traces[h.trace].color));
    let name = traces[h.trace].name.to_owned();
    let s = h.sample;
    response.on_hover_ui_at_pointer(move |ui| {
        ui.label(name);
        ui.label(format!(
            "t = {:.4} ms\nx = {:.3} µm\ny = dx/dt = {:.3} mm/s\nz = d²x/dt² = {:.3} m/s²",
            s.t * 1e3,
            s.x * 1e6,
            s.v * 1e3,
            s.a
        ));
    })
}
