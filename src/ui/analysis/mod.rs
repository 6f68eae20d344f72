//! The Analysis tab: the paper's tables and figures computed from the model ([`paper`]),
//! the stability map ([`map`]), the sweeps with the describing-function prediction
//! ([`sweeps`]), the Nyquist picture ([`describing`]), the frequency response to a sine
//! command ([`bode`]) and the fit to a measured response ([`fit`]). The computations are the
//! session's ([`crate::session::analysis`]), advanced a few milliseconds per frame; each
//! view here only draws what is done so far, and forwards a cancel, a click and the CSV
//! exports.
//!
//! A new view is a variant of [`AnalysisView`] (with its link value in
//! [`crate::session::link`]), a job in the session's `Analysis`, and a file here with its
//! `ui` function.

use crate::ui::theme;
use egui::{Color32, Ui};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, Points, VLine};

use super::axis::{Axes, AxisSpec, Scale};
use super::export::{self, Note};
use super::legend::{self, Entry, Mark};
use crate::session::progressive::Progressive;
use crate::session::table::Table;
use crate::session::{AnalysisView, Session, Settings};

pub mod bode;
pub mod describing;
pub mod fit;
pub mod lab;
pub mod map;
pub mod mystery;
pub mod paper;
pub mod sweeps;

/// What the views ask the app to do.
pub enum Request {
    /// Load these settings into the simulation view.
    Load(Settings),
    /// Save the analysis area as a PNG of this name.
    Png(String),
}

/// Draws the Analysis tab: the view picker, then the view chosen; returns what the app
/// should do.
pub fn ui(ui: &mut Ui, session: &mut Session, note: &Note) -> Option<Request> {
    let mut png = None;
    let a = session.view_mut().analysis_mut();
    ui.horizontal_wrapped(|ui| {
        for (v, label, tip) in [
            (
                AnalysisView::Paper,
                "Paper",
                "Tables 1, 3–6 and Figs. 4–6, 10, 12, 13 computed from the model beside the printed values",
            ),
            (
                AnalysisView::Map,
                "Stability map",
                "The (h, x0) plane split by the critical line; click to run that scenario",
            ),
            (
                AnalysisView::Sweeps,
                "Sweeps",
                "Limit cycle versus K·T, critical values versus v, with the describing-function prediction",
            ),
            (
                AnalysisView::Describing,
                "Describing function",
                "Nyquist curve of the linear element with the −1/N(A) locus of the backlash",
            ),
            (
                AnalysisView::Bode,
                "Frequency response",
                "Gain and phase of the closed loop following a sine, at several amplitudes, simulated beside the describing function and the linear loop",
            ),
            (
                AnalysisView::Fit,
                "Fit to data",
                "Fit h, v (or K, T, ζ) and x0 to a measured response read from a CSV file",
            ),
        ] {
            ui.selectable_value(&mut a.view, v, label).on_hover_text(tip);
        }
        ui.separator();
        if ui
            .button("PNG")
            .on_hover_text("Save what this view shows as a PNG image")
            .clicked()
        {
            png = Some(Request::Png(format!("{}.png", file_stem(a.view))));
        }
    });
    ui.separator();
    let view = a.view;
    let settings = *session.bench().settings();
    let mut action = None;
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            let a = session.view_mut().analysis_mut();
            match view {
                AnalysisView::Paper => paper::ui(ui, a, &settings, note),
                AnalysisView::Map => action = map::ui(ui, a, &settings, note),
                AnalysisView::Sweeps => sweeps::ui(ui, a, &settings, note),
                AnalysisView::Describing => describing::ui(ui, a, &settings),
                AnalysisView::Bode => bode::ui(ui, a, &settings, note),
                AnalysisView::Fit => action = fit::ui(ui, a, &settings),
            }
        });
    action.or(png)
}

/// The file name (without extension) of a view's PNG.
fn file_stem(v: AnalysisView) -> &'static str {
    match v {
        AnalysisView::Paper => "paper",
        AnalysisView::Map => "stability-map",
        AnalysisView::Sweeps => "sweeps",
        AnalysisView::Describing => "describing-function",
        AnalysisView::Bode => "frequency-response",
        AnalysisView::Fit => "fit",
    }
}

/// A progress bar and a cancel button while a job runs, or what a cancel left.
fn progress<T>(ui: &mut Ui, what: &str, job: &mut Progressive<T>) {
    if job.finished() {
        if job.cancelled() {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "{what}: cancelled after {} of {}",
                    job.results().len(),
                    job.len()
                ));
            });
        }
        return;
    }
    ui.horizontal(|ui| {
        ui.add(
            egui::ProgressBar::new(job.progress())
                .desired_width(220.0)
                .text(format!("{what}: {} of {}", job.results().len(), job.len())),
        );
        if ui
            .button("Cancel")
            .on_hover_text("Stop this computation")
            .clicked()
        {
            job.cancel();
        }
    });
}

