//! The Fit to data view: open a measured response (a CSV file: the native file dialog,
//! the browser's file chooser, or a file dropped on the window), fit it, and see the
//! measured and fitted x(t) with the residuals, the estimates with ± σ, and a button that
//! loads the fitted scenario into the controls. The fit is the session's
//! ([`crate::session::fit`]), advanced a frame's budget at a time.

use egui::Ui;

use super::{Chart, Request, Series, error_label};
use crate::fit::{Fit, FitError, Key};
use crate::session::Settings;
use crate::session::analysis::Analysis;
use crate::session::file::FileKind;
use crate::session::fit::{FitSet, FitView};
use crate::ui::axis::Axes;
use crate::ui::theme::SERIES;

/// Draws the view; returns a scenario to load into the controls.
pub fn ui(ui: &mut Ui, a: &mut Analysis, settings: &Settings) -> Option<Request> {
    let f = &mut a.fit;
    super::mystery::panel(ui, f, settings);
    ui.label(
        "Fit the loop to a measured response: a CSV file with a header naming a time and a \
         displacement column (t, x in s and m, or with units: t (ms), x (um), t_s, x_m; \
         the app's own run export reads as it is). The release is the file's first \
         sample, from rest, with the initial backlash of the controls.",
    );
    ui.horizontal_wrapped(|ui| {
        let open = ui
            .button("Open CSV…")
            .on_hover_text("Choose a file of a measured response (or drop it on the window)");
        crate::ui::hook::note_rect(ui.ctx(), "Open CSV", open.rect);
        if open.clicked() {
            crate::ui::files::choose(ui.ctx(), FileKind::Record);
        }
        ui.label("or drop a .csv file on the window.");
        if f.mystery().is_none() {
            try_it(ui, f, settings);
        }
    });
    if let Some(why) = f.refused() {
        error_label(ui, &why);
    }
    let Some(loaded) = f.loaded().cloned() else {
        if let Some(n) = f.notice() {
            error_label(ui, &n.to_string());
        }
        super::mystery::maker(ui, f, settings);
        return None;
    };
    ui.label(format!(
        "{}: {} samples over {:.4} ms, x from {:.3} to {:.3} µm.",
        loaded.name,
        loaded.data.len(),
        loaded.data.duration() * 1e3,
        loaded.data.x.iter().copied().fold(f64::INFINITY, f64::min) * 1e6,
        loaded
            .data
            .x
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            * 1e6,
    ));
    super::lab::records(ui, f);
    controls(ui, f, settings);
    let mut action = None;
    match f.result() {
        None => {}
        Some(Err(FitError::Cancelled)) => {
            ui.label("The fit was cancelled.");
        }
        Some(Err(e)) => error_label(ui, &format!("No fit: {e}")),
        Some(Ok(fit)) => {
            estimates(ui, fit);
            if let Some(s) = f.fitted_settings() {
                match s {
                    Ok(s) => {
                        let load = ui.button("Load into the controls").on_hover_text(
                            "Set h, x0 and v (or K, T, ζ) to the fitted values and run",
                        );
                        crate::ui::hook::note_rect(ui.ctx(), "Load into the controls", load.rect);
                        if load.clicked() {
                            action = Some(Request::Load(s));
                        }
                    }
                    Err(e) => {
                        error_label(ui, &format!("The fitted scenario cannot be loaded: {e}"));
                    }
                }
            }
            let fit = fit.clone();
            plots(ui, f, &fit);
            if f.wants_joint() && f.joint().is_some() {
                action = action.or(super::lab::result(ui, f));
            }
        }
    }
    if f.result().is_none() && !f.running() {
        plot_record(ui, f);
    }
    action
}

/// "Try it on a simulated record": a record of the controls' servo as the mystery
/// servo's sensor reads it, fitted at once; once one is in, the button adds the next (a
/// step, a sine) to the lab.
fn try_it(ui: &mut Ui, f: &mut FitView, settings: &Settings) {
    let (label, hover) = if f.trial_records() == 0 {
        (
            "Try it on a simulated record",
            "No record of your own? Make one of the servo the controls set, as a sensor \
             with 0.2 µm of noise and 0.05 µm resolution reads it, and fit it",
        )
    } else {
        (
            "Add a simulated record",
            "Add another record of the same servo to the lab (a step, then a sine) and fit \
             them together",
        )
    };
    let b = ui.button(label).on_hover_text(hover);
    crate::ui::hook::note_rect(ui.ctx(), "Try it on a simulated record", b.rect);
    if b.clicked()
        && let Err(e) = f.try_record(settings)
    {
        f.say(e);
    }
}

