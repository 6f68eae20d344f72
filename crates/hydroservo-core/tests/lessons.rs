//! Contract (issue 13), in the session layer: the lessons read, each step opens the
//! scenario, view, panels, camera and pinned figure it names, every question has an
//! answer from the model and is judged against it, the numbers the captions state are the
//! model's, and links open lesson steps and shared sequences.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use hydroservo_core::session::scene::{Ask, Panels, Sequence};
use hydroservo_core::session::teach::{Answer, Outcome, Source, truth};
use hydroservo_core::session::{Link, Readouts, Session, Settings, Tab, lessons};
use hydroservo_sim::analysis::{self, Fate};
use hydroservo_sim::{InitialBacklash, Method, Order, PhysicalParams, Plant};

/// Contract: every lesson file reads; there are at least four, each of 3 to 8 steps, in
/// the order of the model's progression.
#[test]
fn the_lessons_read() {
    for (name, r) in lessons::read_all() {
        assert!(r.is_ok(), "{name}: {}", r.unwrap_err());
    }
    let ids: Vec<&str> = lessons::all().iter().map(|l| l.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "backlash",
            "second-order",
            "third-order",
            "paper",
            "command"
        ]
    );
    for l in lessons::all() {
        assert!(
            (3..=8).contains(&l.scenes.len()),
            "{}: {} steps",
            l.id,
            l.scenes.len()
        );
    }
}

/// Contract: opening a step sets the scenario and view its link names, its panels and
/// camera, pins its figure, and hides the run exactly when it asks a question.
#[test]
fn every_step_sets_what_it_names() {
    for l in lessons::all() {
        for (i, scene) in l.scenes.iter().enumerate() {
            let mut s = Session::new(Settings::default());
            assert!(s.open_lesson(&l.id, i));
            let want = Link::parse(&scene.link, &Link::default()).unwrap();
            let at = format!("{} step {}", l.id, i + 1);
            assert_eq!(*s.bench().settings(), want.settings, "{at}");
            assert_eq!(s.view().prefs().tab, want.tab, "{at}");
            if want.tab == Tab::Analysis {
                assert_eq!(s.view().analysis_view(), want.view, "{at}");
            }
            assert_eq!(s.view().panels(), scene.panels, "{at}");
            assert_eq!(
                s.bench().pinned().len(),
                if scene.pin.is_some() { 3 } else { 0 },
                "{at}"
            );
            assert_eq!(
                s.teaching().outcome_hidden(),
                scene.question.is_some(),
                "{at}"
            );
            assert_eq!(s.bench().run().playing(), scene.question.is_none(), "{at}");
            assert!(s.view().notice().is_none(), "{at}: {:?}", s.view().notice());
            let t = s.teaching().followed().unwrap();
            assert_eq!((t.step, t.steps()), (i, l.scenes.len()), "{at}");
        }
    }
}

/// Contract: every question has an answer for its scenario, and committing to the answer
/// is judged right, to another answer wrong; the run then plays.
#[test]
fn every_question_is_answered_by_the_model() {
    for l in lessons::all() {
        for (i, scene) in l.scenes.iter().enumerate() {
            let Some(q) = &scene.question else { continue };
            let at = format!("{} step {}", l.id, i + 1);
            let settings = Link::parse(&scene.link, &Link::default()).unwrap().settings;
            let r = Readouts::compute(&settings).unwrap();
            let t = truth(q.ask, &settings, &r).unwrap_or_else(|e| panic!("{at}: {e}"));
            assert!(!t.why.is_empty(), "{at}");
            let wrong = match t.value {
                Answer::Fate(o) => Answer::Fate(*Outcome::ALL.iter().find(|&&x| x != o).unwrap()),
                Answer::Number(v) => Answer::Number(2.0 * v),
                Answer::Boundary(x) => Answer::Boundary(2.0 * x),
                Answer::Cause(c) => {
                    let Ask::Cause { finding } = q.ask else {
                        panic!("{at}: a cause for another question");
                    };
                    Answer::Cause(*finding.causes().iter().find(|&&x| x != c).unwrap())
                }
            };
            for (p, right) in [(t.value, true), (wrong, false)] {
                let mut s = Session::new(Settings::default());
                s.open_lesson(&l.id, i);
                if let Answer::Boundary(x0) = p {
                    s.set_settings(Settings {
                        x0,
                        ..*s.bench().settings()
                    });
                }
                assert!(s.teaching().outcome_hidden(), "{at}");
                s.predict(p);
                let v = s.teaching().followed().unwrap().verdict.clone().unwrap();
                assert_eq!(v.right, right, "{at}: {}", v.line);
                assert!(
                    !s.teaching().outcome_hidden() && s.bench().run().playing(),
                    "{at}"
                );
            }
        }
    }
}

