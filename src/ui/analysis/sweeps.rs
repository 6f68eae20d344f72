//! The sweeps: the second-order limit cycle (A/h, P/T) over K·T from the existence
//! threshold 3.0448, and the third-order critical values (x0_c/h, A*/h) over v, each
//! with the describing-function prediction and its error.

use egui::{Color32, Ui};

use super::{Chart, Marker, Series, csv_button, error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::table::Table;
use crate::sim::analysis;
use crate::sim::sweep::{KtRow, VRow};
use crate::ui::axis::{Axes, AxisSpec};
use crate::ui::export::Note;
use crate::ui::theme::SERIES;

/// The Sweeps view: the second-order limit cycle over K·T, then the third-order critical
/// values over v.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) {
    kt_sweep(ui, a, note);
    ui.separator();
    v_sweep(ui, a, s, note);
}

/// A/h and P/T over K·T (two plots, their K·T axes linked), exact and describing
/// function, and the DF error; all on log axes, the quantities spanning decades.
fn kt_sweep(ui: &mut Ui, a: &mut Analysis, note: &Note) {
    let kt_job = a.kt_job();
    progress(ui, "K·T sweep", kt_job);
    let kt_rows = kt_job.results();
    ui.heading("Second order: limit cycle versus K·T (exact and describing function)");
    let threshold = analysis::limit_cycle_threshold();
    let pick = |f: fn(&KtRow) -> Option<f64>| -> Vec<[f64; 2]> {
        kt_rows
            .iter()
            .filter_map(|(kt, r)| r.as_ref().ok().and_then(f).map(|y| [*kt, y]))
            .collect()
    };
    let err: Vec<[f64; 2]> = kt_rows
        .iter()
        .filter_map(|(kt, r)| {
            let r = r.as_ref().ok()?;
            let (e, d) = (r.amplitude_ratio?, r.df_amplitude_ratio?);
            Some([*kt, 100.0 * (d - e) / e])
        })
        .collect();
    let link = egui::Id::unique("kt sweep x");
    let kt_axis = || AxisSpec::log("K·T");
    let threshold_marker = || Marker {
        name: format!("existence threshold K·T = {threshold:.4}"),
        x: threshold,
        color: Color32::RED,
        dashed: false,
    };
    Chart::new(
        "kt sweep A",
        Axes::new(kt_axis(), AxisSpec::log("A/h")),
        220.0,
    )
    .with(Series::line(
        "A/h exact",
        pick(|r| r.amplitude_ratio),
        SERIES[0],
    ))
    .with(Series::dashed(
        "A/h describing function",
        pick(|r| r.df_amplitude_ratio),
        SERIES[2],
    ))
    .marker(threshold_marker())
    .linked(link)
    .show(ui);
    Chart::new(
        "kt sweep P",
        Axes::new(kt_axis(), AxisSpec::log("P/T")),
        200.0,
    )
    .with(Series::line(
        "P/T exact",
        pick(|r| r.period_ratio),
        SERIES[1],
    ))
    .with(Series::dashed(
        "P/T describing function",
        pick(|r| r.df_period_ratio),
        SERIES[3],
    ))
    .marker(threshold_marker())
    .linked(link)
    .show(ui);
    Chart::new(
        "kt sweep error",
        Axes::new(
            kt_axis(),
            AxisSpec::log("DF error of A/h (%)").or_short("DF error (%)"),
        ),
        170.0,
    )
    .with(Series::line("DF error of A/h (%)", err, SERIES[2]))
    .linked(link)
    .show(ui);
    csv_button(ui, note, "CSV: K·T sweep", "kt-sweep.csv", || {
        Table::of_kt_sweep(kt_rows)
    });
}

/// x0_c/h and A*/h over v (log axis: they diverge at v*), exact and describing function,
/// and the DF error.
fn v_sweep(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) {
    ui.heading("Third order: critical x0/h and A*/h versus v (diverging as v approaches v*)");
    let v_job = match a.v_job(s) {
        Ok(job) => job,
        Err(e) => {
            error_label(ui, e);
            return;
        }
    };
    progress(ui, "v sweep", v_job);
    let v_rows = v_job.results();
    let vpick = |f: fn(&VRow) -> Option<f64>| -> Vec<[f64; 2]> {
        v_rows
            .iter()
            .filter_map(|(v, r)| r.as_ref().ok().and_then(f).map(|y| [v * 100.0, y]))
            .collect()
    };
    let verr: Vec<[f64; 2]> = v_rows
        .iter()
        .filter_map(|(v, r)| {
            let r = r.as_ref().ok()?;
            let (e, d) = (r.amplitude_ratio?, r.df_amplitude_ratio?);
            Some([v * 100.0, 100.0 * (d - e) / e])
        })
        .collect();
    let v_star = s.physical.hurwitz_boundary().ok().flatten();
    let link = egui::Id::unique("v sweep x");
    let mut ratios = Chart::new(
        "v sweep",
        Axes::new(AxisSpec::linear("v (%)"), AxisSpec::log("x0_c/h, A*/h")),
        240.0,
    )
    .with(Series::line(
        "x0_c/h exact",
        vpick(|r| r.x0_critical_ratio),
        SERIES[0],
    ))
    .with(Series::line(
        "A*/h exact",
        vpick(|r| r.amplitude_ratio),
        SERIES[1],
    ))
    .with(Series::dashed(
        "A*/h describing function",
        vpick(|r| r.df_amplitude_ratio),
        SERIES[3],
    ))
    .linked(link);
    if let Some(v) = v_star {
        ratios = ratios.marker(Marker {
            name: format!("v* = {:.4} %", v * 100.0),
            x: v * 100.0,
            color: Color32::RED,
            dashed: false,
        });
    }
    ratios.show(ui);
    Chart::new(
        "v sweep error",
        Axes::new(
            AxisSpec::linear("v (%)"),
            AxisSpec::linear("DF error of A*/h (%)").or_short("DF error (%)"),
        ),
        170.0,
    )
    .with(Series::line("DF error of A*/h (%)", verr, SERIES[2]))
    .linked(link)
    .show(ui);
    csv_button(ui, note, "CSV: v sweep", "v-sweep.csv", || {
        Table::of_v_sweep(v_rows)
    });
}
