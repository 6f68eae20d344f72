//! The stacked time plots x(t), y(t) = ẋ, z(t) = ẍ (the paper's notation) with linked time
//! axes.

use crate::ui::theme;
use egui::{Id, Ui};
use egui_plot::{Line, PlotPoint, PlotPoints, Points, Polygon};

use crate::sound::plot::TimePlot;

use super::axis::AxisSpec;

mod frame;
use super::legend::{self, Entry, Mark};
use frame::{Frame, LessonMarks};

use super::export::{self, Note};
use crate::session::decimate::{min_max, visible_range};
use crate::session::describe::Described;
use crate::session::keyed::Keyed;
use crate::session::motion::Ghosts;
use crate::session::table::Table;
use crate::session::teach::{Level, MarkPoints};
use crate::session::{Run, Session, ViewMode};
use crate::sim::Sample;

/// Display units: ms, µm, mm/s, m/s².
const T_SCALE: f64 = 1e3;
const X_SCALE: f64 = 1e6;
const V_SCALE: f64 = 1e3;

/// How the plots are shown this frame.
pub struct PlotSetup<'a> {
    /// Overlay x_k(t) on x(t).
    pub show_xk: &'a mut bool,
    /// Overlay the following error x_a − x on x(t) (a run that follows a command).
    pub show_error: &'a mut bool,
    /// Follow the newest samples while playing.
    pub rolling: &'a mut bool,
    /// The run is playing live and the window should follow it.
    pub follow: bool,
    /// Rolling window length (s).
    pub window: f64,
    /// The instant the views mark (s).
    pub cursor: Option<f64>,
    /// Faint runs drawn behind the run (the ghosts of a slider drag), oldest first.
    pub ghosts: &'a Ghosts,
    /// Room to leave under the plots (points).
    pub below: f32,
    /// Levels x(t) marks at ±value: a prediction and the model's answer (lessons).
    pub marks: &'a [Level],
    /// Points x(t) marks over the run: a finding's data (lessons).
    pub points: &'a [MarkPoints],
    /// The run in words, the plots' descriptions for a screen reader.
    pub described: &'a Described,
}

/// The run's generation and length, and the window's bounds (bits) and buckets.
type SeriesKey = (u64, usize, u64, u64, usize);

/// A ghost's id and the window's bounds (bits) and buckets.
type GhostKey = (u64, u64, u64, usize);

/// A series ready for egui_plot.
type Series = Vec<PlotPoint>;

/// The run's series: x, x_k, ẋ, ẍ, x_a and x_a − x.
const SERIES: usize = 6;

/// The decimated series of the last frame, reused while nothing changed, and lent to the
/// plots (no copy a frame).
#[derive(Default)]
pub struct PlotCache {
    series: Keyed<SeriesKey, [Series; SERIES]>,
    /// Each ghost's x, ẋ, ẍ series, and the keys they were made for (a ghost keeps its
    /// series while the others come and go).
    ghosts: Vec<[Series; 3]>,
    ghost_keys: Vec<GhostKey>,
}

/// `samples` over run time `[lo, hi]` (s) as the series `f` (display units), thinned to
/// about 4 × `buckets` points (min and max of each bucket, so that no peak is lost).
fn series_of(
    samples: &[Sample],
    lo: f64,
    hi: f64,
    buckets: usize,
    f: fn(&Sample) -> f64,
) -> Series {
    let part = &samples[visible_range(samples, |s| s.t, lo, hi)];
    let pts: Vec<[f64; 2]> = part.iter().map(|s| [s.t * T_SCALE, f(s)]).collect();
    min_max(&pts, buckets)
        .into_iter()
        .map(|[x, y]| PlotPoint::new(x, y))
        .collect()
}

