//! The identification lab inside the Fit to data view: further records (fitted with the
//! first, or for validation), the window compared, a sensor offset per record, profile
//! intervals; after the fit, the shared estimates with their profile intervals, each
//! record's x0, offset and residual, the correlation matrix, the profile of h, each
//! record's overlay, and the design curve of the next run with "run this next". The
//! computation is the core's joint fit and design ([`crate::fit`]).

use std::fmt::Write as _;

use egui::Ui;

use super::{Chart, Marker, Request, Series, error_label};
use crate::fit::{FitWindow, JointFit, Key, LEVEL_68, LEVEL_95, Role, RunKind};
use crate::session::fit::{FitView, MAX_RECORDS};
use crate::ui::axis::Axes;
use crate::ui::theme::SERIES;

/// The further records with their roles and a remove button, and the lab's options.
pub fn records(ui: &mut Ui, f: &mut FitView) {
    if let Some(n) = f.notice() {
        ui.colored_label(ui.visuals().warn_fg_color, n.to_string());
    }
    let mut remove = None;
    let mut roles = Vec::new();
    let running = f.running();
    let names: Vec<String> = (f.loaded().iter().map(|l| l.name.clone()))
        .chain(f.extras().iter().map(|e| e.loaded.name.clone()))
        .collect();
    if names.len() > 1 || f.mystery().is_none() {
        ui.add_enabled_ui(!running, |ui| commands(ui, f, &names));
    }
    for (i, e) in f.extras().iter().enumerate() {
        ui.horizontal_wrapped(|ui| {
            ui.label(format!(
                "+ {}: {} samples over {:.4} ms,",
                e.loaded.name,
                e.loaded.data.len(),
                e.loaded.data.duration() * 1e3
            ));
            ui.add_enabled_ui(!running, |ui| {
                let mut role = e.role;
                egui::ComboBox::from_id_salt(("lab role", i))
                    .selected_text(role_name(e.role))
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut role, Role::Fitted, role_name(Role::Fitted));
                        ui.selectable_value(
                            &mut role,
                            Role::Validation,
                            role_name(Role::Validation),
                        );
                    })
                    .response
                    .on_hover_text("Fitted with the first record, or predicted from it");
                if ui
                    .button("Remove")
                    .on_hover_text(format!("Remove {} from the lab", e.loaded.name))
                    .clicked()
                {
                    remove = Some(i);
                }
                if role != e.role {
                    roles.push((i, role));
                }
            });
        });
    }
    for (i, role) in roles {
        f.set_role(i, role);
    }
    if let Some(i) = remove {
        f.remove(i);
    }
    options(ui, f, running);
}

/// The lab's options: adding files, offsets and delays, profiles, the window.
fn options(ui: &mut Ui, f: &mut FitView, running: bool) {
    let mut lab = f.lab();
    ui.horizontal_wrapped(|ui| {
        ui.add_enabled_ui(!running, |ui| {
            ui.checkbox(&mut lab.adding, "Add files to the records")
                .on_hover_text(format!(
                    "Files opened or dropped join the lab (up to {MAX_RECORDS} records of one \
                     servo: h and v shared, each its own x0) instead of replacing the record"
                ));
            ui.checkbox(&mut lab.extras.offset, "Sensor offset per record")
                .on_hover_text("Fit a constant offset of each record's sensor with the plant");
            ui.checkbox(&mut lab.extras.delay, "Delay per record")
                .on_hover_text(
                    "Fit each record's time delay: the release that long after its first sample",
                );
            ui.checkbox(&mut lab.profile, "Profile intervals")
                .on_hover_text(
                    "Profile-likelihood intervals (68 % and 95 %) of h and v, or K, T, ζ",
                );
        });
    });
    ui.horizontal_wrapped(|ui| {
        ui.add_enabled_ui(!running, |ui| {
            ui.label("Compare from");
            let mut from = lab.window.from.unwrap_or(0.0) * 1e3;
            let mut to = lab.window.to.unwrap_or(0.0) * 1e3;
            let a = ui.add(
                egui::DragValue::new(&mut from)
                    .range(0.0..=1e6)
                    .speed(0.1)
                    .suffix(" ms"),
            );
            ui.label("to");
            let b = ui.add(
                egui::DragValue::new(&mut to)
                    .range(0.0..=1e6)
                    .speed(0.1)
                    .suffix(" ms"),
            );
            ui.label(
                "(0: the record's start, its end); the model is released at the first sample.",
            );
            let id = selecting_id();
            let mut on = selecting(ui);
            if ui
                .checkbox(&mut on, "Select on the plot")
                .on_hover_text("Drag across the fitted record's plot to choose the window")
                .changed()
            {
                ui.data_mut(|d| d.insert_temp(id, on));
            }
            if a.changed() || b.changed() {
                lab.window.from = (from > 0.0).then_some(from * 1e-3);
                lab.window.to = (to > 0.0).then_some(to * 1e-3);
            }
        });
    });
    f.set_lab(lab);
}

