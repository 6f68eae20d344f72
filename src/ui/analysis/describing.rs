//! The describing-function view: the Nyquist curve of the settings' linear element with
//! the −1/N(A) locus of the backlash, their intersections (harmonic balance), and each
//! prediction against the exact cycle or orbit.

use egui::{RichText, Ui};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, Points};

use super::{error_label, progress};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::studies::{DfPart, DfPicture, ExactAmplitude};
use crate::sim::Order;
use crate::ui::axis::Axes;
use crate::ui::clip;
use crate::ui::legend::{self, Entry, Mark};
use crate::ui::theme::{self, SERIES};

/// The describing-function view of the settings' linear element.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings) {
    let plant = match s.plant() {
        Ok(p) => p,
        Err(e) => return error_label(ui, &e),
    };
    let job = match a.df_job(s) {
        Ok(job) => job,
        Err(e) => return error_label(ui, e),
    };
    progress(ui, "Describing function", job);
    let mut pic = None;
    let mut exact = None;
    for part in job.results() {
        match part {
            Ok(DfPart::Picture(p)) => pic = Some(p),
            Ok(DfPart::Exact(e)) => exact = *e,
            Err(e) => error_label(ui, e),
        }
    }
    let Some(pic) = pic else {
        return;
    };
    ui.label(format!(
        "The linear element of the settings (K·T = {:.4}{}), nondimensional: G(jω) with ω in \
         rad per T. Harmonic balance G(jω)·N(A) = −1: where the curve meets −1/N(A).",
        plant.kt(),
        if plant.order == Order::Third {
            format!(", 2ζ = {:.4}", plant.two_zeta())
        } else {
            String::new()
        }
    ));
    predictions_table(ui, pic, exact);
    nyquist_plot(ui, pic);
}

/// The Nyquist picture of the settings' linear element alone (the frequency-response
/// view shows it under its charts), once the describing-function job has made it.
pub(super) fn nyquist_of(ui: &mut Ui, a: &mut Analysis, s: &Settings) {
    let job = match a.df_job(s) {
        Ok(job) => job,
        Err(e) => return error_label(ui, e),
    };
    let picture = job.results().iter().find_map(|part| match part {
        Ok(DfPart::Picture(p)) => Some(p),
        _ => None,
    });
    match picture {
        Some(p) => nyquist_plot(ui, p),
        None => progress(ui, "Describing function", job),
    }
}

/// The predictions beside the exact amplitude.
fn predictions_table(ui: &mut Ui, pic: &DfPicture, exact: Option<ExactAmplitude>) {
    // The table scrolls sideways on a narrow screen.
    egui::ScrollArea::horizontal()
        .id_salt("df predictions scroll")
        .show(ui, |ui| {
            egui::Grid::new("df predictions")
                .striped(true)
                .show(ui, |ui| {
                    ui.label(RichText::new("prediction").strong());
                    ui.label(RichText::new("A/h").strong());
                    ui.label(RichText::new("ωT").strong());
                    ui.label(RichText::new("period (ms)").strong());
                    ui.label(RichText::new("Loeb").strong());
                    ui.label(RichText::new("vs exact").strong());
                    ui.end_row();
                    for (i, p) in pic.predictions.iter().enumerate() {
                        ui.label(format!("{}", i + 1));
                        ui.label(format!("{:.5}", p.amplitude_ratio));
                        ui.label(format!("{:.5}", p.omega_tau));
                        ui.label(format!("{:.5}", p.period * 1e3));
                        ui.label(if p.stable { "stable" } else { "unstable" });
                        ui.label(exact.map_or("—".to_owned(), |e| {
                            format!(
                                "{} = {:.5}: {:+.2} %",
                                e.name,
                                e.ratio,
                                100.0 * (p.amplitude_ratio - e.ratio) / e.ratio
                            )
                        }));
                        ui.end_row();
                    }
                });
        });
    if pic.predictions.is_empty() {
        ui.label("No intersection: the describing function predicts no oscillation.");
    }
}

