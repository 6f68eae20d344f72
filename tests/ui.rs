//! Headless tests of the app through egui_kittest: the controls are found by their
//! accessible labels and driven through AccessKit, as a screen reader would.

// Native only: it drives the UI (kittest) or runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use hydroservo::App;
use hydroservo::session::{Prefs, ViewMode};
use hydroservo::session::{Settings, Status, presets};

const FRAME_DT: f32 = 1.0 / 60.0;

fn harness_with(settings: Option<Settings>) -> Harness<'static, App> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(FRAME_DT)
        .build_eframe(move |cc| {
            let mut app = App::new(cc);
            if let Some(s) = settings {
                app.session_mut().set_settings(s);
            }
            app
        })
}

fn harness() -> Harness<'static, App> {
    harness_with(None)
}

/// Contract: every control of the panel and the top bar is reachable by its label.
#[test]
fn every_control_has_an_accessible_label() {
    let mut h = harness();
    h.step();
    for label in [
        "Backlash h (µm)",
        "Air volume ratio v (%)",
        "Initial displacement x0 (µm)",
    ] {
        h.get_by_role_and_label(Role::Slider, label);
    }
    for label in [
        "Preset",
        "Initial backlash",
        "Integrator",
        "Lessons",
        "Listen",
        "Sound",
    ] {
        h.get_by_label(label);
    }
    for label in [
        "2nd (incompressible)",
        "3rd (compressible)",
        "Set K, T, ζ by hand",
        "Duration (ms)",
        "Pause",
        "Step",
        "Restart",
        "Reset all",
        "Slow",
        "Normal",
        "Fast",
        "?",
        "Reset to defaults",
        "Live",
        "Instant",
        "Show x_k",
        "Rolling window",
        "Physical data (Table 1 formulas)",
    ] {
        h.get_by_label(label);
    }
    // Narrower than 1400 points the speed factor, "keep running" and the look are in
    // "More" (the bar keeps to one row).
    h.get_by_label("More").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "sim s/s");
    h.get_by_label("Keep running");
    h.get_by_label("Projector look (P)");
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    // The physical data, inside their collapsing section.
    h.get_by_label("Physical data (Table 1 formulas)").click();
    h.step();
    h.step();
    for label in [
        "Supply pressure p0 (bar)",
        "Piston area A10 (cm²)",
        "Mass m (kg)",
        "Cylinder volume V (cm³)",
        "Oil compressibility β0 (1/GPa)",
        "Viscous friction B (N·s/m)",
        "Atmospheric pressure pa (bar)",
        "Valve overlap ε0 (µm)",
        "Valve speed gain D0 (1/s)",
    ] {
        h.get_by_role_and_label(Role::SpinButton, label);
    }
    // The manual plant fields appear when asked for.
    h.get_by_label("Set K, T, ζ by hand").click();
    h.step();
    h.step();
    for label in ["Gain K (1/s)", "Time constant T (ms)", "Damping ratio ζ"] {
        h.get_by_label(label);
    }
    assert!(h.state().session().bench().settings().manual_plant);
    // RK4 shows its step.
    let mut s = *h.state().session().bench().settings();
    s.integrator = hydroservo::session::Integrator::Rk4;
    h.state_mut().session_mut().set_settings(s);
    h.step();
    h.get_by_label("RK4 step dt (µs)");
    h.get_by_label("RK4 backlash");
}

/// A field of the settings, read.
type Field = fn(&Settings) -> f64;

