//! What the stacked time plots share (their size, linked time axis, followed window,
//! ghosts and cursor) and what a lesson marks on x(t) (levels and points, the model's
//! and the student's).

use egui::{Color32, Id, Ui};
use egui_plot::{Line, Plot, PlotPoint, PlotPoints, Points};

use super::{T_SCALE, X_SCALE};
use crate::session::teach::{Level, MarkPoints};
use crate::ui::axis::{Axes, AxisSpec};
use crate::ui::legend::{Entry, Mark};
use crate::ui::theme;

/// What the three stacked plots share.
pub(super) struct Frame {
    /// Height of each (points).
    pub(super) height: f32,
    /// Their width (points).
    pub(super) width: f32,
    /// The link of their time axes and cursors.
    pub(super) link: Id,
    /// While the live run plays, the window of time (ms) they follow.
    pub(super) window: Option<(f64, f64)>,
    /// The run's end (ms).
    pub(super) t_end: f64,
    /// The instant marked (ms).
    pub(super) cursor: Option<f64>,
    /// The colour of the ghosts.
    pub(super) ghost_color: Color32,
    /// The colour of the cursor's line.
    pub(super) cursor_color: Color32,
}

impl Frame {
    /// A plot of the stack: its y axis, the shared time axis (linked across the three).
    pub(super) fn plot<'a>(&self, ui: &Ui, name: &str, y: AxisSpec) -> Plot<'a> {
        let axes = Axes {
            y_width: 64.0,
            ..Axes::new(AxisSpec::linear("t (ms)"), y)
        };
        let plot = Plot::new(name.to_owned())
            .height(self.height)
            .link_axis(self.link, [true, false])
            .link_cursor(self.link, [true, false]);
        axes.apply(ui, plot, egui::vec2(self.width, self.height))
    }

    /// Follows the live run's window of time, if it plays; draws the ghosts (fading with
    /// age) and the cursor's instant.
    pub(super) fn decorate<'a>(&self, pu: &mut egui_plot::PlotUi<'a>, ghosts: &[&'a [PlotPoint]]) {
        if let Some((lo, hi)) = self.window {
            pu.set_plot_bounds_x(lo..=hi);
            pu.set_auto_bounds([false, true]);
        }
        let n = ghosts.len();
        for (i, g) in ghosts.iter().enumerate() {
            let alpha = 0.15 + 0.45 * (i + 1) as f32 / n as f32;
            pu.add(
                Line::new("", PlotPoints::Borrowed(g))
                    .color(self.ghost_color.gamma_multiply(alpha))
                    .width(1.0)
                    .allow_hover(false),
            );
        }
        if let Some(t) = self.cursor {
            pu.add(
                egui_plot::VLine::new("", t)
                    .color(self.cursor_color)
                    .width(theme::line(pu.ctx(), 1.5))
                    .allow_hover(false),
            );
        }
    }
}

/// What a lesson marks on x(t): levels at ±value and points, the model's in ink, the
/// student's (or the table's at its labels) in magenta.
pub(super) struct LessonMarks<'a> {
    pub(super) marks: &'a [Level],
    pub(super) points: &'a [MarkPoints],
    pub(super) ink: Color32,
}

impl LessonMarks<'_> {
    pub(super) const STUDENT: Color32 = theme::STUDENT_LINE;

    pub(super) fn level_color(&self, m: &Level) -> Color32 {
        if m.truth { self.ink } else { Self::STUDENT }
    }

    pub(super) fn point_color(&self, p: &MarkPoints) -> Color32 {
        if p.filled { self.ink } else { Self::STUDENT }
    }

    /// Their legend entries.
    pub(super) fn keys(&self, keys: &mut Vec<Entry>) {
        for m in self.marks {
            keys.push(Entry::new(m.name, self.level_color(m), Mark::Dashed));
        }
        for p in self.points {
            keys.push(Entry::new(p.name, self.point_color(p), Mark::Dot));
        }
    }

    /// Draws them in the plot (ms, µm).
    pub(super) fn draw(&self, pu: &mut egui_plot::PlotUi<'_>) {
        for m in self.marks {
            for sign in [-1.0, 1.0] {
                pu.add(
                    egui_plot::HLine::new(m.name, sign * m.value * X_SCALE)
                        .color(self.level_color(m))
                        .style(egui_plot::LineStyle::Dashed { length: 8.0 })
                        .width(theme::line(pu.ctx(), 1.5))
                        .allow_hover(false),
                );
            }
        }
        for p in self.points {
            let pts: Vec<[f64; 2]> = p
                .points
                .iter()
                .map(|[t, x]| [t * T_SCALE, x * X_SCALE])
                .collect();
            // The hollow set larger, so that a filled point inside it still shows.
            let radius = if p.filled { 2.2 } else { 4.5 };
            pu.add(
                Points::new(p.name, pts)
                    .radius(theme::line(pu.ctx(), radius))
                    .filled(p.filled)
                    .color(self.point_color(p)),
            );
        }
    }
}
