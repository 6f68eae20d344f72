//! The bars around the views: the top bar (time controls, Listen, view mode, theme), the tab
//! picker, and the status bar (time, status, export outcome, link notice).

use egui::Ui;

use super::audio::{self, Audio};
use super::export::Note;
use super::popup::menu;
use super::theme::theme_choice;
use super::{teach, web};
use crate::session::Pace;
use crate::session::prefs::{SCALE_RANGE, SPEED_RANGE, pace_speed};
use crate::session::{Prefs, Session, Status, Tab, ViewMode};

/// What the bars open and close.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(clippy::struct_excessive_bools, reason = "each is a toggle of the bar")]
pub struct Toggles {
    /// The control panel.
    pub controls: bool,
    /// The lecture scenes dialog.
    pub scenes: bool,
    /// The keyboard shortcuts overlay.
    pub help: bool,
}

impl Default for Toggles {
    fn default() -> Self {
        Self {
            controls: true,
            scenes: false,
            help: false,
        }
    }
}

/// Windows narrower than this (points) fold the speed, "keep running" and the theme
/// into a menu, so that the top bar keeps to two short rows on a phone.
const FOLD: f32 = 760.0;

/// Windows narrower than this (points) fold the speed slider, "keep running" and the look
/// into "More" and keep the paces: the bar, with Listen, keeps to one row on a laptop's
/// 1280 points, where the page's skeleton draws it (index.html).
const FOLD_SPEED: f32 = 1400.0;

/// The top bar: the controls' toggle (on narrow windows or when the panel is hidden),
/// live or instant, the time controls, the lessons, the speed, the look and the
/// shortcuts' overlay.
pub fn top_bar(
    ui: &mut Ui,
    session: &mut Session,
    toggles: &mut Toggles,
    audio: &Audio,
    note: &Note,
) {
    let folded = ui.available_width() < FOLD;
    let speed_folded = ui.available_width() < FOLD_SPEED;
    ui.horizontal_wrapped(|ui| {
        ui.heading("hydroservo");
        if ui.available_width() < 900.0 || !toggles.controls {
            ui.toggle_value(&mut toggles.controls, "Controls")
                .on_hover_text("Show or hide the control panel");
        }
        ui.separator();
        mode_switch(ui, session);
        ui.separator();
        play_buttons(ui, session);
        ui.separator();
        audio::listen_controls(ui, session, audio, note);
        ui.separator();
        teach::lessons_menu(ui, session, &mut toggles.scenes);
        if folded {
            menu(ui, "More", &mut |ui| {
                pace_buttons(ui, session);
                speed_controls(ui, session);
                ui.separator();
                look_controls(ui, session);
            })
            .on_hover_text("The speed, keep running, and the look");
        } else if speed_folded {
            pace_buttons(ui, session);
            menu(ui, "More", &mut |ui| {
                speed_controls(ui, session);
                ui.separator();
                look_controls(ui, session);
            })
            .on_hover_text("The speed factor, keep running, and the look");
        } else {
            pace_buttons(ui, session);
            speed_controls(ui, session);
            ui.separator();
            menu(ui, "Look", &mut |ui| look_controls(ui, session))
                .on_hover_text("Light or dark, the projector look, the scale, full screen");
        }
        if ui
            .button("?")
            .on_hover_text("Keyboard shortcuts (?)")
            .clicked()
        {
            toggles.help = !toggles.help;
        }
    });
}

/// An embedded page's bar (`embed=1`): the time controls, and a link that opens the same
/// scenario on the whole page in a new tab.
pub fn embed_bar(ui: &mut Ui, session: &mut Session) {
    ui.horizontal_wrapped(|ui| {
        play_buttons(ui, session);
        ui.separator();
        let url = web::page_url(&session.full_page_link());
        ui.add(
            egui::Hyperlink::from_label_and_url("Open the whole page", url).open_in_new_tab(true),
        )
        .on_hover_text("This scenario in hydroservo's own page, with every control");
    });
}

