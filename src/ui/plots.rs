//! The stacked time plots x(t), y(t) = ẋ, z(t) = ẍ (the paper's notation) with linked time
//! axes.

use egui::{Color32, Id, Ui};
use egui_plot::{Line, Plot, PlotPoints, Points, Polygon};

use super::axis::{Axes, AxisSpec};
use super::legend::{self, Key, Mark};

use super::export::{self, Note};
use crate::session::decimate::{min_max, visible_range};
use crate::session::keyed::Keyed;
use crate::session::table::Table;
use crate::session::{Run, Session, ViewMode};
use crate::sim::Sample;

/// Display units: ms, µm, mm/s, m/s².
const T_SCALE: f64 = 1e3;
const X_SCALE: f64 = 1e6;
const V_SCALE: f64 = 1e3;

/// How the plots are shown this frame.
pub struct View<'a> {
    /// Overlay x_k(t) on x(t).
    pub show_xk: &'a mut bool,
    /// Follow the newest samples while playing.
    pub rolling: &'a mut bool,
    /// The run is playing live and the window should follow it.
    pub follow: bool,
    /// Rolling window length (s).
    pub window: f64,
}

/// The run's generation and length, and the window's bounds (bits) and buckets.
type SeriesKey = (u64, usize, u64, u64, usize);

/// The decimated series of the last frame, reused while nothing changed.
#[derive(Default)]
pub struct Cache {
    series: Keyed<SeriesKey, [Vec<[f64; 2]>; 4]>,
}

impl Cache {
    /// The four series (x, x_k, ẋ, ẍ) in display units over run time `[lo, hi]` (s), each
    /// thinned to about 4 × `buckets` points.
    pub fn series(&mut self, run: &Run, lo: f64, hi: f64, buckets: usize) -> &[Vec<[f64; 2]>; 4] {
        let samples = run.samples();
        let key = (
            run.generation(),
            samples.len(),
            lo.to_bits(),
            hi.to_bits(),
            buckets,
        );
        self.series.get_or_compute(key, || {
            let range = visible_range(samples, |s| s.t, lo, hi);
            let part = &samples[range];
            let pick = |f: fn(&Sample) -> f64| -> Vec<[f64; 2]> {
                let pts: Vec<[f64; 2]> = part.iter().map(|s| [s.t * T_SCALE, f(s)]).collect();
                min_max(&pts, buckets)
            };
            [
                pick(|s| s.x * X_SCALE),
                pick(|s| s.xk * X_SCALE),
                pick(|s| s.v * V_SCALE),
                pick(|s| s.a),
            ]
        })
    }
}

/// The time plots with their export buttons, filling the available space: the run shown,
/// following its newest samples while it plays live (rolling window).
pub fn time_view(ui: &mut Ui, session: &mut Session, cache: &mut Cache, note: &Note) {
    ui.vertical(|ui| {
        let area = ui.available_rect_before_wrap();
        ui.horizontal(|ui| {
            if ui
                .small_button("CSV of this run")
                .on_hover_text("Save t, x, y, z, x_k of the run shown (run.csv)")
                .clicked()
            {
                export::save_table(note, "run.csv", &Table::of_samples(session.run().samples()));
            }
            if ui
                .small_button("PNG of the plots")
                .on_hover_text("Save the time plots as a PNG image (time-plots.png)")
                .clicked()
            {
                export::request_png(ui.ctx(), area, "time-plots.png".to_owned(), note.clone());
            }
        });
        let mut prefs = *session.prefs();
        let follow = prefs.mode == ViewMode::Live && session.run().playing() && prefs.rolling;
        let window = session.window();
        show(
            ui,
            session.run(),
            cache,
            &mut View {
                show_xk: &mut prefs.show_xk,
                rolling: &mut prefs.rolling,
                follow,
                window,
            },
        );
        session.set_prefs(prefs);
    });
}