impl PlotCache {
    /// The run's six series (x, x_k, ẋ, ẍ, x_a, x_a − x; the last two empty without a
    /// command) and each ghost's three (x, ẋ, ẍ) in display
    /// units over run time `[lo, hi]` (s): the run's thinned to about 4 × `buckets`
    /// points, the ghosts' (drawn faint and thin) to a quarter of that.
    pub fn frame(
        &mut self,
        run: &Run,
        ghosts: &Ghosts,
        (lo, hi): (f64, f64),
        buckets: usize,
    ) -> (&[Series; SERIES], &[[Series; 3]]) {
        let samples = run.samples();
        let key = (
            run.generation(),
            samples.len(),
            lo.to_bits(),
            hi.to_bits(),
            buckets,
        );
        let command = run.settings().command != crate::sim::Command::None;
        let series = self.series.get_or_compute(key, || {
            let of_command = |f: fn(&Sample) -> f64| {
                if command {
                    series_of(samples, lo, hi, buckets, f)
                } else {
                    Vec::new()
                }
            };
            [
                series_of(samples, lo, hi, buckets, |s| s.x * X_SCALE),
                series_of(samples, lo, hi, buckets, |s| s.xk * X_SCALE),
                series_of(samples, lo, hi, buckets, |s| s.v * V_SCALE),
                series_of(samples, lo, hi, buckets, |s| s.a),
                of_command(|s| s.xa * X_SCALE),
                of_command(|s| (s.xa - s.x) * X_SCALE),
            ]
        });
        let few = (buckets / 4).max(50);
        let keys: Vec<GhostKey> = ghosts
            .runs()
            .map(|g| (g.id, lo.to_bits(), hi.to_bits(), few))
            .collect();
        if keys != self.ghost_keys {
            let mut kept: Vec<_> = self
                .ghost_keys
                .drain(..)
                .zip(self.ghosts.drain(..))
                .map(Some)
                .collect();
            self.ghosts = ghosts
                .runs()
                .zip(&keys)
                .map(|(g, key)| {
                    kept.iter_mut()
                        .find(|k| k.as_ref().is_some_and(|(k, _)| k == key))
                        .and_then(Option::take)
                        .map_or_else(
                            || {
                                [
                                    series_of(&g.samples, lo, hi, few, |s| s.x * X_SCALE),
                                    series_of(&g.samples, lo, hi, few, |s| s.v * V_SCALE),
                                    series_of(&g.samples, lo, hi, few, |s| s.a),
                                ]
                            },
                            |(_, series)| series,
                        )
                })
                .collect();
            self.ghost_keys = keys;
        }
        (series, &self.ghosts)
    }
}

/// The time plots with their export buttons, filling the available space: the run shown,
/// following its newest samples while it plays live (rolling window).
pub fn time_view(ui: &mut Ui, session: &mut Session, cache: &mut PlotCache, note: &Note) {
    ui.vertical(|ui| {
        let area = ui.available_rect_before_wrap();
        ui.horizontal_wrapped(|ui| {
            if ui
                .small_button("CSV of this run")
                .on_hover_text("Save t, x, y, z, x_k (and x_a) of the run shown (run.csv)")
                .clicked()
            {
                let run = session.bench().run();
                export::save_table(note, "run.csv", &Table::of_run(run, run.samples()));
            }
            if ui
                .small_button("PNG of the plots")
                .on_hover_text("Save the time plots as a PNG image (time-plots.png)")
                .clicked()
            {
                export::request_png(ui.ctx(), area, "time-plots.png".to_owned(), note.clone());
            }
            super::data_table::button(ui);
            // Beside the 3D view (half the width) the Listen group takes a line of its own
            // rather than breaking in two.
            if area.width() < LISTEN_ON_ITS_OWN_LINE {
                ui.end_row();
            } else {
                ui.separator();
            }
            ui.label("Listen:");
            for curve in [TimePlot::X, TimePlot::V, TimePlot::A] {
                listen_button(ui, curve);
            }
        });
        let mut prefs = *session.view().prefs();
        let follow =
            prefs.mode == ViewMode::Live && session.bench().run().playing() && prefs.rolling;
        let window = session.window();
        let caption = session.bench_mut().caption();
        let scrub = !session.bench().run().playing() || session.bench().run().finished();
        let line = ui.text_style_height(&egui::TextStyle::Body) + 2.0;
        let below = line * caption.len() as f32 + if scrub { 26.0 } else { 0.0 };
        let cursor = session.bench().cursor();
        let marks = session
            .teaching()
            .prediction_marks(session.bench().settings().h);
        let points = session.teaching().overlay_points();
        let described = session.bench_mut().described().clone();
        let hover = show(
            ui,
            session.bench().run(),
            cache,
            &mut PlotSetup {
                show_xk: &mut prefs.show_xk,
                show_error: &mut prefs.show_error,
                rolling: &mut prefs.rolling,
                follow,
                window,
                cursor,
                ghosts: session.bench().ghosts(),
                below,
                marks: &marks,
                points: &points,
                described: &described,
            },
        );
        session.bench_mut().set_hover(hover);
        if scrub {
            scrubber(ui, session);
        }
        for l in caption {
            ui.label(l);
        }
        session.set_prefs(prefs);
    });
}