/// A button that saves `table()` as the CSV `file`; the outcome goes to the status bar.
fn csv_button(ui: &mut Ui, note: &Note, label: &str, file: &str, table: impl FnOnce() -> Table) {
    if ui
        .small_button(label)
        .on_hover_text(format!("Save as CSV ({file})"))
        .clicked()
    {
        export::save_table(note, file, &table());
    }
}

/// An error of a computation, in the error colour.
/// A striped table: a grid with a bold row of `headers` (one column each), then the rows
/// `body` adds (each ended with `end_row`).
fn table(ui: &mut Ui, id: &str, headers: &[&str], body: impl FnOnce(&mut Ui)) {
    egui::Grid::new(id)
        .num_columns(headers.len())
        .striped(true)
        .show(ui, |ui| {
            for h in headers {
                ui.strong(*h);
            }
            ui.end_row();
            body(ui);
        });
}

fn error_label(ui: &mut Ui, e: &impl std::fmt::Display) {
    ui.colored_label(ui.visuals().error_fg_color, e.to_string());
}

/// A series of a figure, in the values it shows (not log-transformed).
pub(super) struct Series {
    /// Its name in the legend.
    pub name: String,
    /// Its points.
    pub points: Vec<[f64; 2]>,
    /// Its colour.
    pub color: Color32,
    /// A line, a dashed line or points.
    pub mark: Mark,
}

impl Series {
    /// A solid line.
    pub fn line(name: impl Into<String>, points: Vec<[f64; 2]>, color: Color32) -> Self {
        Self {
            name: name.into(),
            points,
            color,
            mark: Mark::Line,
        }
    }

    /// A dashed line (the describing function's predictions).
    pub fn dashed(name: impl Into<String>, points: Vec<[f64; 2]>, color: Color32) -> Self {
        Self {
            mark: Mark::Dashed,
            ..Self::line(name, points, color)
        }
    }

    /// Points (the paper's printed values).
    pub fn dots(name: impl Into<String>, points: Vec<[f64; 2]>, color: Color32) -> Self {
        Self {
            mark: Mark::Dot,
            ..Self::line(name, points, color)
        }
    }
}

/// A vertical marker line at a value of x (v*, the existence threshold…).
pub(super) struct Marker {
    /// Its name in the legend.
    pub name: String,
    /// Where (the value shown on the x axis).
    pub x: f64,
    /// Its colour.
    pub color: Color32,
    /// Dashed or solid.
    pub dashed: bool,
}

/// A plot of the analysis views: its axes (linear or log), series and markers, the
/// legend in the corner the data leave empty (under the plot when narrow), the hover
/// readout in the values shown, and an x axis optionally linked with other figures'.
pub(super) struct Chart {
    /// The plot's id.
    pub id: String,
    /// Its axes.
    pub axes: Axes,
    /// Its height (points).
    pub height: f32,
    /// The series.
    pub series: Vec<Series>,
    /// The vertical markers.
    pub markers: Vec<Marker>,
    /// A group of figures whose x axes and cursors move together.
    pub link_x: Option<egui::Id>,
    /// Whether it draws its legend (a figure under another with the same series need not).
    pub legend: bool,
    /// Whether a drag pans it (off where a drag selects a span).
    pub pan: bool,
}

impl Chart {
    /// A figure of `height` points.
    pub fn new(id: impl Into<String>, axes: Axes, height: f32) -> Self {
        Self {
            id: id.into(),
            axes,
            height,
            series: Vec::new(),
            markers: Vec::new(),
            link_x: None,
            legend: true,
            pan: true,
        }
    }

    /// The figure without panning: a drag across it is the caller's (a span's selection).
    #[must_use]
    pub fn without_pan(mut self) -> Self {
        self.pan = false;
        self
    }

    /// The figure with this series added.
    #[must_use]
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// The figure with this marker added.
    #[must_use]
    pub fn marker(mut self, m: Marker) -> Self {
        self.markers.push(m);
        self
    }

    /// The figure with its x axis linked to the group `id`.
    #[must_use]
    pub fn linked(mut self, id: egui::Id) -> Self {
        self.link_x = Some(id);
        self
    }

    /// The figure without its legend: the one above it names the same series.
    #[must_use]
    pub fn without_legend(mut self) -> Self {
        self.legend = false;
        self
    }

    /// Draws the figure. Series and markers of the same name share one legend entry (and
    /// are hidden together).
    pub fn show(self, ui: &mut Ui) -> egui::Response {
        self.show_pointing(ui).0
    }