/// Contract: setting h, v and x0 through AccessKit changes the settings (in SI units) and
/// the computed trajectory.
#[test]
fn sliders_change_parameters_and_trajectory() {
    let mut h = harness();
    // Compute the whole run at once, so that trajectories can be compared.
    let prefs = Prefs {
        mode: ViewMode::Instant,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.step();
    let before: Vec<f64> = h
        .state()
        .session()
        .bench()
        .run()
        .samples()
        .iter()
        .map(|s| s.x)
        .collect();
    assert!(before.len() > 100);

    let fields: [(&str, f64, Field, f64); 3] = [
        ("Backlash h (µm)", 30.0, |s| s.h, 30e-6),
        ("Air volume ratio v (%)", 1.2, |s| s.v, 0.012),
        ("Initial displacement x0 (µm)", 80.0, |s| s.x0, 80e-6),
    ];
    for (label, shown, field, si) in fields {
        let prev: Vec<f64> = h
            .state()
            .session()
            .bench()
            .run()
            .samples()
            .iter()
            .map(|s| s.x)
            .collect();
        h.get_by_role_and_label(Role::Slider, label)
            .set_value_accesskit(shown);
        h.step();
        h.step();
        let got = field(h.state().session().bench().settings());
        assert!(
            (got - si).abs() <= 1e-12 * si,
            "{label}: {got}, expected {si}"
        );
        assert_eq!(
            field(h.state().session().bench().run().settings()),
            got,
            "{label}: the run uses the new value"
        );
        let after: Vec<f64> = h
            .state()
            .session()
            .bench()
            .run()
            .samples()
            .iter()
            .map(|s| s.x)
            .collect();
        assert_ne!(prev, after, "{label}: the trajectory changed");
    }
    let after: Vec<f64> = h
        .state()
        .session()
        .bench()
        .run()
        .samples()
        .iter()
        .map(|s| s.x)
        .collect();
    assert_ne!(before, after);
}

/// Contract: each preset of the menu loads its documented settings.
#[test]
fn presets_set_documented_values() {
    let all = presets::all();
    assert_eq!(
        all.len(),
        11,
        "Figs. 7a–c, Table 4, Figs. 13a–c, a step, a hunting step, a ramp, a sine"
    );
    for p in &all {
        let mut h = harness();
        h.step();
        h.get_by_role_and_label(Role::ComboBox, "Preset").click();
        h.step();
        h.step(); // the popup opens on the frame after the click
        h.get_by_label(p.name).click();
        h.step();
        h.step();
        assert_eq!(
            *h.state().session().bench().settings(),
            p.settings,
            "{}",
            p.name
        );
        assert!(
            !matches!(
                h.state().session().bench().run().status(),
                Status::Invalid(_)
            ),
            "{}",
            p.name
        );
    }
    let by_name = |n: &str| {
        all.iter()
            .find(|p| p.name.starts_with(n))
            .map(|p| p.settings)
    };
    let t4 = by_name("Table 4").expect("Table 4 preset");
    assert_eq!((t4.h, t4.x0, t4.v), (20e-6, 110.11e-6, 0.02));
    let f13c = by_name("Fig. 13c").expect("Fig. 13c preset");
    assert_eq!((f13c.h, f13c.x0), (20e-6, 140e-6));
    let f7b = by_name("Fig. 7b").expect("Fig. 7b preset");
    assert_eq!(
        (f7b.h, f7b.x0, f7b.order),
        (100e-6, 4813.39e-6, hydroservo::sim::Order::Second)
    );
    assert!((f7b.gain * f7b.time_constant - 1488.0).abs() < 1.0);
    let sine = by_name("Sine: the jump").expect("the sine preset");
    assert_eq!(
        (sine.h, sine.v, sine.command),
        (
            20e-6,
            0.01,
            hydroservo::sim::Command::Sine {
                amplitude: 20e-6,
                frequency: 305.0
            }
        )
    );
}

/// Contract: while playing, each frame advances simulated time by frame time × speed;
/// pause stops it and step advances by one output interval.
#[test]
fn live_loop_advances_by_frame_time_times_speed() {
    let mut h = harness();
    h.step();
    let speed = h.state().session().view().prefs().speed;
    assert!(h.state().session().bench().run().playing());
    let t0 = h.state().session().bench().run().time();
    let n = 30;
    for _ in 0..n {
        h.step();
    }
    let dt = h.state().session().bench().run().time() - t0;
    let expected = f64::from(n) * f64::from(FRAME_DT) * speed;
    assert!(
        (dt - expected).abs() < 1e-9 * expected,
        "advanced {dt} s, expected {expected} s"
    );

    h.get_by_label("Pause").click();
    h.step();
    let paused_at = h.state().session().bench().run().time();
    for _ in 0..10 {
        h.step();
    }
    assert_eq!(
        h.state().session().bench().run().time(),
        paused_at,
        "pause stops time"
    );
    assert_eq!(h.state().session().bench().run().status(), Status::Paused);

    h.get_by_label("Step").click();
    h.step();
    let interval = h
        .state()
        .session()
        .bench()
        .run()
        .sample_interval()
        .expect("a valid run");
    let stepped = h.state().session().bench().run().time() - paused_at;
    assert!(
        (stepped - interval).abs() < 1e-9 * interval,
        "step advanced {stepped} s"
    );

    h.get_by_label("Play").click();
    h.step();
    h.step();
    assert!(h.state().session().bench().run().time() > paused_at + interval);
}

/// Contract: the space key toggles play and pause.
#[test]
fn space_toggles_play() {
    let mut h = harness();
    h.step();
    assert!(h.state().session().bench().run().playing());
    h.key_press(egui::Key::Space);
    h.step();
    assert!(!h.state().session().bench().run().playing());
}

/// Contract: an unstable case stops cleanly with its reason shown, and finite values.
#[test]
fn unstable_case_stops_with_reason() {
    let unstable = presets::all()
        .into_iter()
        .find(|p| p.name.starts_with("Fig. 13c"))
        .expect("preset");
    let mut h = harness_with(Some(unstable.settings));
    let prefs = Prefs {
        mode: ViewMode::Instant,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.step();
    h.step();
    let status = h.state().session().bench().run().status();
    assert!(matches!(status, Status::Diverged(_)), "{status:?}");
    h.get_by_label_contains("stopped, unstable");
    for s in h.state().session().bench().run().samples() {
        assert!(s.x.is_finite() && s.v.is_finite() && s.a.is_finite());
    }
    // The readout agrees: this x0 is above the critical one.
    h.get_by_label("grows");
    // Restart returns to x0; the app recovers without a reload.
    h.get_by_label("Reset to defaults").click();
    h.step();
    h.step();
    assert_eq!(*h.state().session().bench().settings(), Settings::default());
    assert_eq!(
        h.state().session().bench().run().status(),
        Status::Completed
    );
}

/// Contract: a malformed link loads the defaults and shows a notice; a good one loads its
/// scenario.
#[test]
fn links_open_scenarios_or_explain() {
    let mut h = harness();
    h.state_mut()
        .session_mut()
        .open_link("order=3&h=abc&v=0.02");
    h.step();
    h.step(); // the panels settle on the second frame
    assert_eq!(*h.state().session().bench().settings(), Settings::default());
    let notice = h
        .state()
        .session()
        .view()
        .notice()
        .expect("a notice")
        .to_owned();
    assert!(notice.contains("“h”"), "{notice}");
    h.get_by_label_contains("The link could not be used");
    h.get_by_label("Dismiss").click();
    h.step();
    assert!(h.state().session().view().notice().is_none());

    h.state_mut()
        .session_mut()
        .open_link("#order=2&h=1e-5&v=0&x0=2e-4&manual=1&k=20140&t=1e-3&zeta=0.25");
    h.step();
    let s = h.state().session().bench().settings();
    assert_eq!(
        (s.order, s.h, s.x0, s.gain),
        (hydroservo::sim::Order::Second, 1e-5, 2e-4, 20140.0)
    );
    // Second order, K·T = 20.14: the limit cycle of A/h = 4.817 is read out.
    h.get_by_label("Limit-cycle amplitude (µm)");
    h.get_by_label_contains("A/h = 4.817");
}

/// Contract: a narrow window opens on the plots, with the controls behind a toggle.
#[test]
fn narrow_window_folds_the_controls() {
    let mut h = Harness::builder()
        .with_size(egui::vec2(420.0, 800.0))
        .with_step_dt(FRAME_DT)
        .build_eframe(|cc| App::new(cc));
    h.step();
    h.step();
    assert!(
        h.query_by_label("Reset to defaults").is_none(),
        "opens on the plots"
    );
    h.get_by_label("Controls").click();
    h.step();
    h.step();
    h.get_by_label("Reset to defaults");
    h.get_by_label("Controls").click();
    h.step();
    h.step();
    assert!(
        h.query_by_label("Reset to defaults").is_none(),
        "controls hidden again"
    );
}

/// An in-memory eframe storage, as the browser's local storage or the desktop's file.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

/// Contract: the settings and view preferences persist between visits; stored values
/// that are no longer valid fall back to the defaults.
#[test]
fn settings_persist_between_visits() {
    let fig13c = presets::all()
        .into_iter()
        .find(|p| p.name.starts_with("Fig. 13c"))
        .expect("preset")
        .settings;
    let mut first = harness_with(Some(fig13c));
    let prefs = Prefs {
        speed: 0.003,
        keep_running: true,
        ..*first.state().session().view().prefs()
    };
    first.state_mut().session_mut().set_prefs(prefs);
    first.step();
    let mut storage = MemoryStorage::default();
    eframe::App::save(first.state_mut(), &mut storage);

    let stored: &'static MemoryStorage = Box::leak(Box::new(storage));
    let second = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |cc| {
            cc.storage = Some(stored);
            App::new(cc)
        });
    assert_eq!(*second.state().session().bench().settings(), fig13c);
    assert_eq!(second.state().session().view().prefs().speed, 0.003);
    assert!(second.state().session().view().prefs().keep_running);

    // A stored state from a damaged file: invalid values are not loaded.
    let mut bad = MemoryStorage::default();
    // The app stores its values as JSON.
    eframe::Storage::set_string(
        &mut bad,
        "hydroservo",
        r#"{"settings":{"h":-1.0},"prefs":{"speed":1e300}}"#.into(),
    );
    let bad: &'static MemoryStorage = Box::leak(Box::new(bad));
    let third = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |cc| {
            cc.storage = Some(bad);
            App::new(cc)
        });
    assert_eq!(
        *third.state().session().bench().settings(),
        Settings::default()
    );
    assert!(
        third.state().session().view().prefs().speed <= hydroservo::session::prefs::SPEED_RANGE.1
    );
}

