//! The Motion tab, the views that explain the motion: the backlash's hysteresis loop (x_k
//! against x), the return map on the reversal section with the run's cobweb, the event
//! log (click a row to mark its instant), the steps to the next and previous switching,
//! and the run's caption in words. Every view marks the cursor's instant.

use egui::{Color32, RichText, Ui};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, Points};

use super::axis::Axes;
use super::clip;
use super::export::{self, Note};
use super::legend::{self, Entry, Mark};
use super::theme::{self, SERIES};
use crate::session::Session;
use crate::session::motion::{map_points, reversals};
use crate::session::table::Table;
use crate::sim::{Event, EventKind, Mode};

/// Colours of the backlash's modes: engaged from below, from above, the play open.
pub fn mode_color(mode: Mode) -> Color32 {
    match mode {
        Mode::Up => SERIES[0],
        Mode::Down => SERIES[2],
        Mode::Gap => theme::GAP_LINE,
    }
}

/// The Motion tab.
pub fn motion_ui(ui: &mut Ui, session: &mut Session, note: &Note) {
    event_steps(ui, session);
    caption(ui, session);
    ui.separator();
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            let w = ui.available_width();
            let side_by_side = w >= 760.0;
            let size = if side_by_side {
                egui::vec2((w - 8.0) / 2.0, 340.0)
            } else {
                egui::vec2(w, 300.0)
            };
            if side_by_side {
                ui.horizontal_top(|ui| {
                    ui.vertical(|ui| hysteresis_plot(ui, session, size));
                    ui.vertical(|ui| return_map_plot(ui, session, size));
                });
            } else {
                hysteresis_plot(ui, session, size);
                return_map_plot(ui, session, size);
            }
            ui.separator();
            event_log(ui, session, note);
        });
}

/// "Previous switching" and "Next switching": the run stepped exactly to an event.
pub fn event_steps(ui: &mut Ui, session: &mut Session) {
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Previous switching")
            .on_hover_text(
                "Go back to the event before the cursor (the run is computed again up to it)",
            )
            .clicked()
        {
            session.bench_mut().step_to_previous_event();
        }
        if ui
            .button("Next switching")
            .on_hover_text(
                "Advance the run to its next switching or reversal: exactly to it with the \
                 exact integrator, to the end of the step in which it falls with RK4",
            )
            .clicked()
        {
            session.bench_mut().step_to_next_event();
        }
        if let Some(t) = session.bench().cursor() {
            ui.label(format!("cursor at t = {:.5} ms", t * 1e3));
            if ui.small_button("Clear").clicked() {
                session.bench_mut().set_cursor(None);
            }
        }
    });
}

/// The run's caption in words.
pub fn caption(ui: &mut Ui, session: &mut Session) {
    for line in session.bench_mut().caption() {
        ui.label(line);
    }
}