    /// The figure in words: its axes, each series by its extremes, each marker.
    fn words(&self, ax: &AxisSpec, ay: &AxisSpec) -> String {
        let words: Vec<String> = [format!("x is {}, y is {}.", ax.title, ay.title)]
            .into_iter()
            .chain(
                self.series
                    .iter()
                    .map(|s| crate::session::describe::series(&s.name, &s.points, ("", ""))),
            )
            .chain(
                self.markers
                    .iter()
                    .map(|m| format!("{} at x = {:.4}.", m.name, m.x)),
            )
            .collect();
        words.join(" ")
    }

    /// Draws the figure as [`Self::show`] does, and says where the pointer is on its x
    /// axis (in the value shown), when it is over the plot.
    pub fn show_pointing(self, ui: &mut Ui) -> (egui::Response, Option<f64>) {
        let width = ui.available_width();
        let (ax, ay) = (self.axes.x.clone(), self.axes.y.clone());
        // The figure in words for a screen reader: the axes, each series, each marker.
        let words = self.words(&ax, &ay);
        let plotted: Vec<Vec<[f64; 2]>> = self
            .series
            .iter()
            .map(|s| {
                s.points
                    .iter()
                    .filter_map(|p| Some([ax.plotted(p[0])?, ay.plotted(p[1])?]))
                    .collect()
            })
            .collect();
        let refs: Vec<&[[f64; 2]]> = plotted.iter().map(Vec::as_slice).collect();
        let mut plot = Plot::new(&self.id)
            .height(self.height)
            .label_formatter(hover_label(&ax, &ay));
        if let Some(link) = self.link_x {
            plot = plot
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false]);
        }
        let under = self.legend && legend::under(width, &refs);
        if let Some(l) = legend::placed(width, &refs).filter(|_| self.legend) {
            plot = plot.legend(l);
        }
        let mut axes = self.axes;
        if self.link_x.is_some() {
            // Linked figures line their x axes up: the same y axis width.
            axes.y_width = axes.y_width.max(56.0);
        }
        plot = axes.apply(ui, plot, egui::vec2(width, self.height));
        if !self.pan {
            plot = plot.allow_drag(false).allow_boxed_zoom(false);
        }
        let mut keys = Vec::new();
        let mut pointer = None;
        let response = plot
            .show(ui, |pu| {
                pointer = pu.pointer_coordinate().map(|p| p.x);
                let mut key = |entry: Entry| {
                    if !keys.iter().any(|k: &Entry| k.name == entry.name) {
                        keys.push(entry);
                    }
                };
                for (s, pts) in self.series.iter().zip(plotted) {
                    key(Entry::new(s.name.clone(), s.color, s.mark));
                    match s.mark {
                        Mark::Dot => pu.add(
                            Points::new(s.name.clone(), PlotPoints::from(pts))
                                .radius(3.5)
                                .color(s.color),
                        ),
                        Mark::Dashed => pu.add(
                            Line::new(s.name.clone(), PlotPoints::from(pts))
                                .color(s.color)
                                .style(LineStyle::Dashed { length: 6.0 }),
                        ),
                        Mark::Line | Mark::Band => pu.add(
                            Line::new(s.name.clone(), PlotPoints::from(pts))
                                .width(theme::line(pu.ctx(), 2.0))
                                .color(s.color),
                        ),
                    }
                }
                for m in &self.markers {
                    let Some(x) = ax.plotted(m.x) else {
                        continue;
                    };
                    let mark = if m.dashed { Mark::Dashed } else { Mark::Line };
                    key(Entry::new(m.name.clone(), m.color, mark));
                    let line = VLine::new(m.name.clone(), x).color(m.color);
                    pu.add(if m.dashed {
                        line.style(LineStyle::Dashed { length: 4.0 })
                    } else {
                        line
                    });
                }
            })
            .response;
        crate::ui::a11y::describe_image(
            &response,
            &format!("{} against {}", ay.title, ax.title),
            &words,
        );
        if under {
            legend::keys_row(ui, &keys);
        }
        let pointer = pointer.map(|x| match ax.scale {
            Scale::Linear => x,
            Scale::Log10 => 10f64.powf(x),
        });
        (response, pointer)
    }
}

/// The hover readout of a chart: the series' name, then x and y in the values shown (a
/// log axis's plotted exponent turned back into its value).
fn hover_label(
    ax: &AxisSpec,
    ay: &AxisSpec,
) -> impl Fn(&egui_plot::HoverPosition<'_>) -> Option<String> + 'static {
    let (tx, ty) = (ax.title.clone(), ay.title.clone());
    let (sx, sy) = (ax.scale, ay.scale);
    let real = |scale: Scale, v: f64| match scale {
        Scale::Linear => v,
        Scale::Log10 => 10f64.powf(v),
    };
    move |hover| {
        let (head, p) = super::axis::hover_head(hover);
        Some(format!(
            "{head}{tx} = {:.5}\n{ty} = {:.5}",
            real(sx, p.x),
            real(sy, p.y)
        ))
    }
}
