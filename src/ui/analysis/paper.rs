//! The Paper tab: every table of the paper beside the model (printed value, computed
//! value, relative error, a note where the paper is misprinted) and its figures with the
//! printed points over the computed curves.

use egui::{RichText, Ui};

use super::{Chart, Series, csv_button, error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::studies::PaperPart;
use crate::session::table::Table;
use crate::sim::paper::{self, PaperValues, Reproduction};
use crate::sim::sweep::HRow;
use crate::sim::{Plant, Sample};
use crate::ui::axis::Axes;
use crate::ui::export::Note;
use crate::ui::theme::SERIES;

/// The Paper tab: Tables 1, 3–6 and Figs. 4–6, 10, 12 and 13 from the model beside the
/// printed values.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) {
    ui.horizontal(|ui| {
        ui.label("Third order at v = 2 %:");
        ui.radio_value(
            &mut a.values,
            PaperValues::Runs,
            "values the paper's runs used",
        )
        .on_hover_text(PaperValues::Runs.describe());
        ui.radio_value(&mut a.values, PaperValues::Table1, "Table 1 values")
            .on_hover_text(PaperValues::Table1.describe());
    });
    ui.label(
        RichText::new(
            "Every computed number below comes from the model and the physical data of the \
             controls panel; the printed values are the paper's, misprints included.",
        )
        .small(),
    );
    let job = a.paper_job(s);
    progress(ui, "Paper tab", job);
    for part in job.results() {
        match part {
            Err(e) => error_label(ui, e),
            Ok(PaperPart::Tables(ts)) => {
                for t in ts {
                    reproduction(ui, t, note);
                }
            }
            Ok(PaperPart::Curves(c)) => figs_4_6(ui, c, note),
            Ok(PaperPart::Fig10(rows)) => fig10(ui, rows),
            Ok(PaperPart::Fig12(rows)) => fig12(ui, rows),
            Ok(PaperPart::Fig13(runs)) => fig13(ui, runs, note),
        }
    }
}

/// A printed value as the paper has it (to 6 significant decimals, trailing zeros off).
fn printed(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_owned()
}

/// The paper's ẋ and ẍ in the names the app uses (egui's bundled fonts lack the dotted
/// letters).
fn plain(text: &str) -> String {
    text.replace("ẋ", "y = dx/dt")
        .replace("ẍ", "z = d²x/dt²")
        .replace("≤", "<=")
}

fn reproduction(ui: &mut Ui, t: &Reproduction, note: &Note) {
    egui::CollapsingHeader::new(RichText::new(plain(&t.title)).strong())
        .id_salt(t.id)
        .default_open(t.id != "table4")
        .show(ui, |ui| {
            // Wide tables scroll sideways on a narrow screen; the page scrolls down.
            egui::ScrollArea::horizontal()
                .id_salt((t.id, "scroll"))
                .show(ui, |ui| {
                    egui::Grid::new(t.id).striped(true).show(ui, |ui| {
                        ui.label(RichText::new(t.key_label).strong());
                        // Table 4: when the paper's program printed the row.
                        let has_instants = t.rows.iter().any(|r| r.printed_at.is_some());
                        if has_instants {
                            ui.label(RichText::new("printed at (ms)").strong());
                        }
                        for l in &t.value_labels {
                            ui.label(RichText::new(format!("{} paper", plain(l))).strong());
                            ui.label(RichText::new("computed").strong());
                            ui.label(RichText::new("rel. error").strong());
                        }
                        ui.label(RichText::new("note").strong());
                        ui.end_row();
                        for r in &t.rows {
                            ui.label(format!("{}", r.key));
                            if has_instants {
                                ui.label(
                                    r.printed_at.map_or("—".to_owned(), |t| format!("{t:.3}")),
                                );
                            }
                            for c in &r.values {
                                ui.label(printed(c.paper));
                                ui.label(c.computed.map_or("—".to_owned(), |v| format!("{v:.6}")));
                                let err = c.rel_error();
                                let text = err.map_or("—".to_owned(), |e| format!("{e:.2e}"));
                                let color = match err {
                                    Some(e) if e > 1e-2 && r.note.is_none() => {
                                        ui.visuals().warn_fg_color
                                    }
                                    _ => ui.visuals().text_color(),
                                };
                                ui.label(RichText::new(text).color(color));
                            }
                            ui.label(RichText::new(plain(r.note.as_deref().unwrap_or(""))).small());
                            ui.end_row();
                        }
                    });
                });
            for n in &t.notes {
                ui.label(RichText::new(plain(n)).small());
            }
            ui.label(format!(
                "Largest relative error over the rows without a note: {:.2e}",
                t.max_rel_error()
            ));
            csv_button(ui, note, "CSV", &format!("{}.csv", t.id), || {
                Table::of_reproduction(t)
            });
        });
}