/// Contract: the fates the questions ask about are the runs' own: a run of the step's
/// scenario, long enough, ends as the answer says (dies out: |x_k| at the end within
/// 1 % of h; grows: past 100·x0; a cycle: neither).
#[test]
fn fate_answers_are_what_the_runs_do() {
    use hydroservo_sim::{SimOptions, simulate};
    for l in lessons::all() {
        for (i, scene) in l.scenes.iter().enumerate() {
            if scene.question.as_ref().map(|q| q.ask) != Some(Ask::Fate) {
                continue;
            }
            let at = format!("{} step {}", l.id, i + 1);
            let settings = Link::parse(&scene.link, &Link::default()).unwrap().settings;
            let r = Readouts::compute(&settings).unwrap();
            let Answer::Fate(o) = truth(Ask::Fate, &settings, &r).unwrap().value else {
                panic!("{at}");
            };
            let (scenario, opts) = settings.run_setup().unwrap();
            let long = SimOptions {
                duration: 2.0,
                ..opts
            };
            let run = simulate(&scenario, &long);
            let (h, x0) = (settings.h, settings.x0.abs());
            let grew = match &run {
                Err(_) => true,
                Ok(t) => t.samples.iter().any(|s| s.x.abs() > 100.0 * x0),
            };
            let last = run.as_ref().ok().and_then(|t| t.samples.last().copied());
            match o {
                Outcome::Grows => assert!(grew, "{at}: did not grow"),
                Outcome::DiesOut => {
                    let s = last.unwrap();
                    assert!(
                        !grew && s.xk.abs() < 0.01 * h,
                        "{at}: x_k = {} at the end",
                        s.xk
                    );
                }
                Outcome::Cycle => {
                    let s = last.unwrap();
                    let tail = run.as_ref().unwrap().samples.iter().rev().take(2000);
                    let amp = tail.map(|s| s.x.abs()).fold(0.0, f64::max);
                    assert!(
                        !grew && amp > h,
                        "{at}: amplitude {amp} at the end, x_k {}",
                        s.xk
                    );
                }
            }
        }
    }
}

fn third(v: f64) -> Plant {
    PhysicalParams::default().third_order(v).unwrap()
}

fn x0c_over_h(p: &Plant) -> f64 {
    let h = 2e-5;
    let r = analysis::critical(p, h, InitialBacklash::FromBelow, Method::Exact, 1e-9).unwrap();
    r.x0_critical.unwrap() / h
}