/// x_k against x: the play operator's band (slope-one edges x_k = x ∓ h), the run's path
/// coloured by mode, the current point and the cursor's.
fn hysteresis_plot(ui: &mut Ui, session: &mut Session, size: egui::Vec2) {
    // As high as the return map's title row (its Listen button), so the plots line up.
    ui.horizontal(|ui| {
        ui.set_min_height(ui.spacing().interact_size.y);
        ui.strong("The backlash: x_k against x");
    });
    let path = session.bench_mut().hysteresis().to_vec();
    let run = session.bench().run();
    let h = run.settings().h;
    let (lo, hi) = run
        .samples()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.x), hi.max(s.x))
        });
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else {
        (-2.0 * h, 2.0 * h)
    };
    let um = 1e6;
    let edge = ui.visuals().weak_text_color();
    let current = run.current();
    let cursor = session.bench().cursor_sample();
    let warn = ui.visuals().warn_fg_color;
    let plot = Plot::new("hysteresis loop")
        .width(size.x)
        .height(size.y)
        .data_aspect(1.0);
    let axes = Axes::linear("x (µm)", "x_k (µm)");
    let response = axes.apply(ui, plot, size).show(ui, |pu| {
        let view = pu.plot_bounds();
        for (sign, name) in [(-1.0, "edge x_k = x − h"), (1.0, "edge x_k = x + h")] {
            let pts = vec![
                [lo * um, (lo + sign * h) * um],
                [hi * um, (hi + sign * h) * um],
            ];
            for part in clip::for_dashing(pts, &view, pu.auto_bounds()) {
                pu.add(
                    Line::new(name, PlotPoints::from(part))
                        .color(edge)
                        .style(LineStyle::Dashed { length: 5.0 }),
                );
            }
        }
        for (mode, pts) in &path {
            let pts: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * um, p[1] * um]).collect();
            pu.add(
                Line::new(mode_name(*mode), PlotPoints::from(pts))
                    .color(mode_color(*mode))
                    .width(theme::line(pu.ctx(), 1.8)),
            );
        }
        if let Some(c) = current {
            pu.add(
                Points::new("now", vec![[c.x * um, c.xk * um]])
                    .radius(4.0)
                    .color(SERIES[0]),
            );
        }
        if let Some(c) = cursor {
            pu.add(
                Points::new("cursor", vec![[c.x * um, c.xk * um]])
                    .radius(6.0)
                    .filled(false)
                    .color(warn),
            );
        }
    });
    super::hook::note_shown_plot(
        ui.ctx(),
        "Hysteresis loop",
        &response,
        "Hysteresis loop: x_k against x (µm)",
    );
    let words = hysteresis_words(&path, um);
    super::a11y::describe(&response.response, &words);
    legend::keys_row(
        ui,
        &[
            Entry::new(mode_name(Mode::Up), mode_color(Mode::Up), Mark::Line),
            Entry::new(mode_name(Mode::Down), mode_color(Mode::Down), Mark::Line),
            Entry::new(mode_name(Mode::Gap), mode_color(Mode::Gap), Mark::Line),
            Entry::new("edges x_k = x − h and x + h", edge, Mark::Dashed),
        ],
    );
}

/// The hysteresis loop in words: the range of its path and its pieces in the play.
fn hysteresis_words(path: &[(Mode, Vec<[f64; 2]>)], um: f64) -> String {
    let all: Vec<[f64; 2]> = path
        .iter()
        .flat_map(|(_, pts)| pts.iter().map(|p| [p[0] * um, p[1] * um]))
        .collect();
    let opened = path.iter().filter(|(m, _)| *m == Mode::Gap).count();
    format!(
        "{} The play is open on {opened} of its {} pieces (flat: x_k holds while x crosses \
         the gap 2h).",
        crate::session::describe::series("x_k against x", &all, ("µm", "µm")),
        path.len()
    )
}

/// The return map in words: the run's points and the map's fixed point.
fn return_map_words(points: &[[f64; 2]], fixed: &str) -> String {
    format!(
        "{} The map's fixed point: {fixed}.",
        crate::session::describe::series(
            "This run's reversals, A_n+1/h against A_n/h",
            points,
            ("", "")
        )
    )
}

/// The legend name of a mode.
fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Up => "engaged from below",
        Mode::Down => "engaged from above",
        Mode::Gap => "play open",
    }
}

/// The sequence of amplitudes A_0/h, A_1/h, … that the return map's points `[A_n/h,
/// A_n+1/h]` step through.
fn amplitudes(points: &[[f64; 2]]) -> Vec<f64> {
    points
        .first()
        .map(|p| p[0])
        .into_iter()
        .chain(points.iter().map(|p| p[1]))
        .collect()
}

/// The return map's title and its Listen button (the amplitudes `sequence` as a plot).
fn return_map_title(ui: &mut Ui, sequence: &[f64]) {
    ui.horizontal(|ui| {
        ui.set_min_height(ui.spacing().interact_size.y);
        ui.strong("The return map: amplitude at reversal n + 1 against reversal n");
        let r = ui
            .small_button("Listen")
            .on_hover_text("Play this run's amplitudes A_n/h in order as pitch over 4 s");
        r.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Button, true, "Listen to the return map")
        });
        super::hook::note_rect(ui.ctx(), "Listen to the return map", r.rect);
        if r.clicked() {
            super::audio::ask_sequence(ui.ctx(), "return_map", sequence.to_vec());
        }
    });
}

