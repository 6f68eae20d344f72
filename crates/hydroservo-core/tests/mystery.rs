//! Contract (issue 26): a teacher's mystery servo. The maker hides the servo the controls
//! set in a student's link (which carries no value) and a teacher's (with the key); the
//! student's page opens it in the Fit view, records runs of the hidden servo within the
//! budget (refused past it), fits them together and submits: each estimate is judged
//! within its fit interval against the hidden value, which is shown only then. A
//! student cannot reveal the values; the teacher's link can; a damaged code is refused
//! in words.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use hydroservo_core::fit::Key;
use hydroservo_core::session::fit::{LabError, Maker, MysteryLinks};
use hydroservo_core::session::progressive::Budget;
use hydroservo_core::session::settings::Settings;
use hydroservo_core::session::{AnalysisView, Session};

/// Advances the view's fit until it ends.
fn fit_to_the_end(s: &mut Session) {
    let settings = *s.bench().settings();
    let fit = &mut s.view_mut().analysis_mut().fit;
    fit.start(&settings);
    let mut steps = 0;
    while fit.advance(Budget::items(usize::MAX)) || fit.running() {
        steps += 1;
        assert!(steps < 10_000, "the fit did not end");
    }
}

/// The servo the teacher hides: v = 1.5 %, h = 15 µm.
fn hidden() -> Settings {
    Settings {
        v: 0.015,
        h: 15e-6,
        ..Settings::default()
    }
}

/// The maker's links of the hidden servo (a budget of 3 runs, key "barn owl"); without
/// a key it refuses in words.
fn links() -> (String, String) {
    let mut teacher = Session::new(Settings::default());
    teacher.set_settings(hidden());
    let fit = &mut teacher.view_mut().analysis_mut().fit;
    fit.make_mystery(&hidden(), 1);
    assert_eq!(fit.made(), Some(&Err(LabError::NoKey)));
    assert!(LabError::NoKey.to_string().contains("key"));
    fit.set_maker(Maker {
        key: "barn owl".into(),
        budget: 3,
        ..fit.maker().clone()
    });
    fit.make_mystery(&hidden(), 1);
    let MysteryLinks { student, teacher } = fit.made().cloned().unwrap().unwrap();
    (student, teacher)
}

#[test]
fn the_students_link_shows_no_value() {
    let (student_link, teacher_link) = links();
    assert!(teacher_link.starts_with(&student_link) && teacher_link.ends_with("teacher=barn+owl"));
    for digits in ["015", "1.5", "15e-6", "1.5e-5", "owl"] {
        assert!(!student_link.contains(digits), "{digits} in {student_link}");
    }
    let mut s = Session::new(Settings::default());
    s.open_link(&student_link);
    assert_eq!(s.view().analysis_view(), AnalysisView::Fit);
    assert!(s.view().notice().is_none(), "{:?}", s.view().notice());
    let m = s
        .view()
        .analysis()
        .fit
        .mystery()
        .expect("a mystery is open")
        .clone();
    assert!(!m.teacher && !m.shown());
    assert!(s.link().contains(&format!("mystery={}", m.code)) && !s.link().contains("teacher"));
    s.view_mut().analysis_mut().fit.reveal();
    assert!(
        !s.view().analysis().fit.mystery().unwrap().shown(),
        "a student cannot reveal"
    );
}

#[test]
fn the_teachers_link_shows_the_values_and_a_damaged_code_is_refused() {
    let (student_link, teacher_link) = links();
    let mut t = Session::new(Settings::default());
    t.open_link(&teacher_link);
    t.view_mut().analysis_mut().fit.reveal();
    let m = t.view().analysis().fit.mystery().unwrap();
    assert!(m.teacher && m.shown());
    assert_eq!(
        m.mystery.truths(),
        vec![(Key::H, hidden().h), (Key::V, hidden().v)]
    );
    let mut w = Session::new(Settings::default());
    w.open_link(&format!("{student_link}&teacher=cat"));
    assert!(
        w.view()
            .notice()
            .is_some_and(|n| n.contains("teacher key does not open"))
    );
    let mut d = Session::new(Settings::default());
    d.open_link(&student_link.replace("mystery=", "mystery=x"));
    assert!(
        d.view().notice().is_some_and(|n| n.contains("damaged")),
        "{:?}",
        d.view().notice()
    );
    assert!(d.view().analysis().fit.mystery().is_none());
}

#[test]
fn a_student_identifies_a_mystery_servo() {
    let (student_link, _) = links();
    let mut s = Session::new(Settings::default());
    s.open_link(&student_link);
    // The student's controls are their own guess; the records are the hidden servo's.
    for x0 in [70e-6, 130e-6, -100e-6] {
        s.set_settings(Settings {
            x0,
            duration: 0.03,
            v: 0.02,
            h: 5e-6,
            ..Settings::default()
        });
        let settings = *s.bench().settings();
        let name = s
            .view_mut()
            .analysis_mut()
            .fit
            .record_mystery(&settings)
            .expect("recorded");
        assert!(name.contains(&format!("{:.1} µm", x0 * 1e6)), "{name}");
    }
    let settings = *s.bench().settings();
    let err = s
        .view_mut()
        .analysis_mut()
        .fit
        .record_mystery(&settings)
        .unwrap_err();
    assert_eq!(err, LabError::BudgetSpent { budget: 3 });
    assert!(
        err.to_string().contains("budget of 3 runs is spent"),
        "{err}"
    );
    let err = s.view_mut().analysis_mut().fit.submit().unwrap_err();
    assert_eq!(err, LabError::NoJointFit);
    assert!(err.to_string().contains("fit the records first"), "{err}");

    fit_to_the_end(&mut s);
    let fit = &s.view().analysis().fit;
    let joint = fit
        .joint()
        .expect("a joint fit")
        .as_ref()
        .expect("fitted")
        .clone();
    assert_eq!(joint.records.len(), 3);
    for (key, truth) in [(Key::H, hidden().h), (Key::V, hidden().v)] {
        let e = joint.shared.iter().find(|e| e.key == key).unwrap();
        let sd = e.std.expect("determined");
        println!(
            "{} = {:.6e} ± {sd:.2e} (hidden {truth:.6e})",
            key.name(),
            e.value
        );
        assert!((e.value - truth).abs() < 5.0 * sd, "{}", key.name());
    }
    s.view_mut().analysis_mut().fit.submit().expect("submitted");
    let m = s.view().analysis().fit.mystery().unwrap();
    assert!(m.shown());
    let verdict = m.verdict.as_ref().unwrap();
    assert_eq!(verdict.len(), 2);
    for j in verdict {
        let (lo, hi) = j.interval.expect("an interval");
        assert_eq!(j.inside, lo <= j.truth && j.truth <= hi, "{j:?}");
        println!(
            "{}: {:?} in [{lo:.6e}, {hi:.6e}], hidden {:.6e}: {}",
            j.key.name(),
            j.estimate,
            j.truth,
            j.inside
        );
    }
    let settings = *s.bench().settings();
    assert!(
        s.view_mut()
            .analysis_mut()
            .fit
            .record_mystery(&settings)
            .is_err(),
        "closed after submitting"
    );
}