/// Each record's command, as a spec typed in (none, step:A, ramp:R, sine:A:F in SI
/// units); one that cannot be read is named in red and the command stays.
fn commands(ui: &mut Ui, f: &mut FitView, names: &[String]) {
    ui.collapsing("Commands the records were made under", |ui| {
        egui::Grid::new("lab commands")
            .num_columns(3)
            .show(ui, |ui| {
                for name in names {
                    let id = egui::Id::unique("hydroservo::lab::command").with(name);
                    let mut text: String = ui
                        .data(|d| d.get_temp(id))
                        .unwrap_or_else(|| f.command_of(name).spec());
                    ui.label(name);
                    let edit = ui.add(
                        egui::TextEdit::singleline(&mut text)
                            .desired_width(160.0)
                            .hint_text("none, step:A, ramp:R, sine:A:F"),
                    );
                    let edit =
                        edit.on_hover_text(format!("The command {name} was made under (SI units)"));
                    if edit.changed() {
                        ui.data_mut(|d| d.insert_temp(id, text.clone()));
                    }
                    if edit.lost_focus() || edit.changed() && text.ends_with('\n') {
                        match f.set_command(name, text.trim()) {
                            Ok(()) => {
                                ui.data_mut(|d| d.remove_temp::<String>(id));
                                ui.label("");
                            }
                            Err(e) => {
                                ui.colored_label(ui.visuals().error_fg_color, e.to_string());
                            }
                        }
                    } else if crate::sim::Command::parse(text.trim()).is_err() {
                        ui.colored_label(ui.visuals().error_fg_color, "not a command yet");
                    } else {
                        ui.label("");
                    }
                    ui.end_row();
                }
            });
    });
}

/// Where the view keeps whether a drag on the plot selects the window (a UI state).
fn selecting_id() -> egui::Id {
    egui::Id::unique("hydroservo::lab::selecting")
}

/// Whether a drag on the fitted record's plot selects the window.
pub fn selecting(ui: &Ui) -> bool {
    ui.data(|d| d.get_temp(selecting_id())).unwrap_or(false)
}

/// The chart with the window's ends marked (t in ms).
pub fn window_marks(chart: Chart, f: &FitView) -> Chart {
    let mut chart = chart;
    for (name, t) in [
        ("window from", f.lab().window.from),
        ("window to", f.lab().window.to),
    ] {
        if let Some(t) = t {
            chart = chart.marker(Marker {
                name: name.into(),
                x: t * 1e3,
                color: SERIES[3],
                dashed: false,
            });
        }
    }
    chart
}

/// A drag across the plot (t in ms at the pointer) sets the window from its start to its
/// end; a click without a drag clears it.
pub fn select_window(ui: &Ui, response: &egui::Response, pointer: Option<f64>, f: &mut FitView) {
    // Not while a fit runs: a new window would drop it (the lab's controls are off then).
    if f.running() {
        return;
    }
    let start = selecting_id().with("start");
    if response.drag_started()
        && let Some(t) = pointer
    {
        ui.data_mut(|d| d.insert_temp(start, t));
    }
    if response.drag_stopped() {
        let from: Option<f64> = ui.data_mut(|d| d.remove_temp(start));
        if let (Some(a), Some(b)) = (from, pointer) {
            let (lo, hi) = (a.min(b).max(0.0), a.max(b).max(0.0));
            if hi > lo {
                f.set_window(FitWindow {
                    from: (lo > 0.0).then_some(lo * 1e-3),
                    to: Some(hi * 1e-3),
                });
            }
        }
    } else if response.clicked() {
        f.set_window(FitWindow::default());
    }
}

