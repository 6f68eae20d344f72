//! Contract (issue 16): the Fit to data view loads a record (as a dropped or chosen file
//! arrives), fits it from the Fit button to the end across frames, shows the estimates
//! with ± σ, the measured and fitted x(t) and the residuals, and its "Load into the
//! controls" button sets the controls to the fitted scenario; a bad file is refused with
//! its line named and the record before it stays. Looks as committed in
//! `tests/snapshots/fit_wide.png` (wgpu on Mesa's software renderer).

// Native only: it drives the UI through kittest.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hydroservo::App;
use hydroservo::fit::Measured;
use hydroservo::session::fit::LabOptions;
use hydroservo::session::table::Table;
use hydroservo::session::{AnalysisView, Run, Settings, Tab};

/// The record the app itself exports for these settings (its "run.csv").
fn export(settings: Settings) -> Vec<u8> {
    let mut run = Run::new(settings);
    run.run_to_end();
    Table::of_samples(run.samples()).to_csv().into_bytes()
}

/// The same record with a fixed measurement noise of 0.2 µm (a sine of a large argument
/// is spread enough), as a sensor would give it: the residuals shown are then the noise,
/// not the rounding of an exact fit.
fn noisy(settings: Settings) -> Vec<u8> {
    let mut data = Measured::from_bytes(&export(settings)).expect("the export reads");
    for (i, x) in data.x.iter_mut().enumerate() {
        *x += 0.2e-6 * (1e4 * (i as f64 + 0.5)).sin();
    }
    data.to_csv().into_bytes()
}

fn app(wgpu: bool) -> Harness<'static, App> {
    app_of_height(wgpu, 800.0)
}

fn app_of_height(wgpu: bool, height: f32) -> Harness<'static, App> {
    let b = Harness::builder()
        .with_size(egui::vec2(1280.0, height))
        .with_step_dt(1.0 / 60.0)
        .with_theme(egui::Theme::Light);
    let b = if wgpu { b.wgpu() } else { b };
    let mut h = b.build_eframe(|cc| App::new(cc));
    h.step();
    h
}

/// Presses Fit and steps frames until the fit has a result; returns the frames taken.
fn fit_to_the_end(h: &mut Harness<'static, App>) -> usize {
    h.get_by_label("Fit").click();
    let mut frames = 0;
    while h
        .state_mut()
        .session_mut()
        .view_mut()
        .analysis_mut()
        .fit
        .result()
        .is_none()
    {
        h.step();
        frames += 1;
        assert!(frames < 600, "the fit did not end in 600 frames");
    }
    frames
}

/// [`fit_to_the_end`], then steps frames until the lab's joint fit that follows has
/// ended (a part a frame: its search, then each profile).
fn fit_and_join(h: &mut Harness<'static, App>) {
    fit_to_the_end(h);
    let mut frames = 0;
    while h.state().session().view().analysis().fit.running() {
        h.step();
        frames += 1;
        assert!(frames < 60, "the joint fit did not end");
    }
}

#[test]
fn a_record_is_fitted_and_loaded_into_the_controls() {
    let truth = Settings {
        v: 0.014,
        h: 12e-6,
        x0: 75e-6,
        duration: 0.03,
        ..Settings::default()
    };
    let mut h = app(true);
    let n = h
        .state_mut()
        .session_mut()
        .load_record("run.csv", &noisy(truth))
        .expect("the record reads");
    h.step();
    assert_eq!(h.state().session().view().prefs().tab, Tab::Analysis);
    assert_eq!(
        h.state().session().view().analysis_view(),
        AnalysisView::Fit
    );
    h.get_by_label_contains(&format!("run.csv: {n} samples"));

    // A bad file is refused, named with its line; the record stays.
    let refused = h
        .state_mut()
        .session_mut()
        .load_record("bad.csv", b"t_s,x_m\n0,1e-4\n1e-4,oops\n");
    assert!(refused.is_err());
    h.step();
    h.get_by_label_contains(
        "bad.csv was not loaded: line 3: the displacement \"oops\" is not a number",
    );
    h.get_by_label_contains(&format!("run.csv: {n} samples"));

    let frames = fit_to_the_end(&mut h);
    // The live run behind the view advances with the frames, whose number the fit's
    // time budget sets: run it to its end, so that the picture does not depend on it.
    h.state_mut()
        .session_mut()
        .bench_mut()
        .run_mut()
        .run_to_end();
    for _ in 0..3 {
        h.step();
    }
    println!("fitted in {frames} frames");
    h.get_by_label("± 1 σ");
    h.get_by_label_contains("Residual RMS");
    assert!(h.query_by_label("not determined").is_none());
    h.snapshot("fit_wide");

    h.get_by_label("Load into the controls").click();
    h.step();
    // The controls hold the fitted values themselves; the noise moves those from the
    // truth by far less than a percent.
    let fitted = h
        .state_mut()
        .session_mut()
        .view_mut()
        .analysis_mut()
        .fit
        .fitted_settings()
        .expect("a fit")
        .expect("valid");
    let s = *h.state().session().bench().settings();
    for (name, got, want, truth) in [
        ("h", s.h, fitted.h, truth.h),
        ("x0", s.x0, fitted.x0, truth.x0),
        ("v", s.v, fitted.v, truth.v),
    ] {
        assert_eq!(got, want, "{name}");
        assert!(
            (got / truth - 1.0).abs() < 1e-2,
            "{name}: {got} against {truth}"
        );
    }
    assert!(!s.manual_plant);
    // As long as the record: its last sample, within a sample interval of the run's end.
    assert!(
        (s.duration - truth.duration).abs() < 1e-4,
        "duration {}",
        s.duration
    );
}

