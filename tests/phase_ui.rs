//! Headless tests of the phase-space view: the camera follows drags, double-click and
//! the snap buttons; the figure sets pin their three runs.

// Native only: it drives the UI (kittest) or runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]

use egui::{Event, Modifiers, PointerButton, Pos2, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::Tab;
use hydroservo::session::phase::{Camera, Plane, RADIANS_PER_PIXEL};
use hydroservo::session::{Prefs, ViewMode};

fn harness() -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|cc| App::new(cc));
    let prefs = Prefs {
        mode: ViewMode::Instant,
        tab: Tab::Phase,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.step();
    h.step();
    h
}

fn camera(h: &Harness<'_, App>) -> Camera {
    h.state().session().view().prefs().phase.camera
}

fn view_centre(h: &Harness<'_, App>) -> Pos2 {
    h.get_by_label("Phase space view").rect().center()
}

fn button(h: &Harness<'_, App>, pos: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::default(),
    });
}

/// Contract: dragging on the view rotates the camera by the drag (yaw by −dx, pitch by
/// dy, at RADIANS_PER_PIXEL); a double-click returns to the isometric view.
#[test]
fn drag_rotates_and_double_click_resets() {
    let mut h = harness();
    assert_eq!(camera(&h), Camera::isometric());
    let c = view_centre(&h);
    h.event(Event::PointerMoved(c));
    button(&h, c, true);
    h.step();
    for k in 1..=10 {
        h.event(Event::PointerMoved(
            c + vec2(6.0 * k as f32, -2.0 * k as f32),
        ));
        h.step();
    }
    button(&h, c + vec2(60.0, -20.0), false);
    h.step();
    let cam = camera(&h);
    let iso = Camera::isometric();
    assert_ne!(cam, iso, "the drag turned the camera");
    // The drag counts from the moment it is recognised (egui needs a few pixels of motion),
    // so the rotation is at most the whole drag and in its direction.
    let dyaw = iso.yaw - cam.yaw;
    let dpitch = cam.pitch - iso.pitch;
    assert!(
        dyaw > 0.0 && dyaw <= 60.0 * RADIANS_PER_PIXEL + 1e-9,
        "yaw moved by {dyaw}"
    );
    assert!(
        (-20.0 * RADIANS_PER_PIXEL - 1e-9..0.0).contains(&dpitch),
        "pitch moved by {dpitch}"
    );

    for _ in 0..2 {
        h.event(Event::PointerMoved(c));
        button(&h, c, true);
        button(&h, c, false);
    }
    h.step();
    h.step();
    assert_eq!(camera(&h).yaw, iso.yaw);
    assert_eq!(camera(&h).pitch, iso.pitch);
}

/// Contract: the snap buttons look square on at their planes; "Isometric" returns.
#[test]
fn snap_buttons_set_the_camera() {
    let mut h = harness();
    for (label, plane) in [
        ("x–y plane", Plane::XY),
        ("y–z plane", Plane::YZ),
        ("x–z plane", Plane::XZ),
    ] {
        h.get_by_label(label).click();
        h.step();
        h.step();
        assert_eq!(camera(&h), Camera::isometric().snapped(plane), "{label}");
    }
    h.get_by_label("Isometric").click();
    h.step();
    h.step();
    assert_eq!(camera(&h), Camera::isometric());
}

/// Contract: scrolling over the view zooms it.
#[test]
fn scroll_zooms() {
    let mut h = harness();
    let c = view_centre(&h);
    h.event(Event::PointerMoved(c));
    h.step();
    h.event(Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        modifiers: Modifiers::default(),
        source: egui::MouseWheelSource::Wheel,
    });
    for _ in 0..20 {
        h.step();
    }
    assert!(camera(&h).zoom > 1.05, "zoom {}", camera(&h).zoom);
}

