//! Frame cost of the app: `cargo bench --bench app`.
//!
//! The app is driven headless through egui_kittest at 1280×800, at the default scenario
//! (live view, playing). Each measured frame is one egui pass of the whole app plus the
//! tessellation of its shapes into meshes (what a renderer uploads); the GPU work itself is
//! not included.
//!
//! - `slider every frame`: the h slider is moved through AccessKit before every frame, so
//!   each frame restarts the run and recomputes the readouts (critical x0 and A*);
//! - `slider every frame, instant`: the same in the instant view, which also computes
//!   the whole 30 ms run every frame;
//! - `playing`: the live run advancing with no input;
//! - `instant view, 10 s at a 10 ns RK4 step`: a frame of the instant view while it
//!   computes a 10⁹-step run over many frames;
//! - `explaining views`: every view of a 98 900-sample run at once, with eight ghosts, the
//!   cursor and the switching surface.

#![allow(clippy::unwrap_used)] // Benchmark inputs are fixed and valid.
#![allow(missing_docs)] // criterion_group! generates undocumented functions.

use criterion::{Criterion, criterion_group, criterion_main};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::Settings;
use hydroservo::session::{Prefs, ViewMode};

fn harness(mode: ViewMode) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|_cc| App::with_settings(Settings::default()));
    let prefs = Prefs {
        mode,
        // A long run, so that the live view never completes while it is measured.
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    let s = Settings {
        duration: 10.0,
        ..Settings::default()
    };
    h.state_mut().session_mut().set_settings(s);
    h.step();
    h.step();
    h
}

/// One measured frame: an egui pass and the tessellation of its shapes.
fn frame<S>(h: &mut Harness<'_, S>) {
    h.step();
    let out = h.output();
    let shapes = out.shapes.clone();
    let ppp = out.pixels_per_point;
    let meshes = h.ctx.tessellate(shapes, ppp);
    std::hint::black_box(meshes);
}

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("app frame");
    for (name, mode) in [
        ("slider every frame", ViewMode::Live),
        ("slider every frame, instant", ViewMode::Instant),
    ] {
        let mut h = harness(mode);
        if mode == ViewMode::Instant {
            let s = Settings::default();
            h.state_mut().session_mut().set_settings(s);
        }
        let mut i = 0u32;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                let value = 15.0 + f64::from(i % 20);
                h.get_by_role_and_label(Role::Slider, "Backlash h (µm)")
                    .set_value_accesskit(value);
                frame(&mut h);
            });
        });
        assert!(h.state().session().bench().settings().h > 0.0);
    }
    // Issue 14: the v slider dragged to and fro in the instant view with the pointer, a
    // new run each frame, for a 0.2 s run (8 200 samples) and a 2 s one (82 000).
    for (duration, samples) in [(0.2, "8 200"), (2.0, "82 000")] {
        let mut h = harness(ViewMode::Instant);
        let base = Settings::from_query(
            &format!("order=3&h=2e-5&v=0.01&x0=1e-4&duration={duration}"),
            &Settings::default(),
        )
        .unwrap();
        h.state_mut().session_mut().set_settings(base);
        h.step();
        let at = press_v_slider(&mut h);
        let mut i = 0u32;
        g.bench_function(format!("instant drag of v, {samples} samples"), |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                h.event(egui::Event::PointerMoved(at(
                    0.006 + 0.0002 * f64::from(i % 40)
                )));
                frame(&mut h);
            });
        });
        let v = h.state().session().bench().settings().v;
        assert!((0.005..0.0150).contains(&v), "the drag set v = {v}");
        assert!(
            h.state().session().bench().run().coarse(),
            "a drag draws coarse runs"
        );
        release(&mut h);
        h.step();
        h.step();
        assert!(h.state().session().bench().run().samples().len() > 8000);
    }
    sine_drag(&mut g);
    let mut h = harness(ViewMode::Live);
    g.bench_function("playing", |b| b.iter(|| frame(&mut h)));
    assert!(h.state().session().bench().run().time() > 0.0);

    // The instant view computing the longest run at the smallest RK4 step (10 s at
    // 10 ns, 10⁹ steps) a bounded part per frame: the frame cost while it works. The run
    // is restarted whenever it nears its end, so that every measured frame computes.
    let long = Settings::from_query(
        "order=3&h=2e-5&v=0.02&x0=1e-4&method=rk4&dt=1e-8&duration=10",
        &Settings::default(),
    )
    .unwrap();
    let mut h = harness(ViewMode::Instant);
    h.state_mut().session_mut().set_settings(long);
    g.bench_function("instant view, 10 s at a 10 ns RK4 step", |b| {
        b.iter(|| {
            if h.state().session().bench().run().time() > 9.0 {
                h.state_mut().session_mut().restart();
            }
            frame(&mut h);
        });
    });
    assert!(!h.state().session().bench().run().finished());
    g.finish();
}

