//! Legends that hide no data: inside a wide plot, in the corner its data leave emptiest;
//! under a narrow one (a phone), as a row of keys.

use egui::{Color32, Stroke, Ui, pos2, vec2};
use egui_plot::{Corner, Legend};

/// Plots narrower than this (points) show their legend under the plot.
pub const WIDE: f32 = 480.0;

/// How a series is drawn, for its key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// A filled band.
    Band,
    /// Points.
    Dot,
}

/// One entry of a legend.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The series' name, as in the plot.
    pub name: String,
    /// Its colour.
    pub color: Color32,
    /// How it is drawn.
    pub mark: Mark,
}

impl Entry {
    /// A key.
    pub fn new(name: impl Into<String>, color: Color32, mark: Mark) -> Self {
        Self {
            name: name.into(),
            color,
            mark,
        }
    }
}

/// The corner of the plot the points of `series` leave emptiest (a box of 40 % by 35 %
/// of their bounds in each corner), the top right when they tie; `None` when every corner
/// holds more than 2 % of the points (an oscillation filling the plot).
pub fn quiet_corner(series: &[&[[f64; 2]]]) -> Option<Corner> {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in series.iter().flat_map(|s| s.iter()) {
        for k in 0..2 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !(hi[0] > lo[0] && hi[1] > lo[1]) {
        return Some(Corner::RightTop);
    }
    let total: usize = series.iter().map(|s| s.len()).sum();
    let (fx, fy) = (0.4, 0.35);
    let count = |right: bool, top: bool| -> usize {
        let x0 = if right {
            hi[0] - fx * (hi[0] - lo[0])
        } else {
            lo[0]
        };
        let y0 = if top {
            hi[1] - fy * (hi[1] - lo[1])
        } else {
            lo[1]
        };
        let (x1, y1) = (x0 + fx * (hi[0] - lo[0]), y0 + fy * (hi[1] - lo[1]));
        series
            .iter()
            .flat_map(|s| s.iter())
            .filter(|p| p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1)
            .count()
    };
    [
        (Corner::RightTop, count(true, true)),
        (Corner::LeftTop, count(false, true)),
        (Corner::RightBottom, count(true, false)),
        (Corner::LeftBottom, count(false, false)),
    ]
    .into_iter()
    .min_by_key(|(_, n)| *n)
    .filter(|(_, n)| *n * 50 <= total)
    .map(|(c, _)| c)
}

/// The legend of a plot `width` points wide: in the quiet corner of `series` when wide
/// and there is one, `None` otherwise (then [`keys_row`] goes under the plot: see
/// [`under`]).
pub fn placed(width: f32, series: &[&[[f64; 2]]]) -> Option<Legend> {
    if width < WIDE {
        return None;
    }
    quiet_corner(series).map(|corner| {
        Legend::default()
            .position(corner)
            .background_alpha(0.85)
            .follow_insertion_order(true)
    })
}

/// Whether a plot's legend goes under it: narrow, or no quiet corner (see [`placed`]).
pub fn under(width: f32, series: &[&[[f64; 2]]]) -> bool {
    placed(width, series).is_none()
}

/// The keys of a plot as a row of marks and names, wrapped to the width available, for
/// under a plot. Each key is one widget of known size, so that the row wraps.
pub fn keys_row(ui: &mut Ui, keys: &[Entry]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing = vec2(12.0, 2.0);
        for k in keys {
            let font = egui::TextStyle::Small.resolve(ui.style());
            let galley =
                ui.painter()
                    .layout_no_wrap(k.name.clone(), font, ui.visuals().text_color());
            let mark = vec2(18.0, 12.0);
            let size = vec2(mark.x + 4.0 + galley.size().x, mark.y.max(galley.size().y));
            let (rect, response) = ui.allocate_exact_size(size, egui::Sense::hover());
            response
                .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, k.name.clone()));
            let p = ui.painter();
            let (l, r, y) = (rect.left(), rect.left() + mark.x, rect.center().y);
            match k.mark {
                Mark::Line => {
                    p.line_segment([pos2(l, y), pos2(r, y)], Stroke::new(2.0, k.color));
                }
                Mark::Dashed => {
                    for i in 0..3 {
                        let x = l + 7.0 * i as f32;
                        p.line_segment(
                            [pos2(x, y), pos2((x + 4.0).min(r), y)],
                            Stroke::new(2.0, k.color),
                        );
                    }
                }
                Mark::Band => {
                    p.rect_filled(
                        egui::Rect::from_min_max(pos2(l, y - 4.0), pos2(r, y + 4.0)),
                        1.0,
                        k.color,
                    );
                }
                Mark::Dot => {
                    p.circle_filled(pos2(0.5 * (l + r), y), 3.5, k.color);
                }
            }
            p.galley(
                pos2(r + 4.0, y - galley.size().y / 2.0),
                galley,
                ui.visuals().text_color(),
            );
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the legend goes where the data are not: a decaying oscillation filling
    /// the left half leaves the right top empty; a curve rising to the top right leaves
    /// the left top (or right bottom) empty.
    #[test]
    fn legends_go_where_the_data_are_not() {
        let decay: Vec<[f64; 2]> = (0..400)
            .map(|i| {
                let t = f64::from(i) / 10.0;
                [t, 100.0 * (-t / 5.0).exp() * (t * 2.0).cos()]
            })
            .collect();
        assert_eq!(quiet_corner(&[&decay]), Some(Corner::RightTop));
        let rising: Vec<[f64; 2]> = (0..100).map(|i| [f64::from(i), f64::from(i * i)]).collect();
        let c = quiet_corner(&[&rising]);
        assert!(
            matches!(c, Some(Corner::LeftTop | Corner::RightBottom)),
            "{c:?}"
        );
        // A sustained oscillation fills every corner: the legend goes under the plot.
        let sine: Vec<[f64; 2]> = (0..2000)
            .map(|i| {
                let t = f64::from(i) / 100.0;
                [t, (t * 6.0).sin()]
            })
            .collect();
        assert_eq!(quiet_corner(&[&sine]), None);
        assert!(under(800.0, &[&sine]));
        assert!(placed(300.0, &[&decay]).is_none(), "narrow: under the plot");
        assert!(placed(800.0, &[&decay]).is_some());
    }
}
