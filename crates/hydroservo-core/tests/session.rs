//! The session layer without any UI: settings and their links, presets, the live run.

// On wasm32 these tests run in headless Chromium through wasm-bindgen-test (see
// scripts/test-wasm.sh), so WebAssembly's floating point is checked, not assumed.
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use hydroservo_core::session::run::Run;
use hydroservo_core::session::settings::{Settings, StartBacklash};
use hydroservo_core::session::{Integrator, LinkError, Readouts, Session, Status, presets};
use hydroservo_sim::{Order, Rk4Backlash, simulate};
use proptest::prelude::*;

fn arb_settings() -> impl Strategy<Value = Settings> {
    (
        prop_oneof![Just(Order::Second), Just(Order::Third)],
        0.0f64..1e-3,
        0.0f64..0.2,
        -5e-3f64..5e-3,
        prop_oneof![
            Just(StartBacklash::FromBelow),
            Just(StartBacklash::FromAbove),
            Just(StartBacklash::Centred)
        ],
        any::<bool>(),
        (1.0f64..1e5, 1e-5f64..1e-2, 0.01f64..2.0),
        (any::<bool>(), 1e-7f64..1e-5, any::<bool>()),
        1e-3f64..1.0,
    )
        .prop_map(
            |(order, h, v, x0, start, manual, (k, t, z), (rk4, dt, hold), duration)| Settings {
                order,
                h,
                v,
                x0,
                start,
                manual_plant: manual,
                gain: k,
                time_constant: t,
                zeta: z,
                integrator: if rk4 {
                    Integrator::Rk4
                } else {
                    Integrator::Exact
                },
                dt,
                rk4_backlash: if hold {
                    Rk4Backlash::Hold
                } else {
                    Rk4Backlash::Clamp
                },
                duration,
                ..Settings::default()
            },
        )
}