/// Draws the three plots, filling the available space but `view.below`; returns the
/// instant (s) hovered in any of them.
pub fn show(
    ui: &mut Ui,
    run: &Run,
    cache: &mut PlotCache,
    view: &mut PlotSetup<'_>,
) -> Option<f64> {
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(view.show_xk, "Show x_k")
            .on_hover_text("Overlay the backlash output x_k(t), the position the feedback sees");
        if run.settings().command != crate::sim::Command::None {
            ui.checkbox(view.show_error, "Show error x_a − x")
                .on_hover_text(
                    "Overlay the following error: how far x is from the command x_a (µm)",
                );
        }
        ui.checkbox(view.rolling, "Rolling window")
            .on_hover_text("While the live run plays, the plots follow its last stretch of time");
        ui.label(
            egui::RichText::new(
                "Drag to pan, scroll to zoom, double-click to fit; hover to mark an instant",
            )
            .small()
            .weak(),
        );
    });
    let now = run.time();
    let (lo, hi) = if view.follow {
        ((now - view.window).max(0.0), now.max(view.window))
    } else {
        (0.0, run.settings().duration.max(now))
    };
    let width = ui.available_width().max(100.0);
    let buckets = (width as usize).clamp(100, 4000);
    let (series, ghosts) = cache.frame(run, view.ghosts, (lo, hi), buckets);
    // The legend of x(t) goes under it (a run fills its plot's corners): leave it a line.
    let reserve = 12.0 + 18.0 + view.below;
    let frame = Frame {
        height: ((ui.available_height() - reserve) / 3.0).max(80.0),
        width,
        link: Id::unique("hydroservo_time_axis"),
        window: view.follow.then_some((lo * T_SCALE, hi * T_SCALE)),
        t_end: run.settings().duration.max(now) * T_SCALE,
        cursor: view.cursor.map(|t| t * T_SCALE),
        ghost_color: ui.visuals().weak_text_color(),
        cursor_color: ui.visuals().warn_fg_color,
    };
    let ghost_of =
        |k: usize| -> Vec<&[PlotPoint]> { ghosts.iter().map(|g| g[k].as_slice()).collect() };
    let mut hover = x_plot(
        ui,
        &frame,
        (run, series),
        (*view.show_xk, *view.show_error),
        &ghost_of(0),
        (view.marks, view.points),
        &view.described.x,
    );
    let green = theme::Y_LINE;
    hover = hover.or(one_series_plot(
        ui,
        &frame,
        (
            "y(t)",
            AxisSpec::linear("y = dx/dt (mm/s)").or_short("y (mm/s)"),
            &view.described.v,
        ),
        Line::new("y = dx/dt", PlotPoints::Borrowed(&series[2]))
            .color(green)
            .width(theme::line(ui.ctx(), 1.6)),
        (&ghost_of(1), "mm/s"),
    ));
    let red = theme::Z_LINE;
    hover = hover.or(one_series_plot(
        ui,
        &frame,
        (
            "z(t)",
            AxisSpec::linear("z = d²x/dt² (m/s²)").or_short("z (m/s²)"),
            &view.described.a,
        ),
        Line::new("z = d²x/dt²", PlotPoints::Borrowed(&series[3]))
            .color(red)
            .width(theme::line(ui.ctx(), 1.6)),
        (&ghost_of(2), "m/s²"),
    ));
    hover.map(|t| t / T_SCALE)
}

