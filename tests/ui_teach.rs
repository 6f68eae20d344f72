//! Contract (issue 13), through kittest: every lesson step renders with every glyph it
//! needs; a question hides the run until it is answered and then shows the verdict with
//! the prediction drawn; the projector look and the scale change the look; Reset All
//! restores the step; the shortcuts work; the lecture scenes dialog adds, imports (a
//! dropped file) and refuses a bad file without losing anything.

// Native only: it drives the UI through kittest.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::scene::Ask;
use hydroservo::session::teach::{Answer, Outcome, truth};
use hydroservo::session::{Link, Readouts, Settings, lessons};
use hydroservo::ui::SHORTCUTS;

const WIDE: egui::Vec2 = egui::vec2(1280.0, 800.0);
const PHONE: egui::Vec2 = egui::vec2(390.0, 844.0);

fn app(size: egui::Vec2) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|cc| App::new(cc));
    h.step();
    h
}

fn open(h: &mut Harness<'static, App>, id: &str, step: usize) {
    assert!(h.state_mut().session_mut().open_lesson(id, step));
    for _ in 0..3 {
        h.step();
    }
}

/// Contract: the fonts have every character of every lesson's texts and of the shortcuts'
/// overlay (a missing glyph draws as a box).
#[test]
fn every_lesson_text_has_its_glyphs() {
    let h = app(WIDE);
    let mut texts: Vec<String> = Vec::new();
    for l in lessons::all() {
        texts.extend([l.title.clone(), l.summary.clone()]);
        for s in &l.scenes {
            texts.extend([s.title.clone(), s.caption.clone(), s.details.clone()]);
            texts.extend(s.question.iter().map(|q| q.prompt.clone()));
        }
    }
    for s in &SHORTCUTS {
        texts.extend([s.keys.to_owned(), s.what.to_owned()]);
    }
    texts.extend(["Back", "Next", "Right.", "Not quite.", "× h"].map(str::to_owned));
    texts.extend(Outcome::ALL.map(|o| o.label().to_owned()));
    let font = egui::FontId::proportional(14.0);
    let missing: Vec<char> = h.ctx.fonts_mut(|f| {
        let mut m: Vec<char> = texts
            .iter()
            .flat_map(|t| t.chars())
            .filter(|&c| !c.is_whitespace() && !f.has_glyph(&font, c))
            .collect();
        m.sort_unstable();
        m.dedup();
        m
    });
    assert!(missing.is_empty(), "no glyph for {missing:?}");
}

/// The model's answer to the step's question, as the student would enter it.
fn right_answer(h: &Harness<'static, App>) -> Answer {
    let t = h.state().session().teaching().followed().unwrap();
    let q = t.scene().question.clone().unwrap();
    let s = *h.state().session().bench().settings();
    truth(q.ask, &s, &Readouts::compute(&s).unwrap())
        .unwrap()
        .value
}

/// Contract: every step of every lesson opens with its words in the lesson panel; a step
/// with a question shows the question card and no plot until it is answered through the
/// card, then the verdict and the run.
#[test]
fn every_step_renders_and_every_question_is_answered_in_the_ui() {
    let mut h = app(WIDE);
    for l in lessons::all() {
        for (i, scene) in l.scenes.iter().enumerate() {
            open(&mut h, &l.id, i);
            let at = format!("{} step {}", l.id, i + 1);
            h.get_by_label(&scene.title);
            h.get_by_label(&format!("Step {} of {}", i + 1, l.scenes.len()));
            let want = Link::parse(&scene.link, &Link::default()).unwrap().settings;
            assert_eq!(
                *h.state().session().bench().settings(),
                want,
                "{at}: drawing the step changed its scenario"
            );
            let Some(q) = &scene.question else {
                assert!(h.query_by_label("Predict first").is_none(), "{at}");
                continue;
            };
            h.get_by_label("Predict first");
            assert!(
                h.query_by_label("Show x_k").is_none(),
                "{at}: the plots show"
            );
            assert!(
                h.query_by_label("Critical x0 (µm)").is_none(),
                "{at}: the readouts give the answer away"
            );
            match (q.ask, right_answer(&h)) {
                (Ask::Fate, Answer::Fate(o)) => h.get_by_label(o.label()).click(),
                (Ask::Cause { .. }, Answer::Cause(c)) => h.get_by_label(c.label()).click(),
                (Ask::Number { .. }, Answer::Number(v)) => {
                    h.get_by_role(egui::accesskit::Role::TextInput).click();
                    h.step();
                    h.get_by_role(egui::accesskit::Role::TextInput)
                        .type_text(&format!("{v:.4}"));
                    h.step();
                    h.get_by_label("Commit").click();
                }
                (Ask::Boundary, Answer::Boundary(x0c)) => {
                    let s = *h.state().session().bench().settings();
                    h.state_mut().session_mut().set_settings(Settings {
                        x0: x0c * 1.02,
                        ..s
                    });
                    h.step();
                    h.get_by_label_contains("Commit: the boundary is at")
                        .click();
                }
                other => panic!("{at}: {other:?}"),
            }
            for _ in 0..3 {
                h.step();
            }
            let verdict = h
                .state()
                .session()
                .teaching()
                .followed()
                .unwrap()
                .verdict
                .clone();
            assert!(
                verdict.as_ref().is_some_and(|v| v.right),
                "{at}: {verdict:?}"
            );
            h.get_by_label("Right.");
            assert!(h.query_by_label("Predict first").is_none(), "{at}");
            assert!(h.state().session().bench().run().playing(), "{at}");
        }
    }
}