/// The Nyquist curve near the critical point, the −1/N(A) locus and the intersections.
/// The Nyquist plot in words: where the locus meets −1/N(A), and what each meeting
/// predicts.
fn nyquist_words(pic: &DfPicture) -> String {
    let meetings: Vec<String> = pic
        .predictions
        .iter()
        .zip(&pic.meetings)
        .map(|(p, m)| {
            format!(
                "at Re {:.3}, Im {:.3}: an oscillation of A/h = {:.3}, {}",
                m[0],
                m[1],
                p.amplitude_ratio,
                if p.stable { "stable" } else { "unstable" }
            )
        })
        .collect();
    if meetings.is_empty() {
        "The locus G(jω) and the curve −1/N(A) do not meet: the describing function predicts no oscillation.".to_owned()
    } else {
        format!(
            "The locus G(jω) meets the curve −1/N(A) {} time(s): {}.",
            meetings.len(),
            meetings.join("; ")
        )
    }
}

fn nyquist_plot(ui: &mut Ui, pic: &DfPicture) {
    // Only the part near the critical point (the integrator sends G to infinity at ω → 0).
    let near = |p: &&[f64; 3]| p[1].hypot(p[2]) < 20.0;
    let ny: Vec<[f64; 2]> = pic
        .nyquist
        .iter()
        .filter(near)
        .map(|p| [p[1], p[2]])
        .collect();
    let lo: Vec<[f64; 2]> = pic
        .locus
        .iter()
        .filter(near)
        .map(|p| [p[1], p[2]])
        .collect();
    let hits = pic.meetings.clone();
    // The legend where the curves are not, within the default view (−4…1, −3…1).
    let in_view = |v: &Vec<[f64; 2]>| -> Vec<[f64; 2]> {
        v.iter()
            .copied()
            .filter(|p| (-4.0..=1.0).contains(&p[0]) && (-3.0..=1.0).contains(&p[1]))
            .chain([[-4.0, -3.0], [1.0, 1.0]])
            .collect()
    };
    let (a, b) = (in_view(&ny), in_view(&lo));
    let width = ui.available_width();
    let height = 420.0;
    let mut plot = Plot::new("nyquist")
        .height(height)
        .data_aspect(1.0)
        .default_x_bounds(-4.0, 1.0)
        .default_y_bounds(-3.0, 1.0);
    let under = legend::under(width, &[&a, &b]);
    if let Some(l) = legend::placed(width, &[&a, &b]) {
        plot = plot.legend(l);
    }
    let plot = Axes::linear("Re", "Im").apply(ui, plot, egui::vec2(width, height));
    let shown = plot.show(ui, |pu| {
        pu.add(
            Line::new("G(jω)", PlotPoints::from(ny))
                .width(theme::line(pu.ctx(), 2.0))
                .color(SERIES[0]),
        );
        let view = pu.plot_bounds();
        for part in clip::for_dashing(lo, &view, pu.auto_bounds()) {
            pu.add(
                Line::new("−1/N(A)", PlotPoints::from(part))
                    .width(theme::line(pu.ctx(), 2.0))
                    .color(SERIES[2])
                    .style(LineStyle::Dashed { length: 6.0 }),
            );
        }
        pu.add(
            Points::new("intersections", PlotPoints::from(hits))
                .radius(5.0)
                .color(SERIES[3]),
        );
        // Each intersection named: the oscillation it predicts.
        for (p, m) in pic.predictions.iter().zip(&pic.meetings) {
            let label = format!(
                "  A/h = {:.3}, {}",
                p.amplitude_ratio,
                if p.stable { "stable" } else { "unstable" }
            );
            pu.add(
                egui_plot::Text::new(
                    "intersection label",
                    egui_plot::PlotPoint::new(m[0], m[1]),
                    RichText::new(label).color(SERIES[3]),
                )
                .anchor(egui::Align2::LEFT_BOTTOM),
            );
        }
    });
    crate::ui::a11y::describe_image(
        &shown.response,
        "Nyquist plot: G(jω) and −1/N(A)",
        &nyquist_words(pic),
    );
    if under {
        legend::keys_row(
            ui,
            &[
                Entry::new("G(jω)", SERIES[0], Mark::Line),
                Entry::new("−1/N(A)", SERIES[2], Mark::Dashed),
                Entry::new("intersections", SERIES[3], Mark::Dot),
            ],
        );
    }
}
