//! Identification (`sim::fit`) on synthetic records made by the simulator with known
//! parameters and seeded Gaussian noise.
//!
//! Contract: for each parameter set the estimates fall within a few σ of the truth, the
//! σ agree with the scatter of the estimates over several seeds, records made by the RK4
//! method (a slight model mismatch) are still fitted close, the app's own run export fits
//! back to the settings that made it, and a record that cannot determine a parameter says
//! so instead of inventing a value.

use hydroservo_core::fit::{
    Fit, FitModel, FitOptions, FitWindow, JointFit, JointOptions, Key, Measured, Record,
    RecordExtras, Role, fit, fit_records, fit_records_from,
};
use hydroservo_sim::{
    Command, Method, PhysicalParams, Plant, Rk4Backlash, Scenario, SimOptions, simulate,
};

/// A small deterministic generator (xorshift64*) and Box–Muller: Gaussian noise that is
/// the same on every machine.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A record of `scenario` over `duration` with `n` samples and noise of `sigma` (m).
fn record(
    scenario: &Scenario,
    method: Method,
    duration: f64,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Measured {
    let options = SimOptions {
        duration,
        sample_interval: duration / (n - 1) as f64,
        method,
        ..SimOptions::default()
    };
    let run = simulate(scenario, &options).expect("simulates");
    let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    Measured::new(
        run.samples.iter().map(|s| s.t).collect(),
        run.samples
            .iter()
            .map(|s| s.x + sigma * noise.gauss())
            .collect(),
    )
    .expect("a valid record")
}

fn value(f: &Fit, key: Key) -> f64 {
    f.estimate(key).expect("fitted").value
}

fn sigma(f: &Fit, key: Key) -> f64 {
    f.estimate(key).and_then(|e| e.std).expect("determined")
}

/// Fits `data` and prints the fit's notes, RMS and counts.
fn fit_and_say(data: &Measured, options: &FitOptions) -> Fit {
    let f = fit(data, options).expect("fits");
    println!(
        "{:?} rms {:.3e} iterations {} evaluations {}",
        f.notes, f.rms, f.iterations, f.evaluations
    );
    f
}

/// Checks every fitted parameter of `f` against `truth` within `k` σ, and prints them.
fn within(f: &Fit, truth: &[(Key, f64)], k: f64, what: &str) {
    for &(key, t) in truth {
        estimate_within(f.estimate(key).expect("fitted"), key.name(), t, k, what);
    }
}

/// Checks that estimate `e` of `name` is within k σ of the truth t (printing it), and
/// that it has a σ.
fn estimate_within(e: &hydroservo_core::fit::Estimate, name: &str, t: f64, k: f64, what: &str) {
    let s = e
        .std
        .unwrap_or_else(|| panic!("{what}: {name} undetermined: {:?}", e.undetermined));
    println!(
        "{what}: {name} = {:.6e} ± {s:.2e} (truth {t:.6e}, {:.2} σ)",
        e.value,
        (e.value - t) / s
    );
    assert!(
        (e.value - t).abs() <= k * s,
        "{what}: {name} = {} ± {s} against {t}",
        e.value
    );
}

fn third(v: f64) -> Plant {
    PhysicalParams::default().third_order(v).expect("plant")
}

/// Third order by v: a decaying run (v below the Hurwitz boundary) and a growing one.
#[test]
fn third_order_by_air_ratio() {
    for (v, h, x0, duration) in [(0.012, 20e-6, 100e-6, 0.03), (0.02, 15e-6, 95e-6, 0.03)] {
        let scenario = Scenario::new(third(v), h, x0);
        let data = record(&scenario, Method::Exact, duration, 1500, 0.3e-6, 1);
        let f = fit_and_say(&data, &FitOptions::default());
        within(
            &f,
            &[(Key::H, h), (Key::V, v), (Key::X0, x0)],
            4.0,
            &format!("v={v}"),
        );
        assert!(
            f.rms < 1.5 * 0.3e-6 && f.rms > 0.7 * 0.3e-6,
            "rms {}",
            f.rms
        );
    }
}

/// Third order by hand and second order by hand.
#[test]
fn by_hand() {
    let plant = Plant::third(1100.0, 4.5e-4, 0.28).expect("plant");
    let (h, x0) = (12e-6, 80e-6);
    let data = record(
        &Scenario::new(plant, h, x0),
        Method::Exact,
        0.03,
        1500,
        0.2e-6,
        2,
    );
    let options = FitOptions {
        model: FitModel::ThirdByHand,
        ..FitOptions::default()
    };
    let f = fit_and_say(&data, &options);
    within(
        &f,
        &[
            (Key::H, h),
            (Key::K, 1100.0),
            (Key::T, 4.5e-4),
            (Key::Zeta, 0.28),
            (Key::X0, x0),
        ],
        4.0,
        "third by hand",
    );

    let plant = Plant::second(900.0, 0.02).expect("plant");
    let (h, x0) = (5e-6, 60e-6);
    let data = record(
        &Scenario::new(plant, h, x0),
        Method::Exact,
        0.3,
        1500,
        0.2e-6,
        3,
    );
    let options = FitOptions {
        model: FitModel::SecondByHand,
        ..FitOptions::default()
    };
    let f = fit_and_say(&data, &options);
    within(
        &f,
        &[(Key::H, h), (Key::K, 900.0), (Key::T, 0.02), (Key::X0, x0)],
        4.0,
        "second by hand",
    );
}

/// The deviations are calibrated: over sixteen seeds the scatter of each estimate about the
/// truth agrees with the mean reported σ (their ratio within 0.5–2; with sixteen seeds the
/// sample deviation itself is uncertain by about a quarter).
#[test]
fn deviations_agree_with_the_scatter() {
    let (v, h, x0) = (0.012, 20e-6, 100e-6);
    let scenario = Scenario::new(third(v), h, x0);
    let truth = [(Key::H, h), (Key::V, v), (Key::X0, x0)];
    let mut errors = vec![Vec::new(); 3];
    let mut sigmas = vec![Vec::new(); 3];
    for seed in 10..26 {
        let data = record(&scenario, Method::Exact, 0.03, 600, 1e-6, seed);
        let f = fit(&data, &FitOptions::default()).expect("fits");
        for (i, &(key, t)) in truth.iter().enumerate() {
            errors[i].push(value(&f, key) - t);
            sigmas[i].push(sigma(&f, key));
        }
    }
    for (i, &(key, _)) in truth.iter().enumerate() {
        let scatter =
            (errors[i].iter().map(|e| e * e).sum::<f64>() / errors[i].len() as f64).sqrt();
        let reported = sigmas[i].iter().sum::<f64>() / sigmas[i].len() as f64;
        println!(
            "{}: scatter {scatter:.3e}, mean σ {reported:.3e}",
            key.name()
        );
        let ratio = scatter / reported;
        assert!(
            (0.5..2.0).contains(&ratio),
            "{}: scatter/σ = {ratio}",
            key.name()
        );
    }
}

/// A record made by the paper's RK4 (step T2/40, the backlash clamped per step) is a
/// slightly different model: the exact fit still lands within 1 % of the truth.
#[test]
fn a_record_made_by_rk4_is_fitted_close() {
    let (v, h, x0) = (0.015, 10e-6, 40e-6);
    let plant = third(v);
    let method = Method::Rk4 {
        dt: plant.time_constant / 40.0,
        backlash: Rk4Backlash::Clamp,
    };
    let data = record(&Scenario::new(plant, h, x0), method, 0.03, 1000, 0.1e-6, 4);
    let f = fit(&data, &FitOptions::default()).expect("fits");
    for (key, t) in [(Key::H, h), (Key::V, v), (Key::X0, x0)] {
        let e = value(&f, key);
        println!("rk4: {} = {e:.6e} (truth {t:.6e})", key.name());
        assert!(
            (e / t - 1.0).abs() < 0.01,
            "{}: {e} against {t}",
            key.name()
        );
    }
}

/// The app's own export of a run (`t (ms)`, `x (um)`, …) reads and fits back to the
/// settings that made it, for the air-ratio set and for a second-order loop by hand.
#[test]
fn the_apps_run_export_fits_back() {
    use hydroservo_core::session::table::Table;
    use hydroservo_core::session::{Run, Settings, StartBacklash};
    let cases = [
        (
            Settings {
                v: 0.013,
                h: 12e-6,
                x0: 70e-6,
                duration: 0.03,
                ..Settings::default()
            },
            FitModel::ThirdByAir(PhysicalParams::default()),
        ),
        (
            Settings {
                order: hydroservo_sim::Order::Second,
                manual_plant: true,
                gain: 400.0,
                time_constant: 0.01,
                h: 8e-6,
                x0: -50e-6,
                start: StartBacklash::FromAbove,
                duration: 0.2,
                ..Settings::default()
            },
            FitModel::SecondByHand,
        ),
    ];
    for (settings, model) in cases {
        let mut run = Run::new(settings);
        run.run_to_end();
        let csv = Table::of_samples(run.samples()).to_csv();
        let data = Measured::from_csv(&csv).expect("the export reads");
        let options = FitOptions {
            model,
            initial_backlash: settings.initial_backlash(),
            ..FitOptions::default()
        };
        let f = fit(&data, &options).expect("fits");
        let scenario = settings.scenario().expect("valid");
        for (key, t) in [
            (Key::H, scenario.backlash),
            (Key::X0, scenario.x0),
            (Key::K, scenario.plant.gain),
            (Key::T, scenario.plant.time_constant),
            (Key::V, settings.v),
        ] {
            if let Some(e) = f.estimate(key) {
                println!(
                    "export: {} = {:.9e} (settings {t:.9e})",
                    key.name(),
                    e.value
                );
                assert!(
                    (e.value / t - 1.0).abs() < 1e-6,
                    "{}: {} against {t}",
                    key.name(),
                    e.value
                );
            }
        }
    }
}

/// A record that never closes the play (the first 1.2 ms of a release with a wide play)
/// shows K only through K·(x0 − h): the fit names h and K as undetermined instead of
/// giving values with small σ.
#[test]
fn a_record_inside_the_play_names_what_it_cannot_tell() {
    let plant = Plant::third(1000.0, 5e-4, 0.3).expect("plant");
    let data = record(
        &Scenario::new(plant, 50e-6, 100e-6),
        Method::Exact,
        1.2e-3,
        200,
        0.0,
        5,
    );
    let options = FitOptions {
        model: FitModel::ThirdByHand,
        ..FitOptions::default()
    };
    let f = fit(&data, &options).expect("a fit with reasons");
    for key in [Key::H, Key::K] {
        let e = f.estimate(key).expect("fitted");
        let why = e
            .undetermined
            .as_deref()
            .unwrap_or_else(|| panic!("{} determined: {e:?}", key.name()));
        println!("{}: {why}", key.name());
        assert!(why.contains("never closes the play"), "{why}");
        assert!(e.std.is_none());
    }
}

/// Uneven times are fitted at the times given; a flat record is refused with the reason.
#[test]
fn uneven_times_and_a_flat_record() {
    let (v, h, x0) = (0.012, 20e-6, 100e-6);
    let run = simulate(
        &Scenario::new(third(v), h, x0),
        &SimOptions {
            duration: 0.03,
            sample_interval: 1e-5,
            ..SimOptions::default()
        },
    )
    .expect("simulates");
    // Every sample whose index is not a multiple of 3 or 7: uneven gaps.
    let kept: Vec<_> = run
        .samples
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 3 != 1 && i % 7 != 2)
        .map(|(_, s)| *s)
        .collect();
    let data = Measured::new(
        kept.iter().map(|s| s.t).collect(),
        kept.iter().map(|s| s.x).collect(),
    )
    .expect("valid");
    let f = fit(&data, &FitOptions::default()).expect("fits");
    for (key, t) in [(Key::H, h), (Key::V, v), (Key::X0, x0)] {
        assert!(
            (value(&f, key) / t - 1.0).abs() < 1e-6,
            "{}: {}",
            key.name(),
            value(&f, key)
        );
    }
    let flat = Measured::new((0..50).map(f64::from).collect(), vec![3e-5; 50]).expect("valid");
    let err = fit(&flat, &FitOptions::default()).expect_err("nothing to fit");
    assert!(err.to_string().contains("does not move"), "{err}");
}

