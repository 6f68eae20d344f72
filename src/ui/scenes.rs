//! The lecturer's scenes dialog: save the current view as a scene with a caption, reorder
//! and delete scenes, present them, export and import them as a file (or drop one on the
//! window), and copy one link that opens them all.

use egui::{RichText, Ui};

use super::export::{self, Note};
use super::web;
use crate::session::Session;
use crate::session::file::{Arrived, FileKind, ImportError, Received};
use crate::session::teach::Source;

/// What the window keeps between frames.
#[derive(Default)]
pub struct ScenesUi {
    /// The window is open.
    pub open: bool,
    /// The new scene's title and caption, as typed.
    title: String,
    caption: String,
    /// A scene file pasted in.
    pasted: String,
    /// The outcome of the last import, copy or export (error, words).
    message: Option<(bool, String)>,
}

impl ScenesUi {
    /// The outcome of the last import, copy or export: whether it is an error, its words.
    pub fn message(&self) -> Option<&(bool, String)> {
        self.message.as_ref()
    }

    /// Says the outcome of an action in the window.
    fn say(&mut self, error: bool, text: impl Into<String>) {
        self.message = Some((error, text.into()));
    }
}

/// Says in the dialog, and opens it, what became of the scene file `name` taken in.
pub fn imported(state: &mut ScenesUi, name: &str, outcome: Result<usize, ImportError>) {
    state.open = true;
    match outcome {
        Ok(n) => state.say(false, format!("Imported {n} scenes from {name}.")),
        Err(e) => state.say(true, format!("{name} was not imported: {e}")),
    }
}

/// The lecture scenes dialog (while open).
pub fn window(ctx: &egui::Context, session: &mut Session, state: &mut ScenesUi, note: &Note) {
    let mut open = state.open;
    super::popup::dialog(ctx, "Lecture scenes", &mut open, 460.0, |ui| {
        body(ui, session, state, note);
    });
    state.open = open;
}

fn body(ui: &mut Ui, session: &mut Session, state: &mut ScenesUi, note: &Note) {
    let mut title = session.teaching().lecture().title.clone();
    ui.horizontal(|ui| {
        let l = ui.label("Lecture");
        ui.text_edit_singleline(&mut title).labelled_by(l.id);
    });
    session.teaching_mut().lecture_mut().set_title(&title);
    ui.separator();
    ui.label(RichText::new("Save what is shown now as a scene").strong());
    ui.horizontal(|ui| {
        let l = ui.label("Scene title");
        ui.text_edit_singleline(&mut state.title).labelled_by(l.id);
    });
    let l = ui.label("Caption");
    ui.add(
        egui::TextEdit::multiline(&mut state.caption)
            .desired_rows(2)
            .hint_text("What to look at, in a sentence or two"),
    )
    .labelled_by(l.id);
    if ui
        .add_enabled(
            !state.title.trim().is_empty(),
            egui::Button::new("Add scene"),
        )
        .on_hover_text("The scenario, the tab, the camera and the panels shown, with your words")
        .clicked()
    {
        if session.add_scene(state.title.trim(), state.caption.trim()) {
            state.title.clear();
            state.caption.clear();
            state.message = None;
        } else {
            state.say(true, "The lecture is full.");
        }
    }
    ui.separator();
    scene_list(ui, session);
    ui.separator();
    actions(ui, session, state, note);
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Open scene file…")
            .on_hover_text("Replaces the lecture's scenes by a file's; a file that cannot be read changes nothing")
            .clicked()
        {
            super::files::choose(ui.ctx(), FileKind::Scenes);
        }
        ui.label("or drop a scene file (.json) on the page, or paste one here:");
    });
    let l = ui.label("Scene file's text");
    ui.add(
        egui::TextEdit::multiline(&mut state.pasted)
            .desired_rows(2)
            .hint_text("{ \"format\": \"hydroservo-scenes/1\", … }"),
    )
    .labelled_by(l.id);
    if ui
        .add_enabled(!state.pasted.trim().is_empty(), egui::Button::new("Import"))
        .on_hover_text("Replaces the lecture's scenes; a file that cannot be read changes nothing")
        .clicked()
    {
        let pasted = Arrived {
            name: "the text pasted".to_owned(),
            kind: FileKind::Scenes,
            contents: Ok(state.pasted.clone().into_bytes()),
        };
        match session.receive(pasted) {
            Received::Scenes(Ok(n)) => {
                state.pasted.clear();
                state.say(false, format!("Imported {n} scenes."));
            }
            Received::Scenes(Err(e)) => state.say(true, format!("Not imported: {e}")),
            Received::Record(_) => {}
        }
    }
    if let Some((error, text)) = &state.message {
        let color = if *error {
            ui.visuals().error_fg_color
        } else {
            ui.visuals().text_color()
        };
        ui.colored_label(color, text);
    }
}

/// The scenes, each with show, up, down and delete.
fn scene_list(ui: &mut Ui, session: &mut Session) {
    let n = session.teaching().lecture().scenes.len();
    if n == 0 {
        ui.label(RichText::new("No scenes yet.").weak());
        return;
    }
    let presenting = session
        .teaching()
        .followed()
        .filter(|t| t.source == Source::Lecture)
        .map(|t| t.step);
    for i in 0..n {
        let scene = session.teaching().lecture().scenes[i].clone();
        ui.horizontal_wrapped(|ui| {
            let label = format!("{}. {}", i + 1, scene.title);
            let text = if presenting == Some(i) {
                RichText::new(label).strong().underline()
            } else {
                RichText::new(label).strong()
            };
            ui.label(text).on_hover_text(&scene.caption);
            if ui
                .small_button("Show")
                .on_hover_text("Present from this scene")
                .clicked()
            {
                session.present_lecture();
                session.go_to_step(i);
            }
            if ui
                .add_enabled(i > 0, egui::Button::new("Up").small())
                .clicked()
            {
                session.teaching_mut().lecture_mut().move_scene(i, true);
            }
            if ui
                .add_enabled(i + 1 < n, egui::Button::new("Down").small())
                .clicked()
            {
                session.teaching_mut().lecture_mut().move_scene(i, false);
            }
            if ui.small_button("Delete").clicked() {
                session.teaching_mut().lecture_mut().remove_scene(i);
            }
        });
    }
}

/// Present, export, copy the link.
fn actions(ui: &mut Ui, session: &mut Session, state: &mut ScenesUi, note: &Note) {
    let any = !session.teaching().lecture().scenes.is_empty();
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(any, egui::Button::new("Present"))
            .on_hover_text("Step through the scenes like a lesson (Page Down, Page Up)")
            .clicked()
        {
            session.present_lecture();
        }
        if ui
            .add_enabled(any, egui::Button::new("Export file"))
            .on_hover_text("The scenes as a JSON file, to keep or to send")
            .clicked()
            && let Some(json) = session.teaching().lecture().export()
        {
            let outcome =
                match export::save_bytes("lecture.json", json.as_bytes(), "application/json") {
                    Ok(place) => format!("Saved lecture.json: {place}"),
                    Err(e) => format!("lecture.json failed: {e}"),
                };
            *note.lock() = Some(outcome);
        }
        if ui
            .add_enabled(any, egui::Button::new("Copy link"))
            .on_hover_text("One link that opens all the scenes, for the students")
            .clicked()
            && let Some(link) = session.teaching().lecture().link()
        {
            let url = web::page_url(&link);
            ui.ctx().copy_text(url.clone());
            state.say(false, format!("Copied a link of {} characters.", url.len()));
        }
    });
}