/// The projector look, the scale of text and lines, the theme and full screen.
fn look_controls(ui: &mut Ui, session: &mut Session) {
    let mut prefs = *session.view().prefs();
    ui.checkbox(&mut prefs.projector, "Projector look (P)")
        .on_hover_text("Light, high contrast, thicker lines: for a lecture hall");
    ui.checkbox(&mut prefs.high_contrast, "High contrast")
        .on_hover_text("White on black, every control outlined, thicker lines (the page starts in it when the system asks for more contrast)");
    ui.add(
        egui::Slider::new(&mut prefs.scale, SCALE_RANGE.0..=SCALE_RANGE.1)
            .step_by(0.05)
            .text("Scale"),
    )
    .on_hover_text("The size of text and lines");
    ui.add_enabled_ui(!prefs.projector && !prefs.high_contrast, theme_choice);
    if ui
        .button("Full screen (F)")
        .on_hover_text("The page or window full screen, on or off")
        .clicked()
    {
        web::toggle_fullscreen(ui.ctx());
    }
    session.set_prefs(prefs);
}

/// PhET's three speeds over the slow-motion factor: a quarter, one or four of the loop's
/// oscillations a second.
fn pace_buttons(ui: &mut Ui, session: &mut Session) {
    let live = session.view().prefs().mode == ViewMode::Live;
    let Ok(plant) = session.bench().run().settings().plant() else {
        return;
    };
    let speed = session.view().prefs().speed;
    for (pace, label, tip) in [
        (
            Pace::Slow,
            "Slow",
            "A quarter of an oscillation a second (1)",
        ),
        (Pace::Normal, "Normal", "About one oscillation a second (2)"),
        (Pace::Fast, "Fast", "About four oscillations a second (3)"),
    ] {
        let s = pace_speed(pace, &plant);
        let on = (speed - s).abs() <= 1e-9 * s;
        if ui
            .add_enabled(live, egui::Button::selectable(on, label))
            .on_hover_text(tip)
            .clicked()
        {
            session.set_pace(pace);
        }
    }
}

/// Live or instant.
fn mode_switch(ui: &mut Ui, session: &mut Session) {
    let mut mode = session.view().prefs().mode;
    let live = ui
        .selectable_value(&mut mode, ViewMode::Live, "Live")
        .on_hover_text("Simulated time advances as the page runs, slowed down by the speed factor");
    super::hook::note_rect(ui.ctx(), "mode Live", live.rect);
    let instant = ui
        .selectable_value(&mut mode, ViewMode::Instant, "Instant")
        .on_hover_text("The whole run is computed at once whenever a setting changes");
    super::hook::note_rect(ui.ctx(), "mode Instant", instant.rect);
    if mode != session.view().prefs().mode {
        session.set_prefs(Prefs {
            mode,
            ..*session.view().prefs()
        });
    }
}

/// Play/pause, step and restart.
fn play_buttons(ui: &mut Ui, session: &mut Session) {
    let live = session.view().prefs().mode == ViewMode::Live;
    let label = if session.bench().run().playing() {
        "Pause"
    } else {
        "Play"
    };
    if ui
        .add_enabled(live, egui::Button::new(label))
        .on_hover_text("Start or stop the live simulation (space)")
        .clicked()
    {
        session.toggle_play();
    }
    if ui
        .add_enabled(live, egui::Button::new("Step"))
        .on_hover_text("Advance by one output interval and pause (S)")
        .clicked()
    {
        session.bench_mut().step();
    }
    if ui
        .add_enabled(live, egui::Button::new("Next switching"))
        .on_hover_text(
            "Advance to the run's next switching of the backlash or reversal, exactly (exact \
             integrator), and pause (N)",
        )
        .clicked()
    {
        session.bench_mut().step_to_next_event();
    }
    if ui
        .button("Restart")
        .on_hover_text("Start again from x0 at rest (R)")
        .clicked()
    {
        session.restart();
    }
    let what = if session.teaching().followed().is_some() {
        "Reset All: this step as it opened (Alt+R)"
    } else {
        "Reset All: the default scenario and view (Alt+R)"
    };
    if ui.button("Reset all").on_hover_text(what).clicked() {
        session.reset_all();
    }
}