/// Issue 24: a sine command's frequency dragged to and fro with the pointer (the readouts'
/// linear loop and describing function anew, a new run each frame, its steady state read),
/// live and in the instant view of the jump preset's 1 s run (305 periods at 305 Hz).
fn sine_drag(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    for (name, mode) in [
        ("sine frequency drag, live", ViewMode::Live),
        ("sine frequency drag, instant 1 s", ViewMode::Instant),
    ] {
        let mut h = harness(mode);
        let base = Settings::from_query(
            "order=3&h=2e-5&v=0.01&x0=0&command=sine:2e-5:305&duration=1",
            &Settings::default(),
        )
        .unwrap();
        h.state_mut().session_mut().set_settings(base);
        h.step();
        let rect = h
            .get_by_role_and_label(Role::Slider, "Sine frequency f (Hz)")
            .rect();
        let y = rect.center().y;
        let at = |u: f32| egui::pos2(rect.left() + u * rect.width(), y);
        h.event(egui::Event::PointerMoved(at(0.75)));
        h.event(egui::Event::PointerButton {
            pos: at(0.75),
            button: egui::PointerButton::Primary,
            pressed: true,
            modifiers: egui::Modifiers::NONE,
        });
        h.step();
        let mut i = 0u32;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                h.event(egui::Event::PointerMoved(
                    at(0.7 + 0.0025 * (i % 40) as f32),
                ));
                frame(&mut h);
            });
        });
        let command = h.state().session().bench().settings().command;
        assert!(
            matches!(command, hydroservo::sim::Command::Sine { frequency, .. }
                if (100.0..1000.0).contains(&frequency) && frequency != 305.0),
            "the drag set {command:?}"
        );
        release(&mut h);
        h.step();
    }
}

/// Presses the pointer on the v slider and keeps it down: returns where the pointer goes
/// for a given v (the slider is linear; its mapping is read from two positions).
fn press_v_slider(h: &mut Harness<'_, App>) -> impl Fn(f64) -> egui::Pos2 + use<> {
    let rect = h
        .get_by_role_and_label(Role::Slider, "Air volume ratio v (%)")
        .rect();
    let y = rect.center().y;
    let x1 = rect.left() + 0.2 * rect.width();
    let x2 = rect.left() + 0.3 * rect.width();
    h.event(egui::Event::PointerMoved(egui::pos2(x1, y)));
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(x1, y),
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    let v1 = h.state().session().bench().settings().v;
    h.event(egui::Event::PointerMoved(egui::pos2(x2, y)));
    h.step();
    let v2 = h.state().session().bench().settings().v;
    assert!(v2 > v1, "the pointer drags the v slider: {v1} then {v2}");
    move |v| {
        let x = f64::from(x1) + (v - v1) * f64::from(x2 - x1) / (v2 - v1);
        egui::pos2(x as f32, y)
    }
}

/// Lets the pointer's button go.
fn release(h: &mut Harness<'_, App>) {
    let pos = h.ctx.input(|i| i.pointer.latest_pos()).unwrap_or_default();
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
}

/// 100 000 samples of a spiral in phase space, 200 turns: ẍ changes sign 400 times.
fn spiral(n: usize) -> Vec<hydroservo::sim::Sample> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 1e-6;
            let w = 2.0 * std::f64::consts::PI * 200.0 / (n as f64 * 1e-6);
            let r = 1e-4 * (1.0 + 0.5 * (i as f64 / n as f64));
            hydroservo::sim::Sample {
                t,
                x: r * (w * t).cos(),
                v: -r * w * (w * t).sin(),
                a: -r * w * w * (w * t).cos(),
                xk: 0.0,
                mode: hydroservo::sim::Mode::Gap,
                xa: 0.0,
            }
        })
        .collect()
}

