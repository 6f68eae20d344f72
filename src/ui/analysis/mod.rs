//! The Analysis tab: the paper's tables and figures computed from the model ([`paper`]),
//! the stability map ([`map`]), the sweeps with the describing-function prediction
//! ([`sweeps`]) and the Nyquist picture ([`describing`]). The computations are the
//! session's ([`crate::session::analysis`]), advanced a few milliseconds per frame; each
//! view here only draws what is done so far, and forwards a cancel, a click and the CSV
//! exports.
//!
//! A new view is a variant of [`AnalysisView`] (with its link value in
//! [`crate::session::link`]), a job in the session's `Analysis`, and a file here with its
//! `ui` function.

use egui::Ui;
use egui_plot::{Legend, Plot};

use super::export::{self, Note};
use crate::session::studies::Progressive;
use crate::session::table::Table;
use crate::session::{AnalysisView, Session, Settings};

pub mod describing;
pub mod map;
pub mod paper;
pub mod sweeps;

/// What the views ask the app to do.
pub enum Action {
    /// Load these settings into the simulation view.
    Load(Settings),
    /// Save the analysis area as a PNG of this name.
    Png(String),
}

/// Draws the Analysis tab: the view picker, then the view chosen; returns what the app
/// should do.
pub fn ui(ui: &mut Ui, session: &mut Session, note: &Note) -> Option<Action> {
    let mut png = None;
    let a = session.analysis();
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
        ] {
            ui.selectable_value(&mut a.view, v, label).on_hover_text(tip);
        }
        ui.separator();
        if ui
            .button("PNG")
            .on_hover_text("Save what this view shows as a PNG image")
            .clicked()
        {
            png = Some(Action::Png(format!("{}.png", file_stem(a.view))));
        }
    });
    ui.separator();
    let view = a.view;
    let settings = *session.settings();
    let mut action = None;
    egui::ScrollArea::both()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            let a = session.analysis();
            match view {
                AnalysisView::Paper => paper::ui(ui, a, &settings, note),
                AnalysisView::Map => action = map::ui(ui, a, &settings, note),
                AnalysisView::Sweeps => sweeps::ui(ui, a, &settings, note),
                AnalysisView::Describing => describing::ui(ui, a, &settings),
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
fn error_label(ui: &mut Ui, e: &impl std::fmt::Display) {
    ui.colored_label(ui.visuals().error_fg_color, e.to_string());
}

/// A plot of the analysis views with its axis titles and a legend.
fn small_plot(
    ui: &mut Ui,
    id: &str,
    x: &str,
    y: &str,
    add: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    Plot::new(id)
        .height(260.0)
        .x_axis_label(x)
        .y_axis_label(y)
        .legend(Legend::default())
        .show(ui, add);
}