fn figs_4_6(ui: &mut Ui, c: &[(f64, Plant)], note: &Note) {
    ui.heading("Figs. 4–6: T2, 2ζ and K versus the air volume ratio v");
    let avail = ui.available_width();
    // Three side by side, or one a row on a narrow screen.
    let w = if avail < 720.0 {
        avail
    } else {
        avail / 3.0 - 8.0
    };
    ui.horizontal_wrapped(|ui| {
        for (k, name, unit) in [
            (0usize, "T2", "T2 (ms)"),
            (1, "2ζ", "2ζ"),
            (2, "K", "K (1/s)"),
        ] {
            let value = |p: &Plant| match k {
                0 => p.time_constant * 1e3,
                1 => p.two_zeta(),
                _ => p.gain,
            };
            let line: Vec<[f64; 2]> = c.iter().map(|(v, p)| [v * 100.0, value(p)]).collect();
            let printed: Vec<[f64; 2]> = paper::TABLE1
                .iter()
                .map(|r| [r[0], if k == 0 { r[1] * 0.1 } else { r[k + 1] }])
                .collect();
            ui.vertical(|ui| {
                ui.set_width(w);
                Chart::new(format!("fig4-6 {k}"), Axes::linear("v (%)", unit), 200.0)
                    .with(Series::line(format!("{name} (formulas)"), line, SERIES[0]))
                    .with(Series::dots("Table 1", printed, SERIES[2]))
                    .show(ui);
            });
        }
    });
    csv_button(ui, note, "CSV: Figs. 4–6", "figs4-6.csv", || Table {
        headers: vec![
            "v (%)".into(),
            "T2 (s)".into(),
            "2zeta".into(),
            "K (1/s)".into(),
        ],
        rows: c
            .iter()
            .map(|(v, p)| {
                vec![
                    Some(v * 100.0),
                    Some(p.time_constant),
                    Some(p.two_zeta()),
                    Some(p.gain),
                ]
            })
            .collect(),
    });
}

/// Fig. 10: the second-order limit-cycle amplitude over h, with Table 3 (×10).
fn fig10(ui: &mut Ui, rows: &[HRow]) {
    ui.heading("Fig. 10: limit-cycle amplitude versus h (second order)");
    let line: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|r| r.amplitude.map(|a| [r.h * 1e6, a * 1e6]))
        .collect();
    let printed: Vec<[f64; 2]> = paper::table3_as_meant().to_vec();
    Chart::new("fig10", Axes::linear("h (µm)", "A (µm)"), 260.0)
        .with(Series::line("computed", line, SERIES[0]))
        .with(Series::dots("Table 3 (×10)", printed, SERIES[2]))
        .show(ui);
}

/// Figs. 12a/b: the critical x0 and A* over h, with Tables 5 and 6 (both in µm: one
/// axis).
fn fig12(ui: &mut Ui, rows: &[HRow]) {
    ui.heading("Figs. 12a/b: critical x0 and critical amplitude A* versus h (v = 2 %)");
    let x0: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|r| r.x0_critical.map(|v| [r.h * 1e6, v * 1e6]))
        .collect();
    let amp: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|r| r.amplitude.map(|v| [r.h * 1e6, v * 1e6]))
        .collect();
    Chart::new("fig12", Axes::linear("h (µm)", "x0_c, A* (µm)"), 260.0)
        .with(Series::line("x0_c computed", x0, SERIES[0]))
        .with(Series::dots("Table 5", paper::TABLE5.to_vec(), SERIES[2]))
        .with(Series::line("A* computed", amp, SERIES[1]))
        .with(Series::dots("Table 6", paper::TABLE6.to_vec(), SERIES[3]))
        .show(ui);
}

/// Figs. 11/13: the three responses, with Table 4's points.
fn fig13(ui: &mut Ui, runs: &[(f64, Vec<Sample>)], note: &Note) {
    ui.heading("Figs. 11/13: stable, limit and unstable responses (h = 20 µm, v = 2 %)");
    let t4: Vec<[f64; 2]> = paper::TABLE4.iter().map(|r| [r[0], r[1]]).collect();
    let mut fig = Chart::new("fig13", Axes::linear("t (ms)", "x (µm)"), 260.0);
    for (i, (x0, samples)) in runs.iter().enumerate() {
        let pts: Vec<[f64; 2]> = samples.iter().map(|s| [s.t * 1e3, s.x * 1e6]).collect();
        fig = fig.with(Series::line(
            format!("x0 = {} µm", x0 * 1e6),
            pts,
            SERIES[[2, 1, 3][i % 3]],
        ));
    }
    fig.with(Series::dots("Table 4 (x0 = 110.11 µm)", t4, SERIES[4]))
        .show(ui);
    if let Some((_, samples)) = runs.get(1) {
        csv_button(ui, note, "CSV: Fig. 13b run", "fig13b.csv", || {
            Table::of_samples(samples)
        });
    }
}