/// Contract: the numbers the captions state are the model's, to the digits printed.
#[test]
fn the_captions_numbers_are_the_models() {
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
    // The existence threshold K·T = 3.0448 (lessons 1, 2 and 4).
    let cycle = |kt: f64| {
        let p = Plant::second(1000.0, kt / 1000.0).unwrap();
        analysis::limit_cycle(&p, 1e-4, Method::Exact)
            .unwrap()
            .cycle
    };
    assert!(cycle(3.0449).is_some() && cycle(3.0447).is_none());
    // Fig. 7's K·T ≈ 1488 and its cycle A/h = 48.13 (lessons 2 and 4).
    let fig7 = lessons::find("second-order").unwrap().scenes[0]
        .link
        .clone();
    let s = Link::parse(&fig7, &Link::default()).unwrap().settings;
    let p = s.plant().unwrap();
    assert!(close(p.kt(), 1488.0, 0.5), "K·T = {}", p.kt());
    let a = analysis::limit_cycle(&p, s.h, Method::Exact)
        .unwrap()
        .cycle
        .unwrap();
    assert!(
        close(a.amplitude / s.h, 48.13, 0.005),
        "A/h = {}",
        a.amplitude / s.h
    );
    // The paper's printed second order: K·T = 0.229, no cycle.
    assert!(close(957.0 * 2.39e-4, 0.229, 0.0005));
    // v* = 1.5328 %, the margins at 1.48 % and 1.5 % (lessons 3 and 4).
    let vs = PhysicalParams::default()
        .hurwitz_boundary()
        .unwrap()
        .unwrap();
    assert!(close(vs * 100.0, 1.5328, 5e-5), "v* = {vs}");
    assert!(close(third(0.0148).hurwitz_margin(), 0.0075, 5e-5));
    assert!(close(third(0.015).hurwitz_margin(), 0.0046, 5e-5));
    // x0_c/h over v (lesson 3): 11.0 at 1.6 %, 5.58 at 2 %, 3.21 at 3 %.
    assert!(close(x0c_over_h(&third(0.016)), 11.0, 0.05));
    assert!(close(x0c_over_h(&third(0.02)), 5.58, 0.005));
    assert!(close(x0c_over_h(&third(0.03)), 3.21, 0.005));
    // The paper's runs (K = 1000, 2ζ = 0.483438): 5.5163·h and A* = 3.254·h (lesson 4);
    // the printed Table 1 row: 5.6549·h.
    let runs = Plant::third(1000.0, 5.467e-4, 0.241_719).unwrap();
    assert!(close(x0c_over_h(&runs), 5.5163, 5e-5));
    let r =
        analysis::critical(&runs, 2e-5, InitialBacklash::FromBelow, Method::Exact, 1e-9).unwrap();
    assert!(close(r.orbit.unwrap().amplitude / 2e-5, 3.254, 5e-4));
    let printed = Plant::third(997.55, 5.467e-4, 0.485_438 / 2.0).unwrap();
    assert!(
        close(x0c_over_h(&printed), 5.6549, 5e-5),
        "{}",
        x0c_over_h(&printed)
    );
    // The fate at v = 1.5 %: the exact run dies out, the paper's RK4 (hold) does not.
    assert_eq!(
        fate_of("order=3&h=0.00002&v=0.015&x0=0.0004", Order::Third),
        Fate::Converged
    );
}

/// Contract: Table 4's step (lesson 4): its element is the clock's fit (K = 999.31,
/// 2ζ = 0.48250, T2 = 0.546618 ms), its rows agree to 0.029 µm where the paper printed them,
/// to 0.03 µm at their labels up to 2.5 ms and up to 4.3 µm off at their labels from 3 ms
/// on; the answer is the output clock, and the rows are drawn once it is given.
#[test]
fn the_table4_steps_numbers_are_the_models() {
    use hydroservo_core::session::scene::{Cause, Finding};
    use hydroservo_core::session::teach::Answer;
    use hydroservo_sim::paper::{TABLE4, table4};
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
    let step = lessons::find("paper")
        .unwrap()
        .scenes
        .iter()
        .find(|s| s.title.starts_with("Predict: Table 4"))
        .expect("the Table 4 step");
    let s = Link::parse(&step.link, &Link::default()).unwrap().settings;
    let fit = table4::clock().unwrap();
    let p = s.plant().unwrap();
    for (a, b) in [
        (p.gain, fit.plant.gain),
        (p.two_zeta(), fit.plant.two_zeta()),
        (p.time_constant, fit.plant.time_constant),
    ] {
        assert!(((a - b) / b).abs() < 1e-6, "{a} against the fit's {b}");
    }
    assert!(close(fit.plant.gain, 999.31, 0.005));
    assert!(close(fit.plant.two_zeta(), 0.48250, 5e-6));
    assert!(close(fit.plant.time_constant * 1e3, 0.546618, 5e-7));
    assert!(fit.max_dx < 0.029 + 5e-4, "{}", fit.max_dx);
    assert_eq!((s.h, s.x0), table4::TABLE4_RUN);
    let run = hydroservo_sim::simulate(
        &s.scenario().unwrap(),
        &hydroservo_sim::SimOptions {
            duration: 0.018,
            sample_interval: 1e-5,
            ..hydroservo_sim::SimOptions::default()
        },
    )
    .unwrap();
    let off = |r: usize| {
        let i = (TABLE4[r][0] / 1e-2).round() as usize;
        (run.samples[i].x * 1e6 - TABLE4[r][1]).abs()
    };
    let rows = |f: fn(f64) -> bool| {
        (0..TABLE4.len())
            .filter(move |&r| f(TABLE4[r][0]) && !table4::x_is_typo(r))
            .collect::<Vec<_>>()
    };
    let early = rows(|t| t <= 2.5).into_iter().map(off).fold(0.0, f64::max);
    let late = rows(|t| t > 2.5).into_iter().map(off).fold(0.0, f64::max);
    assert!(early < 0.03, "{early}");
    assert!(close(late, 4.3, 0.05), "{late}");
    let r = Readouts::compute(&s).unwrap();
    let ask = hydroservo_core::session::scene::Ask::Cause {
        finding: Finding::Table4AfterMinimum,
    };
    assert_eq!(
        truth(ask, &s, &r).unwrap().value,
        Answer::Cause(Cause::OutputClock)
    );
    // The overlay shows the rows once answered.
    let mut session = Session::new(Settings::default());
    let i = lessons::find("paper")
        .unwrap()
        .scenes
        .iter()
        .position(|sc| sc.title == step.title)
        .unwrap();
    assert!(session.open_lesson("paper", i));
    assert!(session.teaching().overlay_points().is_empty());
    session.predict(Answer::Cause(Cause::OutputClock));
    let points = session.teaching().overlay_points();
    assert_eq!(points.len(), 2);
    assert!(points.iter().all(|p| p.points.len() == TABLE4.len()));
}