/// The return map described for a screen reader (with what listening to it plays), and
/// its context menu (Listen).
fn described_and_heard(
    response: &egui::Response,
    points: &[[f64; 2]],
    fixed_name: &str,
    sequence: &[f64],
) {
    let words = format!(
        "{} Listening plays its sequence of amplitudes as pitch over 4 s, low to high, a \
         tick where it turns, from the left to the right.",
        return_map_words(points, fixed_name)
    );
    super::a11y::describe(response, &words);
    response.context_menu(|ui| {
        if ui.button("Listen to the return map").clicked() {
            super::audio::ask_sequence(ui.ctx(), "return_map", sequence.to_vec());
            ui.close();
        }
    });
}

/// The return map's name for a screen reader.
const RETURN_MAP_NAME: &str = "Return map: each amplitude against the one before";

/// The return map: A_n+1/h against A_n/h on the reversal section, with the diagonal, the
/// map's curve (exact), its fixed point and slope, the run's points and their cobweb.
fn return_map_plot(ui: &mut Ui, session: &mut Session, size: egui::Vec2) {
    let h = session.bench().run().settings().h;
    let rev = reversals(session.bench().run().events());
    let steps = map_points(&rev, h);
    let cursor_point = session
        .bench()
        .cursor()
        .and_then(|t| steps.iter().rfind(|m| m.t <= t).map(|m| m.p));
    let points: Vec<[f64; 2]> = steps.iter().map(|m| m.p).collect();
    let sequence = amplitudes(&points);
    return_map_title(ui, &sequence);
    let map = match session.bench_mut().return_map() {
        Ok(m) => m.clone(),
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
            return;
        }
    };
    let top = map
        .curve
        .iter()
        .chain(&points)
        .map(|p| p[0].max(p[1]))
        .fold(map.fixed.unwrap_or(2.0) * 1.5, f64::max);
    let warn = ui.visuals().warn_fg_color;
    let weak = ui.visuals().weak_text_color();
    let fixed_name = match (map.fixed, map.slope) {
        (Some(a), Some(k)) => format!(
            "fixed point A/h = {a:.5}, slope {k:.4} ({})",
            if k.abs() < 1.0 { "stable" } else { "unstable" }
        ),
        (Some(a), None) => format!("fixed point A/h = {a:.5}"),
        _ => "no fixed point".to_owned(),
    };
    let plot = Plot::new("return map")
        .width(size.x)
        .height(size.y)
        .data_aspect(1.0);
    let axes = Axes::linear("A_n / h", "A_n+1 / h");
    // The cobweb in unbroken pieces: up from the diagonal to each point, across to the
    // diagonal at the next.
    let mut cobweb: Vec<Vec<[f64; 2]>> = Vec::new();
    for m in &steps {
        let [a, b] = m.p;
        match cobweb.last_mut() {
            Some(piece) if m.follows => piece.extend([[a, a], [a, b]]),
            _ => cobweb.push(vec![[a, a], [a, b]]),
        }
    }
    let response = axes.apply(ui, plot, size).show(ui, |pu| {
        let view = pu.plot_bounds();
        for part in clip::for_dashing(vec![[1.0, 1.0], [top, top]], &view, pu.auto_bounds()) {
            pu.add(
                Line::new("A_n+1 = A_n", PlotPoints::from(part))
                    .color(weak)
                    .style(LineStyle::Dashed { length: 5.0 }),
            );
        }
        pu.add(
            Line::new("the map (exact)", PlotPoints::from(map.curve.clone()))
                .color(SERIES[0])
                .width(theme::line(pu.ctx(), 2.0)),
        );
        for piece in cobweb {
            pu.add(
                Line::new("cobweb of this run", PlotPoints::from(piece))
                    .color(SERIES[2])
                    .width(1.0),
            );
        }
        pu.add(
            Points::new("this run's reversals", PlotPoints::from(points.clone()))
                .radius(3.0)
                .color(SERIES[2]),
        );
        if let Some(a) = map.fixed {
            pu.add(
                Points::new(fixed_name.clone(), vec![[a, a]])
                    .radius(5.0)
                    .color(SERIES[3]),
            );
        }
        if let Some(p) = cursor_point {
            pu.add(
                Points::new("cursor", vec![p])
                    .radius(7.0)
                    .filled(false)
                    .color(warn),
            );
        }
    });
    super::hook::note_shown_plot(ui.ctx(), "Return map", &response, RETURN_MAP_NAME);
    described_and_heard(&response.response, &points, &fixed_name, &sequence);
    legend::keys_row(
        ui,
        &[
            Entry::new("the map (exact)", SERIES[0], Mark::Line),
            Entry::new("A_n+1 = A_n", weak, Mark::Dashed),
            Entry::new("this run's reversals and cobweb", SERIES[2], Mark::Dot),
            Entry::new(fixed_name, SERIES[3], Mark::Dot),
        ],
    );
}