/// Contract: no control that the app draws in any tab or analysis view is without a name
/// for a screen reader (a button, a box, a slider, a field, a combo box with no label nor
/// labelling relation), and no plot without a description in words, the page's
/// accessibility tree being this tree mirrored.
#[test]
fn no_control_is_unnamed_in_any_tab() {
    let interactive = [
        Role::Button,
        Role::CheckBox,
        Role::RadioButton,
        Role::Slider,
        Role::SpinButton,
        Role::ComboBox,
        Role::TextInput,
        Role::MultilineTextInput,
        Role::Tab,
        Role::Link,
        Role::Switch,
        Role::MenuItem,
    ];
    let mut h = harness();
    h.run_steps(3);
    let mut seen = 0;
    for tab in [
        "Time + phase",
        "Time plots",
        "Phase space",
        "Projections",
        "Motion",
        "Analysis",
        // The analysis views, each in turn.
        "Stability map",
        "Sweeps",
        "Describing function",
        "Frequency response",
        "Fit to data",
        "Paper",
    ] {
        h.get_by_role_and_label(Role::Button, tab).click();
        h.run_steps(4);
        let unnamed: Vec<String> = h
            .query_all(egui_kittest::kittest::By::new().predicate(move |n| {
                interactive.contains(&n.role())
                    && !n.is_hidden()
                    && n.label().is_none_or(|l| l.trim().is_empty())
            }))
            .map(|n| format!("{n:?}"))
            .collect();
        assert!(unnamed.is_empty(), "{tab}: unnamed controls {unnamed:#?}");
        // Every plot (an image) is described in words, not only named.
        let undescribed: Vec<String> = h
            .query_all(egui_kittest::kittest::By::new().predicate(move |n| {
                n.role() == Role::Image
                    && !n.is_hidden()
                    && n.description().is_none_or(|d| d.trim().is_empty())
            }))
            .map(|n| n.accesskit_node().label().unwrap_or_default())
            .collect();
        assert!(
            undescribed.is_empty(),
            "{tab}: plots without words {undescribed:?}"
        );
        seen += h
            .query_all(
                egui_kittest::kittest::By::new()
                    .predicate(move |n| interactive.contains(&n.role())),
            )
            .count();
    }
    assert!(seen > 150, "only {seen} controls over the tabs and views");
}