fn fate_of(link: &str, order: Order) -> Fate {
    let s = Link::parse(link, &Link::default()).unwrap().settings;
    assert_eq!(s.order, order);
    analysis::classify(&s.scenario().unwrap(), s.method()).unwrap()
}

/// Contract: `lesson=ID&step=N` opens that step, and the link written back is the same;
/// a changed scenario is written after it; a bad lesson, step or sequence is a notice
/// and the rest of the link is used.
#[test]
fn links_open_lesson_steps() {
    let mut s = Session::new(Settings::default());
    s.open_link("lesson=third-order&step=3");
    assert_eq!(s.teaching().followed().unwrap().step, 2);
    assert_eq!(s.link(), "lesson=third-order&step=3");
    assert!(s.view().notice().is_none());
    s.open_link("lesson=third-order&step=3&h=4e-5");
    assert_eq!(s.bench().settings().h, 4e-5);
    assert!(
        s.link()
            .starts_with("lesson=third-order&step=3&order=3&h=0.00004"),
        "{}",
        s.link()
    );
    let mut back = Session::new(Settings::default());
    back.open_link(&s.link());
    assert_eq!(back.bench().settings(), s.bench().settings());
    assert_eq!(back.teaching().followed().unwrap().step, 2);
    s.open_link("lesson=nope&h=3e-5");
    assert!(s.teaching().followed().is_none());
    assert_eq!(s.bench().settings().h, 3e-5);
    assert!(
        s.view().notice().unwrap().contains("no lesson “nope”"),
        "{:?}",
        s.view().notice()
    );
    s.open_link("lesson=backlash&step=99");
    assert_eq!(s.teaching().followed().unwrap().step, 3);
    assert!(s.view().notice().unwrap().contains("past the last step"));
    s.open_link("lesson=backlash&step=x");
    assert_eq!(s.teaching().followed().unwrap().step, 0);
    assert!(s.view().notice().is_some());
    s.open_link("scenes=damaged&tab=time");
    assert!(s.teaching().followed().is_none());
    assert_eq!(s.view().prefs().tab, Tab::Time);
    assert!(
        s.view().notice().unwrap().contains("damaged"),
        "{:?}",
        s.view().notice()
    );
    s.open_link("projector=1&h=2e-5");
    assert!(s.view().prefs().projector);
    assert!(s.link().ends_with("&projector=1"));
}

