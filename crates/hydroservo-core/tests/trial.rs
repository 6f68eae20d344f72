//! Contract (issue 41): the Fit view can be tried without a file. "Try it on a simulated
//! record" makes a record of the servo the controls set, read by the mystery servo's
//! sensor (noise 0.2 µm, resolution 0.05 µm), hiding nothing, and fits it: one press
//! leads to a fitted record whose estimates hold the controls' values within their σ; a
//! second press adds a step record to the lab and the two are fitted together. A file
//! of one's own replaces the records tried; a mystery servo refuses the button.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use hydroservo_core::fit::{Estimate, Key};
use hydroservo_core::session::fit::{FitSet, FitView, LabError, Maker, trial_command};
use hydroservo_core::session::mystery::{HiddenPlant, Mystery};
use hydroservo_core::session::progressive::Budget;
use hydroservo_core::session::settings::Settings;
use hydroservo_sim::{Command, Method, Order, SimOptions, simulate};

/// Advances the fit (the lab's included) until it ends.
fn to_the_end(fit: &mut FitView) {
    let mut steps = 0;
    while fit.advance(Budget::items(usize::MAX)) || fit.running() {
        steps += 1;
        assert!(steps < 10_000, "the fit did not end");
    }
}

/// Whether an estimate holds `truth` within 5 σ.
fn holds(e: &Estimate, truth: f64) -> bool {
    let sd = e.std.expect("determined");
    println!(
        "{} = {:.6e} ± {sd:.2e} (made with {truth:.6e})",
        e.key.name(),
        e.value
    );
    (e.value - truth).abs() < 5.0 * sd
}

/// Controls other than the defaults: v = 1.2 %, h = 12 µm, x0 = 90 µm.
fn controls() -> Settings {
    Settings {
        v: 0.012,
        h: 12e-6,
        x0: 90e-6,
        duration: 0.03,
        ..Settings::default()
    }
}

#[test]
fn one_press_gives_a_fitted_record_of_the_controls_servo() {
    let s = controls();
    let mut fit = FitView::default();
    let name = fit.try_record(&s).expect("made");
    assert!(name.contains("90.0 µm"), "{name}");
    assert_eq!(fit.set(), FitSet::ByAir);
    assert!(fit.running(), "the fit starts with the press");
    // The record is the controls' run as the sensor reads it: the noise about its σ and
    // every reading a multiple of the resolution.
    let sensor = Maker::default();
    let loaded = fit.loaded().expect("loaded").clone();
    let n = loaded.data.len();
    let run = simulate(
        &s.scenario().unwrap(),
        &SimOptions {
            duration: s.duration,
            sample_interval: s.duration / (n - 1) as f64,
            method: Method::Exact,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert_eq!(run.samples.len(), n);
    let dev: Vec<f64> = (loaded.data.x.iter().zip(&run.samples))
        .map(|(m, r)| m - r.x)
        .collect();
    let sd = (dev.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt();
    assert!(
        (sd - sensor.noise).abs() < 0.1 * sensor.noise,
        "the readings depart from the run by {sd:e} m, not about {:e}",
        sensor.noise
    );
    for x in &loaded.data.x {
        let q = x / sensor.resolution;
        assert!((q - q.round()).abs() < 1e-6, "{x} is not a reading");
    }
    to_the_end(&mut fit);
    let result = fit.result().expect("a result").as_ref().expect("fitted");
    for (key, truth) in [(Key::H, s.h), (Key::V, s.v)] {
        assert!(holds(result.estimate(key).expect("fitted"), truth));
    }
    assert!(fit.joint().is_none(), "one record is fitted alone");
}

#[test]
fn a_second_press_makes_a_lab_of_two_fitted_together() {
    let s = controls();
    let mut fit = FitView::default();
    fit.try_record(&s).unwrap();
    to_the_end(&mut fit);
    let second = fit.try_record(&s).expect("added");
    assert!(second.contains("step"), "{second}");
    assert_eq!(fit.extras().len(), 1);
    assert_eq!(fit.trial_records(), 2);
    let records = fit.records();
    assert_eq!(records[1].command, trial_command(&s, 1).unwrap());
    assert!(matches!(records[1].command, Command::Step { amplitude } if amplitude == 45e-6));
    to_the_end(&mut fit);
    let joint = fit.joint().expect("a joint fit").as_ref().expect("fitted");
    assert_eq!(joint.records.len(), 2);
    for (key, truth) in [(Key::H, s.h), (Key::V, s.v)] {
        let e = joint.shared.iter().find(|e| e.key == key).unwrap();
        assert!(holds(e, truth));
    }
    // A third press is a sine at about half the loop's bandwidth.
    let third = fit.try_record(&s).expect("added");
    let k = s.plant().unwrap().gain;
    match trial_command(&s, 2).unwrap() {
        Command::Sine {
            amplitude,
            frequency,
        } => {
            assert_eq!(amplitude, 45e-6);
            let want = (k / (4.0 * std::f64::consts::PI)).max(4.0 / s.duration);
            assert!(
                (frequency - want).abs() < 1e-9,
                "{frequency} Hz, not {want}"
            );
            assert!(third.contains("sine"), "{third}");
        }
        c => panic!("{c:?}"),
    }
    assert_eq!(fit.extras().len(), 2);
}

#[test]
fn the_set_follows_the_controls_and_a_file_replaces_the_records_tried() {
    let second = Settings {
        order: Order::Second,
        manual_plant: true,
        gain: 3000.0,
        time_constant: 1e-3,
        h: 10e-6,
        x0: 60e-6,
        ..Settings::default()
    };
    let mut fit = FitView::default();
    fit.try_record(&second).unwrap();
    assert_eq!(fit.set(), FitSet::SecondByHand);
    fit.cancel();
    let csv: String = std::iter::once("t,x\n".to_owned())
        .chain((0..200).map(|i| format!("{},{}\n", f64::from(i) * 1e-4, 1e-4 * 0.99f64.powi(i))))
        .collect();
    fit.load("own.csv", csv.as_bytes()).expect("read");
    assert_eq!(fit.trial_records(), 0);
    assert_eq!(fit.loaded().unwrap().name, "own.csv");
    // The next press starts again from the controls' own run.
    let name = fit.try_record(&second).unwrap();
    assert!(name.starts_with("simulated release"), "{name}");
    assert!(fit.extras().is_empty());
}

#[test]
fn a_mystery_servo_refuses_the_button_and_bad_controls_are_said() {
    let mut fit = FitView::default();
    let m = Mystery::new(HiddenPlant::Air { v: 0.02 }, 1e-5, 0.0, 0.0, 3, "k").unwrap();
    fit.open_mystery(m, &m.encode(1), false);
    let err = fit.try_record(&controls()).unwrap_err();
    assert_eq!(err, LabError::MysteryOpen);
    assert!(err.to_string().contains("record its runs"), "{err}");
    let mut fit = FitView::default();
    let bad = Settings {
        h: f64::NAN,
        ..controls()
    };
    let err = fit.try_record(&bad).unwrap_err();
    assert!(matches!(err, LabError::Unrecordable(_)), "{err:?}");
    assert!(fit.loaded().is_none());
}