mod any_input {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        /// Contract: any text is read or refused with a message; never a panic.
        #[test]
        fn any_text_is_read_or_refused(text in "(t|x|time|t_s|x \\(um\\)|,|;|\\n|[0-9]|\\.|e|-|NaN|inf|#| )*") {
            match Measured::from_csv(&text) {
                Ok(m) => prop_assert!(m.len() >= hydroservo_core::fit::MIN_SAMPLES),
                Err(e) => prop_assert!(!e.to_string().trim().is_empty()),
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Contract: any valid record, however little it looks like the model, gives a fit
        /// with finite numbers or an error with a reason; never a panic or a NaN.
        #[test]
        fn any_record_is_fitted_or_refused(
            xs in proptest::collection::vec(-1e-3..1e-3f64, 20..80),
            dt in 1e-6..1e-2f64,
            order in 0..3usize,
        ) {
            let data = Measured::new((0..xs.len()).map(|i| i as f64 * dt).collect(), xs).expect("valid");
            let model = [FitModel::ThirdByAir(PhysicalParams::default()), FitModel::ThirdByHand, FitModel::SecondByHand][order];
            match fit(&data, &FitOptions { model, ..FitOptions::default() }) {
                Ok(f) => {
                    prop_assert!(f.rms.is_finite());
                    for e in &f.estimates {
                        prop_assert!(e.value.is_finite(), "{e:?}");
                        prop_assert!(e.std.is_none_or(f64::is_finite), "{e:?}");
                    }
                }
                Err(e) => prop_assert!(!e.to_string().trim().is_empty()),
            }
        }
    }
}

/// A step of the fit is bounded work whatever the record's length: no step runs the model
/// more often than `most_runs_per_step` (so that the app can run a fit across frames).
#[test]
fn every_step_is_bounded() {
    use hydroservo_core::fit::{Fitter, Progress};
    let scenario = Scenario::new(third(0.014), 10e-6, 60e-6);
    let data = record(&scenario, Method::Exact, 0.06, 4000, 0.2e-6, 7);
    for model in [
        FitModel::ThirdByAir(PhysicalParams::default()),
        FitModel::ThirdByHand,
    ] {
        let mut f = Fitter::new(
            &data,
            &FitOptions {
                model,
                ..FitOptions::default()
            },
        )
        .expect("starts");
        let bound = f.most_runs_per_step();
        let mut steps = 0;
        loop {
            let before = f.runs();
            let p = f.step();
            let used = f.runs() - before;
            assert!(
                used <= bound,
                "a step ran the model {used} times (bound {bound})"
            );
            steps += 1;
            if p == Progress::Done {
                break;
            }
        }
        println!("{steps} steps, at most {bound} runs each");
        let fit = f.finish().expect("fits");
        assert!(fit.rms < 0.3e-6, "rms {}", fit.rms);
    }
}

/// The app's Fit to data state: a fit started, advanced a little and cancelled says so
/// and runs no more; started again it ends with the estimates; a refused file keeps the
/// record loaded before.
#[test]
fn the_view_state_cancels_and_refits() {
    use hydroservo_core::fit::FitError;
    use hydroservo_core::session::Settings;
    use hydroservo_core::session::fit::FitView;
    use hydroservo_core::session::progressive::Budget;
    let settings = Settings {
        v: 0.012,
        h: 20e-6,
        x0: 100e-6,
        ..Settings::default()
    };
    let data = record(
        &settings.scenario().expect("valid"),
        Method::Exact,
        0.03,
        1200,
        0.0,
        8,
    );
    let mut view = FitView::default();
    assert_eq!(view.load("a.csv", data.to_csv().as_bytes()), Ok(1200));
    view.start(&settings);
    assert!(view.running());
    assert!(view.advance(Budget::items(1)), "more to do after one step");
    view.cancel();
    assert!(!view.running());
    assert!(matches!(view.result(), Some(Err(FitError::Cancelled))));
    assert!(
        !view.advance(Budget::items(1)),
        "a cancelled fit does not go on"
    );
    assert!(view.load("b.csv", b"t,x\n0,1\n").is_err());
    assert_eq!(view.loaded().map(|l| l.name.as_str()), Some("a.csv"));
    view.start(&settings);
    while view.advance(Budget::items(1)) {}
    let fit = view.result().expect("ended").as_ref().expect("fitted");
    assert!((fit.estimate(Key::H).expect("h").value / 20e-6 - 1.0).abs() < 1e-6);
    let loaded = view
        .fitted_settings()
        .expect("a fit")
        .expect("valid settings");
    assert!((loaded.v / 0.012 - 1.0).abs() < 1e-6 && !loaded.manual_plant);
}

/// The lab's joint fit is made a part a frame, so that no frame holds all of it: after the
/// first record's own fit, each call of `advance` (a budget of one item) makes one part:
/// its setup, each polish and covariance of its search (at least three parts: a polish
/// from the first fit, its covariance, the polish again), then one shared parameter's
/// profile (h, then v), the progress rising to 0.5, 0.75, 1. Its result is
/// `fit_records_from`'s on the same records from the same first fit; cancelled after its
/// first part it says so and makes no more.
#[test]
fn the_labs_joint_fit_is_made_a_part_a_frame() {
    use hydroservo_core::fit::FitError;
    use hydroservo_core::session::Settings;
    use hydroservo_core::session::fit::{FitView, LabOptions};
    use hydroservo_core::session::progressive::Budget;
    let settings = Settings {
        v: 0.019,
        h: 12e-6,
        x0: 50e-6,
        ..Settings::default()
    };
    let scenario = settings.scenario().expect("valid");
    let a = record(&scenario, Method::Exact, 0.03, 1500, 0.2e-6, 3);
    let other = Scenario {
        x0: 70e-6,
        ..scenario
    };
    let b = record(&other, Method::Exact, 0.03, 1500, 0.2e-6, 4);
    let lab = |cancel: bool| {
        let mut view = FitView::default();
        assert_eq!(view.load("a.csv", a.to_csv().as_bytes()), Ok(1500));
        view.set_lab(LabOptions {
            adding: true,
            profile: true,
            ..view.lab()
        });
        assert_eq!(view.load("b.csv", b.to_csv().as_bytes()), Ok(1500));
        view.start(&settings);
        let mut calls = 0;
        while !view.joint_running() {
            assert!(
                view.advance(Budget::items(usize::MAX)),
                "the joint fit follows"
            );
            calls += 1;
            assert!(calls < 1000, "the first record's fit did not end");
        }
        let mut fractions = Vec::new();
        while view.advance(Budget::items(usize::MAX)) {
            fractions.push(view.progress());
            if cancel {
                view.cancel();
                assert!(!view.running() && !view.advance(Budget::items(1)));
                break;
            }
        }
        fractions.push(view.progress());
        (view, fractions)
    };
    let (view, fractions) = lab(false);
    println!("progress after each part: {fractions:?}");
    assert!(fractions.len() >= 6, "a call per part: {fractions:?}");
    assert!(fractions.windows(2).all(|w| w[0] <= w[1]), "{fractions:?}");
    assert!(fractions[..fractions.len() - 3].iter().all(|&p| p < 0.5));
    assert_eq!(fractions[fractions.len() - 3..], [0.5, 0.75, 1.0]);
    assert!(!view.running());
    let stepped = view.joint().expect("ended").as_ref().expect("fitted");
    let single = view
        .result()
        .expect("ended")
        .as_ref()
        .expect("fitted")
        .clone();
    let options = JointOptions {
        fit: FitOptions {
            model: FitModel::ThirdByAir(settings.physical),
            initial_backlash: settings.initial_backlash(),
            ..FitOptions::default()
        },
        profile: true,
        ..JointOptions::default()
    };
    let records = [
        Record::new("a.csv", a.clone()),
        Record::new("b.csv", b.clone()),
    ];
    let whole = fit_records_from(&records, &options, vec![Some(single), None]).expect("fits");
    assert_eq!(stepped.shared, whole.shared);
    assert_eq!(
        (stepped.profiles.len(), &stepped.profiles),
        (2, &whole.profiles)
    );
    assert_eq!(stepped.records[1].x0, whole.records[1].x0);
    let (view, _) = lab(true);
    assert!(matches!(view.joint(), Some(Err(FitError::Cancelled))));
}

/// The profile of one parameter of a joint fit.
fn profile_of(f: &JointFit, key: Key) -> &hydroservo_core::fit::Profile {
    f.profiles.iter().find(|p| p.key == key).expect("profiled")
}

fn shared(f: &JointFit, key: Key) -> &hydroservo_core::fit::Estimate {
    f.shared.iter().find(|e| e.key == key).expect("fitted")
}

/// The deviations and the profile intervals are honest on every kind of record: one that
/// decays into the play and rests there for its last 40 % (the record on which the
/// tangent Jacobian's σ were 5 to 50 times too small, see `sim::fit::judge`), the same
/// from the other side (x0 < 0), one that decays to a limit cycle... and one that grows
/// (x0 above x0_c). Over eight seeds per record: for each parameter the RMS of
/// (estimate − truth)/σ within 0.5–2 (the σ describe the scatter), and over all 96
/// (record, seed, parameter) the share of truths inside the 68 % profile interval
/// within 55–80 % (the interval covers as it says; the binomial's deviation is 5 %).
#[test]
fn intervals_agree_with_the_scatter_on_every_kind_of_record() {
    let cases = [
        ("resting in the play", 0.019, 12e-6, 50e-6),
        ("resting, x0 < 0", 0.019, 12e-6, -50e-6),
        ("decaying", 0.012, 20e-6, 100e-6),
        ("growing", 0.019, 12e-6, 85e-6),
    ];
    let options = JointOptions {
        profile: true,
        ..JointOptions::default()
    };
    let (mut inside, mut total) = (0_u32, 0_u32);
    for (what, v, h, x0) in cases {
        let scenario = Scenario::new(third(v), h, x0);
        let truth = [(Key::H, h), (Key::V, v), (Key::X0, x0)];
        let mut z = [0.0; 3];
        let seeds = 30..54;
        for seed in seeds.clone() {
            let data = record(&scenario, Method::Exact, 1499.0 * 20e-6, 1500, 0.2e-6, seed);
            let f = fit_records(&[Record::new(what, data)], &options).expect("fits");
            for (i, &(key, t)) in truth.iter().enumerate() {
                let e = if key == Key::X0 {
                    &f.records[0].x0
                } else {
                    shared(&f, key)
                };
                let s = e
                    .std
                    .unwrap_or_else(|| panic!("{what}: {} undetermined", key.name()));
                z[i] += ((e.value - t) / s).powi(2);
                if key != Key::X0 {
                    let p = profile_of(&f, key);
                    let (lo, hi) = (
                        p.lo68.expect("bounded below"),
                        p.hi68.expect("bounded above"),
                    );
                    total += 1;
                    inside += u32::from(lo <= t && t <= hi);
                    println!(
                        "{what} seed {seed}: {} = {:.6e} ± {:.2e}, profile [{lo:.6e}, {hi:.6e}], truth {t:.6e} {:?}",
                        key.name(),
                        e.value,
                        s,
                        p.notes
                    );
                }
            }
        }
        for (i, &(key, _)) in truth.iter().enumerate() {
            let rms = (z[i] / seeds.clone().count() as f64).sqrt();
            println!(
                "{what}: {} RMS of (estimate − truth)/σ = {rms:.2}",
                key.name()
            );
            assert!(
                (0.5..2.0).contains(&rms),
                "{what}: {}: RMS z = {rms}",
                key.name()
            );
        }
    }
    let share = f64::from(inside) / f64::from(total);
    println!("68 % profile intervals cover the truth in {inside} of {total} ({share:.2})");
    assert!((0.55..=0.80).contains(&share), "coverage {share}");
}

/// A record of `scenario` as `record` makes it, under a command.
fn commanded(scenario: Scenario, command: Command, seed: u64) -> Measured {
    let scenario = Scenario {
        command,
        ..scenario
    };
    record(&scenario, Method::Exact, 0.03, 1500, 0.3e-6, seed)
}

/// Checks a joint fit's shared estimates and record x0 against the truth within 4 σ.
fn joint_within(f: &JointFit, truth: &[(Key, f64)], x0: &[f64], what: &str) {
    for &(key, t) in truth {
        estimate_within(shared(f, key), key.name(), t, 4.0, what);
    }
    for (r, &t) in f.records.iter().zip(x0) {
        estimate_within(&r.x0, &format!("x0[{}]", r.name), t, 4.0, what);
    }
}

/// Two short records that never close the play each show K only through K·(x0 − h): alone
/// neither determines h (the fit names it undetermined, with its reason). Together they give K·(x0a − h) and K·(x0b − h) with
/// x0a and x0b read at their starts, two equations for K and h: the joint fit determines
/// both, within 4 σ of the truth.
#[test]
fn two_records_that_each_leave_h_undetermined_fix_it_together() {
    let plant = Plant::third(1000.0, 5e-4, 0.3).expect("plant");
    let (h, x0a, x0b) = (50e-6, 80e-6, 110e-6);
    let make = |x0: f64, seed: u64| {
        record(
            &Scenario::new(plant, h, x0),
            Method::Exact,
            1.2e-3,
            200,
            0.02e-6,
            seed,
        )
    };
    let (a, b) = (make(x0a, 1), make(x0b, 2));
    let options = FitOptions {
        model: FitModel::ThirdByHand,
        ..FitOptions::default()
    };
    for data in [&a, &b] {
        let alone = fit(data, &options).expect("a fit with reasons");
        let e = alone.estimate(Key::H).expect("fitted");
        println!("alone: h = {:.3e}, {:?}", e.value, e.undetermined);
        assert!(
            e.undetermined.is_some() && e.std.is_none(),
            "alone, h is {e:?}"
        );
    }
    let joint = fit_records(
        &[Record::new("a", a), Record::new("b", b)],
        &JointOptions {
            fit: options,
            ..JointOptions::default()
        },
    )
    .expect("fits");
    joint_within(
        &joint,
        &[
            (Key::H, h),
            (Key::K, 1000.0),
            (Key::T, 5e-4),
            (Key::Zeta, 0.3),
        ],
        &[x0a, x0b],
        "together",
    );
}

/// A disturbance late in a record (a 30 µm bump after 22 ms) spoils its fit, and the
/// notes say so; a window that ends before it fits the truth, without the note. Sensor
/// spikes in the first millisecond are left out by a window that starts after them (the
/// model is still released at the first sample).
#[test]
fn a_window_leaves_out_a_disturbance() {
    let (v, h, x0) = (0.012, 20e-6, 100e-6);
    let clean = record(
        &Scenario::new(third(v), h, x0),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        3,
    );
    let disturbed = Measured::new(
        clean.t.clone(),
        (clean.t.iter().zip(&clean.x))
            .map(|(&t, &x)| if t > 0.022 { x + 30e-6 } else { x })
            .collect(),
    )
    .expect("valid");
    let whole = fit_records(
        &[Record::new("bumped", disturbed.clone())],
        &JointOptions::default(),
    )
    .expect("fits");
    println!("whole: {:?}", whole.notes);
    assert!(
        whole
            .notes
            .iter()
            .any(|n| n.contains("record bumped") && n.contains("noise"))
    );
    let cut = Record {
        window: FitWindow {
            from: None,
            to: Some(0.02),
        },
        ..Record::new("bumped", disturbed)
    };
    let f = fit_records(&[cut], &JointOptions::default()).expect("fits");
    assert!(f.notes.is_empty(), "{:?}", f.notes);
    assert_eq!(
        f.records[0].samples,
        (0, clean.t.partition_point(|&t| t <= 0.02))
    );
    joint_within(&f, &[(Key::H, h), (Key::V, v)], &[x0], "to 20 ms");

    let spiked = Measured::new(
        clean.t.clone(),
        (clean.t.iter().zip(&clean.x).enumerate())
            .map(|(i, (&t, &x))| if t < 1e-3 && i % 7 == 3 { x + 20e-6 } else { x })
            .collect(),
    )
    .expect("valid");
    let from = Record {
        window: FitWindow {
            from: Some(1.2e-3),
            to: None,
        },
        ..Record::new("spiked", spiked)
    };
    let f = fit_records(&[from], &JointOptions::default()).expect("fits");
    assert!(f.notes.is_empty(), "{:?}", f.notes);
    joint_within(&f, &[(Key::H, h), (Key::V, v)], &[x0], "from 1.2 ms");
}

/// A validation record of the same servo is predicted to its noise; one of another servo
/// (v = 1.6 % where the fitted records have 1.2 %) is not, and the notes name it.
#[test]
fn a_validation_record_tells_the_same_servo_from_another() {
    let (v, h) = (0.012, 20e-6);
    let a = record(
        &Scenario::new(third(v), h, 100e-6),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        4,
    );
    let b = record(
        &Scenario::new(third(v), h, -70e-6),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        5,
    );
    let other = record(
        &Scenario::new(third(0.016), h, -70e-6),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        5,
    );
    let validate = |data: Measured, name: &str| Record {
        role: Role::Validation,
        ..Record::new(name, data)
    };
    let same = fit_records(
        &[Record::new("a", a.clone()), validate(b, "b")],
        &JointOptions::default(),
    )
    .expect("fits");
    let rms = same.validation_rms.expect("a validation record");
    println!("same servo: validation RMS {rms:.3e}, fit {:.3e}", same.rms);
    assert!(rms < 1.3 * 0.3e-6, "{rms}");
    assert!(same.notes.is_empty(), "{:?}", same.notes);
    assert!(
        same.names.iter().all(|n| !n.contains("[b]")),
        "b is not fitted: {:?}",
        same.names
    );
    assert!((same.records[1].x0.value / -70e-6 - 1.0).abs() < 0.01);

    let another = fit_records(
        &[Record::new("a", a), validate(other, "c")],
        &JointOptions::default(),
    )
    .expect("fits");
    let rms = another.validation_rms.expect("a validation record");
    println!(
        "another servo: validation RMS {rms:.3e}; {:?}",
        another.notes
    );
    assert!(rms > 5.0 * 0.3e-6, "{rms}");
    assert!(
        another.notes.iter().any(|n| n.contains("record c")),
        "{:?}",
        another.notes
    );
}

/// Each record's sensor offset (+3 µm and −2 µm) is fitted with the plant; without the
/// offsets the residuals are far above the noise and the notes say so.
#[test]
fn sensor_offsets_are_fitted_per_record() {
    let (v, h, x0a, x0b) = (0.012, 20e-6, 100e-6, -80e-6);
    let shift = |m: Measured, by: f64| {
        Measured::new(m.t.clone(), m.x.iter().map(|x| x + by).collect()).expect("valid")
    };
    let a = shift(
        record(
            &Scenario::new(third(v), h, x0a),
            Method::Exact,
            0.03,
            1500,
            0.3e-6,
            6,
        ),
        3e-6,
    );
    let b = shift(
        record(
            &Scenario::new(third(v), h, x0b),
            Method::Exact,
            0.03,
            1500,
            0.3e-6,
            7,
        ),
        -2e-6,
    );
    let records = [Record::new("a", a), Record::new("b", b)];
    let f = fit_records(
        &records,
        &JointOptions {
            extras: RecordExtras {
                offset: true,
                ..RecordExtras::default()
            },
            ..JointOptions::default()
        },
    )
    .expect("fits");
    joint_within(&f, &[(Key::H, h), (Key::V, v)], &[x0a, x0b], "offsets");
    for (r, truth) in f.records.iter().zip([3e-6, -2e-6]) {
        let o = r.offset.as_ref().expect("an offset");
        let s = o.std.expect("determined");
        println!("offset[{}] = {:.4e} ± {s:.2e}", r.name, o.value);
        assert!(
            (o.value - truth).abs() <= 4.0 * s,
            "{}: {}",
            r.name,
            o.value
        );
    }
    assert!(f.names.contains(&"offset[b]".to_string()), "{:?}", f.names);
    let without = fit_records(&records, &JointOptions::default()).expect("fits");
    println!(
        "without offsets: rms {:.3e}, {:?}",
        without.rms, without.notes
    );
    assert!(without.rms > 2.0 * 0.3e-6, "{}", without.rms);
}

/// A record made under a step command (from rest at 0 to 100 µm) is fitted alone and
/// with a release of the same servo, the command given with it.
#[test]
fn a_commanded_record_is_fitted_with_its_command() {
    let (v, h) = (0.012, 20e-6);
    let step = Command::Step { amplitude: 100e-6 };
    let stepped = commanded(Scenario::new(third(v), h, 0.0), step, 8);
    let alone = fit(
        &stepped,
        &FitOptions {
            command: step,
            ..FitOptions::default()
        },
    )
    .expect("fits alone");
    within(&alone, &[(Key::H, h), (Key::V, v)], 4.0, "step alone");
    let release = record(
        &Scenario::new(third(v), h, 90e-6),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        9,
    );
    let records = [
        Record::new("release", release),
        Record {
            command: step,
            ..Record::new("step", stepped)
        },
    ];
    let f = fit_records(&records, &JointOptions::default()).expect("fits");
    joint_within(
        &f,
        &[(Key::H, h), (Key::V, v)],
        &[90e-6, 0.0],
        "with a step",
    );
}

/// Bad requests are refused in words that name the record: no record to fit, a window
/// without enough samples, a negative time.
#[test]
fn bad_joint_requests_are_named() {
    let data = record(
        &Scenario::new(third(0.012), 20e-6, 100e-6),
        Method::Exact,
        0.03,
        600,
        0.3e-6,
        1,
    );
    let only_validation = Record {
        role: Role::Validation,
        ..Record::new("v.csv", data.clone())
    };
    let err = fit_records(&[only_validation], &JointOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("every record is for validation"), "{err}");
    let short = Record {
        window: FitWindow {
            from: Some(0.01),
            to: Some(0.0102),
        },
        ..Record::new("short.csv", data.clone())
    };
    let err = fit_records(&[short], &JointOptions::default())
        .unwrap_err()
        .to_string();
    println!("{err}");
    assert!(
        err.contains("short.csv") && err.contains("at least 20"),
        "{err}"
    );
    let negative = Record {
        window: FitWindow {
            from: Some(-1.0),
            to: None,
        },
        ..Record::new("neg.csv", data)
    };
    let err = fit_records(&[negative], &JointOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("neg.csv") && err.contains("from"), "{err}");
}

/// The design's predicted σ of h and v after a candidate run agree (within a factor 1.5)
/// with the σ the joint fit reports once that run is made and fitted with the record; the
/// design's best candidate is the one with the smallest predicted σ_h.
#[test]
fn the_design_predicts_the_deviations_of_the_next_run() {
    use hydroservo_core::fit::{RunKind, design};
    use hydroservo_sim::InitialBacklash;
    let (v, h) = (0.012, 20e-6);
    let make = |x0: f64, seed: u64| {
        record(
            &Scenario::new(third(v), h, x0),
            Method::Exact,
            0.02,
            1000,
            0.3e-6,
            seed,
        )
    };
    let a = Record::new("a", make(60e-6, 11));
    let options = JointOptions::default();
    let now = fit_records(std::slice::from_ref(&a), &options).expect("fits");
    let values = [30e-6, 90e-6, 150e-6, -120e-6];
    let candidates: Vec<(f64, hydroservo_core::fit::Candidate)> = values
        .iter()
        .copied()
        .zip(RunKind::Release.candidates(&values, 0.0))
        .collect();
    let d = design(
        &now,
        options.fit.model,
        InitialBacklash::FromBelow,
        &candidates,
    )
    .expect("designs");
    let best = d.best.expect("a best candidate");
    for (i, p) in d.predicted.iter().enumerate() {
        let next = Record::new("next", make(p.at, 12 + i as u64));
        let after = fit_records(&[a.clone(), next], &options).expect("fits");
        for key in [Key::H, Key::V] {
            let predicted = p.sigma_of(key).expect("predicted");
            let reported = shared(&after, key).std.expect("determined");
            println!(
                "x0 = {:.0} µm: σ_{} predicted {predicted:.3e}, reported {reported:.3e}",
                p.at * 1e6,
                key.name()
            );
            let ratio = predicted / reported;
            assert!((0.67..1.5).contains(&ratio), "{}: {ratio}", key.name());
        }
        assert!(p.sigma_of(Key::H).unwrap() >= d.predicted[best].sigma_of(Key::H).unwrap());
    }
}

/// A short record that never closes the play leaves h undetermined now; the design says
/// that a second release from another x0 determines it, and the fit of the two agrees
/// with the predicted σ_h within a factor 1.5.
#[test]
fn the_design_shows_which_run_determines_h() {
    use hydroservo_core::fit::{RunKind, design};
    use hydroservo_sim::InitialBacklash;
    let plant = Plant::third(1000.0, 5e-4, 0.3).expect("plant");
    let h = 50e-6;
    let make = |x0: f64, seed: u64| {
        record(
            &Scenario::new(plant, h, x0),
            Method::Exact,
            1.2e-3,
            200,
            0.02e-6,
            seed,
        )
    };
    let options = JointOptions {
        fit: FitOptions {
            model: FitModel::ThirdByHand,
            ..FitOptions::default()
        },
        ..JointOptions::default()
    };
    let a = Record::new("a", make(80e-6, 1));
    let now = fit_records(std::slice::from_ref(&a), &options).expect("fits");
    let d = design(
        &now,
        options.fit.model,
        InitialBacklash::FromBelow,
        &[(110e-6, RunKind::Release.candidates(&[110e-6], 0.0)[0])],
    )
    .expect("designs");
    println!("now {:?}", d.now);
    assert!(
        d.now.iter().any(|(k, s)| *k == Key::H && s.is_none()),
        "{:?}",
        d.now
    );
    let predicted = d.predicted[0]
        .sigma_of(Key::H)
        .expect("h determined after the run");
    let after = fit_records(&[a, Record::new("b", make(110e-6, 2))], &options).expect("fits");
    let reported = shared(&after, Key::H).std.expect("determined");
    println!("σ_h predicted {predicted:.3e}, reported {reported:.3e}");
    assert!((0.67..1.5).contains(&(predicted / reported)));
}

/// A record whose release comes 0.4 ms (20 samples) after its first sample, resting at x0
/// before, fitted with a release record: with a delay per record the joint fit finds the
/// delay (and the other record's, 0) and the plant within 4 σ; without, the delayed
/// record's residuals are far above its noise and the notes name it.
#[test]
fn a_time_delay_is_fitted_per_record() {
    let (v, h, x0) = (0.012, 20e-6, 100e-6);
    let (dt, lag, n) = (20e-6, 20, 1500);
    let scenario = Scenario::new(third(v), h, x0);
    let clean = record(
        &scenario,
        Method::Exact,
        (n - lag - 1) as f64 * dt,
        n - lag,
        0.0,
        0,
    );
    let mut noise = Noise(21);
    let total = lag + clean.len();
    let late = Measured::new(
        (0..total).map(|k| k as f64 * dt).collect(),
        (0..total)
            .map(|k| if k < lag { x0 } else { clean.x[k - lag] } + 0.3e-6 * noise.gauss())
            .collect(),
    )
    .expect("valid");
    let other = record(
        &Scenario::new(third(v), h, -80e-6),
        Method::Exact,
        0.03,
        n,
        0.3e-6,
        22,
    );
    let records = [Record::new("late", late), Record::new("on time", other)];
    let with = JointOptions {
        extras: RecordExtras {
            delay: true,
            ..RecordExtras::default()
        },
        ..JointOptions::default()
    };
    let f = fit_records(&records, &with).expect("fits");
    joint_within(
        &f,
        &[(Key::H, h), (Key::V, v)],
        &[x0, -80e-6],
        "with delays",
    );
    for (r, truth) in f.records.iter().zip([lag as f64 * dt, 0.0]) {
        let d = r.delay.as_ref().expect("a delay");
        let s = d.std.expect("determined");
        println!(
            "delay[{}] = {:.4e} ± {s:.2e} s (truth {truth:.1e})",
            r.name, d.value
        );
        assert!(
            (d.value - truth).abs() <= 4.0 * s,
            "{}: {}",
            r.name,
            d.value
        );
    }
    assert!(
        f.names.contains(&"delay[late]".to_string()),
        "{:?}",
        f.names
    );
    let without = fit_records(&records, &JointOptions::default()).expect("fits");
    println!("without delays: {:?}", without.notes);
    assert!(
        without.records[0].rms > 3.0 * 0.3e-6,
        "{}",
        without.records[0].rms
    );
    assert!(
        without.notes.iter().any(|n| n.contains("record late")),
        "{:?}",
        without.notes
    );
}

/// Each record's own initial state of the backlash: a release from above (x_k(0) = x0 + h)
/// fitted with one from below, each told its own, gives the truth within 4 σ; told the
/// fit's (from below) for both, the one from above is not explained and the notes name it.
#[test]
fn each_record_has_its_own_initial_backlash() {
    use hydroservo_sim::InitialBacklash;
    let (v, h) = (0.012, 20e-6);
    let above = Scenario {
        initial_backlash: InitialBacklash::FromAbove,
        ..Scenario::new(third(v), h, 60e-6)
    };
    let a = record(&above, Method::Exact, 0.03, 1500, 0.3e-6, 31);
    let b = record(
        &Scenario::new(third(v), h, 90e-6),
        Method::Exact,
        0.03,
        1500,
        0.3e-6,
        32,
    );
    let told = [
        Record {
            initial: Some(InitialBacklash::FromAbove),
            ..Record::new("above", a.clone())
        },
        Record::new("below", b.clone()),
    ];
    let f = fit_records(&told, &JointOptions::default()).expect("fits");
    assert!(f.notes.is_empty(), "{:?}", f.notes);
    joint_within(
        &f,
        &[(Key::H, h), (Key::V, v)],
        &[60e-6, 90e-6],
        "each its own",
    );
    let untold = [Record::new("above", a), Record::new("below", b)];
    let g = fit_records(&untold, &JointOptions::default()).expect("fits");
    println!("untold: {:?}", g.notes);
    assert!(
        g.notes.iter().any(|n| n.contains("record above")),
        "{:?}",
        g.notes
    );
}

/// The words of a fit that left the model's range say what in the record may have caused
/// it and what to try: no oscillation, too few samples a period, a period longer than the
/// record, a growth by orders of magnitude; else the units, the order and the backlash.
#[test]
fn a_failed_fit_says_what_to_try() {
    use hydroservo_core::fit::Features;
    let base = Features {
        x0: 1e-4,
        scale: 1e-4,
        noise: 1e-7,
        crossings: 6,
        omega: 1700.0,
        growth: -50.0,
        period: Some(3.7e-3),
        peaks: vec![1e-4, 6e-5],
    };
    let (duration, spacing) = (0.03, 2e-5);
    let plain = base.advice(duration, spacing);
    assert!(plain.contains("check the units"), "{plain}");
    let flat = Features {
        crossings: 0,
        period: None,
        ..base.clone()
    };
    assert!(
        flat.advice(duration, spacing)
            .contains("crosses zero 0 time(s)")
    );
    let coarse = base.advice(duration, 1e-3);
    assert!(
        coarse.contains("fewer than four times a period") && coarse.contains("unit of t"),
        "{coarse}"
    );
    let short = base.advice(2e-3, spacing);
    assert!(short.contains("longer than the record"), "{short}");
    let growing = Features {
        growth: 300.0,
        ..base
    };
    let said = growing.advice(duration, spacing);
    assert!(said.contains("grows about 8103-fold"), "{said}");
}