/// Contract: the time plots and the 3D view carry, as their accessible description, the
/// run in words that the session computes from it ([`hydroservo::session::describe`]),
/// and follow the run as it changes; the data table opens from the plots, with each cell
/// named by its column.
#[test]
fn plots_are_described_and_their_data_is_a_table() {
    let mut h = harness_with(Some(Settings {
        x0: 40e-6,
        ..Settings::default()
    }));
    h.get_by_role_and_label(Role::Button, "Instant").click();
    h.run_steps(4);
    h.get_by_role_and_label(Role::Button, "Time + phase")
        .click();
    h.run_steps(4);
    let words = h.state_mut().session_mut().bench_mut().described().clone();
    assert!(words.x.contains("starts at 40.0 µm"), "{}", words.x);
    let description = |h: &Harness<'static, App>, name: &str| -> String {
        h.get_by_label(name)
            .accesskit_node()
            .description()
            .unwrap_or_default()
    };
    assert_eq!(description(&h, "x(t): position against time"), words.x);
    assert_eq!(description(&h, "y(t) against time"), words.v);
    assert_eq!(description(&h, "z(t) against time"), words.a);
    assert_eq!(description(&h, "Phase space view"), words.phase);
    // Another start: the words follow it.
    let s = Settings {
        x0: 80e-6,
        ..*h.state().session().bench().settings()
    };
    h.state_mut().session_mut().set_settings(s);
    h.run_steps(4);
    let after = description(&h, "x(t): position against time");
    assert!(after.contains("starts at 80.0 µm"), "{after}");

    h.get_all_by_role_and_label(Role::Button, "Data as a table")
        .next()
        .expect("the button beside the plots")
        .click();
    h.run_steps(3);
    h.get_by_label("Data of this run");
    let run = h.state().session().bench().run();
    let first_reversal = run
        .events()
        .iter()
        .find(|e| matches!(e.kind, hydroservo::sim::EventKind::Reversal { .. }))
        .expect("the run turns");
    let t = format!("t (ms): {:.4}", first_reversal.t * 1e3);
    h.get_by_label(&t);
    let x = format!("x (um): {:.4}", first_reversal.x * 1e6);
    assert!(h.query_all_by_label(&x).count() >= 1, "{x}");
    assert!(h.query_all_by_label("what: reversal at a maximum").count() >= 1);
}