proptest! {
    /// Contract: a link gives back exactly the settings it was made from (every field a
    /// link carries, bit for bit).
    #[test]
    fn link_round_trip(s in arb_settings()) {
        let q = s.to_query();
        match Settings::from_query(&q, &Settings::default()) {
            Ok(back) => {
                prop_assert_eq!(back.order, s.order);
                prop_assert_eq!(back.h.to_bits(), s.h.to_bits());
                prop_assert_eq!(back.v.to_bits(), s.v.to_bits());
                prop_assert_eq!(back.x0.to_bits(), s.x0.to_bits());
                prop_assert_eq!(back.start, s.start);
                prop_assert_eq!(back.manual_plant, s.manual_plant);
                if s.manual_plant {
                    prop_assert_eq!(back.gain.to_bits(), s.gain.to_bits());
                    prop_assert_eq!(back.time_constant.to_bits(), s.time_constant.to_bits());
                    prop_assert_eq!(back.zeta.to_bits(), s.zeta.to_bits());
                }
                prop_assert_eq!(back.integrator, s.integrator);
                if s.integrator == Integrator::Rk4 {
                    prop_assert_eq!(back.dt.to_bits(), s.dt.to_bits());
                    prop_assert_eq!(back.rk4_backlash, s.rk4_backlash);
                }
                prop_assert_eq!(back.duration.to_bits(), s.duration.to_bits());
            }
            // Random settings can be invalid as a whole (an RK4 step above T/2): then the
            // link says so, and the settings themselves are refused the same way.
            Err(LinkError::Invalid(e)) => prop_assert_eq!(s.validated().err(), Some(e)),
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }

    /// Contract: any text is a scenario or a clear error, never a panic.
    #[test]
    fn any_link_text_is_handled(text in ".{0,200}") {
        if let Ok(s) = Settings::from_query(&text, &Settings::default()) {
            prop_assert!(s.validated().is_ok());
        }
    }

    /// Contract: links built from valid keys with arbitrary values are read or refused
    /// with the offending key named.
    #[test]
    fn bad_values_name_their_key(key in prop::sample::select(vec!["order", "h", "v", "x0", "start", "manual", "k", "t", "zeta", "method", "dt", "rk4", "duration"]), value in "[a-z0-9.eE+-]{0,12}") {
        match Settings::from_query(&format!("{key}={value}"), &Settings::default()) {
            Ok(_) | Err(LinkError::Invalid(_)) => {}
            Err(LinkError::BadValue { key: k, .. }) => prop_assert_eq!(k, key),
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }
}

#[test]
fn link_errors_are_specific() {
    let d = Settings::default();
    assert!(
        matches!(Settings::from_query("colour=red", &d), Err(LinkError::UnknownKey(k)) if k == "colour")
    );
    assert!(
        matches!(Settings::from_query("h=1e-5&h=2e-5", &d), Err(LinkError::Duplicate(k)) if k == "h")
    );
    assert!(matches!(
        Settings::from_query("h=NaN", &d),
        Err(LinkError::BadValue { .. })
    ));
    assert!(matches!(
        Settings::from_query("order=4", &d),
        Err(LinkError::BadValue { .. })
    ));
    let e = Settings::from_query("h=-1e-5", &d).expect_err("negative h");
    assert!(e.to_string().contains("backlash h"), "{e}");
    let e = Settings::from_query("v=1.5", &d).expect_err("v > 1");
    assert!(e.to_string().contains("air volume ratio"), "{e}");
    // Percent-encoding and a leading '#' or '?' are understood.
    let s = Settings::from_query("#h=2%2E5e-5&x0=%2B1e-4", &d).expect("valid");
    assert_eq!((s.h, s.x0), (2.5e-5, 1e-4));
    assert_eq!(Settings::from_query("?", &d), Ok(d));
}

/// Contract: the instant run equals the core's `simulate` for the same scenario.
#[test]
fn run_to_end_equals_simulate() {
    let s = Settings::default();
    let mut run = Run::new(s);
    run.run_to_end();
    let (scenario, options) = s.run_setup().expect("valid");
    let whole = simulate(&scenario, &options).expect("runs");
    assert_eq!(run.status(), Status::Completed);
    assert_eq!(run.samples().len(), whole.samples.len());
    for (a, b) in run.samples().iter().zip(&whole.samples) {
        assert_eq!(a, b);
    }
}

/// Contract: advancing in many small frames gives the same samples as one go.
#[test]
fn frames_do_not_change_the_motion() {
    let s = Settings::default();
    let mut whole = Run::new(s);
    whole.run_to_end();
    let mut live = Run::new(s);
    let mut frames = 0;
    while !live.finished() {
        live.tick(1.0 / 60.0, 0.05);
        frames += 1;
        assert!(frames < 10_000);
    }
    assert_eq!(live.samples().len(), whole.samples().len());
    for (a, b) in live.samples().iter().zip(whole.samples()) {
        assert!((a.x - b.x).abs() <= 1e-12 * s.h, "{a:?} vs {b:?}");
    }
}

/// Contract: with "keep running", a parameter change continues from the current state:
/// time, position and velocity are continuous across the change.
#[test]
fn retarget_continues_the_motion() {
    let s = Settings::default();
    let mut run = Run::new(s);
    run.advance_by(0.004);
    let before = run.current().expect("a sample");
    let n = run.samples().len();
    let s2 = Settings {
        h: 10e-6,
        v: 0.015,
        ..s
    };
    run.retarget(s2);
    assert_eq!(run.settings().h, 10e-6);
    assert_eq!(run.samples().len(), n, "no duplicate sample at the change");
    assert!((run.time() - before.t).abs() < 1e-15);
    run.advance_by(1e-4);
    let next = run.samples()[n];
    assert!(next.t > before.t);
    // Continuity: the next sample is where the old state's Taylor step puts it.
    let dt = next.t - before.t;
    let predicted = before.x + before.v * dt + 0.5 * before.a * dt * dt;
    assert!(
        (next.x - predicted).abs() < 0.05 * s.h,
        "x jumped: {} vs {}",
        next.x,
        predicted
    );
    // A restart goes back to x0.
    run.restart(s2);
    assert_eq!(run.current().map(|c| c.x), Some(s2.x0));
    assert_eq!(run.time(), 0.0);
}

/// Contract: invalid settings give a status that names the bad value, never a panic.
#[test]
fn invalid_settings_are_reported() {
    let bad = Settings {
        integrator: Integrator::Rk4,
        dt: 1e-3, // above T/2
        ..Settings::default()
    };
    let mut run = Run::new(bad);
    run.run_to_end();
    match run.status() {
        Status::Invalid(e) => assert!(e.to_string().contains("RK4"), "{e}"),
        other => panic!("expected invalid, got {other:?}"),
    }
    assert!(Readouts::compute(&bad).is_err());
    let nan = Settings {
        h: f64::NAN,
        ..Settings::default()
    };
    assert!(matches!(Run::new(nan).status(), Status::Invalid(_)));
}

/// Contract: the live loop's work per call is bounded: a huge frame time with a tiny RK4
/// step advances only as far as the work limit, and says it is lagging.
#[test]
fn work_per_frame_is_bounded() {
    let s = Settings {
        integrator: Integrator::Rk4,
        dt: 1e-8,
        duration: 1.0,
        ..Settings::default()
    };
    let mut run = Run::new(s);
    let advanced = run.tick(0.1, 1.0);
    assert!(run.lagging());
    assert!((advanced - hydroservo_core::session::run::MAX_RK4_STEPS_PER_CALL * 1e-8).abs() < 1e-9);
}

/// Contract: the readouts come from the model: the second-order limit cycle at
/// K·T = 20.14 has A/h = 4.8173 (tests/data/reference.json), and the third-order critical
/// x0 of the paper's runs at v = 2 % is 5.5163·h.
#[test]
fn readouts_report_the_analyses() {
    let second = Settings {
        order: Order::Second,
        manual_plant: true,
        gain: 20140.0,
        time_constant: 1e-3,
        h: 1e-5,
        ..Settings::default()
    };
    let r = Readouts::compute(&second).expect("valid");
    let amp = r
        .lines
        .iter()
        .find(|l| l.label.starts_with("Limit-cycle amplitude"))
        .expect("a cycle");
    let a: f64 = amp.value.parse().expect("a number");
    assert!((a / 10.0 - 4.81729).abs() < 1e-3, "A = {a} µm");

    let fig13 = presets::all()
        .into_iter()
        .find(|p| p.name.starts_with("Fig. 13a"))
        .expect("preset");
    let r = Readouts::compute(&fig13.settings).expect("valid");
    let x0c = r
        .lines
        .iter()
        .find(|l| l.label.starts_with("Critical x0"))
        .expect("x0c");
    let x0c: f64 = x0c.value.parse().expect("a number");
    assert!((x0c / 20.0 - 5.516267).abs() < 1e-3, "x0c = {x0c} µm");
    assert!(r.hurwitz_margin.expect("third order") < 0.0);
}

/// Contract: presets are valid, and the three second-order ones straddle the limit cycle
/// as their names say (inside grows, outside decays, the amplitude lies between).
#[test]
fn presets_are_valid_and_named_right() {
    for p in presets::all() {
        p.settings
            .validated()
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
    }
    let get = |n: &str| {
        presets::all()
            .into_iter()
            .find(|p| p.name.starts_with(n))
            .expect(n)
            .settings
    };
    let (a, b, c) = (get("Fig. 7a"), get("Fig. 7b"), get("Fig. 7c"));
    let r = Readouts::compute(&b).expect("valid");
    let amp: f64 = r
        .lines
        .iter()
        .find(|l| l.label.starts_with("Limit-cycle amplitude"))
        .expect("cycle")
        .value
        .parse()
        .expect("num");
    assert!(a.x0 * 1e6 < amp && amp < c.x0 * 1e6);
    assert!(
        (amp - b.x0 * 1e6).abs() < 0.01 * amp,
        "Fig. 7b starts on the cycle: {amp} µm"
    );
}

/// Contract (issue 17): a link opened by the session keeps every key it can read, names
/// the others in the notice (so a link from a newer version with unknown keys still opens
/// its scenario), and the next good link clears the notice.
#[test]
fn a_link_keeps_the_keys_it_can_read() {
    use hydroservo_core::session::{AnalysisView, Tab};
    let mut s = Session::new(Settings::default());
    s.open_link("order=2&h=3.5e-5&x0=abc&colour=red&zoom=2&tab=analysis&view=sweeps");
    assert_eq!(s.bench().settings().order, Order::Second);
    assert_eq!(s.bench().settings().h, 3.5e-5);
    assert_eq!(
        s.bench().settings().x0,
        Settings::default().x0,
        "x0 = abc is not read"
    );
    assert_eq!(s.view().prefs().tab, Tab::Analysis);
    assert_eq!(s.view().analysis_view(), AnalysisView::Sweeps);
    let notice = s.view().notice().expect("a notice").to_owned();
    for named in ["“x0”", "“colour”", "“zoom”"] {
        assert!(notice.contains(named), "{named} in {notice}");
    }
    assert!(!notice.contains("“h”"), "{notice}");
    assert_eq!(
        s.bench().run().settings().h,
        3.5e-5,
        "the run follows the link"
    );
    s.open_link(&s.link());
    assert_eq!(s.view().notice(), None);
}

/// Contract (issue 14): the readouts but the fate depend on neither x0, the integrator nor
/// the duration, so the session keeps them across a drag of x0: computed from the
/// settings themselves they are those of the plant key, and the session's readouts after
/// each change equal a fresh computation, errors included.
#[test]
fn the_readouts_of_the_plant_do_not_depend_on_x0() {
    let bases = [
        "order=3&h=2e-5&v=0.02",
        "order=3&h=2e-5&v=0.012&start=centred",
        "order=2&h=1e-5&manual=1&k=20140&t=1e-3",
        "order=3&h=0&v=0.02",
    ];
    let variants = [
        "x0=1e-4",
        "x0=1.2e-4&duration=0.05",
        "x0=3e-5&method=rk4&dt=3e-5",
        "x0=-2e-4",
    ];
    let mut session = Session::new(Settings::default());
    let (mut compared, mut errors) = (0, 0);
    for base in bases {
        for variant in variants {
            let query = format!("{base}&{variant}");
            let good = Settings::from_query(&query, &Settings::default()).expect("a good query");
            // And two invalid ones: the error must be the settings' own.
            let bad_x0 = Settings {
                x0: f64::NAN,
                ..good
            };
            let bad_duration = Settings {
                duration: -1.0,
                ..good
            };
            for s in [good, bad_x0, bad_duration] {
                let fresh = Readouts::compute(&s);
                let direct = Readouts::of_plant(&s).and_then(|r| r.with_fate(&s));
                // Compared as printed: an error may hold a NaN, which equals nothing.
                let fresh_text = format!("{fresh:?}");
                assert_eq!(fresh_text, format!("{direct:?}"), "{query}");
                session.set_settings(s);
                let kept = format!("{:?}", session.bench_mut().readouts());
                assert_eq!(kept, fresh_text, "{query} through the session");
                compared += 1;
                errors += usize::from(fresh.is_err());
            }
        }
    }
    assert!(
        compared >= 40 && errors >= 24,
        "{compared} compared, {errors} errors"
    );
}

/// Contract (issue 14): `mode=instant` opens the instant view, which computes the run at
/// once; the session's link says so; like the tab, a link that does not name the mode
/// leaves it as it is, and `mode=live` returns to the live view.
#[test]
fn a_link_opens_the_instant_view() {
    use hydroservo_core::session::{Session, ViewMode};
    let mut s = Session::new(Settings::default());
    s.open_link("order=3&h=2e-5&v=0.02&x0=1e-4&duration=0.002&mode=instant");
    assert_eq!(s.view().prefs().mode, ViewMode::Instant);
    assert!(s.link().contains("&mode=instant"), "{}", s.link());
    for _ in 0..20 {
        s.frame(1.0 / 60.0);
    }
    assert!(
        s.bench().run().finished(),
        "the instant view computes the whole run"
    );
    s.open_link("order=3&h=2e-5&v=0.02&x0=2e-4");
    assert_eq!(s.view().prefs().mode, ViewMode::Instant);
    s.open_link("order=3&h=2e-5&v=0.02&x0=2e-4&mode=live");
    assert_eq!(s.view().prefs().mode, ViewMode::Live);
    assert!(!s.link().contains("mode"), "{}", s.link());
}

/// Contract (issue 14): in the instant view a slider drag's runs are coarse, at most
/// `COARSE_SAMPLES` samples, and they are the same motion (each coarse sample is the whole
/// run's at that time, to 1e-9 of the amplitude); when the drag ends the last settings'
/// run is computed in full, as without a drag. The live view never runs coarse.
#[test]
fn a_drag_in_the_instant_view_draws_coarse_then_whole() {
    use hydroservo_core::session::run::COARSE_SAMPLES;
    use hydroservo_core::session::{Session, ViewMode};
    let mut s = Session::new(Settings::default());
    s.open_link("order=3&h=2e-5&v=0.01&x0=1e-4&duration=2&mode=instant");
    assert_eq!(s.view().prefs().mode, ViewMode::Instant);
    s.frame(1.0 / 60.0);
    let whole_before = s.bench().run().samples().len();
    assert!(whole_before > 80_000, "{whole_before} samples");
    s.bench_mut().set_dragging(true);
    for v in [0.011, 0.012, 0.013] {
        s.set_settings(Settings {
            v,
            ..*s.bench().settings()
        });
        s.frame(1.0 / 60.0);
        assert!(s.bench().run().coarse(), "v = {v}");
        assert!(
            s.bench().run().finished(),
            "a coarse run is computed in its frame"
        );
        let n = s.bench().run().samples().len();
        assert!(
            n as f64 <= COARSE_SAMPLES + 1.0 && n > 1000,
            "{n} coarse samples"
        );
    }
    let coarse: Vec<_> = s.bench().run().samples().to_vec();
    s.bench_mut().set_dragging(false);
    assert!(!s.bench().run().coarse());
    assert!(s.bench().run().finished(), "the whole run follows at once");
    let whole = s.bench().run().samples();
    assert!(whole.len() > 80_000, "{} samples", whole.len());
    let expected = simulate(
        &s.bench().settings().run_setup().expect("valid").0,
        &s.bench().settings().run_setup().expect("valid").1,
    )
    .expect("runs");
    assert_eq!(whole.len(), expected.samples.len());
    assert!(whole.iter().zip(&expected.samples).all(|(a, b)| a.x == b.x));
    let amplitude = whole.iter().map(|p| p.x.abs()).fold(0.0, f64::max);
    let mut matched = 0;
    for c in &coarse {
        let i = whole.partition_point(|p| p.t < c.t - 1e-12);
        let w = whole[i];
        assert!(
            (w.t - c.t).abs() < 1e-9 * c.t.max(1e-3),
            "t {} vs {}",
            w.t,
            c.t
        );
        assert!(
            (w.x - c.x).abs() < 1e-9 * amplitude,
            "x({}) = {} coarse, {} whole",
            c.t,
            c.x,
            w.x
        );
        matched += 1;
    }
    assert_eq!(matched, coarse.len());
    // The live view runs whole whatever the pointer does.
    s.open_link("order=3&h=2e-5&v=0.01&x0=1e-4&duration=2&mode=live");
    s.bench_mut().set_dragging(true);
    s.set_settings(Settings {
        v: 0.012,
        ..*s.bench().settings()
    });
    assert!(!s.bench().run().coarse());
    s.bench_mut().set_dragging(false);
}

/// Contract (issue 17): the critical x0 read out is the one of the run's own family of
/// starts: for starts centred in the play (x_k(0) = x0) it is that family's, not the
/// family "from below"; runs of the centred family 1 % above and below it grow and decay.
#[test]
fn the_critical_x0_is_of_the_runs_own_family() {
    use hydroservo_sim::analysis::{Fate, classify, critical};
    use hydroservo_sim::{InitialBacklash, Method};
    let centred = Settings {
        start: StartBacklash::Centred,
        ..Settings::default()
    };
    let r = Readouts::compute(&centred).expect("valid");
    let x0c = r
        .critical
        .as_ref()
        .and_then(|c| c.x0_critical)
        .expect("a critical x0");
    let plant = centred.plant().expect("plant");
    let below = critical(
        &plant,
        centred.h,
        InitialBacklash::FromBelow,
        Method::Exact,
        1e-6,
    )
    .expect("critical")
    .x0_critical
    .expect("x0_c from below");
    assert!(
        (x0c / below - 1.0).abs() > 1e-3,
        "centred {x0c} against from below {below}: another family"
    );
    let fate = |x0: f64| {
        let s = Settings { x0, ..centred };
        classify(&s.scenario().expect("scenario"), Method::Exact).expect("fate")
    };
    assert_eq!(fate(1.01 * x0c), Fate::Diverged);
    assert_eq!(fate(0.99 * x0c), Fate::Converged);
    let line = r
        .lines
        .iter()
        .find(|l| l.label.starts_with("Critical x0"))
        .expect("the line");
    assert!(line.explain.contains("x_k(0) = x0)"), "{}", line.explain);
}

/// Contract: the session's verbs: pinning keeps at most five runs (the oldest dropped),
/// a figure set replaces them and shows its middle case, a trace toggles, and stored
/// state restores the settings and preferences.
#[test]
fn session_pins_toggles_and_restores() {
    use hydroservo_core::session::pinned::{FigureSet, MAX_PINNED};
    use hydroservo_core::session::{Prefs, Session, Stored};
    let mut s = Session::new(Settings {
        duration: 2e-3,
        ..Settings::default()
    });
    for _ in 0..MAX_PINNED + 2 {
        s.bench_mut().pin_current();
    }
    let names: Vec<&str> = s.bench().pinned().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names.len(), MAX_PINNED);
    assert_eq!(names[0], "pinned 3", "{names:?}");
    s.pin_figure(FigureSet::Fig15);
    let names: Vec<&str> = s.bench().pinned().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["a: stable", "b: limit", "c: unstable"]);
    assert!(
        (s.bench().settings().x0 - 110.2e-6).abs() < 1e-15,
        "the middle case is shown"
    );
    s.bench_mut().toggle_trace("b: limit");
    assert!(!s.bench().trace_visible("b: limit"));
    s.bench_mut().toggle_trace("b: limit");
    assert!(s.bench().trace_visible("b: limit"));
    let stored = Stored {
        settings: *s.bench().settings(),
        prefs: Prefs {
            speed: 0.5,
            ..Prefs::default()
        },
        ..Stored::default()
    };
    let back = Session::restore(stored.clone(), None);
    assert_eq!(back.stored(), stored);
    assert_eq!(back.bench().run().settings(), s.bench().settings());
}