/// Contract: a wrong fate is told as such, with both answers; "Try again" hides the run.
#[test]
fn a_wrong_prediction_is_told_and_can_be_retried() {
    let mut h = app(WIDE);
    open(&mut h, "third-order", 1);
    let Answer::Fate(right) = right_answer(&h) else {
        panic!("a fate question")
    };
    let wrong = Outcome::ALL.into_iter().find(|o| *o != right).unwrap();
    h.get_by_label(wrong.label()).click();
    h.step();
    h.step();
    h.get_by_label("Not quite.");
    h.get_by_label_contains(&format!("You said it {}", wrong.label()));
    h.get_by_label("Try again").click();
    h.step();
    h.step();
    h.get_by_label("Predict first");
}

/// Contract: after a number question the x(t) plot draws the prediction and the model's
/// answer; the lesson's step in both sizes and the projector look are as committed.
#[test]
fn a_question_step_looks_as_committed() {
    let mut h = app(WIDE);
    open(&mut h, "second-order", 2);
    h.try_snapshot("teach_question_wide").unwrap();
    h.get_by_role(egui::accesskit::Role::TextInput).click();
    h.step();
    h.get_by_role(egui::accesskit::Role::TextInput)
        .type_text("30");
    h.step();
    h.get_by_label("Commit").click();
    h.step();
    h.hover_at(egui::pos2(5.0, 795.0));
    let s = h.state_mut().session_mut();
    s.view_mut().set_tab(hydroservo::session::Tab::Time);
    s.bench_mut().run_mut().run_to_end();
    for _ in 0..4 {
        h.step();
    }
    h.get_by_label("your amplitude");
    h.get_by_label("limit cycle");
    h.try_snapshot("teach_verdict_wide").unwrap();
    let mut phone = app(PHONE);
    open(&mut phone, "third-order", 2);
    phone.try_snapshot("teach_boundary_phone").unwrap();
}

/// Contract: P turns the projector look on (light, black text, thicker lines) and off
/// (the theme given back); the scale sets egui's zoom.
#[test]
fn the_projector_look_and_the_scale() {
    let mut h = app(WIDE);
    open(&mut h, "paper", 5);
    h.key_press(egui::Key::P);
    h.step();
    h.step();
    assert!(h.state().session().view().prefs().projector);
    let v = h.ctx.global_style().visuals.clone();
    assert_eq!(v.override_text_color, Some(egui::Color32::BLACK));
    assert_eq!(v.panel_fill, egui::Color32::WHITE);
    let s = h.state_mut().session_mut();
    let prefs = hydroservo::session::Prefs {
        scale: 1.5,
        ..*s.view().prefs()
    };
    s.set_prefs(prefs);
    s.bench_mut().run_mut().run_to_end();
    for _ in 0..6 {
        h.step();
    }
    assert!((h.ctx.zoom_factor() - 1.5).abs() < 1e-6);
    h.try_snapshot("teach_projector_wide").unwrap();
    h.key_press(egui::Key::P);
    h.step();
    h.step();
    assert_eq!(h.ctx.global_style().visuals.override_text_color, None);
}