fn role_name(role: Role) -> &'static str {
    match role {
        Role::Fitted => "fitted",
        Role::Validation => "validation",
    }
}

/// The lab's result: returns a scenario to load ("run this next").
pub fn result(ui: &mut Ui, f: &mut FitView) -> Option<Request> {
    let joint = match f.joint()? {
        Ok(j) => j.clone(),
        Err(e) => {
            error_label(ui, &format!("No joint fit: {e}"));
            return None;
        }
    };
    ui.separator();
    ui.strong(format!(
        "All {} records together: the plant shared, each record its own x0{}",
        joint.records.len(),
        match (f.lab().extras.offset, f.lab().extras.delay) {
            (true, true) => ", offset and delay",
            (true, false) => " and offset",
            (false, true) => " and delay",
            (false, false) => "",
        }
    ));
    shared(ui, &joint);
    per_record(ui, &joint);
    correlation(ui, &joint);
    for n in &joint.notes {
        ui.colored_label(ui.visuals().warn_fg_color, format!("Note: {n}"));
    }
    if let Some(p) = joint.profiles.iter().find(|p| p.key == Key::H) {
        let points: Vec<[f64; 2]> = p.points.iter().map(|&(h, d)| [h * 1e6, d]).collect();
        Chart::new("lab profile of h", Axes::linear("h (µm)", "Δχ²"), 180.0)
            .with(Series::line("profile of h", points, SERIES[0]))
            .with(Series::dashed(
                "68 % level (Δχ² = 1)",
                level_line(p, LEVEL_68),
                SERIES[1],
            ))
            .with(Series::dashed(
                "95 % level (Δχ² = 3.84)",
                level_line(p, LEVEL_95),
                SERIES[2],
            ))
            .show(ui);
    }
    overlays(ui, &joint);
    design(ui, f)
}

/// A horizontal line at Δχ² = level across the profile's range (h in µm).
fn level_line(p: &crate::fit::Profile, level: f64) -> Vec<[f64; 2]> {
    let lo = p.points.first().map_or(p.value, |q| q.0) * 1e6;
    let hi = p.points.last().map_or(p.value, |q| q.0) * 1e6;
    vec![[lo, level], [hi, level]]
}

/// A value in the units the view shows.
pub(super) fn shown(key: Key, v: f64) -> (f64, &'static str) {
    match key {
        Key::H | Key::X0 | Key::Offset => (v * 1e6, "µm"),
        Key::T | Key::Delay => (v * 1e3, "ms"),
        Key::V => (v * 100.0, "%"),
        Key::K => (v, "1/s"),
        Key::Zeta => (v, ""),
    }
}

fn shared(ui: &mut Ui, j: &JointFit) {
    super::table(
        ui,
        "lab shared",
        &[
            "shared",
            "estimate",
            "± 1 σ",
            "68 % profile",
            "95 % profile",
        ],
        |ui| {
            for e in &j.shared {
                let (value, unit) = shown(e.key, e.value);
                ui.label(e.key.name());
                ui.label(format!("{value:.6} {unit}"));
                match (&e.std, &e.undetermined) {
                    (Some(s), _) => ui.label(format!("{:.2e} {unit}", shown(e.key, *s).0)),
                    (None, Some(why)) => ui
                        .colored_label(ui.visuals().warn_fg_color, "not determined")
                        .on_hover_text(why.as_str()),
                    (None, None) => ui.label("–"),
                };
                let profile = j.profiles.iter().find(|p| p.key == e.key);
                let end = |v: Option<f64>| {
                    v.map_or("beyond".to_owned(), |v| format!("{:.6}", shown(e.key, v).0))
                };
                for (lo, hi) in
                    profile.map_or([(None, None); 2], |p| [(p.lo68, p.hi68), (p.lo95, p.hi95)])
                {
                    if profile.is_some() {
                        ui.label(format!("{} – {} {unit}", end(lo), end(hi)));
                    } else {
                        ui.label("–");
                    }
                }
                ui.end_row();
            }
        },
    );
    for p in &j.profiles {
        for n in &p.notes {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("Profile of {}: {n}", p.key.name()),
            );
        }
    }
}