/// Contract (issue 23): every file that arrives goes through `Session::receive` by its
/// kind; a record the platform could not read is refused in the Fit to data view with the
/// platform's reason (not as an empty file) and what was loaded before stays; a scene file
/// that is not UTF-8 or not a scene file changes nothing of the lecture.
#[test]
fn arriving_files_are_taken_in_or_refused_with_their_reason() {
    use hydroservo_core::session::file::{
        Arrived, FileKind, ImportError, ReadError, Received, RecordError,
    };
    use hydroservo_core::session::{AnalysisView, Session, Tab};
    let mut s = Session::new(Settings::default());
    let csv: String = std::iter::once("t,x".to_owned())
        .chain((0..40).map(|i| format!("{},{}", f64::from(i) * 1e-4, 1e-4 * 0.9f64.powi(i))))
        .collect::<Vec<_>>()
        .join("\n");
    let record = |name: &str, contents| Arrived {
        name: name.to_owned(),
        kind: FileKind::of_name(name),
        contents,
    };
    assert_eq!(
        s.receive(record("run.csv", Ok(csv.into_bytes()))),
        Received::Record(Ok(40))
    );
    assert_eq!(s.view().prefs().tab, Tab::Analysis);
    assert_eq!(s.view().analysis_view(), AnalysisView::Fit);
    let why = ReadError::Unreadable("permission denied".into());
    assert_eq!(
        s.receive(record("locked.csv", Err(why.clone()))),
        Received::Record(Err(RecordError::Read(why)))
    );
    let fit = &s.view().analysis().fit;
    let said = fit.refused().expect("the refusal is said");
    assert_eq!(
        said,
        "locked.csv was not loaded: it could not be read (permission denied)"
    );
    assert!(!said.contains("empty"), "{said}");
    assert_eq!(fit.loaded().map(|l| l.name.as_str()), Some("run.csv"));
    let lecture = s.teaching().lecture().clone();
    assert_eq!(
        s.receive(record("scenes.json", Ok(vec![0xff, 0x00]))),
        Received::Scenes(Err(ImportError::Read(ReadError::NotText)))
    );
    assert!(matches!(
        s.receive(record("scenes.json", Ok(b"{ \"format\": ".to_vec()))),
        Received::Scenes(Err(ImportError::Scene(_)))
    ));
    assert_eq!(*s.teaching().lecture(), lecture);
}