/// The kind of an event, in words.
pub fn event_kind(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Reversal { from: Mode::Up } => "reversal at a maximum: the play opens",
        EventKind::Reversal { from: Mode::Down } => "reversal at a minimum: the play opens",
        EventKind::Reversal { from: Mode::Gap } | EventKind::GapReversal => "turn inside the play",
        EventKind::Closure { to: Mode::Up } => "play closes: engaged upward",
        EventKind::Closure { to: Mode::Down } => "play closes: engaged downward",
        EventKind::Closure { to: Mode::Gap } => "play closes",
    }
}

/// Rows of the event log shown before it scrolls.
const LOG_ROWS: usize = 14;

/// The event log: every switching of the run shown; a click on a row marks its instant.
fn event_log(ui: &mut Ui, session: &mut Session, note: &Note) {
    let events: Vec<Event> = session.bench().run().events().to_vec();
    ui.horizontal(|ui| {
        ui.strong(format!("Events of the run ({})", events.len()));
        if ui
            .small_button("CSV of the events")
            .on_hover_text("Save t, kind, x, dx/dt, d²x/dt², x_k of every event (events.csv)")
            .clicked()
        {
            export::save_table(note, "events.csv", &Table::of_events(&events));
        }
    });
    let cursor = session.bench().cursor();
    let row_h = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
    let mut clicked = None;
    egui::ScrollArea::both()
        .id_salt("event log")
        .max_height(row_h * LOG_ROWS as f32)
        .show_rows(ui, row_h, events.len(), |ui, rows| {
            egui::Grid::new("event log grid")
                .striped(true)
                .show(ui, |ui| {
                    for head in [
                        "t (ms)",
                        "event",
                        "x (µm)",
                        "dx/dt (mm/s)",
                        "d²x/dt² (m/s²)",
                        "x_k (µm)",
                    ] {
                        ui.label(RichText::new(head).strong());
                    }
                    ui.end_row();
                    for (i, e) in events.iter().enumerate().skip(rows.start).take(rows.len()) {
                        let selected = cursor.is_some_and(|t| t.to_bits() == e.t.to_bits());
                        if ui
                            .selectable_label(selected, format!("{:.5}", e.t * 1e3))
                            .on_hover_text("Mark this instant in every view")
                            .clicked()
                        {
                            clicked = Some(i);
                        }
                        ui.label(event_kind(e.kind));
                        ui.label(format!("{:.4}", e.x * 1e6));
                        ui.label(format!("{:.4}", e.v * 1e3));
                        ui.label(format!("{:.4}", e.a));
                        ui.label(format!("{:.4}", e.xk * 1e6));
                        ui.end_row();
                    }
                });
        });
    if let Some(i) = clicked {
        session.bench_mut().set_cursor(Some(events[i].t));
    }
}