/// The speed factor and "keep running" (live view).
fn speed_controls(ui: &mut Ui, session: &mut Session) {
    let live = session.view().prefs().mode == ViewMode::Live;
    let mut prefs = *session.view().prefs();
    ui.add_enabled(
        live,
        egui::Slider::new(&mut prefs.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
            .logarithmic(true)
            .text("sim s/s"),
    )
    .on_hover_text(
        "Slow-motion factor: simulated seconds per real second. The motion is \
         millisecond-scale; 0.01 shows 10 ms of simulated time per second.",
    );
    ui.add_enabled(
        live,
        egui::Checkbox::new(&mut prefs.keep_running, "Keep running"),
    )
    .on_hover_text(
        "A parameter change continues the motion from its current state instead of \
             restarting from x0",
    );
    session.set_prefs(prefs);
}

/// The tabs of the central area.
pub fn tab_bar(ui: &mut Ui, session: &mut Session) {
    ui.horizontal_wrapped(|ui| {
        let mut tab = session.view().prefs().tab;
        for (t, label, tip) in [
            (
                Tab::Both,
                "Time + phase",
                "The time plots beside the 3D phase-space view",
            ),
            (
                Tab::Time,
                "Time plots",
                "x(t), y(t) = dx/dt and z(t) = d²x/dt², stacked",
            ),
            (
                Tab::Phase,
                "Phase space",
                "The trajectory in (x, y, z) = (x, dx/dt, d²x/dt²), isometric, dashed where z < 0",
            ),
            (
                Tab::Projections,
                "Projections",
                "The diagrams y(x) and z(y), dashed where z = d²x/dt² < 0 (Figs. 8, 14)",
            ),
            (
                Tab::Motion,
                "Motion",
                "What explains the motion: the backlash's hysteresis loop, the return map, the event log",
            ),
            (
                Tab::Analysis,
                "Analysis",
                "The paper's tables and figures from the model, the stability map, sweeps and the describing function",
            ),
        ] {
            let r = ui.selectable_value(&mut tab, t, label).on_hover_text(tip);
            super::hook::note_rect(ui.ctx(), &format!("tab {label}"), r.rect);
        }
        session.view_mut().set_tab(tab);
    });
}

/// The status bar: simulated time, the run's status, the last export's outcome and the
/// link notice, each dismissable.
pub fn status_bar(ui: &mut Ui, session: &mut Session, note: &Note) {
    let run = session.bench().run();
    let status = run.status();
    let color = match status {
        Status::Diverged(_) | Status::Invalid(_) => ui.visuals().error_fg_color,
        Status::Completed => ui.visuals().text_color(),
        Status::Running | Status::Paused => ui.visuals().weak_text_color(),
    };
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("t = {:.3} ms", run.time() * 1e3));
        ui.separator();
        ui.colored_label(color, status.describe());
        if run.lagging() {
            ui.separator();
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "slower than the speed asks: the per-frame work limit is reached",
            );
        }
    });
    let exported = note.lock().clone();
    if let Some(text) = exported {
        ui.horizontal_wrapped(|ui| {
            ui.label(text);
            if ui.small_button("Dismiss").clicked() {
                *note.lock() = None;
            }
        });
    }
    if let Some(notice) = session.view().notice().map(str::to_owned) {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(ui.visuals().warn_fg_color, notice);
            if ui.small_button("Dismiss").clicked() {
                session.view_mut().dismiss_notice();
            }
        });
    }
}