/// Contract: Reset All (button or Alt+R) puts the step back as it opened; Page Down and
/// Page Up step through the lesson; "?" opens the shortcuts and Esc closes them; 1, 2, 3
/// set the pace.
#[test]
fn reset_all_and_the_shortcuts() {
    let mut h = app(WIDE);
    open(&mut h, "backlash", 0);
    let step = *h.state().session().bench().settings();
    let s = h.state_mut().session_mut();
    s.set_settings(Settings { h: 3e-4, ..step });
    h.step();
    h.get_by_label("Reset all").click();
    h.step();
    assert_eq!(*h.state().session().bench().settings(), step);
    h.state_mut()
        .session_mut()
        .set_settings(Settings { h: 3e-4, ..step });
    h.key_press_modifiers(egui::Modifiers::ALT, egui::Key::R);
    h.step();
    assert_eq!(*h.state().session().bench().settings(), step, "Alt+R");
    h.key_press(egui::Key::PageDown);
    h.step();
    assert_eq!(h.state().session().teaching().followed().unwrap().step, 1);
    h.key_press(egui::Key::PageUp);
    h.step();
    assert_eq!(h.state().session().teaching().followed().unwrap().step, 0);
    h.key_press(egui::Key::Questionmark);
    h.step();
    h.step();
    h.get_by_label("Keyboard shortcuts");
    h.key_press(egui::Key::Escape);
    h.step();
    h.step();
    assert!(h.query_by_label("Keyboard shortcuts").is_none());
    // On a phone the list fits the screen's width, and its Close button closes it.
    let mut phone = app(PHONE);
    phone.key_press(egui::Key::Questionmark);
    phone.step();
    phone.step();
    phone.try_snapshot("help_dialog_phone").unwrap();
    phone.get_by_label("Close").click();
    phone.step();
    phone.step();
    assert!(phone.query_by_label("Keyboard shortcuts").is_none());
    let before = h.state().session().view().prefs().speed;
    h.key_press(egui::Key::Num3);
    h.step();
    let fast = h.state().session().view().prefs().speed;
    h.key_press(egui::Key::Num1);
    h.step();
    let slow = h.state().session().view().prefs().speed;
    assert!(
        (fast / slow - 16.0).abs() < 1e-9,
        "{fast} {slow} (was {before})"
    );
    let playing = h.state().session().bench().run().playing();
    h.key_press(egui::Key::Space);
    h.step();
    assert_ne!(h.state().session().bench().run().playing(), playing);
}

/// A file dropped on the window, as eframe reports it.
#[derive(Debug)]
struct Dropped(std::path::PathBuf, Vec<u8>);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        Ok(self.1.clone())
    }
}

fn drop_file(h: &mut Harness<'static, App>, name: &str, text: &str) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(
            name.into(),
            text.as_bytes().to_vec(),
        )));
    h.step();
    h.step();
}

/// Contract: the scenes dialog adds the current view as a scene; a dropped scene file
/// replaces the lecture; a bad one is refused by name and changes nothing.
#[test]
fn the_scenes_dialog_adds_and_imports() {
    let mut h = app(WIDE);
    h.get_by_label("Lessons").click();
    h.step();
    h.step();
    h.get_by_label("Lecture scenes…").click();
    h.step();
    h.step();
    h.get_by_label("Lecture scenes");
    h.get_by_label("Scene title").click();
    h.step();
    h.get_by_label("Scene title").type_text("Growth");
    h.step();
    h.get_by_label("Add scene").click();
    h.step();
    h.step();
    assert_eq!(h.state().session().teaching().lecture().scenes.len(), 1);
    h.get_by_label("1. Growth");
    h.try_snapshot("scenes_dialog_wide").unwrap();
    let file = lessons::find("backlash").unwrap().to_json();
    drop_file(&mut h, "backlash.json", &file);
    h.get_by_label_contains("Imported 4 scenes from backlash.json");
    let lecture = h.state().session().teaching().lecture().clone();
    drop_file(&mut h, "broken.json", "{ \"format\": ");
    h.get_by_label_contains("broken.json was not imported");
    assert_eq!(*h.state().session().teaching().lecture(), lecture);
    // The lesson's first scene, as a link, opens what the lesson does.
    let link = &lecture.scenes[0].link;
    let want = Link::parse(link, &Link::default()).unwrap();
    h.get_by_label("Present").click();
    h.step();
    assert_eq!(*h.state().session().bench().settings(), want.settings);
}