/// Contract (issue 24): a command is a link key (`command=sine:A:F`, SI units), written
/// only when there is one, read back exactly; a bad one is refused by name and the rest of
/// the link opens; a sine too fast for the run's samples is refused with what to change.
#[test]
fn a_command_is_a_link_key() {
    use hydroservo_core::session::{Link, Session};
    use hydroservo_sim::Command;
    let base = Link::default();
    assert!(!base.to_fragment().contains("command"));
    let l = Link::parse("order=3&h=2e-5&x0=0&command=sine:0.0001:50", &base).expect("a good link");
    assert_eq!(
        l.settings.command,
        Command::Sine {
            amplitude: 1e-4,
            frequency: 50.0
        }
    );
    assert!(
        l.to_fragment().ends_with("&command=sine%3A0.0001%3A50"),
        "{}",
        l.to_fragment()
    );
    assert_eq!(Link::parse(&l.to_fragment(), &base), Ok(l));
    let mut s = Session::new(Settings::default());
    s.open_link("h=3e-5&command=sine:1e-4&x0=0");
    assert_eq!(s.bench().settings().h, 3e-5);
    assert_eq!(s.bench().settings().command, Command::None);
    let notice = s.view().notice().expect("a notice");
    assert!(
        notice.contains("“command” has the value “sine:1e-4”"),
        "{notice}"
    );
    // 10 kHz over 10 s is 100 000 periods: more than the samples a run keeps can draw.
    let fast = Settings {
        command: Command::Sine {
            amplitude: 1e-4,
            frequency: 10_000.0,
        },
        duration: 10.0,
        ..Settings::default()
    };
    let e = fast.validated().expect_err("too fast").to_string();
    assert!(e.contains("shorten the duration"), "{e}");
    let ok = Settings {
        duration: 0.05,
        ..fast
    };
    let (scenario, options) = ok.run_setup().expect("a good setup");
    assert_eq!(scenario.command, ok.command);
    assert!(options.sample_interval <= 1.0 / (40.0 * 10_000.0) + 1e-18);
}