fn per_record(ui: &mut Ui, j: &JointFit) {
    super::table(
        ui,
        "lab records",
        &[
            "record",
            "role",
            "x0",
            "offset",
            "delay",
            "residual RMS",
            "noise",
        ],
        |ui| {
            for r in &j.records {
                ui.label(&r.name);
                ui.label(role_name(r.role));
                let pm = |e: &crate::fit::Estimate| {
                    e.std.map_or(format!("{:.4} µm", e.value * 1e6), |s| {
                        format!("{:.4} ± {:.2e} µm", e.value * 1e6, s * 1e6)
                    })
                };
                ui.label(pm(&r.x0));
                ui.label(r.offset.as_ref().map_or("–".to_owned(), pm));
                ui.label(r.delay.as_ref().map_or("–".to_owned(), |d| {
                    d.std.map_or(format!("{:.4} ms", d.value * 1e3), |s| {
                        format!("{:.4} ± {:.2e} ms", d.value * 1e3, s * 1e3)
                    })
                }));
                ui.label(format!("{:.4} µm", r.rms * 1e6));
                ui.label(format!("{:.4} µm", r.noise * 1e6));
                ui.end_row();
            }
        },
    );
    let mut words = format!("Residual RMS {:.4} µm over the fitted records", j.rms * 1e6);
    if let Some(v) = j.validation_rms {
        let _ = write!(words, ", {:.4} µm over the validation records", v * 1e6);
    }
    let _ = write!(words, "; {} runs of the model.", j.evaluations);
    ui.label(words);
}

fn correlation(ui: &mut Ui, j: &JointFit) {
    ui.collapsing("Correlation of the estimates", |ui| {
        egui::Grid::new("lab correlation")
            .num_columns(j.names.len() + 1)
            .striped(true)
            .show(ui, |ui| {
                ui.label("");
                for n in &j.names {
                    ui.strong(n);
                }
                ui.end_row();
                for (n, row) in j.names.iter().zip(&j.correlation) {
                    ui.strong(n);
                    for c in row {
                        ui.label(format!("{c:+.3}"));
                    }
                    ui.end_row();
                }
            });
    });
}

fn overlays(ui: &mut Ui, j: &JointFit) {
    let link = egui::Id::unique("hydroservo::lab::overlays");
    let mut chart = Chart::new("lab overlay", Axes::linear("t (ms)", "x (µm)"), 220.0);
    let mut residuals = Chart::new(
        "lab residuals",
        Axes::linear("t (ms)", "residual (µm)"),
        120.0,
    );
    for (i, r) in j.records.iter().enumerate() {
        let colour = SERIES[i % SERIES.len()];
        let pts = |y: &[f64]| -> Vec<[f64; 2]> {
            r.times
                .iter()
                .zip(y)
                .map(|(t, y)| [t * 1e3, y * 1e6])
                .collect()
        };
        let measured = pts(&r
            .residuals
            .iter()
            .zip(&r.fitted)
            .map(|(e, m)| m + e)
            .collect::<Vec<_>>());
        chart = chart
            .with(Series::line(
                format!("{} measured", r.name),
                measured,
                colour,
            ))
            .with(Series::dashed(
                format!("{} fitted", r.name),
                pts(&r.fitted),
                colour,
            ));
        residuals = residuals.with(Series::line(r.name.clone(), pts(&r.residuals), colour));
    }
    chart.linked(link).show(ui);
    residuals.linked(link).show(ui);
}

/// A candidate run in words ("a step of 40.00 µm from rest at 0").
fn run_words(p: &crate::fit::Predicted) -> String {
    match p.candidate.command {
        crate::sim::Command::Step { amplitude } => {
            format!("a step of {:.2} µm from rest at 0", amplitude * 1e6)
        }
        crate::sim::Command::Sine {
            amplitude,
            frequency,
        } => format!("a sine of {:.2} µm at {frequency:.1} Hz", amplitude * 1e6),
        _ => format!("a release from x0 = {:.2} µm", p.at * 1e6),
    }
}

