//! The sweeps: the second-order limit cycle (A/h, P/T) over K·T from the existence
//! threshold 3.0448, and the third-order critical values (x0_c/h, A*/h) over v, each
//! with the describing-function prediction and its error.

use egui::{Color32, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::{csv_button, error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::table::Table;
use crate::sim::analysis;
use crate::sim::sweep::{KtRow, VRow};
use crate::ui::export::Note;
use crate::ui::theme::SERIES;

/// The Sweeps view: the second-order limit cycle over K·T, then the third-order critical
/// values over v.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) {
    kt_sweep(ui, a, note);
    ui.separator();
    v_sweep(ui, a, s, note);
}

/// A/h and P/T over K·T, exact and describing function, and the DF error.
fn kt_sweep(ui: &mut Ui, a: &mut Analysis, note: &Note) {
    let kt_job = a.kt_job();
    progress(ui, "K·T sweep", kt_job);
    let kt_rows = kt_job.results();
    ui.heading("Second order: limit cycle versus K·T (exact and describing function)");
    let threshold = analysis::limit_cycle_threshold();
    let pick = |f: fn(&KtRow) -> Option<f64>| -> Vec<[f64; 2]> {
        kt_rows
            .iter()
            .filter_map(|(kt, r)| r.as_ref().ok().and_then(f).map(|y| [kt.log10(), y]))
            .collect()
    };
    let err: Vec<[f64; 2]> = kt_rows
        .iter()
        .filter_map(|(kt, r)| {
            let r = r.as_ref().ok()?;
            let (e, d) = (r.amplitude_ratio?, r.df_amplitude_ratio?);
            Some([kt.log10(), 100.0 * (d - e) / e])
        })
        .collect();
    Plot::new("kt sweep")
        .height(240.0)
        .x_axis_label("log10(K·T)")
        .y_axis_label("A/h, P/T")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new("A/h exact", PlotPoints::from(pick(|r| r.amplitude_ratio)))
                    .width(2.0)
                    .color(SERIES[0]),
            );
            pu.add(
                Line::new(
                    "A/h describing function",
                    PlotPoints::from(pick(|r| r.df_amplitude_ratio)),
                )
                .color(SERIES[2])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            pu.add(
                Line::new("P/T exact", PlotPoints::from(pick(|r| r.period_ratio)))
                    .width(2.0)
                    .color(SERIES[1]),
            );
            pu.add(
                Line::new(
                    "P/T describing function",
                    PlotPoints::from(pick(|r| r.df_period_ratio)),
                )
                .color(SERIES[3])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            pu.add(
                VLine::new(
                    format!("existence threshold K·T = {threshold:.4}"),
                    threshold.log10(),
                )
                .color(Color32::RED),
            );
        });
    Plot::new("kt sweep error")
        .height(140.0)
        .x_axis_label("log10(K·T)")
        .y_axis_label("DF error of A/h (%)")
        .show(ui, |pu| {
            pu.add(Line::new("DF error (%)", PlotPoints::from(err)).color(SERIES[2]));
        });
    csv_button(ui, note, "CSV: K·T sweep", "kt-sweep.csv", || {
        Table::of_kt_sweep(kt_rows)
    });
}

/// x0_c/h and A*/h over v, exact and describing function, and the DF error.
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
    Plot::new("v sweep")
        .height(240.0)
        .x_axis_label("v (%)")
        .y_axis_label("x0_c/h, A*/h")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new(
                    "x0_c/h exact",
                    PlotPoints::from(vpick(|r| r.x0_critical_ratio)),
                )
                .width(2.0)
                .color(SERIES[0]),
            );
            pu.add(
                Line::new("A*/h exact", PlotPoints::from(vpick(|r| r.amplitude_ratio)))
                    .width(2.0)
                    .color(SERIES[1]),
            );
            pu.add(
                Line::new(
                    "A*/h describing function",
                    PlotPoints::from(vpick(|r| r.df_amplitude_ratio)),
                )
                .color(SERIES[3])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            if let Some(v) = v_star {
                pu.add(
                    VLine::new(format!("v* = {:.4} %", v * 100.0), v * 100.0).color(Color32::RED),
                );
            }
        });
    Plot::new("v sweep error")
        .height(140.0)
        .x_axis_label("v (%)")
        .y_axis_label("DF error of A*/h (%)")
        .show(ui, |pu| {
            pu.add(Line::new("DF error (%)", PlotPoints::from(verr)).color(SERIES[2]));
        });
    csv_button(ui, note, "CSV: v sweep", "v-sweep.csv", || {
        Table::of_v_sweep(v_rows)
    });
}