/// The tracking readouts of `preset`'s run, run to its end (from `x0` when given).
fn tracked(preset: &str, x0: Option<f64>) -> hydroservo_core::session::tracking::Tracking {
    let mut settings = presets::all()
        .into_iter()
        .find(|p| p.name == preset)
        .unwrap_or_else(|| panic!("no preset {preset}"))
        .settings;
    if let Some(x0) = x0 {
        settings.x0 = x0;
    }
    let mut s = Session::new(settings);
    s.bench_mut().run_mut().run_to_end();
    s.bench_mut()
        .tracking()
        .cloned()
        .expect("a command's readouts")
}

/// Contract: each command preset does what its description says, read by the readouts
/// the page shows: the step settles inside A ± h; the second-order step hunts on the
/// limit cycle; the ramp's error is the one expected; the sine has two responses, the
/// large one from rest and the small one from x0 = 100 µm.
#[test]
fn the_command_presets_do_what_they_say() {
    use hydroservo_core::session::tracking::Tracked;
    use hydroservo_sim::analysis::forced::{Hunting, SineSteady};
    let Tracked::Step(step) = tracked("Step: the dead band", None).measured else {
        panic!("a step");
    };
    assert_eq!(step.hunting, Hunting::Settles);
    assert!(step.settling_time.is_some(), "{step:?}");
    assert!(step.residual_error.abs() < step.band, "{step:?}");
    let Tracked::Step(hunt) = tracked("Step: hunting (2nd order)", None).measured else {
        panic!("a step");
    };
    assert!(matches!(hunt.hunting, Hunting::Cycles { .. }), "{hunt:?}");
    assert_eq!(hunt.settling_time, None);
    let Tracked::Ramp(ramp) = tracked("Ramp: following error", None).measured else {
        panic!("a ramp");
    };
    assert!(
        (ramp.error - ramp.expected_error).abs() < 1e-3 * ramp.expected_error.abs(),
        "{ramp:?}"
    );
    assert_eq!(ramp.reversals, 0);
    let gain = |x0| match tracked("Sine: the jump", x0).measured {
        Tracked::Sine(SineSteady::Periodic(f) | SineSteady::Subharmonic { fundamental: f, .. }) => {
            f.gain
        }
        other => panic!("from {x0:?}: {other:?}"),
    };
    let (large, small) = (gain(None), gain(Some(100e-6)));
    assert!(
        (large - 5.5).abs() < 0.1 && (small - 0.99).abs() < 0.02,
        "{large} {small}"
    );
}