/// Contract: a lecturer's scenes are saved, reordered, removed, exported and imported as
/// a file, shared as one link that opens them, and presented step by step; a malformed
/// file changes nothing.
#[test]
fn a_lecture_is_made_shared_and_presented() {
    let mut s = Session::new(Settings::default());
    s.open_link("order=3&h=2e-5&v=0.02&x0=1.4e-4&tab=phase");
    assert!(s.add_scene("Growth", "Above x0_c."));
    s.open_link("order=2&h=1e-4&manual=1&k=1000&t=0.01&x0=5e-4&tab=motion");
    assert!(s.add_scene("Cycle", "K·T = 10."));
    s.teaching_mut().lecture_mut().move_scene(1, true);
    let titles: Vec<&str> = s
        .teaching()
        .lecture()
        .scenes
        .iter()
        .map(|c| c.title.as_str())
        .collect();
    assert_eq!(titles, ["Cycle", "Growth"]);
    let file = s.teaching().lecture().export().unwrap();
    let mut other = Session::new(Settings::default());
    assert_eq!(other.teaching_mut().lecture_mut().import(&file), Ok(2));
    assert_eq!(other.teaching().lecture(), s.teaching().lecture());
    assert!(
        other
            .teaching_mut()
            .lecture_mut()
            .import("{ not json")
            .is_err()
    );
    assert_eq!(
        other.teaching().lecture(),
        s.teaching().lecture(),
        "a bad file changed the lecture"
    );
    // One link opens the sequence at its first scene.
    let link = s.teaching().lecture().link().unwrap();
    let mut student = Session::new(Settings::default());
    student.open_link(&link);
    let t = student.teaching().followed().unwrap();
    assert_eq!((t.source.clone(), t.steps()), (Source::Shared, 2));
    assert_eq!(student.view().prefs().tab, Tab::Motion);
    assert_eq!(student.bench().settings().order, Order::Second);
    student.next_step();
    assert_eq!(student.view().prefs().tab, Tab::Phase);
    assert_eq!(
        student.link(),
        format!("{}&step=2", link.trim_end_matches("&step=1"))
    );
    // Presenting, and Reset All back to the scene after a change.
    assert!(s.present_lecture());
    s.set_settings(Settings {
        h: 5e-5,
        ..*s.bench().settings()
    });
    s.reset_all();
    assert_eq!(s.bench().settings().h, 1e-4);
    s.teaching_mut().lecture_mut().remove_scene(0);
    assert_eq!(s.teaching().lecture().scenes.len(), 1);
    let seq: Sequence = Sequence::from_json(&s.teaching().lecture().export().unwrap()).unwrap();
    assert_eq!(seq.scenes[0].title, "Growth");
    assert_eq!(seq.scenes[0].panels, Panels::default());
}

/// Contract: Reset All outside a lesson restores the default scenario and view, keeping
/// the projector look.
#[test]
fn reset_all_restores_the_defaults() {
    let mut s = Session::new(Settings::default());
    s.open_link("order=2&h=1e-4&tab=motion&projector=1");
    s.bench_mut().pin_current();
    s.reset_all();
    assert_eq!(*s.bench().settings(), Settings::default());
    assert_eq!(s.view().prefs().tab, Tab::Both);
    assert!(s.bench().pinned().is_empty());
    assert!(s.view().prefs().projector);
}

/// The run of lesson `id`'s step `i` played to its end, and what it did under its command.
fn tracked(id: &str, i: usize) -> (Session, hydroservo_core::session::tracking::Tracked) {
    let mut s = Session::new(Settings::default());
    assert!(s.open_lesson(id, i), "{id} step {}", i + 1);
    s.bench_mut().run_mut().run_to_end();
    let t = s
        .bench_mut()
        .tracking()
        .unwrap_or_else(|| panic!("{id} step {}: no command", i + 1))
        .measured
        .clone();
    (s, t)
}