/// Draws the three plots, filling the available space.
pub fn show(ui: &mut Ui, run: &Run, cache: &mut Cache, view: &mut View<'_>) {
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(view.show_xk, "Show x_k")
            .on_hover_text("Overlay the backlash output x_k(t), the position the feedback sees");
        ui.checkbox(view.rolling, "Rolling window")
            .on_hover_text("While the live run plays, the plots follow its last stretch of time");
        ui.label(
            egui::RichText::new("Drag to pan, scroll to zoom, double-click to fit")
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
    let series = cache.series(run, lo, hi, buckets).clone();
    // The legend of x(t) goes under it (a run fills its plot's corners): leave it a line.
    let reserve = 12.0 + 18.0;
    let frame = Frame {
        height: ((ui.available_height() - reserve) / 3.0).max(80.0),
        width,
        link: Id::unique("hydroservo_time_axis"),
        window: view.follow.then_some((lo * T_SCALE, hi * T_SCALE)),
        t_end: run.settings().duration.max(now) * T_SCALE,
    };
    x_plot(ui, &frame, run, &series, *view.show_xk);
    let [_, _, v, a] = series;
    let green = Color32::from_rgb(60, 170, 90);
    one_series_plot(
        ui,
        &frame,
        "y(t)",
        AxisSpec::linear("y = dx/dt (mm/s)").or_short("y (mm/s)"),
        Line::new("y = dx/dt", PlotPoints::from(v))
            .color(green)
            .width(1.6),
        "mm/s",
    );
    let red = Color32::from_rgb(200, 70, 90);
    one_series_plot(
        ui,
        &frame,
        "z(t)",
        AxisSpec::linear("z = d²x/dt² (m/s²)").or_short("z (m/s²)"),
        Line::new("z = d²x/dt²", PlotPoints::from(a))
            .color(red)
            .width(1.6),
        "m/s²",
    );
}

/// What the three stacked plots share.
struct Frame {
    /// Height of each (points).
    height: f32,
    /// Their width (points).
    width: f32,
    /// The link of their time axes and cursors.
    link: Id,
    /// While the live run plays, the window of time (ms) they follow.
    window: Option<(f64, f64)>,
    /// The run's end (ms).
    t_end: f64,
}

impl Frame {
    /// A plot of the stack: its y axis, the shared time axis (linked across the three).
    fn plot<'a>(&self, ui: &Ui, name: &str, y: AxisSpec) -> Plot<'a> {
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

    /// Follows the live run's window of time, if it plays.
    fn follow(&self, pu: &mut egui_plot::PlotUi<'_>) {
        if let Some((lo, hi)) = self.window {
            pu.set_plot_bounds_x(lo..=hi);
            pu.set_auto_bounds([false, true]);
        }
    }
}

/// x(t) with x_k(t), the dead zone ±h and the current point; its legend in the corner
/// the data leave empty, or under it on a narrow screen.
fn x_plot(ui: &mut Ui, f: &Frame, run: &Run, series: &[Vec<[f64; 2]>; 4], show_xk: bool) {
    let [x, xk, ..] = series;
    let h = run.settings().h * X_SCALE;
    let accent = ui.visuals().hyperlink_color;
    let xk_color = Color32::from_rgb(230, 140, 40);
    let band = ui.visuals().selection.bg_fill.gamma_multiply(0.35);
    let band_edge = ui.visuals().selection.bg_fill.gamma_multiply(0.8);
    let current = run.current();
    let mut keys = vec![Key::new("x", accent, Mark::Line)];
    if show_xk {
        keys.push(Key::new("x_k", xk_color, Mark::Line));
    }
    if h > 0.0 {
        keys.push(Key::new("dead zone ±h", band_edge, Mark::Band));
    }
    let plot = f
        .plot(ui, "x(t)", AxisSpec::linear("x (µm)"))
        .label_formatter(hover_label("µm"));
    let (x, xk) = (x.clone(), xk.clone());
    let resp = plot.show(ui, |pu| {
        f.follow(pu);
        if h > 0.0 {
            // The rest positions: with x_k = 0 the loop is at rest anywhere in ±h.
            let (t0, t1) = (0.0, f.t_end);
            pu.add(
                Polygon::new("dead zone ±h", vec![[t0, -h], [t1, -h], [t1, h], [t0, h]])
                    .fill_color(band)
                    .stroke(egui::Stroke::new(1.0, band_edge)),
            );
        }
        if show_xk {
            pu.add(
                Line::new("x_k", PlotPoints::from(xk))
                    .color(xk_color)
                    .width(1.2),
            );
        }
        pu.add(Line::new("x", PlotPoints::from(x)).color(accent).width(1.8));
        if let Some(c) = current {
            pu.add(
                Points::new("", vec![[c.t * T_SCALE, c.x * X_SCALE]])
                    .radius(3.5)
                    .color(accent),
            );
        }
    });
    super::hook::note_rect(ui.ctx(), "x(t) plot", resp.response.rect);
    super::hook::note_plot(ui.ctx(), "x(t)", &resp.transform);
    legend::keys_row(ui, &keys);
}

/// y(t) or z(t): one series, named by the axis title (no legend).
fn one_series_plot(
    ui: &mut Ui,
    f: &Frame,
    name: &str,
    y: AxisSpec,
    line: Line<'_>,
    unit: &'static str,
) {
    f.plot(ui, name, y)
        .label_formatter(hover_label(unit))
        .show(ui, |pu| {
            f.follow(pu);
            pu.add(line);
        });
}

/// The hover readout: the series' name, the time (ms) and the value in `unit`.
fn hover_label(unit: &'static str) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> {
    move |hover| {
        let (name, p) = match hover {
            egui_plot::HoverPosition::NearDataPoint {
                plot_name,
                position,
                ..
            } => (*plot_name, *position),
            egui_plot::HoverPosition::Elsewhere { position } => ("", *position),
        };
        let head = if name.is_empty() {
            String::new()
        } else {
            format!("{name}\n")
        };
        Some(format!("{head}t = {:.4} ms\n{:.4} {unit}", p.x, p.y))
    }
}
