//! The stacked time plots x(t), y(t) = ẋ, z(t) = ẍ (the paper's notation) with linked time
//! axes.

use egui::{Color32, Id, Ui};
use egui_plot::{Legend, Line, Plot, PlotPoints, Points, Polygon};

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
    let width_px = ui.available_width().max(100.0);
    let buckets = (width_px as usize).clamp(100, 4000);
    let h = run.settings().h * X_SCALE;
    let show_xk = *view.show_xk;
    let [x, xk, v, a] = cache.series(run, lo, hi, buckets).clone();
    let current = run.current();
    let link = Id::unique("hydroservo_time_axis");
    let height = ((ui.available_height() - 12.0) / 3.0).max(80.0);
    let accent = ui.visuals().hyperlink_color;
    let xk_color = Color32::from_rgb(230, 140, 40);
    let band = ui.visuals().selection.bg_fill.gamma_multiply(0.35);
    let band_edge = ui.visuals().selection.bg_fill.gamma_multiply(0.8);
    let t_end = run.settings().duration.max(now);

    let plot = |name: &str, y_label: &str| time_plot(name, y_label, height, link);
    let follow = view.follow;
    let set_window = move |pu: &mut egui_plot::PlotUi<'_>| {
        if follow {
            pu.set_plot_bounds_x(lo * T_SCALE..=hi * T_SCALE);
            pu.set_auto_bounds([false, true]);
        }
    };
    plot("x(t)", "x (µm)")
        .label_formatter(hover_label("µm"))
        .show(ui, |pu| {
            set_window(pu);
            if h > 0.0 {
                // The rest positions: with x_k = 0 the loop is at rest anywhere in ±h.
                let (t0, t1) = (0.0, t_end * T_SCALE);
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
    plot("y(t)", "y = dx/dt (mm/s)")
        .label_formatter(hover_label("mm/s"))
        .show(ui, |pu| {
            set_window(pu);
            pu.add(
                Line::new("y = dx/dt", PlotPoints::from(v))
                    .color(Color32::from_rgb(60, 170, 90))
                    .width(1.6),
            );
        });
    plot("z(t)", "z = d²x/dt² (m/s²)")
        .label_formatter(hover_label("m/s²"))
        .show(ui, |pu| {
            set_window(pu);
            pu.add(
                Line::new("z = d²x/dt²", PlotPoints::from(a))
                    .color(Color32::from_rgb(200, 70, 90))
                    .width(1.6),
            );
        });
}

/// One of the stacked plots: its y title, the shared time axis (linked across the three)
/// and a legend.
fn time_plot<'a>(name: &str, y_label: &str, height: f32, link: Id) -> Plot<'a> {
    Plot::new(name.to_owned())
        .height(height)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .x_axis_label("t (ms)")
        // Y tick labels down to 12 px apart: egui_plot's grid steps jump by 10×, and its
        // default 20 px hides every label but 0 on some ranges (|x| ≈ 5 mm).
        .custom_y_axes(vec![
            egui_plot::AxisHints::new_y()
                .label(y_label.to_owned())
                .min_thickness(64.0)
                .label_spacing(12.0..=24.0),
        ])
        .legend(Legend::default())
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