/// The kind of run the design compares, and the button that designs it.
fn design_kind(ui: &mut Ui, f: &mut FitView) {
    ui.horizontal_wrapped(|ui| {
        for (kind, name) in [
            (RunKind::Release, "releases"),
            (RunKind::Step, "steps"),
            (RunKind::Sine, "sines"),
        ] {
            if ui
                .selectable_label(f.design_kind() == kind, name)
                .on_hover_text(format!("Compare {name} as the next run"))
                .clicked()
            {
                f.set_design_kind(kind);
            }
        }
        let b = ui.button("Design the next run").on_hover_text(
            "Predict σ of h and v after one more run (releases over x0, steps over their \
             size, sines over their frequency), from the Fisher information of the records \
             and the run",
        );
        crate::ui::hook::note_rect(ui.ctx(), "Design the next run", b.rect);
        if b.clicked() {
            f.make_design();
        }
    });
}

/// The design curve and "run this next".
fn design(ui: &mut Ui, f: &mut FitView) -> Option<Request> {
    let mut action = None;
    design_kind(ui, f);
    let d = match f.design()? {
        Ok(d) => d.clone(),
        Err(e) => {
            error_label(ui, &format!("No design: {e}"));
            return None;
        }
    };
    let now_h = d
        .now
        .iter()
        .find(|(k, _)| *k == Key::H)
        .and_then(|(_, s)| *s);
    let sine = matches!(
        d.predicted.first().map(|p| p.candidate.command),
        Some(crate::sim::Command::Sine { .. })
    );
    let (unit, title) = match d.predicted.first().map(|p| p.candidate.command) {
        Some(crate::sim::Command::Sine { .. }) => (1.0, "frequency of the next sine (Hz)"),
        Some(crate::sim::Command::Step { .. }) => (1e6, "size of the next step (µm)"),
        _ => (1e6, "x0 of the next release (µm)"),
    };
    let curve: Vec<[f64; 2]> = (d.predicted.iter())
        .filter_map(|p| Some([p.at * unit, p.sigma_of(Key::H)? * 1e6]))
        .collect();
    let axes = if sine {
        crate::ui::axis::Axes::new(
            crate::ui::axis::AxisSpec::log(title),
            crate::ui::axis::AxisSpec::linear("predicted σ_h (µm)"),
        )
    } else {
        Axes::linear(title, "predicted σ_h (µm)")
    };
    let mut chart = Chart::new("lab design", axes, 180.0).with(Series::line(
        "σ_h after the run",
        curve,
        SERIES[0],
    ));
    if let Some(s) = now_h {
        let lo = d.predicted.first().map_or(0.0, |p| p.at * unit);
        let hi = d.predicted.last().map_or(0.0, |p| p.at * unit);
        chart = chart.with(Series::dashed(
            "σ_h now",
            vec![[lo, s * 1e6], [hi, s * 1e6]],
            SERIES[2],
        ));
    }
    if let Some(best) = d.best.and_then(|i| d.predicted.get(i)) {
        chart = chart.marker(Marker {
            name: "best for h".into(),
            x: best.at * unit,
            color: SERIES[1],
            dashed: true,
        });
        let (sh, _) = shown(Key::H, best.sigma_of(Key::H).unwrap_or(f64::NAN));
        let run = run_words(best);
        ui.label(format!(
            "Best next run for h: {run}, σ_h {} µm{}.",
            format_args!("{sh:.2e}"),
            now_h.map_or(String::new(), |s| format!(" (now {:.2e} µm)", s * 1e6)),
        ));
        match f.joint_settings(Some(best.candidate)) {
            Some(Ok(s)) => {
                let b = ui
                    .button("Run this next")
                    .on_hover_text("Load the fitted plant with this x0 into the controls");
                crate::ui::hook::note_rect(ui.ctx(), "Run this next", b.rect);
                if b.clicked() {
                    action = Some(Request::Load(s));
                }
            }
            Some(Err(e)) => error_label(ui, &format!("That run cannot be loaded: {e}")),
            None => {}
        }
    }
    chart.show(ui);
    action
}