/// 100 000 samples of a preset's run (its duration stretched to that many samples).
fn preset_run(prefix: &str) -> Vec<hydroservo::sim::Sample> {
    preset_run_from(prefix, 1.0)
}

/// The same with the initial displacement scaled by `x0_factor`.
fn preset_run_from(prefix: &str, x0_factor: f64) -> Vec<hydroservo::sim::Sample> {
    use hydroservo::session::{Run, presets, settings::motion_time_scale};
    let p = presets::all()
        .into_iter()
        .find(|p| p.name.starts_with(prefix))
        .unwrap();
    let plant = p.settings.plant().unwrap();
    let duration = 100_000.0 * motion_time_scale(&plant) / 20.0;
    let mut run = Run::new(hydroservo::session::Settings {
        duration,
        x0: p.settings.x0 * x0_factor,
        ..p.settings
    });
    run.run_to_end();
    let s = run.samples().to_vec();
    assert!(s.len() >= 99_000, "{} samples", s.len());
    s
}

/// A harness drawing the 3D view of `samples` at 800×700, `each_frame` changing the
/// options before every frame.
fn view_harness<'a>(
    samples: &'a [hydroservo::sim::Sample],
    mut opts: hydroservo::session::PhaseOptions,
    mut each_frame: impl FnMut(&mut hydroservo::session::PhaseOptions) + 'a,
) -> Harness<'a, ()> {
    use hydroservo::ui::{Curve, Drawing, view_3d};
    Harness::builder()
        .with_size(egui::vec2(800.0, 700.0))
        .build_ui(move |ui| {
            let traces = [Curve {
                plant: None,
                name: "run",
                color: egui::Color32::LIGHT_BLUE,
                samples,
                visible: true,
            }];
            each_frame(&mut opts);
            view_3d(
                ui,
                &mut opts,
                &Drawing::of(&traces, samples.last().copied()),
            );
        })
}

/// Drawing the 3D view of 100 000 points with dash splitting, depth cue and (in the
/// "+ shadows" cases) the three shadows, tessellation included:
/// - `limit cycle`: Fig. 7b's second-order run, about 2000 periods on one closed path;
/// - `slow decay`: Fig. 13b's third-order run, a slowly shrinking oscillation;
/// - `growing`: Fig. 13b's run started 0.05 % farther out, a slowly growing oscillation;
/// - `spiral`: a synthetic worst case, 200 turns that never retrace each other.
fn phase_view(c: &mut Criterion) {
    use hydroservo::session::PhaseOptions as Options;
    let cases = [
        ("limit cycle", preset_run("Fig. 7b")),
        ("slow decay", preset_run("Fig. 13b")),
        ("growing", preset_run_from("Fig. 13b", 1.0005)),
        ("spiral", spiral(100_000)),
    ];
    let mut g = c.benchmark_group("phase view 100k points");
    for (name, samples) in &cases {
        for shadows in [false, true] {
            let opts = Options {
                shadows,
                ..Options::default()
            };
            let mut h = view_harness(samples, opts, |o| o.camera = o.camera.dragged(1.0, 0.0));
            let label = if shadows {
                format!("{name} + shadows")
            } else {
                (*name).to_owned()
            };
            g.bench_function(label, |b| b.iter(|| frame(&mut h)));
        }
    }
    // Zooming 2.5× in and out every frame: each frame thins the 100 000 points anew (the
    // cost of the first frame after new data or a large zoom step).
    let mut flip = false;
    let mut h = view_harness(&cases[0].1, Options::default(), |o| {
        flip = !flip;
        o.camera.zoom = if flip { 1.0 } else { 2.5 };
    });
    g.bench_function("limit cycle + shadows, thinned anew", |b| {
        b.iter(|| frame(&mut h));
    });
    g.finish();
}

