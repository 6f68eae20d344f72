//! Teaching in the UI: the lesson picker, the lesson panel (step, caption, details on
//! demand, the verdict) and the question card that stands in for the hidden run.

use egui::{RichText, Ui};

use crate::session::Session;
use crate::session::scene::{Ask, Question};
use crate::session::teach::{Answer, Outcome, Verdict};

/// Windows at least this wide (points) show the lesson beside the views; narrower ones
/// above them.
pub const BESIDE: f32 = 1100.0;

/// The Lessons menu: each lesson (its summary as the tooltip) from its first step; and,
/// in a sequence, leaving it.
pub fn lessons_menu(ui: &mut Ui, session: &mut Session, show_scenes: &mut bool) {
    super::popup::menu(ui, "Lessons", &mut |ui| {
        for l in session.teaching().lessons() {
            if ui.button(&l.title).on_hover_text(&l.summary).clicked() {
                let id = l.id.clone();
                session.open_lesson(&id, 0);
                ui.close();
            }
        }
        ui.separator();
        if ui
            .button("Lecture scenes…")
            .on_hover_text("Save views as scenes of your own lecture, present and share them")
            .clicked()
        {
            *show_scenes = true;
            ui.close();
        }
        if session.teaching().followed().is_some() && ui.button("Leave the lesson").clicked() {
            session.leave_sequence();
            ui.close();
        }
    })
    .on_hover_text("Lessons that follow the paper's story, step by step");
}

/// The lesson panel: beside the views on wide windows, above them on narrow ones. Nothing
/// when no sequence is followed.
pub fn lesson_panel(ui: &mut Ui, session: &mut Session) {
    if session.teaching().followed().is_none() {
        return;
    }
    if ui.available_width() >= BESIDE {
        egui::Panel::right("lesson")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| lesson_body(ui, session));
            });
    } else {
        let max = (ui.available_height() * 0.4).max(120.0);
        egui::Panel::top("lesson").show(ui, |ui| {
            egui::ScrollArea::vertical()
                .max_height(max)
                .min_scrolled_height(max)
                .show(ui, |ui| lesson_body(ui, session));
        });
    }
}

/// The lesson's title, the step and its words, back and next, the verdict.
fn lesson_body(ui: &mut Ui, session: &mut Session) {
    let Some(t) = session.teaching().followed() else {
        return;
    };
    let (title, step, steps) = (t.sequence.title.clone(), t.step, t.steps());
    let scene = t.scene().clone();
    let verdict = t.verdict.clone();
    let unanswerable = t.unanswerable.clone();
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new(title).strong());
        if ui
            .small_button("Leave")
            .on_hover_text("Leave the lesson; the scenario stays")
            .clicked()
        {
            session.leave_sequence();
        }
    });
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(step > 0, egui::Button::new("Back"))
            .on_hover_text("The step before (Page Up)")
            .clicked()
        {
            session.previous_step();
        }
        ui.label(format!("Step {} of {steps}", step + 1));
        if ui
            .add_enabled(step + 1 < steps, egui::Button::new("Next"))
            .on_hover_text("The next step (Page Down)")
            .clicked()
        {
            session.next_step();
        }
    });
    ui.heading(&scene.title);
    ui.label(&scene.caption);
    if !scene.details.is_empty() {
        egui::CollapsingHeader::new("More")
            .id_salt(("details", step))
            .show(ui, |ui| ui.label(&scene.details));
    }
    if let Some(q) = &scene.question {
        ui.separator();
        ui.label(RichText::new(&q.prompt).strong());
        match (&verdict, &unanswerable) {
            (Some(v), _) => verdict_ui(ui, session, v),
            (None, Some(why)) => {
                ui.colored_label(
                    ui.visuals().warn_fg_color,
                    format!("This scenario cannot answer the question: {why}."),
                );
            }
            (None, None) => {
                ui.label(RichText::new("Answer it over the hidden run.").weak());
            }
        }
    }
}

/// The verdict: right or not, the two answers, and why; a retry.
fn verdict_ui(ui: &mut Ui, session: &mut Session, v: &Verdict) {
    let (mark, color) = if v.right {
        ("Right.", crate::ui::theme::right_colour(ui.visuals()))
    } else {
        ("Not quite.", ui.visuals().error_fg_color)
    };
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(color, RichText::new(mark).strong());
        ui.label(&v.line);
    });
    ui.label(format!("Why: {}.", v.truth.why));
    if ui
        .button("Try again")
        .on_hover_text("Hide the run and ask again")
        .clicked()
        && let Some(step) = session.teaching().followed().map(|t| t.step)
    {
        session.go_to_step(step);
    }
}