/// How many pixels of the app's image have this colour (to within 8 per channel).
fn pixels_of(h: &mut Harness<'static, App>, c: egui::Color32) -> usize {
    h.render()
        .expect("rendered")
        .pixels()
        .filter(|p| {
            (i32::from(p[0]) - i32::from(c.r())).abs() <= 8
                && (i32::from(p[1]) - i32::from(c.g())).abs() <= 8
                && (i32::from(p[2]) - i32::from(c.b())).abs() <= 8
        })
        .count()
}

/// Contract: a focus moved by the keyboard shows a ring in the look's focus colour
/// (amber on the dark look), which a pointer press hides, as `:focus-visible` does.
#[test]
fn the_keyboard_focus_has_a_visible_ring() {
    let amber = egui::Color32::from_rgb(255, 200, 40);
    let mut h = harness();
    h.get_by_role_and_label(Role::Button, "Instant").click();
    h.run_steps(4);
    let before = pixels_of(&mut h, amber);
    h.key_press(egui::Key::Tab);
    h.run_steps(2);
    h.key_press(egui::Key::Tab);
    h.run_steps(2);
    assert!(
        h.ctx.memory(egui::Memory::focused).is_some(),
        "Tab focused a widget"
    );
    let ring = pixels_of(&mut h, amber);
    assert!(ring > before + 40, "ring pixels {ring}, before {before}");
    h.get_by_role_and_label(Role::Button, "Time plots").click();
    h.run_steps(3);
    let after = pixels_of(&mut h, amber);
    assert!(
        after <= before + 4,
        "after a click {after}, before {before}"
    );
}

/// Changes the session's view preferences as `change` says.
fn set_prefs(h: &mut Harness<'static, App>, change: impl FnOnce(&mut hydroservo::session::Prefs)) {
    let s = h.state_mut().session_mut();
    let mut prefs = *s.view().prefs();
    change(&mut prefs);
    s.set_prefs(prefs);
}

/// Contract: the high-contrast look is white on black with every control outlined, and
/// turning it off gives the theme back.
#[test]
fn the_high_contrast_look() {
    let mut h = harness();
    h.run_steps(2);
    set_prefs(&mut h, |p| p.high_contrast = true);
    h.run_steps(3);
    let v = h.ctx.global_style().visuals.clone();
    assert_eq!(v.override_text_color, Some(egui::Color32::WHITE));
    assert_eq!(v.panel_fill, egui::Color32::BLACK);
    assert!(v.widgets.inactive.bg_stroke.width >= 1.5);
    h.try_snapshot("high_contrast_wide").unwrap();
    set_prefs(&mut h, |p| p.high_contrast = false);
    h.run_steps(3);
    assert_ne!(
        h.ctx.global_style().visuals.panel_fill,
        egui::Color32::BLACK
    );
}