/// Contract: lesson 5's numbers (following a command) are what its runs do: the step
/// stops in A ± h; the ramp's answer key R/K − h·sign R is the simulated x_a − x and its
/// caption's K the loop's; the second-order step hunts on the ±48.13·h cycle; the
/// describing function's band of three solutions at A = h is 292.2 … 320.3 Hz; from rest
/// the 305 Hz sine settles on the large response (×5.5), from x0 = 100 µm on the small
/// one (×0.99, every third period) beside the DF's small branch 0.98.
#[test]
fn the_command_lessons_numbers_are_the_models() {
    use hydroservo_core::session::readouts::Expected;
    use hydroservo_core::session::tracking::Tracked;
    use hydroservo_sim::analysis::forced::{Hunting, SineSteady};
    use hydroservo_sim::describing;
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
    let l = lessons::find("command").unwrap();
    // The step: settled within A ± h (180 … 220 µm).
    let (_, Tracked::Step(step)) = tracked("command", 0) else {
        panic!("step 1 is a step");
    };
    assert_eq!((step.set_point, step.band), (200e-6, 20e-6));
    assert!(step.settling_time.is_some(), "{step:?}");
    assert_eq!(step.hunting, Hunting::Settles);
    // The ramp: the caption's K, the answer key, the simulated error.
    let (s, Tracked::Ramp(ramp)) = tracked("command", 1) else {
        panic!("step 2 is a ramp");
    };
    let settings = *s.bench().settings();
    let r = Readouts::compute(&settings).unwrap();
    assert!(close(r.plant.gain, 992.6, 0.05), "K = {}", r.plant.gain);
    assert!(l.scenes[1].caption.contains("K = 992.6 1/s"));
    let q = l.scenes[1].question.as_ref().unwrap();
    let Answer::Number(key) = truth(q.ask, &settings, &r).unwrap().value else {
        panic!("a number");
    };
    let want = (5e-3 / r.plant.gain - 20e-6) * 1e6;
    assert!(close(key, want, 1e-9), "{key} against {want}");
    assert!(
        close(ramp.error * 1e6, key, 0.02 * key.abs()),
        "simulated {} µm against {key} µm",
        ramp.error * 1e6
    );
    // Hunting: K·T ≈ 1488, the cycle ±48.13·h about A, and the run never settles.
    let (s, Tracked::Step(hunt)) = tracked("command", 2) else {
        panic!("step 3 is a step");
    };
    let settings = *s.bench().settings();
    let r = Readouts::compute(&settings).unwrap();
    assert!(close(r.plant.kt(), 1488.0, 0.5));
    let Some(Expected::Step {
        hunting: Ok(Hunting::Cycles { amplitude }),
        ..
    }) = r.expected
    else {
        panic!("the second order hunts: {:?}", r.expected);
    };
    assert!(close(amplitude / settings.h, 48.13, 0.005), "{amplitude}");
    assert_eq!(hunt.settling_time, None, "{hunt:?}");
    // The band of three solutions at A = h.
    let settings = Link::parse(&l.scenes[3].link, &Link::default())
        .unwrap()
        .settings;
    let plant = settings.plant().unwrap();
    let jumps = describing::jump_frequencies(&plant, 20e-6, 20e-6, 200.0, 400.0, 400).unwrap();
    assert_eq!(jumps.len(), 2, "{jumps:?}");
    assert!(
        close(jumps[0], 292.2, 0.05) && close(jumps[1], 320.3, 0.05),
        "{jumps:?}"
    );
    // The jump: from rest the large response, from x0 = 100 µm the small one.
    let (_, Tracked::Sine(SineSteady::Periodic(large))) = tracked("command", 4) else {
        panic!("step 5 settles with the command's period");
    };
    assert!(close(large.gain, 5.5, 0.05), "{large:?}");
    let (
        _,
        Tracked::Sine(SineSteady::Subharmonic {
            fundamental,
            multiple,
        }),
    ) = tracked("command", 5)
    else {
        panic!("step 6 settles every third period");
    };
    assert_eq!(multiple, 3);
    assert!(close(fundamental.gain, 0.99, 0.01), "{fundamental:?}");
    let df = describing::forced(&plant, 20e-6, 20e-6, 305.0).unwrap();
    assert_eq!(df.len(), 3, "{df:?}");
    assert!(close(df[0].gain, 0.98, 0.005), "{df:?}");
}
