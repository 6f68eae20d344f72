//! Contract (issue 15), through kittest: the cursor is linked across the views. Hovering
//! x(t) marks that instant, and the 3D view's marker moves with it; clicking a row of the
//! event log marks its instant; the switching steps of the top bar and the Motion tab
//! land on the events; the ghosts of a drag stay drawn.

// Native only: it drives the UI through kittest.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::{Prefs, Tab, ViewMode};

fn app(link: &'static str, tab: Tab) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(move |cc| {
            let mut app = App::new(cc);
            let s = app.session_mut();
            s.open_link(link);
            s.set_prefs(Prefs {
                mode: ViewMode::Instant,
                tab,
                ..*s.view().prefs()
            });
            app
        });
    for _ in 0..3 {
        h.step();
    }
    h
}

fn centre(r: [f32; 4]) -> egui::Pos2 {
    egui::pos2(0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]))
}

/// Contract: hovering x(t) at two places marks those two instants, in order, and moves
/// the 3D view's cursor marker; leaving the plots leaves no hover.
#[test]
fn hovering_x_of_t_moves_the_3d_marker() {
    let mut h = app("order=3&h=2e-5&v=0.02&x0=1.4e-4&duration=0.02", Tab::Both);
    let ctx = h.ctx.clone();
    let report = h.state_mut().report(&ctx);
    let plot = report.plots["x(t)"];
    let at = |t_ms: f64| {
        let [x, y] = plot.screen(t_ms, 0.0);
        egui::pos2(x, y)
    };
    let mut marks = Vec::new();
    for t_ms in [5.0, 15.0] {
        h.event(egui::Event::PointerMoved(at(t_ms)));
        h.step();
        h.step();
        let t = h
            .state()
            .session()
            .bench()
            .cursor()
            .expect("a hovered instant");
        assert!((t * 1e3 - t_ms).abs() < 0.2, "hovered {t} s at {t_ms} ms");
        let r = h.state_mut().report(&ctx);
        assert_eq!(r.session.cursor.map(|c| c.t), Some(t));
        marks.push(r.widgets["Phase space cursor"]);
    }
    assert_ne!(marks[0], marks[1], "the 3D marker moved");
    let view = h.state_mut().report(&ctx).widgets["Phase space view"];
    let inside = |m: [f32; 4]| {
        let c = centre(m);
        c.x >= view[0] && c.x <= view[2] && c.y >= view[1] && c.y <= view[3]
    };
    assert!(marks.iter().all(|m| inside(*m)), "{marks:?} in {view:?}");
    h.event(egui::Event::PointerMoved(egui::pos2(1275.0, 795.0)));
    h.step();
    h.step();
    assert_eq!(
        h.state().session().bench().cursor(),
        None,
        "no hover, no cursor set"
    );
}

/// Contract: a click on a row of the event log marks that event's instant; "Next
/// switching" then steps the run (here restarted live) to its first event.
#[test]
fn clicking_an_event_row_marks_its_instant() {
    let mut h = app("order=3&h=2e-5&v=0.02&x0=1.4e-4&duration=0.02", Tab::Motion);
    let events = h.state().session().bench().run().events().to_vec();
    assert!(events.len() > 5);
    let e = events[3];
    h.get_by_label(&format!("{:.5}", e.t * 1e3)).click();
    h.step();
    h.step();
    assert_eq!(h.state().session().bench().cursor(), Some(e.t));
    // Live, from the start: the top bar's step lands on the first event.
    let s = h.state_mut().session_mut();
    s.set_prefs(Prefs {
        mode: ViewMode::Live,
        ..*s.view().prefs()
    });
    s.restart();
    h.step();
    // The top bar's (the Motion tab has one too).
    h.get_all_by_label("Next switching")
        .next()
        .expect("a button")
        .click();
    h.step();
    h.step();
    let now = h.state().session().bench().run().time();
    assert!(
        (now / events[0].t - 1.0).abs() < 1e-12,
        "{now} against {}",
        events[0].t
    );
    assert!(!h.state().session().bench().run().playing());
    h.get_by_label_contains("Now: ");
}

/// Contract: while a slider is dragged the runs it replaces stay as ghosts (at most
/// eight); a new drag starts a new family.
#[test]
fn a_drag_leaves_ghosts() {
    let mut h = app("order=3&h=2e-5&v=0.02&x0=1.0e-4&duration=0.01", Tab::Both);
    let ctx = h.ctx.clone();
    let rect = h.state_mut().report(&ctx).widgets["Initial displacement x0 (µm)"];
    let y = 0.5 * (rect[1] + rect[3]);
    let press = |h: &mut Harness<'static, App>, x: f32, pressed: bool| {
        h.event(egui::Event::PointerButton {
            pos: egui::pos2(x, y),
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    };
    let x0 = rect[0] + 40.0;
    h.event(egui::Event::PointerMoved(egui::pos2(x0, y)));
    h.step();
    press(&mut h, x0, true);
    h.step();
    for i in 1..=12 {
        h.event(egui::Event::PointerMoved(egui::pos2(
            x0 + 2.0 * i as f32,
            y,
        )));
        h.step();
    }
    let ghosts = h.state().session().bench().ghosts().len();
    assert!((3..=8).contains(&ghosts), "{ghosts} ghosts");
    press(&mut h, x0 + 24.0, false);
    h.step();
    assert_eq!(
        h.state().session().bench().ghosts().len(),
        ghosts,
        "they stay after the drag"
    );
    h.get_by_label_contains("earlier runs of this drag");
}

/// Contract: the ghost of a run that diverged, drawn at the scale of the small run that
/// replaced it, reaches far outside the views; it costs only the part that shows (its
/// dashes are clipped before they are made: unclipped, it was millions of shapes and
/// exhausted the memory of the 32-bit browser page).
#[test]
fn a_diverged_ghost_costs_what_it_shows() {
    // Live, so that the run replacing it starts small (a point).
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|cc| {
            let mut app = App::new(cc);
            let s = app.session_mut();
            s.open_link("order=3&h=2e-5&v=0.02&x0=4e-4&duration=0.2");
            s.set_prefs(Prefs {
                speed: hydroservo::session::prefs::SPEED_RANGE.1,
                ..*s.view().prefs()
            });
            app
        });
    for _ in 0..2000 {
        if h.state().session().bench().run().finished() {
            break;
        }
        h.step();
    }
    assert!(
        h.state().session().bench().run().finished(),
        "the run did not stop"
    );
    let ctx = h.ctx.clone();
    let rect = h.state_mut().report(&ctx).widgets["Initial displacement x0 (µm)"];
    let at = egui::pos2(rect[0] + 90.0, 0.5 * (rect[1] + rect[3]));
    h.event(egui::Event::PointerMoved(at));
    h.step();
    h.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    h.event(egui::Event::PointerMoved(at + egui::vec2(1.0, 0.0)));
    h.step();
    assert!(
        !h.state().session().bench().ghosts().is_empty(),
        "the diverged run is not a ghost"
    );
    let shapes = h.output().shapes.len();
    assert!(shapes < 100_000, "{shapes} shapes in one frame");
}
