//! Listen in the desktop app (issue 40), headless through egui_kittest: the toggle in the
//! top bar opens the system's audio output, or says in the bar why there is none (a test
//! machine has no device), and the rest of the app goes on; the projector look shows the
//! sound's state large.

// Native only: it drives the UI (kittest).
#![cfg(not(target_arch = "wasm32"))]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;

const FRAME_DT: f32 = 1.0 / 60.0;

fn harness() -> Harness<'static, App> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(FRAME_DT)
        .build_eframe(|cc| {
            let mut app = App::new(cc);
            app.session_mut()
                .open_link("order=2&manual=1&k=6000&t=0.001&h=0.00001&x0=0.00005&duration=0.3");
            app
        })
}

fn audio(h: &mut Harness<'static, App>) -> hydroservo::session::listen::AudioReport {
    let ctx = h.ctx.clone();
    h.state_mut().report(&ctx).session.audio
}

/// Contract: Listen starts off with no output; pressed, it opens the output (running) or
/// says why there is none, in words, beside it, while the run goes on; with an output the
/// sound of the run is made at the output's rate; off again, nothing more is made.
#[test]
fn listen_opens_the_output_or_says_why_not() {
    let mut h = harness();
    h.run_steps(2);
    let a = audio(&mut h);
    assert!(!a.on && a.context == "none", "{a:?}");
    h.get_by_label("Listen").click();
    h.run_steps(3);
    let a = audio(&mut h);
    assert!(a.on, "{a:?}");
    if a.context == "running" {
        assert!(a.seconds > 0.0 && a.peak > 0.0, "{a:?}");
    } else {
        let why = a
            .context
            .strip_prefix("unavailable: ")
            .unwrap_or_else(|| panic!("the output's state: {}", a.context));
        assert!(!why.is_empty());
        h.get_by_label(&format!("No sound: {why}"));
    }
    let t0 = h.state().session().bench().run().time();
    h.run_steps(5);
    assert!(
        h.state().session().bench().run().time() > t0,
        "the run goes on"
    );
    h.get_by_label("Listen").click();
    h.run_steps(2);
    assert!(!audio(&mut h).on);
}

/// Contract: in the projector look the toggle reads "SOUND ON" in large type while Listen
/// is on, and "Listen" while it is off.
#[test]
fn the_projector_shows_the_sound_large() {
    let mut h = harness();
    h.run_steps(2);
    let s = h.state_mut().session_mut();
    let mut prefs = *s.view().prefs();
    prefs.projector = true;
    s.set_prefs(prefs);
    h.run_steps(2);
    h.get_by_label("Listen").click();
    h.run_steps(3);
    h.get_by_label("SOUND ON");
    assert!(h.query_by_label("Listen").is_none());
}

/// Contract (Listen to a plot): each time plot has a Listen button that plays it as pitch
/// (the output opened at the press), reported with the pitch range its extremes map to
/// and a tick per reversal; without an output the bar says why in words. The plot's
/// description says what the sound will show.
#[test]
fn each_time_plot_is_heard_from_its_button_or_says_why_not() {
    let mut h = instant_harness();
    let described = h.state_mut().session_mut().bench_mut().described().clone();
    assert!(
        described
            .x
            .contains("Listening plays x(t) as pitch over 4 s: 220 Hz at its lowest"),
        "{}",
        described.x
    );
    for (name, key) in [("x(t)", "x"), ("y(t)", "v"), ("z(t)", "a")] {
        if let Some(p) = heard_or_refused(&mut h, &format!("Listen to {name}"), key) {
            assert!(p.ticks >= 10, "a limit cycle reverses often: {p:?}");
        }
    }
}

/// Contract: the Motion tab's return map is heard too: its sequence of amplitudes as a plot
/// (one tick per turn of the sequence), or the bar says why not.
#[test]
fn the_return_map_is_heard_from_its_button_or_says_why_not() {
    let mut h = instant_harness();
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Motion")
        .click();
    h.run_steps(4);
    heard_or_refused(&mut h, "Listen to the return map", "return_map");
}

/// The harness in the instant view (the whole run shown at once).
fn instant_harness() -> Harness<'static, App> {
    let mut h = harness();
    let s = h.state_mut().session_mut();
    let mut prefs = *s.view().prefs();
    prefs.mode = hydroservo::session::ViewMode::Instant;
    s.set_prefs(prefs);
    h.run_steps(4);
    h
}

/// Presses the plot's Listen button `label`: with an output, the plot `key` is heard for
/// 4 s over the whole pitch range (the run's extremes are sampled) and returned; without
/// one, the bar says why in words and `None` is returned.
fn heard_or_refused(
    h: &mut Harness<'static, App>,
    label: &str,
    key: &str,
) -> Option<hydroservo::session::listen::PlotHeard> {
    h.get_by_label(label).click();
    h.run_steps(2);
    let a = audio(h);
    if let Some(p) = a.plot {
        assert_eq!(p.plot, key, "{p:?}");
        assert!((p.seconds - 4.0).abs() < 1e-3, "{p:?}");
        assert!((p.pitch_range.0 / p.low - 1.0).abs() < 5e-3, "{p:?}");
        assert!((p.pitch_range.1 / p.high - 1.0).abs() < 5e-3, "{p:?}");
        return Some(p);
    }
    let why = a
        .context
        .strip_prefix("unavailable: ")
        .unwrap_or_else(|| panic!("neither heard nor refused: {a:?}"));
    h.get_by_label(&format!("No sound for the plot: {why}"));
    None
}
