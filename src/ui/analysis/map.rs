//! The stability map: the (h, x0) plane of the third-order loop split by the critical
//! line x0 = (x0_c/h)·h at the settings' v, with the lines of other v, and x0_c/h over v
//! with the Hurwitz boundary v*. A click on the plane runs that scenario.

use egui::{Color32, Ui};
use egui_plot::{FilledArea, Line, LineStyle, Plot, PlotPoints};

use super::{Chart, Marker, Request, Series, csv_button, error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::studies::spec;
use crate::session::table::Table;
use crate::sim::sweep::VRow;
use crate::sim::{Order, SimError};
use crate::ui::axis::{Axes, AxisSpec};
use crate::ui::export::Note;
use crate::ui::legend::{self, Entry, Mark};
use crate::ui::theme::SERIES;

/// The largest h of the plane (µm).
const H_MAX: f64 = 50.0;

/// Draws the map; a click on the plane asks to load that scenario.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) -> Option<Request> {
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
         Below v* every run decays. The dashed lines are in the legend's order from top to \
         bottom: the more air, the lower the critical line. Click a point to run that scenario.",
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
        .map(Request::Load),
        _ => None,
    };
    ui.heading("Critical x0/h versus v, with the Hurwitz boundary v*");
    ratio_plot(ui, rows, s);
    csv_button(ui, note, "CSV: stability map", "stability-map.csv", || {
        Table::of_map(rows, &spec::MAP_H)
    });
    action
}

/// The map in words: the bold line of the chosen v, the region it bounds, and the dashed
/// lines' slopes in their order.
fn map_words(bold: Option<(f64, f64)>, shown: &[(f64, f64)]) -> String {
    let mut words = String::new();
    if let Some((v, k)) = bold {
        words = format!(
            "At v = {:.2} % the critical x0 is {k:.3}·h: a run from above the line (shaded) \
             grows, from below it dies out in the play. ",
            v * 100.0
        );
    }
    let others: Vec<String> = shown
        .iter()
        .map(|(v, k)| format!("v = {:.2} %: {k:.3}·h", v * 100.0))
        .collect();
    if !others.is_empty() {
        words = format!(
            "{words}The dashed lines, top to bottom: {}.",
            others.join("; ")
        );
    }
    words
}

/// The unstable region above the critical line x0 = k·h over h ∈ [0, `h_max`], up to
/// `top`: the FilledArea's xs, lower and upper bounds (µm).
pub fn unstable_region(k: f64, h_max: f64, top: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
    ([0.0, h_max], [0.0, k * h_max], [top, top])
}

/// The (h, x0) plane: the bold critical line of `chosen` = (v, x0_c/h) with its unstable
/// region, and dashed lines for some of the other v. Returns the point clicked (µm), if
/// one was.
fn plane_plot(
    ui: &mut Ui,
    rows: &[(f64, Result<VRow, SimError>)],
    chosen: Option<(f64, Option<f64>)>,
) -> Option<egui_plot::PlotPoint> {
    let shown: Vec<(f64, f64)> = rows
        .iter()
        .step_by(7)
        .filter_map(|(v, r)| Some((*v, r.as_ref().ok()?.x0_critical_ratio?)))
        .collect();
    let bold = chosen.and_then(|(v, k)| Some((v, k?)));
    let steepest = shown
        .iter()
        .map(|(_, k)| *k)
        .chain(bold.map(|(_, k)| k))
        .fold(0.0, f64::max);
    let top = (steepest * H_MAX).max(1.0);
    // The lines as the legend's placement sees them: points along each.
    let line = |k: f64| -> Vec<[f64; 2]> {
        (0..=20)
            .map(|i| {
                let h = H_MAX * f64::from(i) / 20.0;
                [h, k * h]
            })
            .collect()
    };
    let mut lines: Vec<Vec<[f64; 2]>> = shown.iter().map(|(_, k)| line(*k)).collect();
    lines.extend(bold.map(|(_, k)| line(k)));
    let refs: Vec<&[[f64; 2]]> = lines.iter().map(Vec::as_slice).collect();
    let red = crate::ui::theme::MAP_LINE;
    let shade = Color32::from_rgba_unmultiplied(0xd9, 0x4f, 0x4f, 40);
    let mut keys = Vec::new();
    let width = ui.available_width();
    let height = 420.0;
    let mut plot = Plot::new("stability map")
        .height(height)
        .include_x(0.0)
        .include_x(H_MAX)
        .include_y(0.0);
    let under = legend::under(width, &refs);
    if let Some(l) = legend::placed(width, &refs) {
        plot = plot.legend(l);
    }
    let plot = Axes::linear("h (µm)", "x0 (µm)").apply(ui, plot, egui::vec2(width, height));
    let resp = plot.show(ui, |pu| {
        if let Some((v, k)) = bold {
            let (xs, lo, hi) = unstable_region(k, H_MAX, top);
            let name = format!("unstable at v = {:.2} %", v * 100.0);
            keys.push(Entry::new(name.clone(), shade, Mark::Band));
            pu.add(FilledArea::new(name, &xs, &lo, &hi).fill_color(shade));
            let name = format!("critical x0 at v = {:.2} %", v * 100.0);
            keys.push(Entry::new(name.clone(), red, Mark::Line));
            pu.add(
                Line::new(name, PlotPoints::from(vec![[0.0, 0.0], [H_MAX, k * H_MAX]]))
                    .width(3.0)
                    .color(red),
            );
        }
        for (i, (v, k)) in shown.iter().enumerate() {
            let name = format!("v = {:.2} %", v * 100.0);
            let color = SERIES[i % SERIES.len()];
            keys.push(Entry::new(name.clone(), color, Mark::Dashed));
            pu.add(
                Line::new(name, PlotPoints::from(vec![[0.0, 0.0], [H_MAX, k * H_MAX]]))
                    .color(color)
                    .style(LineStyle::Dashed { length: 6.0 }),
            );
        }
        pu.pointer_coordinate()
    });
    crate::ui::hook::note_shown_plot(ui.ctx(), "Stability map", &resp, "Critical x0 against h");
    crate::ui::a11y::describe(&resp.response, &map_words(bold, &shown));
    if under {
        legend::keys_row(ui, &keys);
    }
    resp.inner
        .filter(|p| resp.response.clicked() && p.x > 0.0 && p.y >= 0.0)
}

/// x0_c/h over v (log: it diverges at v*), with v* and the settings' v marked.
fn ratio_plot(ui: &mut Ui, rows: &[(f64, Result<VRow, SimError>)], s: &Settings) {
    let v_star = s.physical.hurwitz_boundary().ok().flatten();
    let ratio: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|(v, r)| r.as_ref().ok()?.x0_critical_ratio.map(|k| [v * 100.0, k]))
        .collect();
    let mut fig = Chart::new(
        "map v axis",
        Axes::new(AxisSpec::linear("v (%)"), AxisSpec::log("x0_c/h")),
        220.0,
    )
    .with(Series::line("x0_c/h", ratio, SERIES[0]));
    if let Some(v) = v_star {
        fig = fig.marker(Marker {
            name: format!("v* = {:.4} %", v * 100.0),
            x: v * 100.0,
            color: Color32::RED,
            dashed: false,
        });
    }
    fig.marker(Marker {
        name: "v of the settings".into(),
        x: s.v * 100.0,
        color: SERIES[1],
        dashed: true,
    })
    .show(ui);
}