/// By hand, the second order: the loaded settings are the fitted K and T, by hand.
#[test]
fn a_second_order_fit_loads_k_and_t_by_hand() {
    let truth = Settings {
        order: hydroservo::sim::Order::Second,
        manual_plant: true,
        gain: 300.0,
        time_constant: 0.008,
        h: 6e-6,
        x0: 40e-6,
        duration: 0.25,
        ..Settings::default()
    };
    let mut h = app(false);
    h.state_mut()
        .session_mut()
        .load_record("second.csv", &export(truth))
        .expect("reads");
    h.step();
    h.get_by_label("second order: K, T").click();
    h.step();
    fit_to_the_end(&mut h);
    h.step();
    h.get_by_label("Load into the controls").click();
    h.step();
    let s = *h.state().session().bench().settings();
    assert!(s.manual_plant);
    assert_eq!(s.order, hydroservo::sim::Order::Second);
    for (name, got, want) in [
        ("K", s.gain, 300.0),
        ("T", s.time_constant, 0.008),
        ("h", s.h, 6e-6),
    ] {
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "{name}: {got} against {want}"
        );
    }
}

/// Back in the Fit view, designs the next run of this kind ("releases", "steps" or
/// "sines").
fn design_of(h: &mut Harness<'static, App>, kind: &str) {
    h.state_mut()
        .session_mut()
        .view_mut()
        .show_analysis(AnalysisView::Fit);
    h.step();
    h.get_by_label(kind).click_accesskit();
    h.step();
    h.get_by_label("Design the next run").click_accesskit();
    h.step();
    h.step();
}

/// After a lab's fit: a design of steps, whose best "Run this next" loads with x0 = 0,
/// and one of sines.
fn designs_steps_and_sines(h: &mut Harness<'static, App>) {
    // Steps as the next run: the best loads x0 = 0 and its step.
    design_of(h, "steps");
    let best = {
        let fit = &h.state().session().view().analysis().fit;
        let d = fit.design().expect("designed").as_ref().expect("a design");
        d.predicted[d.best.expect("a best run")].candidate
    };
    assert!(
        matches!(best.command, hydroservo::sim::Command::Step { .. }),
        "{best:?}"
    );
    h.get_by_label_contains("Best next run for h: a step of");
    h.get_by_label("Run this next").click_accesskit();
    h.step();
    let s = *h.state().session().bench().settings();
    assert_eq!((s.x0, s.command), (0.0, best.command));
    // And sines, over frequencies about the fitted loop's.
    design_of(h, "sines");
    h.get_by_label_contains("Best next run for h: a sine of");
}