/// The names of the controls (interactive roles) and of the plots the app shows.
fn shown_names(h: &Harness<'static, App>) -> std::collections::BTreeSet<String> {
    let roles = [
        Role::Button,
        Role::CheckBox,
        Role::RadioButton,
        Role::Slider,
        Role::ComboBox,
        Role::TextInput,
        Role::Tab,
        Role::Link,
        Role::Image,
        Role::Canvas,
    ];
    h.query_all(egui_kittest::kittest::By::new().predicate(move |n| roles.contains(&n.role())))
        .filter_map(|n| n.accesskit_node().label())
        .collect()
}

/// Contract: the page zoomed to 200 % (640 × 400 points at 2 pixels a point) and the
/// app at its largest scale, 2.5, on a 1280 × 800 screen lose no control and no plot of
/// the unzoomed page (those the narrow top bar folds into its "More" menu are one press
/// away), and the views keep a usable height: the page scrolls rather than squeezes
/// them.
#[test]
fn zoomed_pages_lose_no_control_and_no_plot() {
    // Opens the Instant view and then the control panel; returns the height of the x(t)
    // plot's area before (a narrow window opens on the views, its control panel folded).
    let open = |h: &mut Harness<'static, App>| -> f32 {
        h.run_steps(3);
        h.get_by_role_and_label(Role::Button, "Instant").click();
        h.run_steps(3);
        let height = h
            .get_by_label("x(t): position against time")
            .rect()
            .height();
        if h.query_by_role_and_label(Role::Slider, "Air volume ratio v (%)")
            .is_none()
        {
            h.get_by_label("Controls").click();
            h.run_steps(3);
        }
        height
    };
    let mut reference = harness();
    let unzoomed = open(&mut reference);
    let folded = ["Slow", "Normal", "Fast", "sim s/s", "Keep running", "Look"];
    let want: Vec<String> = shown_names(&reference)
        .into_iter()
        .filter(|n| !folded.contains(&n.as_str()))
        .collect();
    assert!(want.len() > 40, "{want:?}");
    for name in ["200 % zoom", "scale 2.5"] {
        let mut h = if name == "scale 2.5" {
            let mut h = harness_with(None);
            set_prefs(&mut h, |p| p.scale = 2.5);
            h
        } else {
            Harness::builder()
                .with_size(egui::vec2(640.0, 400.0))
                .with_pixels_per_point(2.0)
                .with_step_dt(FRAME_DT)
                .build_eframe(|cc| App::new(cc))
        };
        // Twice as large, the plot keeps at least half of its height.
        let height = open(&mut h);
        assert!(
            height >= 0.5 * unzoomed,
            "{name}: x(t) is {height} points high, {unzoomed} unzoomed"
        );
        let shown = shown_names(&h);
        let lost: Vec<&String> = want.iter().filter(|n| !shown.contains(*n)).collect();
        assert!(lost.is_empty(), "{name}: lost {lost:?}");
    }
}

/// Contract: the focused 3D view rotates by the arrow keys, zooms by + and −, and goes
/// back to isometric by Home; the arrows do not step a lesson meanwhile.
#[test]
fn the_3d_view_turns_and_zooms_by_the_keyboard() {
    let mut h = harness();
    h.run_steps(3);
    h.get_by_role_and_label(Role::Button, "Phase space").click();
    h.run_steps(3);
    h.get_by_label("Phase space view").focus();
    h.run_steps(2);
    let camera = |h: &Harness<'static, App>| h.state().session().view().prefs().phase.camera;
    let start = camera(&h);
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(2);
    let turned = camera(&h);
    assert!(
        turned.yaw != start.yaw,
        "yaw {} → {}",
        start.yaw,
        turned.yaw
    );
    h.key_press(egui::Key::ArrowUp);
    h.run_steps(2);
    assert!(camera(&h).pitch != turned.pitch, "pitch");
    h.key_press(egui::Key::Plus);
    h.run_steps(2);
    assert!(
        camera(&h).zoom > start.zoom * 1.1,
        "zoom {}",
        camera(&h).zoom
    );
    h.key_press(egui::Key::Home);
    h.run_steps(2);
    assert_eq!(camera(&h), hydroservo::session::phase::Camera::isometric());
    assert!(
        h.ctx.memory(egui::Memory::focused).is_some(),
        "the view kept the focus"
    );
}