/// Contract: "Fig. 15 set" pins the three runs of Figs. 13a–c and loads 13b; the legend
/// names them.
#[test]
fn figure_set_pins_three_runs() {
    let mut h = harness();
    h.get_by_label("Fig. 15 set").click();
    h.step();
    h.step();
    let names: Vec<&str> = h
        .state()
        .session()
        .bench()
        .pinned()
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(names, ["a: stable", "b: limit", "c: unstable"]);
    assert!((h.state().session().bench().settings().x0 - 110.2e-6).abs() < 1e-15);
    assert!(
        h.state()
            .session()
            .bench()
            .pinned()
            .iter()
            .all(|p| p.samples.len() > 100)
    );
    h.get_by_label("Clear pinned").click();
    h.step();
    h.step();
    assert!(h.state().session().bench().pinned().is_empty());
}

/// Contract: every tab opens and draws without a missing glyph (kittest fails on one).
#[test]
fn every_tab_opens() {
    let mut h = harness();
    for tab in ["Time plots", "Phase space", "Projections", "Time + phase"] {
        h.get_by_label(tab).click();
        h.step();
        h.step();
    }
    assert_eq!(h.state().session().view().prefs().tab, Tab::Both);
    h.get_by_label("Phase space view");
    // Their tooltips draw too (kittest fails on a glyph the fonts lack).
    for tab in [
        "Time plots",
        "Phase space",
        "Projections",
        "x–y plane",
        "y–z plane",
        "Shadows",
    ] {
        h.get_by_label(tab).hover();
        for _ in 0..40 {
            h.step();
        }
    }
}

/// Contract: clicking a legend entry of the 3D view hides that trace in the phase views
/// (the 2D projections follow the same selection); clicking again shows it.
#[test]
fn legend_selects_traces() {
    let mut h = harness();
    h.get_by_label("Fig. 9 set").click();
    h.step();
    h.step();
    let rect = h.get_by_label("Phase space view").rect();
    // The second legend row is the first pinned run.
    let row = egui::pos2(rect.left() + 30.0, rect.top() + 14.0 + 18.0);
    h.event(Event::PointerMoved(row));
    button(&h, row, true);
    button(&h, row, false);
    h.step();
    h.step();
    assert!(!h.state().session().bench().trace_visible("a: inside"));
    assert!(h.state().session().bench().trace_visible("this run"));
    h.event(Event::PointerMoved(row));
    button(&h, row, true);
    button(&h, row, false);
    h.step();
    h.step();
    assert!(h.state().session().bench().trace_visible("a: inside"));
}

/// Contract: the 3D view of the Fig. 15 set (Figs. 13a–c at v = 2 %, 25 ms each,
/// isometric) looks as committed in tests/snapshots/phase_fig15.png, rendered with wgpu on
/// the software renderer. `UPDATE_SNAPSHOTS=1 cargo test --test phase_ui` rewrites it
/// after a deliberate change; look at the new image before committing it.
#[test]
fn snapshot_fig15() {
    use hydroservo::session::PhaseOptions as Options;
    use hydroservo::session::pinned::FIG15_DURATION;
    use hydroservo::session::{Run, presets};
    use hydroservo::ui::PALETTE;
    use hydroservo::ui::{Curve, Drawing, view_3d};
    let runs: Vec<(String, Vec<hydroservo::sim::Sample>)> = ["Fig. 13a", "Fig. 13b", "Fig. 13c"]
        .iter()
        .map(|prefix| {
            let p = presets::all()
                .into_iter()
                .find(|p| p.name.starts_with(prefix))
                .expect("preset");
            let mut run = Run::new(hydroservo::session::Settings {
                duration: FIG15_DURATION,
                ..p.settings
            });
            run.run_to_end();
            (p.name.to_owned(), run.samples().to_vec())
        })
        .collect();
    let mut opts = Options::default();
    let mut h = Harness::builder()
        .with_size(egui::vec2(700.0, 560.0))
        .wgpu()
        .build_ui(|ui| {
            let traces: Vec<Curve<'_>> = runs
                .iter()
                .enumerate()
                .map(|(i, (name, samples))| Curve {
                    plant: None,
                    name,
                    color: PALETTE[i + 1],
                    samples,
                    visible: true,
                })
                .collect();
            view_3d(ui, &mut opts, &Drawing::of(&traces, None));
        });
    h.step();
    h.snapshot("phase_fig15");
}