/// Contract (issue 26): the lab fits several records together. Records opened while "Add
/// files to the records" is on join the first; one is set to validation; with profile
/// intervals on, Fit ends with the joint fit: the shared estimates with their 68 % and 95 %
/// profile intervals (the truth inside the 95 % one), each record's x0 and residual, the
/// correlation. "Design the next run" draws the predicted σ_h over x0, and "Run this next"
/// loads the fitted plant released from the best x0 into the controls.
#[test]
fn the_lab_fits_several_records_and_designs_the_next_run() {
    use hydroservo::fit::{Key, Role};
    let truth = Settings {
        v: 0.014,
        h: 12e-6,
        x0: 75e-6,
        duration: 0.03,
        ..Settings::default()
    };
    // Tall enough for the whole lab, which a window of 800 points scrolls to.
    let mut h = app_of_height(true, 2600.0);
    let session = h.state_mut().session_mut();
    session.load_record("a.csv", &noisy(truth)).expect("reads");
    let fit = &mut session.view_mut().analysis_mut().fit;
    fit.set_lab(LabOptions {
        adding: true,
        ..fit.lab()
    });
    session
        .load_record(
            "b.csv",
            &noisy(Settings {
                x0: -60e-6,
                ..truth
            }),
        )
        .expect("reads");
    session
        .load_record("c.csv", &noisy(Settings { x0: 40e-6, ..truth }))
        .expect("reads");
    let fit = &mut session.view_mut().analysis_mut().fit;
    assert_eq!(fit.extras().len(), 2);
    fit.set_role(1, Role::Validation);
    fit.set_lab(LabOptions {
        profile: true,
        ..fit.lab()
    });
    h.step();
    h.get_by_label_contains("+ b.csv: ");
    fit_and_join(&mut h);
    h.state_mut()
        .session_mut()
        .bench_mut()
        .run_mut()
        .run_to_end();
    for _ in 0..3 {
        h.step();
    }
    h.get_by_label_contains("All 3 records together");
    h.get_by_label("68 % profile");
    h.get_by_label("validation");
    h.get_by_label("Correlation of the estimates");
    let joint = h
        .state()
        .session()
        .view()
        .analysis()
        .fit
        .joint()
        .expect("a joint fit")
        .clone()
        .expect("fitted");
    let p = joint
        .profiles
        .iter()
        .find(|p| p.key == Key::H)
        .expect("h profiled");
    let (lo, hi) = (p.lo95.expect("below"), p.hi95.expect("above"));
    println!(
        "h 95 % [{lo:.6e}, {hi:.6e}], validation RMS {:?}",
        joint.validation_rms
    );
    for r in &joint.records {
        println!(
            "{} {:?} x0 {:.5e} rms {:.3e} noise {:.3e}",
            r.name, r.role, r.x0.value, r.rms, r.noise
        );
    }
    println!(
        "{:?} {:?} {:?}",
        joint.shared,
        joint.notes,
        joint.profiles.iter().map(|p| &p.notes).collect::<Vec<_>>()
    );
    assert!(lo <= truth.h && truth.h <= hi, "[{lo}, {hi}]");
    assert!(joint.validation_rms.expect("validated") < 0.3e-6);

    h.get_by_label("Design the next run").click_accesskit();
    h.step();
    h.step();
    let best = {
        let fit = &h.state().session().view().analysis().fit;
        let d = fit.design().expect("designed").as_ref().expect("a design");
        d.predicted[d.best.expect("a best run")].at
    };
    h.get_by_label_contains("Best next run for h");
    h.snapshot("fit_lab_tall");
    h.get_by_label("Run this next").click_accesskit();
    h.step();
    let s = *h.state().session().bench().settings();
    assert_eq!(s.x0, best);
    assert_eq!(s.h, joint.scenario.backlash);

    designs_steps_and_sines(&mut h);
}

/// Contract (issue 26): the mystery servo's panel. Opened from a student's link, the Fit
/// view says what is hidden and what the sensor is; "Record a run" twice puts two runs of
/// the hidden servo in the lab; Fit fits them together; "Submit the estimates" judges them
/// and shows the hidden values. The maker is offered only outside a mystery.
#[test]
fn a_mystery_servo_is_recorded_fitted_and_submitted() {
    let hidden = Settings {
        v: 0.016,
        h: 14e-6,
        ..Settings::default()
    };
    let mut maker = hydroservo::session::fit::FitView::default();
    maker.set_maker(hydroservo::session::fit::Maker {
        key: "heron".into(),
        budget: 4,
        ..Default::default()
    });
    maker.make_mystery(&hidden, 9);
    let student = maker.made().cloned().unwrap().unwrap().student;
    let mut h = app_of_height(true, 2200.0);
    h.get_by_label("Analysis").click();
    h.step();
    h.state_mut()
        .session_mut()
        .view_mut()
        .show_analysis(AnalysisView::Fit);
    h.step();
    h.get_by_label("Make a mystery servo for students");
    h.state_mut().session_mut().open_link(&student);
    h.step();
    h.get_by_label("Mystery servo");
    h.get_by_label_contains("4 of 4 runs left");
    assert!(
        h.query_by_label("Make a mystery servo for students")
            .is_none()
    );
    for x0 in [60e-6, -110e-6] {
        let s = Settings {
            x0,
            duration: 0.03,
            ..*h.state().session().bench().settings()
        };
        h.state_mut().session_mut().set_settings(s);
        h.step();
        h.get_by_label("Record a run").click_accesskit();
        h.step();
    }
    h.step();
    h.get_by_label_contains("2 of 4 runs left");
    h.get_by_label_contains("run 2 (x0 = -110.0 µm)");
    fit_and_join(&mut h);
    h.step();
    h.get_by_label("Submit the estimates").click_accesskit();
    h.step();
    h.get_by_label_contains("estimates are right");
    h.get_by_label("hidden value");
    h.get_by_label(&format!("{:.6} µm", hidden.h * 1e6));
    h.state_mut()
        .session_mut()
        .bench_mut()
        .run_mut()
        .run_to_end();
    for _ in 0..3 {
        h.step();
    }
    h.snapshot("fit_mystery_tall");
}