/// A frame with every view of the run at once, as the explaining views draw them: the time
/// plots with the cursor's line, eight ghosts and the caption; the 3D view with the
/// switching surface, the cursor and the ghosts; the projections; the Motion tab (the
/// hysteresis loop, the return map with its cobweb, the event log). The run is Fig. 13b's
/// slow decay over 2.7 s: 98 900 samples.
fn explaining_views(c: &mut Criterion) {
    use hydroservo::session::{Session, presets};
    let base = presets::all()
        .into_iter()
        .find(|p| p.name.starts_with("Fig. 13b"))
        .unwrap()
        .settings;
    let mut session = Session::new(base);
    session.set_prefs(Prefs {
        mode: ViewMode::Instant,
        ..*session.view().prefs()
    });
    // Eight ghosts: a drag through eight values of x0, each run computed whole.
    session.bench_mut().set_dragging(true);
    for i in 0..=8 {
        let s = Settings {
            x0: base.x0 * (0.9 + 0.01 * f64::from(i)),
            duration: 2.7,
            ..base
        };
        session.set_settings(s);
        session.bench_mut().run_mut().run_to_end();
    }
    session.bench_mut().set_dragging(false);
    assert_eq!(session.bench().ghosts().len(), 8);
    let samples = session.bench().run().samples().len();
    assert!(samples > 95_000, "{samples} samples");
    let mut prefs = *session.view().prefs();
    prefs.phase.surface = true;
    session.set_prefs(prefs);
    session.bench_mut().set_cursor(Some(1.3));
    let mut g = c.benchmark_group("explaining views");
    for view in [
        "every view",
        "time plots",
        "3D view",
        "projections",
        "Motion tab",
    ] {
        let mut h = views_harness(session_clone(&session), view);
        g.bench_function(format!("{view}, 8 ghosts, 98 900 samples"), |b| {
            b.iter(|| frame(&mut h));
        });
    }
    g.finish();
}

/// The same session again (its run, ghosts and cursor), for another harness.
fn session_clone(s: &hydroservo::session::Session) -> hydroservo::session::Session {
    let mut copy = hydroservo::session::Session::new(*s.bench().settings());
    copy.set_prefs(*s.view().prefs());
    copy.bench_mut().set_dragging(true);
    for g in s.bench().ghosts().runs() {
        copy.set_settings(g.settings);
        copy.bench_mut().run_mut().run_to_end();
    }
    copy.set_settings(*s.bench().settings());
    copy.bench_mut().run_mut().run_to_end();
    copy.bench_mut().set_dragging(false);
    copy.bench_mut().set_cursor(s.bench().cursor());
    copy
}

/// A harness drawing `view` ("every view", or one of them) of `session`.
fn views_harness(
    session: hydroservo::session::Session,
    view: &'static str,
) -> Harness<'static, ViewsState> {
    let state = ViewsState {
        session,
        cache: hydroservo::ui::PlotCache::default(),
        note: hydroservo::ui::Note::default(),
        turn: 0,
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1600.0, 1200.0))
        .build_ui_state(move |ui, st: &mut ViewsState| st.draw(ui, view), state);
    h.step();
    h.step();
    h
}

/// What the explaining views' bench draws from.
struct ViewsState {
    session: hydroservo::session::Session,
    cache: hydroservo::ui::PlotCache,
    note: hydroservo::ui::Note,
    turn: u32,
}

impl ViewsState {
    fn draw(&mut self, ui: &mut egui::Ui, view: &str) {
        use hydroservo::ui::{motion_ui, phase_space_ui, projections_ui, time_view};
        // The camera turns a little every frame, so that the 3D view re-projects.
        self.turn += 1;
        let mut prefs = *self.session.view().prefs();
        prefs.phase.camera = prefs.phase.camera.dragged(f64::from(self.turn % 2), 0.0);
        self.session.set_prefs(prefs);
        let half = egui::vec2(790.0, 590.0);
        let all = view == "every view";
        ui.horizontal_top(|ui| {
            if all || view == "time plots" {
                ui.allocate_ui(half, |ui| {
                    time_view(ui, &mut self.session, &mut self.cache, &self.note);
                });
            }
            if all || view == "3D view" {
                ui.allocate_ui(half, |ui| {
                    phase_space_ui(ui, &mut self.session, &self.note);
                });
            }
        });
        ui.horizontal_top(|ui| {
            if all || view == "projections" {
                ui.allocate_ui(half, |ui| projections_ui(ui, &mut self.session));
            }
            if all || view == "Motion tab" {
                ui.allocate_ui(half, |ui| motion_ui(ui, &mut self.session, &self.note));
            }
        });
    }
}

criterion_group!(benches, frames, phase_view, explaining_views);
criterion_main!(benches);