/// The parameter set, the Fit button, and the progress with a cancel.
fn controls(ui: &mut Ui, f: &mut FitView, settings: &Settings) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Fit:");
        for set in [FitSet::ByAir, FitSet::ThirdByHand, FitSet::SecondByHand] {
            ui.add_enabled_ui(!f.running(), |ui| {
                if ui.selectable_label(f.set() == set, set.label()).clicked() {
                    f.choose_set(set);
                }
            });
        }
        ui.separator();
        if f.running() {
            ui.add(
                egui::ProgressBar::new(f.progress() as f32)
                    .desired_width(180.0)
                    .text(if f.joint_running() {
                        format!("all records together: {:.0} %", 100.0 * f.progress())
                    } else {
                        format!("fitting: {:.0} %", 100.0 * f.progress())
                    }),
            );
            if ui.button("Cancel").on_hover_text("Stop the fit").clicked() {
                f.cancel();
            }
        } else {
            let fit = ui.button("Fit").on_hover_text(
                "Least squares over the exact simulation, from starts read off the record",
            );
            crate::ui::hook::note_rect(ui.ctx(), "Fit", fit.rect);
            if fit.clicked() {
                f.start(settings);
            }
        }
    });
}

fn estimates(ui: &mut Ui, fit: &Fit) {
    super::table(
        ui,
        "fit estimates",
        &["parameter", "estimate", "± 1 σ"],
        |ui| {
            for e in &fit.estimates {
                let (value, unit) = super::lab::shown(e.key, e.value);
                ui.label(e.key.name());
                ui.label(format!("{value:.6} {unit}"));
                match (&e.std, &e.undetermined) {
                    (Some(s), _) => {
                        ui.label(format!("{:.2e} {unit}", super::lab::shown(e.key, *s).0))
                    }
                    (None, Some(why)) => ui
                        .colored_label(ui.visuals().warn_fg_color, "not determined")
                        .on_hover_text(why.as_str()),
                    (None, None) => ui.label("–"),
                };
                ui.end_row();
            }
            let plant = fit.scenario.plant;
            if fit.air_ratio.is_some() {
                for (key, v) in [
                    (Key::K, plant.gain),
                    (Key::T, plant.time_constant),
                    (Key::Zeta, plant.zeta),
                ] {
                    let (value, unit) = super::lab::shown(key, v);
                    ui.label(key.name());
                    ui.label(format!("{value:.6} {unit}"));
                    ui.label("from v");
                    ui.end_row();
                }
            }
        },
    );
    ui.label(format!(
        "Residual RMS {} µm (the record's noise, read from it alone: about {} µm); {} \
         evaluations in the winning polish, {} runs of the model, {} starts screened, {} \
         polished.",
        micro(fit.rms),
        micro(fit.noise),
        fit.iterations,
        fit.evaluations,
        fit.starts.0,
        fit.starts.1
    ));
    for e in &fit.estimates {
        if let Some(why) = &e.undetermined {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("{} not determined: {why}", e.key.name()),
            );
        }
    }
    for n in &fit.notes {
        ui.colored_label(ui.visuals().warn_fg_color, format!("Note: {n}"));
    }
}

/// A length in µm: four decimals, or in scientific notation below a nanometre.
fn micro(m: f64) -> String {
    let um = m * 1e6;
    if um != 0.0 && um.abs() < 1e-3 {
        format!("{um:.2e}")
    } else {
        format!("{um:.4}")
    }
}

/// (t from the first sample in ms, y in µm) for a plot.
fn points(t: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    t.iter()
        .zip(y)
        .map(|(ti, yi)| [(ti - t[0]) * 1e3, yi * 1e6])
        .collect()
}

fn plot_record(ui: &mut Ui, f: &mut FitView) {
    let Some(l) = f.loaded() else { return };
    let mut chart = Chart::new("fit record", Axes::linear("t (ms)", "x (µm)"), 260.0).with(
        Series::line("measured", points(&l.data.t, &l.data.x), SERIES[0]),
    );
    let selecting = super::lab::selecting(ui);
    if selecting {
        chart = super::lab::window_marks(chart, f).without_pan();
    }
    let (response, pointer) = chart.show_pointing(ui);
    if selecting {
        super::lab::select_window(ui, &response, pointer, f);
    }
}

fn plots(ui: &mut Ui, f: &mut FitView, fit: &Fit) {
    let Some(l) = f.loaded().cloned() else { return };
    let t = &l.data.t;
    let measured = points(t, &l.data.x);
    let fitted = points(t, &fit.fitted);
    let residual = points(t, &fit.residuals);
    let link = egui::Id::unique("hydroservo::fit::plots");
    let selecting = super::lab::selecting(ui);
    // A few samples as dots; a dense record as a line, the fit dashed over it.
    let measured = if measured.len() <= 200 {
        Series::dots("measured", measured, SERIES[0])
    } else {
        Series::line("measured", measured, SERIES[0])
    };
    let mut overlay = Chart::new("fit overlay", Axes::linear("t (ms)", "x (µm)"), 240.0)
        .with(measured)
        .with(Series::dashed("fitted", fitted, SERIES[1]))
        .linked(link);
    if selecting {
        overlay = super::lab::window_marks(overlay, f).without_pan();
    }
    let (response, pointer) = overlay.show_pointing(ui);
    if selecting {
        super::lab::select_window(ui, &response, pointer, f);
    }
    Chart::new(
        "fit residuals",
        Axes::linear("t (ms)", "residual (µm)"),
        140.0,
    )
    .with(Series::line("residual", residual, SERIES[2]))
    .linked(link)
    .show(ui);
}