/// x(t) with x_k(t), the command x_a(t) and the error x_a − x, the dead zone ±h (A ± h
/// for a step; none for a moving command) and the current point; its legend under it.
/// Returns the instant hovered (ms).
fn x_plot(
    ui: &mut Ui,
    f: &Frame,
    (run, series): (&Run, &[Series; SERIES]),
    (show_xk, show_error): (bool, bool),
    ghosts: &[&[PlotPoint]],
    (marks, points): (&[Level], &[MarkPoints]),
    words: &str,
) -> Option<f64> {
    let [x, xk, _, _, xa, error] = series;
    let command = run.settings().command;
    let h = run.settings().h * X_SCALE;
    // Where the loop can come to rest: ±h about 0 after a release, A ± h after a step.
    let rest_band = match command {
        crate::sim::Command::None => Some((0.0, "dead zone ±h")),
        crate::sim::Command::Step { amplitude } => Some((amplitude * X_SCALE, "dead band A ± h")),
        crate::sim::Command::Ramp { .. } | crate::sim::Command::Sine { .. } => None,
    };
    let command_color = ui.visuals().text_color().gamma_multiply(0.8);
    let error_color = theme::ERROR_LINE;
    let show_error = show_error && !error.is_empty();
    let accent = ui.visuals().hyperlink_color;
    let xk_color = theme::XK_LINE;
    let band = ui.visuals().selection.bg_fill.gamma_multiply(0.35);
    let band_edge = ui.visuals().selection.bg_fill.gamma_multiply(0.8);
    let current = run.current();
    let mut keys = vec![Entry::new("x", accent, Mark::Line)];
    if show_xk {
        keys.push(Entry::new("x_k", xk_color, Mark::Line));
    }
    if !xa.is_empty() {
        keys.push(Entry::new("x_a (command)", command_color, Mark::Dashed));
    }
    if show_error {
        keys.push(Entry::new("x_a − x", error_color, Mark::Line));
    }
    if let (true, Some((_, name))) = (h > 0.0, rest_band) {
        keys.push(Entry::new(name, band_edge, Mark::Band));
    }
    if !ghosts.is_empty() {
        keys.push(Entry::new(
            "earlier runs of this drag",
            f.ghost_color,
            Mark::Line,
        ));
    }
    let lesson = LessonMarks {
        marks,
        points,
        ink: ui.visuals().text_color(),
    };
    lesson.keys(&mut keys);
    let plot = f
        .plot(ui, "x(t)", AxisSpec::linear("x (µm)"))
        .label_formatter(hover_label("µm"));
    let resp = plot.show(ui, |pu| {
        f.decorate(pu, ghosts);
        if let (true, Some((c, name))) = (h > 0.0, rest_band) {
            // The rest positions: with x_k at the set point c the loop rests anywhere in c ± h.
            let (t0, t1) = (0.0, f.t_end);
            pu.add(
                Polygon::new(
                    name,
                    vec![[t0, c - h], [t1, c - h], [t1, c + h], [t0, c + h]],
                )
                .fill_color(band)
                .stroke(egui::Stroke::new(1.0, band_edge)),
            );
        }
        if !xa.is_empty() {
            pu.add(
                Line::new("x_a (command)", PlotPoints::Borrowed(xa))
                    .color(command_color)
                    .style(egui_plot::LineStyle::Dashed { length: 6.0 })
                    .width(theme::line(pu.ctx(), 1.2)),
            );
        }
        if show_error {
            pu.add(
                Line::new("x_a − x", PlotPoints::Borrowed(error))
                    .color(error_color)
                    .width(theme::line(pu.ctx(), 1.2)),
            );
        }
        if show_xk {
            pu.add(
                Line::new("x_k", PlotPoints::Borrowed(xk))
                    .color(xk_color)
                    .width(theme::line(pu.ctx(), 1.2)),
            );
        }
        pu.add(
            Line::new("x", PlotPoints::Borrowed(x))
                .color(accent)
                .width(theme::line(pu.ctx(), 1.8)),
        );
        lesson.draw(pu);
        if let Some(c) = current {
            pu.add(
                Points::new("", vec![[c.t * T_SCALE, c.x * X_SCALE]])
                    .radius(3.5)
                    .color(accent),
            );
        }
        pu.pointer_coordinate().map(|p| p.x)
    });
    super::hook::note_rect(ui.ctx(), "x(t) plot", resp.response.rect);
    super::hook::note_plot(ui.ctx(), "x(t)", &resp.transform);
    described_and_heard(&resp.response, X_PLOT_NAME, words, TimePlot::X);
    legend::keys_row(ui, &keys);
    resp.inner.filter(|_| resp.response.hovered())
}