/// Contract: with a command the readouts have no fate of a release but what the command
/// expects (a ramp's following error R/K − h·sign R), and the page's readouts of the run
/// fill in as the live run plays.
#[test]
fn a_command_has_its_own_readouts() {
    let settings = Settings::from_query(
        "order=3&h=2e-5&v=0.01&x0=0&command=ramp:-0.004&duration=0.05",
        &Settings::default(),
    )
    .expect("a valid link");
    let r = Readouts::compute(&settings).expect("the readouts");
    assert!(r.fate.is_none());
    assert!(!r.lines.iter().any(|l| l.label == "Run from x0"));
    let expected = r
        .lines
        .iter()
        .find(|l| l.label.starts_with("Expected following error"))
        .expect("the ramp's line");
    let value: f64 = expected.value.parse().expect("a number");
    let k = r.plant.gain;
    let want = (-0.004 / k + 2e-5) * 1e6;
    assert!((value - want).abs() < 1e-3, "{value} against {want}");
    let mut s = Session::new(settings);
    s.bench_mut().run_mut().advance_by(0.01);
    let early = s.bench_mut().tracking().cloned().expect("tracking early");
    s.bench_mut().run_mut().run_to_end();
    let late = s.bench_mut().tracking().cloned().expect("tracking late");
    assert_ne!(early, late, "the readouts follow the run");
}