/// The card that stands in for the views while the step's question is unanswered: the
/// question, and the choices to commit to.
pub fn question_card(ui: &mut Ui, session: &mut Session) {
    let Some(q) = session
        .teaching()
        .followed()
        .and_then(|t| t.scene().question.clone())
    else {
        return;
    };
    super::hook::note_rect(ui.ctx(), "Question", ui.max_rect());
    ui.vertical_centered(|ui| {
        ui.add_space((ui.available_height() * 0.15).min(80.0));
        ui.heading("Predict first");
        ui.label(RichText::new("The run is hidden until you commit to an answer.").weak());
        ui.add_space(12.0);
        ui.label(RichText::new(&q.prompt).size(20.0).strong());
        ui.add_space(12.0);
        answer_ui(ui, session, &q);
    });
}

/// The ways to answer a question.
fn answer_ui(ui: &mut Ui, session: &mut Session, q: &Question) {
    match q.ask {
        Ask::Fate => {
            for o in Outcome::ALL {
                let b = egui::Button::new(RichText::new(o.label()).size(18.0))
                    .min_size(egui::vec2(220.0, 0.0));
                if ui.add(b).clicked() {
                    session.predict(Answer::Fate(o));
                }
                ui.add_space(4.0);
            }
        }
        Ask::Cause { finding } => {
            for &c in finding.causes() {
                let b = egui::Button::new(RichText::new(c.label()).size(18.0))
                    .min_size(egui::vec2(220.0, 0.0));
                if ui.add(b).clicked() {
                    session.predict(Answer::Cause(c));
                }
                ui.add_space(4.0);
            }
        }
        Ask::Number { quantity } => {
            // One answer a step shown: a new step (or a retry) starts empty.
            let id = egui::Id::unique("hydroservo::teach::number")
                .with(session.teaching().scene_generation());
            let mut text = ui.data_mut(|d| d.get_temp::<String>(id).unwrap_or_default());
            let value = text.trim().replace(',', ".").parse::<f64>().ok();
            let ok = value.is_some_and(|v| v.is_finite() && (quantity.signed() || v > 0.0));
            ui.allocate_ui(egui::vec2(240.0, 30.0), |ui| {
                ui.horizontal(|ui| {
                    let edit = ui.add(
                        egui::TextEdit::singleline(&mut text)
                            .desired_width(100.0)
                            .hint_text("a number"),
                    );
                    ui.label(quantity.unit());
                    let commit = ui.add_enabled(ok, egui::Button::new("Commit"));
                    let entered =
                        edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    if ok
                        && (commit.clicked() || entered)
                        && let Some(v) = value
                    {
                        session.predict(Answer::Number(v));
                    }
                })
            });
            if !ok && !text.trim().is_empty() {
                let want = if quantity.signed() {
                    "Enter a number (with its sign)."
                } else {
                    "Enter a positive number."
                };
                ui.colored_label(ui.visuals().error_fg_color, want);
            }
            ui.data_mut(|d| d.insert_temp(id, text));
        }
        Ask::Boundary => {
            let s = *session.bench().settings();
            let mut x0 = s.x0 * 1e6;
            let span = super::controls::x0_span(s.h);
            let moved = ui
                .add(egui::Slider::new(&mut x0, 0.0..=span).text("x0 (µm)"))
                .on_hover_text("Where you think decay turns into growth")
                .changed();
            // Only a move sets x0 (µm and back is not exact in floating point).
            if moved {
                session.set_settings(crate::session::Settings { x0: x0 * 1e-6, ..s });
            }
            let s = *session.bench().settings();
            ui.label(format!(
                "x0 = {:.1} µm = {:.2}·h (the x0 slider of the controls sets it too).",
                s.x0 * 1e6,
                s.x0 / s.h.max(f64::MIN_POSITIVE)
            ));
            if ui
                .button(
                    RichText::new(format!("Commit: the boundary is at {:.1} µm", s.x0 * 1e6))
                        .size(18.0),
                )
                .clicked()
            {
                session.predict(Answer::Boundary(s.x0.abs()));
            }
        }
    }
}
