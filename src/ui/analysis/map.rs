//! The stability map: the (h, x0) plane of the third-order loop split by the critical
//! line x0 = (x0_c/h)·h at the settings' v, with the lines of other v, and x0_c/h over v
//! with the Hurwitz boundary v*. A click on the plane runs that scenario.

use egui::{Color32, Ui};
use egui_plot::{FilledArea, Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::{Action, csv_button, error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::studies::spec;
use crate::session::table::Table;
use crate::sim::sweep::VRow;
use crate::sim::{Order, SimError};
use crate::ui::export::Note;
use crate::ui::theme::SERIES;

/// The largest h of the plane (µm).
const H_MAX: f64 = 50.0;

/// Draws the map; a click on the plane asks to load that scenario.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) -> Option<Action> {
    // The line of the settings' v is drawn bold with its unstable region.
    let here = a.row_at(s).clone();
    let job = match a.v_job(s) {
        Ok(job) => job,
        Err(e) => {
            error_label(ui, e);
            return None;
        }
    };
    progress(ui, "v sweep", job);
    let rows = job.results();
    ui.label(
        "Third order: below its line a run from x0 dies inside the play (stable); above it the \
         oscillation grows (unstable). The critical x0 is proportional to h (Fig. 13, Table 5). \
         Below v* every run decays. Click a point to run that scenario.",
    );
    let chosen = match &here {
        Ok(r) => Some((s.v, r.x0_critical_ratio)),
        Err(e) => {
            error_label(ui, e);
            None
        }
    };
    if let Some((v, None)) = chosen {
        ui.label(format!(
            "At v = {:.3} % (below v*) every run decays: the whole plane is stable.",
            v * 100.0
        ));
    }
    let clicked = plane_plot(ui, rows, chosen);
    let action = match (clicked, chosen) {
        (Some(p), Some((v, _))) => Settings {
            order: Order::Third,
            v,
            h: p.x * 1e-6,
            x0: p.y * 1e-6,
            manual_plant: false,
            ..*s
        }
        .validated()
        .ok()
        .map(Action::Load),
        _ => None,
    };
    ui.heading("Critical x0/h versus v, with the Hurwitz boundary v*");
    ratio_plot(ui, rows, s);
    csv_button(ui, note, "CSV: stability map", "stability-map.csv", || {
        Table::of_map(rows, &spec::MAP_H)
    });
    action
}

/// The (h, x0) plane: the bold critical line of `chosen` = (v, x0_c/h) with its unstable
/// region, and dashed lines for some of the other v. Returns the point clicked (µm), if
/// one was.
fn plane_plot(
    ui: &mut Ui,
    rows: &[(f64, Result<VRow, SimError>)],
    chosen: Option<(f64, Option<f64>)>,
) -> Option<egui_plot::PlotPoint> {
    let shown: Vec<&(f64, Result<VRow, SimError>)> = rows.iter().step_by(7).collect();
    let resp = Plot::new("stability map")
        .height(420.0)
        .x_axis_label("h (µm)")
        .y_axis_label("x0 (µm)")
        .legend(Legend::default())
        .include_x(0.0)
        .include_x(H_MAX)
        .include_y(0.0)
        .show(ui, |pu| {
            if let Some((v, Some(k))) = chosen {
                let xs = [0.0, H_MAX];
                let steepest = shown
                    .iter()
                    .filter_map(|(_, r)| r.as_ref().ok()?.x0_critical_ratio)
                    .fold(k, f64::max);
                let top = (steepest * H_MAX).max(1.0);
                pu.add(
                    FilledArea::new(
                        format!("unstable at v = {:.2} %", v * 100.0),
                        &xs,
                        &[0.0, k * H_MAX],
                        &[top, top],
                    )
                    .fill_color(Color32::from_rgba_unmultiplied(0xd9, 0x4f, 0x4f, 40)),
                );
                pu.add(
                    Line::new(
                        format!("critical x0 at v = {:.2} %", v * 100.0),
                        PlotPoints::from(vec![[0.0, 0.0], [H_MAX, k * H_MAX]]),
                    )
                    .width(3.0)
                    .color(Color32::from_rgb(0xd9, 0x4f, 0x4f)),
                );
            }
            for (i, (v, r)) in shown.iter().enumerate() {
                if let Ok(r) = r
                    && let Some(k) = r.x0_critical_ratio
                {
                    pu.add(
                        Line::new(
                            format!("v = {:.2} %", v * 100.0),
                            PlotPoints::from(vec![[0.0, 0.0], [H_MAX, k * H_MAX]]),
                        )
                        .color(SERIES[i % SERIES.len()])
                        .style(LineStyle::Dashed { length: 6.0 }),
                    );
                }
            }
            pu.pointer_coordinate()
        });
    resp.inner
        .filter(|p| resp.response.clicked() && p.x > 0.0 && p.y >= 0.0)
}

/// x0_c/h over v, with v* and the settings' v marked.
fn ratio_plot(ui: &mut Ui, rows: &[(f64, Result<VRow, SimError>)], s: &Settings) {
    let v_star = s.physical.hurwitz_boundary().ok().flatten();
    let ratio: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|(v, r)| r.as_ref().ok()?.x0_critical_ratio.map(|k| [v * 100.0, k]))
        .collect();
    Plot::new("map v axis")
        .height(220.0)
        .x_axis_label("v (%)")
        .y_axis_label("x0_c/h")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new("x0_c/h", PlotPoints::from(ratio))
                    .width(2.0)
                    .color(SERIES[0]),
            );
            if let Some(v) = v_star {
                pu.add(
                    VLine::new(format!("v* = {:.4} %", v * 100.0), v * 100.0).color(Color32::RED),
                );
            }
            pu.add(
                VLine::new("v of the settings", s.v * 100.0)
                    .color(SERIES[1])
                    .style(LineStyle::Dashed { length: 4.0 }),
            );
        });
}
