//! The frame of the 3D view: the box, the axis triad with arrowheads, ticks with values
//! and axis labels; and the legend in the view's corner.

use egui::{Color32, Rect, Shape, Stroke, Ui, Vec2, pos2, vec2};

use super::screen::Projector;
use super::{LABELS, SCALE, Trace};
use crate::session::phase::Bounds;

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

/// The legend row of trace `i` in a view whose rect is `rect`.
pub(super) fn legend_row(rect: Rect, i: usize) -> Rect {
    let y = rect.top() + 14.0 + 18.0 * i as f32;
    Rect::from_min_max(
        pos2(rect.left() + 6.0, y - 9.0),
        pos2(rect.left() + 200.0, y + 9.0),
    )
}

/// Draws the legend entry of trace `i` (faint when hidden).
pub(super) fn legend_entry(shapes: &mut Vec<Shape>, ui: &Ui, rect: Rect, i: usize, t: &Trace<'_>) {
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
pub(super) fn paint_frame(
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