/// y(t) or z(t): one series, named by the axis title (no legend). Returns the instant
/// hovered (ms).
fn one_series_plot<'a>(
    ui: &mut Ui,
    f: &Frame,
    (name, y, words): (&str, AxisSpec, &str),
    line: Line<'a>,
    (ghosts, unit): (&[&'a [PlotPoint]], &'static str),
) -> Option<f64> {
    let resp = f
        .plot(ui, name, y)
        .label_formatter(hover_label(unit))
        .show(ui, |pu| {
            f.decorate(pu, ghosts);
            pu.add(line);
            pu.pointer_coordinate().map(|p| p.x)
        });
    if let Some(curve) = TimePlot::ALL.into_iter().find(|c| c.name() == name) {
        described_and_heard(
            &resp.response,
            &format!("{name} against time"),
            words,
            curve,
        );
    }
    resp.inner.filter(|_| resp.response.hovered())
}

/// The x(t) plot's name for a screen reader.
const X_PLOT_NAME: &str = "x(t): position against time";

/// A time plot named and described for a screen reader, with its context menu (Listen).
fn described_and_heard(response: &egui::Response, name: &str, words: &str, curve: TimePlot) {
    super::a11y::describe_image(response, name, words);
    listen_menu(response, curve);
}

/// Narrower than this (points), the time view puts its Listen buttons on a line of their
/// own.
const LISTEN_ON_ITS_OWN_LINE: f32 = 640.0;

/// The button that plays `curve`'s plot as pitch (Listen to a plot): reached by Tab like
/// every control, pressed by the pointer, the keyboard or a screen reader.
fn listen_button(ui: &mut Ui, curve: TimePlot) {
    let name = format!("Listen to {}", curve.name());
    let r = ui.small_button(curve.name());
    // Read as what it does, not as the plot's name alone.
    r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &name));
    let r = r.on_hover_text(format!(
        "Play {} as pitch over 4 s: low to high with its value, a tick at each reversal, \
         silent while x rests in the play, left to right with time",
        curve.name()
    ));
    super::hook::note_rect(ui.ctx(), &name, r.rect);
    if r.clicked() {
        super::audio::ask_plot(ui.ctx(), curve);
    }
}

/// The plot's context menu: Listen to it.
fn listen_menu(response: &egui::Response, curve: TimePlot) {
    response.context_menu(|ui| {
        if ui.button(format!("Listen to {}", curve.name())).clicked() {
            super::audio::ask_plot(ui.ctx(), curve);
            ui.close();
        }
    });
}

/// When the run is paused or done: a slider that moves the cursor through the run.
fn scrubber(ui: &mut Ui, session: &mut Session) {
    let end = session.bench().run().time();
    if end <= 0.0 {
        return;
    }
    // The instant set, not the one hovered (the slider would write that back).
    let mut t = session
        .bench()
        .placed_cursor()
        .unwrap_or(end)
        .clamp(0.0, end)
        * T_SCALE;
    let r = ui
        .add(
            egui::Slider::new(&mut t, 0.0..=end * T_SCALE)
                .text("Cursor t (ms)")
                .max_decimals(4),
        )
        .on_hover_text("Move through the run: every view marks this instant");
    super::hook::note_rect(ui.ctx(), "Cursor t (ms)", r.rect);
    if r.changed() {
        session.bench_mut().set_cursor(Some(t / T_SCALE));
    }
}

/// The hover readout: the series' name, the time (ms) and the value in `unit`.
fn hover_label(unit: &'static str) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> {
    move |hover| {
        let (head, p) = super::axis::hover_head(hover);
        Some(format!("{head}t = {:.4} ms\n{:.4} {unit}", p.x, p.y))
    }
}

#[cfg(test)]
mod tests;
