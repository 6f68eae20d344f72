//! The frame of the 3D view: the box, the axis triad with arrowheads, ticks with values
//! and axis labels; and the legend in the view's corner.

use egui::{Color32, Rect, Shape, Stroke, Ui, Vec2, pos2, vec2};

use super::screen::Projector;
use super::{Coords, Curve};
use crate::session::phase::Bounds;
use crate::ui::axis::{Direction, TextMetrics, Tick, linear_ticks};

/// The legend row of trace `i` in a view whose rect is `rect`.
pub(super) fn legend_row(rect: Rect, i: usize) -> Rect {
    let y = rect.top() + 14.0 + 18.0 * i as f32;
    Rect::from_min_max(
        pos2(rect.left() + 6.0, y - 9.0),
        pos2(rect.left() + 200.0, y + 9.0),
    )
}

/// Draws the legend entry of trace `i` (faint when hidden).
pub(super) fn legend_entry(shapes: &mut Vec<Shape>, ui: &Ui, rect: Rect, i: usize, t: &Curve<'_>) {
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

/// The box, the axis triad from the box's minimum corner with arrowheads and the axis
/// letters, and for each axis its ticks with values and its title on the box edge along
/// it that lies outermost on screen ([`edge_ticks`]).
pub(super) fn paint_frame(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    view: Rect,
    pr: &Projector,
    b: &Bounds,
    bbox: bool,
    coords: Coords,
) {
    let axis_color = ui.visuals().text_color().gamma_multiply(0.8);
    let faint = ui.visuals().weak_text_color().gamma_multiply(0.5);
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
        let (a, t) = (at(origin), at(tip));
        shapes.push(Shape::line_segment([a, t], Stroke::new(1.4, axis_color)));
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
        let letter =
            ui.painter()
                .layout_no_wrap(coords.letters()[k].to_owned(), font.clone(), axis_color);
        let off = if dir.length() > 0.5 {
            dir * 9.0
        } else {
            Vec2::ZERO
        };
        shapes.push(Shape::galley(
            t + off - letter.size() / 2.0,
            letter,
            Color32::PLACEHOLDER,
        ));
        edge_ticks(shapes, ui, view, &at, b, (k, coords), axis_color);
    }
}

/// The ticks of axis `k` as on every plot of the app ([`linear_ticks`]), in display
/// units, on the box edge along the axis that lies outermost on screen, their values
/// outside it (away from the box's centre) on a halo of the view's background, and the
/// axis title beyond them: no trajectory runs under any of them.
fn edge_ticks(
    shapes: &mut Vec<Shape>,
    ui: &Ui,
    view: Rect,
    at: &impl Fn([f64; 3]) -> egui::Pos2,
    b: &Bounds,
    (k, coords): (usize, Coords),
    axis_color: Color32,
) {
    let (scale, labels) = (coords.scale(), coords.labels());
    let font = egui::FontId::proportional(11.0);
    let metrics = &TextMetrics::of_font(ui, &font);
    let edge = outer_edge(at, k);
    let mut far = edge;
    far[k] = 1.0;
    let (e0, e1) = (at(edge), at(far));
    let dir = (e1 - e0).normalized();
    let centre = at([0.0, 0.0, 0.0]);
    let mid = e0 + (e1 - e0) * 0.5;
    let mut normal = if dir.length() > 0.5 {
        vec2(-dir.y, dir.x)
    } else {
        vec2(0.0, 1.0)
    };
    if (mid - centre).dot(normal) < 0.0 {
        normal = -normal;
    }
    let along = if dir.x.abs() >= dir.y.abs() {
        Direction::Horizontal
    } else {
        Direction::Vertical
    };
    let (lo, hi) = (b.value(k, -1.0) * scale[k], b.value(k, 1.0) * scale[k]);
    let halo = ui.visuals().extreme_bg_color.gamma_multiply(0.85);
    let mut reach_max: f32 = 0.0;
    for tick in linear_ticks(lo, hi, (e1 - e0).length(), along, *metrics)
        .into_iter()
        .filter(Tick::is_major)
    {
        let mut p = edge;
        p[k] = (tick.value / scale[k] - b.centre(k)) / b.half_extent(k);
        let s = at(p);
        shapes.push(Shape::line_segment(
            [s - normal * 3.0, s + normal * 3.0],
            Stroke::new(1.0, axis_color),
        ));
        let text =
            ui.painter()
                .layout_no_wrap(tick.label, font.clone(), axis_color.gamma_multiply(0.85));
        let size = text.size();
        // Far enough along the normal for the label to clear the edge, whatever its
        // direction.
        let reach = 6.0 + 0.5 * (size.x * normal.x.abs() + size.y * normal.y.abs());
        reach_max =
            reach_max.max(reach + 0.5 * (size.x * normal.x.abs() + size.y * normal.y.abs()));
        let place = s + normal * reach - size / 2.0;
        shapes.push(Shape::rect_filled(
            Rect::from_min_size(place, size).expand(1.5),
            2.0,
            halo,
        ));
        shapes.push(Shape::galley(place, text, Color32::PLACEHOLDER));
    }
    let title = ui
        .painter()
        .layout_no_wrap(labels[k].to_owned(), font, axis_color);
    let size = title.size();
    // Beside a slanted edge, past its labels; over a vertical one, above its top end.
    let place = if along == Direction::Vertical {
        let top = if e0.y < e1.y { e0 } else { e1 };
        top + normal * 4.0 - vec2(0.0, size.y + 6.0) - vec2(size.x * (0.5 - 0.5 * normal.x), 0.0)
    } else {
        let gap = 4.0 + 0.5 * (size.x * normal.x.abs() + size.y * normal.y.abs());
        mid + normal * (reach_max + gap) - size / 2.0
    };
    // Within the view, whose painter clips.
    let place = pos2(
        place.x.clamp(
            view.left() + 2.0,
            (view.right() - size.x - 2.0).max(view.left() + 2.0),
        ),
        place.y.clamp(
            view.top() + 2.0,
            (view.bottom() - size.y - 2.0).max(view.top() + 2.0),
        ),
    );
    shapes.push(Shape::rect_filled(
        Rect::from_min_size(place, size).expand(1.5),
        2.0,
        halo,
    ));
    shapes.push(Shape::galley(place, title, Color32::PLACEHOLDER));
}

/// The corner from which the box edge along axis `k` runs that lies farthest from the
/// box's centre on screen (of the four edges parallel to that axis), the lower one of two
/// about as far (ticks read best under the data, as on a plot).
fn outer_edge(at: &impl Fn([f64; 3]) -> egui::Pos2, k: usize) -> [f64; 3] {
    let centre = at([0.0; 3]);
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let mut best = ([-1.0; 3], f32::NEG_INFINITY);
    for (si, sj) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let mut p = [0.0; 3];
        p[i] = si;
        p[j] = sj;
        let off = at(p) - centre;
        let d = off.length() + 0.25 * off.y;
        if d > best.1 + 1e-3 {
            p[k] = -1.0;
            best = (p, d);
        }
    }
    best.0
}