/// Contract: a drag's ghosts stay while the scenario is varied (a slider, a typed value)
/// and are forgotten when another scenario is shown (a preset, a link).
#[test]
fn a_new_scenario_forgets_the_ghosts() {
    let base = Settings::default();
    let drag = |s: &mut Session| {
        s.bench_mut().set_dragging(true);
        for i in 1..=3 {
            s.set_settings(Settings {
                x0: base.x0 * (1.0 + 0.1 * f64::from(i)),
                ..base
            });
        }
        s.bench_mut().set_dragging(false);
        assert_eq!(s.bench().ghosts().len(), 3, "the drag's runs replaced");
    };
    let mut s = Session::new(base);
    drag(&mut s);
    s.set_settings(Settings {
        h: 2.0 * base.h,
        ..base
    });
    assert_eq!(s.bench().ghosts().len(), 3, "a typed value keeps them");
    let preset = presets::all()[1].settings;
    s.load_preset(preset);
    assert!(s.bench().ghosts().is_empty(), "a preset forgets them");
    assert_eq!(*s.bench().settings(), preset);
    drag(&mut s);
    s.open_link("order=2&h=1e-5&v=0&x0=1e-4");
    assert!(s.bench().ghosts().is_empty(), "a link forgets them");
}

/// The Fit view's records take the command they were made under as a spec; a spec that
/// cannot be read is refused in words and the command stays; the lab's records carry it.
#[test]
fn a_records_command_is_said_in_a_spec() {
    use hydroservo_sim::Command;
    let mut s = Session::new(Settings::default());
    let csv: String = std::iter::once("t_s,x_m\n".to_owned())
        .chain((0..40).map(|i| {
            format!(
                "{},{}\n",
                f64::from(i) * 1e-4,
                1e-4 * (f64::from(i) * 0.3).cos()
            )
        }))
        .collect();
    s.load_record("run.csv", csv.as_bytes()).expect("reads");
    let fit = &mut s.view_mut().analysis_mut().fit;
    assert_eq!(fit.command_of("run.csv"), Command::None);
    fit.set_command("run.csv", "step:1e-4").expect("a command");
    assert_eq!(fit.command_of("run.csv"), Command::Step { amplitude: 1e-4 });
    let err = fit.set_command("run.csv", "jump:1").expect_err("refused");
    assert!(
        matches!(err, hydroservo_core::session::fit::LabError::Command(_)),
        "{err:?}"
    );
    assert!(err.to_string().contains("not a command"), "{err}");
    assert_eq!(fit.command_of("run.csv"), Command::Step { amplitude: 1e-4 });
    assert_eq!(fit.records()[0].command, Command::Step { amplitude: 1e-4 });
}