/// Contract (issue 26): the window chosen by a drag on the plot. With "Select on the
/// plot" on, a drag across the record's plot from a quarter to three quarters of its
/// width sets the window to about the middle half of the record (the plot's margins make
/// it inexact), and the record's fit then compares only that part.
#[test]
fn a_drag_across_the_plot_selects_the_window() {
    let truth = Settings {
        v: 0.014,
        h: 12e-6,
        x0: 75e-6,
        duration: 0.03,
        ..Settings::default()
    };
    let mut h = app(false);
    h.state_mut()
        .session_mut()
        .load_record("run.csv", &noisy(truth))
        .expect("reads");
    h.step();
    h.get_by_label("Select on the plot").click();
    h.step();
    let rect = h.get_by_label_contains("x (µm) against t (ms)").rect();
    let at = |f: f32| egui::pos2(rect.left() + f * rect.width(), rect.center().y);
    let press = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(egui::Event::PointerMoved(at(0.25)));
    h.step();
    h.event(press(at(0.25), true));
    h.step();
    for k in 1..=10 {
        h.event(egui::Event::PointerMoved(at(0.25 + 0.05 * k as f32)));
        h.step();
    }
    h.event(press(at(0.75), false));
    h.step();
    h.step();
    let w = h.state().session().view().analysis().fit.lab().window;
    println!("window {w:?}");
    let (from, to) = (w.from.expect("a start"), w.to.expect("an end"));
    assert!(
        (0.004..0.011).contains(&from) && (0.019..0.026).contains(&to),
        "{w:?}"
    );
    fit_and_join(&mut h);
    let joint = h
        .state()
        .session()
        .view()
        .analysis()
        .fit
        .joint()
        .expect("a joint fit")
        .clone();
    let r = &joint.expect("fitted").records[0];
    assert!(
        r.times.first().unwrap() >= &from && r.times.last().unwrap() <= &to,
        "{:?}",
        r.samples
    );
}

/// Issue 41: the Fit view can be tried without a file. One press of "Try it on a
/// simulated record" leads to a fitted record (the estimates' table is drawn, and they
/// hold the controls' h and v); the button then adds a record, and a second press leads
/// to a lab of two records fitted together.
#[test]
fn the_fit_view_is_tried_without_a_file_in_one_press_and_a_lab_of_two_in_two() {
    let mut h = app(false);
    h.state_mut()
        .session_mut()
        .open_link("tab=analysis&view=fit&v=0.012&h=12e-6&x0=90e-6&duration=0.03");
    h.step();
    assert!(h.state().session().view().analysis().fit.loaded().is_none());
    h.get_by_label("Try it on a simulated record").click();
    h.step();
    {
        let fit = &h.state().session().view().analysis().fit;
        assert!(fit.notice().is_none(), "{:?}", fit.notice());
        assert!(fit.loaded().is_some(), "no record after the press");
    }
    let mut frames = 0;
    while h.state().session().view().analysis().fit.running() {
        h.step();
        frames += 1;
        assert!(frames < 600, "the fit did not end in 600 frames");
    }
    h.step();
    h.get_by_label("± 1 σ");
    let fit = &h.state().session().view().analysis().fit;
    let result = fit.result().expect("a result").as_ref().expect("fitted");
    for (key, truth) in [
        (hydroservo::fit::Key::H, 12e-6),
        (hydroservo::fit::Key::V, 0.012),
    ] {
        let e = result.estimate(key).expect("fitted");
        assert!(
            (e.value / truth - 1.0).abs() < 1e-2,
            "{e:?} against {truth}"
        );
    }
    println!("tried and fitted in {frames} frames");

    h.get_by_label("Add a simulated record").click();
    h.step();
    assert_eq!(h.state().session().view().analysis().fit.trial_records(), 2);
    let mut frames = 0;
    while h.state().session().view().analysis().fit.running() {
        h.step();
        frames += 1;
        assert!(frames < 600, "the lab's fit did not end in 600 frames");
    }
    h.step();
    let fit = &h.state().session().view().analysis().fit;
    assert_eq!(fit.extras().len(), 1);
    let joint = fit.joint().expect("a joint fit").as_ref().expect("fitted");
    assert_eq!(joint.records.len(), 2);
    println!("a lab of two fitted in {frames} frames");
}
