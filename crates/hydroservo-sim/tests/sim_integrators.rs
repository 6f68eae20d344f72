//! Contract: both integrators follow the same hybrid model. The exact method reproduces
//! the paper's Table 4 inside the play to 0.1 µm; RK4 is fourth order where nothing
//! switches and agrees with the exact method as its step shrinks; the model is
//! homogeneous (scaling x0 and h by λ scales every amplitude by λ); no valid input gives
//! a NaN, an infinity or a panic, and invalid input gives a clear error.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

// On wasm32 these tests run in headless Chromium through wasm-bindgen-test (see
// scripts/test-wasm.sh), so WebAssembly's floating point is checked, not assumed.
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{num, reference};
use hydroservo_sim::analysis;
use hydroservo_sim::{
    EventKind, InitialBacklash, Method, Mode, Order, PhysicalParams, Plant, Rk4Backlash, Scenario,
    SimError, SimOptions, StopReason, simulate,
};
use proptest::prelude::*;

fn paper_runs() -> Plant {
    Plant::third(1000.0, 5.467e-4, 0.5 * 0.483438).unwrap()
}

#[test]
fn table4_first_rows_to_0_1_um() {
    let r = reference();
    let scenario = Scenario::new(paper_runs(), 20e-6, 110.11e-6);
    let run = simulate(
        &scenario,
        &SimOptions {
            duration: 1.2e-3,
            sample_interval: 0.5e-3,
            ..SimOptions::default()
        },
    )
    .unwrap();
    for row in r["table4_first_rows"]["rows"].as_array().unwrap() {
        let t = num(&row[0]) * 1e-3;
        let s = run.samples[(t / 0.5e-3).round() as usize];
        assert!((s.t - t).abs() < 1e-12);
        assert!(
            (s.x * 1e6 - num(&row[1])).abs() < 0.1,
            "x({t}) = {} µm",
            s.x * 1e6
        );
        assert!(
            (s.v * 1e2 - num(&row[2])).abs() < 2e-3,
            "v({t}) = {}",
            s.v * 1e2
        );
        assert!((s.a - num(&row[3])).abs() < 0.2, "a({t}) = {}", s.a);
        assert_eq!(s.mode, Mode::Gap, "inside the play until 1 ms");
    }
}

/// Final state after a run that stays inside the play (no switching): x_k(0) = x0, so
/// the play is open by h on both sides.
fn in_gap_final(method: Method) -> [f64; 3] {
    let mut s = Scenario::new(paper_runs(), 20e-6, 50e-6);
    s.initial_backlash = InitialBacklash::Output(50e-6);
    let run = simulate(
        &s,
        &SimOptions {
            duration: 4e-4,
            sample_interval: 4e-4,
            method,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert_eq!(run.events_total, 0, "no switching in this interval");
    let last = run.samples.last().unwrap();
    assert!((last.t - 4e-4).abs() < 1e-12);
    [last.x, last.v, last.a]
}

#[test]
fn rk4_is_fourth_order_without_switching() {
    let exact = in_gap_final(Method::Exact);
    let err = |dt: f64| {
        let r = in_gap_final(Method::Rk4 {
            dt,
            backlash: Rk4Backlash::Clamp,
        });
        (r[0] - exact[0]).abs() / exact[0].abs()
    };
    let (e1, e2, e3) = (err(4e-5), err(2e-5), err(1e-5));
    let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
    assert!(
        (o1 - 4.0).abs() < 0.3 && (o2 - 4.0).abs() < 0.3,
        "orders {o1} {o2}: {e1} {e2} {e3}"
    );
}

#[test]
fn rk4_converges_to_exact_through_switchings() {
    // Through the kink of the backlash RK4 is second order; where in a step a switching
    // falls scatters the error, so compare steps 32× apart: second order gives ~1000×,
    // first order would give 32×.
    let scenario = Scenario::new(paper_runs(), 20e-6, 100e-6);
    let opts = |method| SimOptions {
        duration: 0.01,
        sample_interval: 1e-4,
        method,
        ..SimOptions::default()
    };
    let exact = simulate(&scenario, &opts(Method::Exact)).unwrap();
    let err = |dt: f64| {
        let rk = simulate(
            &scenario,
            &opts(Method::Rk4 {
                dt,
                backlash: Rk4Backlash::Clamp,
            }),
        )
        .unwrap();
        assert_eq!(rk.samples.len(), exact.samples.len());
        assert_eq!(rk.events_total, exact.events_total);
        rk.samples
            .iter()
            .zip(&exact.samples)
            .map(|(a, b)| (a.x - b.x).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (err(2e-5), err(6.25e-7));
    assert!(
        coarse / fine > 200.0,
        "32× smaller step: error {coarse} → {fine}"
    );
    assert!(fine < 1e-10, "max |Δx| at the finest step {fine} m");
}

#[test]
fn hold_variant_delays_the_feedback() {
    // The held feedback destabilises: between the paper's 1.48 % and v* = 1.533 % the
    // exact linear loop (h = 0) decays while RK4 with the feedback held over a 0.03 ms
    // step grows (physics notes §3).
    let plant = PhysicalParams::default().third_order(0.0151).unwrap();
    assert!(plant.is_hurwitz_stable());
    let scenario = Scenario::new(plant, 0.0, 1e-4);
    let growth = |method| {
        let run = simulate(
            &scenario,
            &SimOptions {
                duration: 0.2,
                sample_interval: 1e-5,
                method,
                ..SimOptions::default()
            },
        )
        .unwrap();
        let n = run.samples.len() / 4;
        let peak = |s: &[hydroservo_sim::Sample]| s.iter().map(|s| s.x.abs()).fold(0.0, f64::max);
        peak(&run.samples[3 * n..]) / peak(&run.samples[n..2 * n])
    };
    let exact = growth(Method::Exact);
    let held = growth(Method::Rk4 {
        dt: 3e-5,
        backlash: Rk4Backlash::Hold,
    });
    let clamped = growth(Method::Rk4 {
        dt: 3e-5,
        backlash: Rk4Backlash::Clamp,
    });
    assert!(exact < 1.0, "exact: late/early peak {exact}");
    assert!(clamped < 1.0, "clamped RK4: late/early peak {clamped}");
    assert!(held > 1.0, "held feedback: late/early peak {held}");
}

#[test]
fn events_are_consistent_with_the_play() {
    let scenario = Scenario::new(paper_runs(), 20e-6, 100e-6);
    let run = simulate(&scenario, &SimOptions::default()).unwrap();
    assert!(run.events_total > 10);
    let h = 20e-6;
    for e in &run.events {
        match e.kind {
            EventKind::Closure { to: Mode::Up } => assert!(((e.x - e.xk) - h).abs() < 1e-15),
            EventKind::Closure { to: Mode::Down } => assert!(((e.x - e.xk) + h).abs() < 1e-15),
            EventKind::Reversal { .. } | EventKind::GapReversal => assert_eq!(e.v, 0.0),
            EventKind::Closure { to: Mode::Gap } => panic!("closure into the gap"),
        }
        assert!((e.x - e.xk).abs() <= h * (1.0 + 1e-12));
    }
    // Samples respect the play too.
    for s in &run.samples {
        assert!((s.x - s.xk).abs() <= h * (1.0 + 1e-12), "{s:?}");
    }
    // Closures and engaged reversals alternate.
    let switching: Vec<_> = run
        .events
        .iter()
        .filter(|e| !matches!(e.kind, EventKind::GapReversal))
        .collect();
    for w in switching.windows(2) {
        let closure = |e: &&hydroservo_sim::Event| matches!(e.kind, EventKind::Closure { .. });
        assert_ne!(
            closure(&w[0]),
            closure(&w[1]),
            "{:?} then {:?}",
            w[0].kind,
            w[1].kind
        );
    }
}

#[test]
fn unstable_run_stops_cleanly_with_its_reason() {
    let plant = PhysicalParams::default().third_order(0.05).unwrap();
    let run = simulate(
        &Scenario::new(plant, 10e-6, 200e-6),
        &SimOptions {
            duration: 1.0,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let StopReason::Diverged { t, x, limit } = run.stop else {
        panic!("expected divergence, got {:?}", run.stop);
    };
    assert!(t < 1.0 && x.is_finite() && x.abs() > limit);
    assert!((limit - 1e3 * 200e-6).abs() < 1e-12);
    assert!(run.stop.describe().contains("diverged"));
    for s in &run.samples {
        assert!(s.x.is_finite() && s.v.is_finite() && s.a.is_finite());
    }
}

#[test]
fn memory_stays_bounded_for_long_runs() {
    let scenario = Scenario::new(paper_runs(), 20e-6, 100e-6);
    let run = simulate(
        &scenario,
        &SimOptions {
            duration: 2.0,
            sample_interval: 1e-6,
            max_samples: 1000,
            max_events: 10,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(run.samples.len() <= 1000);
    assert!(run.samples.len() > 400);
    assert_eq!(run.events.len(), 10);
    assert!(run.events_total > 10);
    // The kept events are the latest ones.
    assert!(run.events.windows(2).all(|w| w[0].t < w[1].t));
    // Thinned samples are evenly spaced at the reported interval.
    for w in run.samples.windows(2) {
        assert!((w[1].t - w[0].t - run.sample_interval).abs() < 1e-9 * run.sample_interval);
    }
    assert!(run.sample_interval >= 2e-3 / 1.0);
}

#[test]
fn invalid_input_is_a_clear_error() {
    let p = paper_runs();
    let opts = SimOptions::default();
    let cases: Vec<(Scenario, SimOptions)> = vec![
        (Scenario::new(p, -1e-6, 1e-4), opts),
        (Scenario::new(p, f64::NAN, 1e-4), opts),
        (Scenario::new(p, 1e-5, f64::INFINITY), opts),
        (
            Scenario {
                initial_backlash: InitialBacklash::Output(1.0),
                ..Scenario::new(p, 1e-5, 1e-4)
            },
            opts,
        ),
        (
            Scenario::new(p, 1e-5, 1e-4),
            SimOptions {
                duration: -1.0,
                ..opts
            },
        ),
        (
            Scenario::new(p, 1e-5, 1e-4),
            SimOptions {
                sample_interval: 0.0,
                ..opts
            },
        ),
        (
            Scenario::new(p, 1e-5, 1e-4),
            SimOptions {
                method: Method::Rk4 {
                    dt: 1e-3,
                    backlash: Rk4Backlash::Clamp,
                },
                ..opts
            },
        ),
        (
            Scenario::new(p, 1e-5, 1e-4),
            SimOptions {
                duration: 1e9,
                ..opts
            },
        ),
    ];
    for (s, o) in cases {
        let e: SimError = simulate(&s, &o).unwrap_err();
        assert!(!e.to_string().is_empty());
    }
    assert!(
        analysis::limit_cycle(&p, 1e-5, Method::Exact).is_err(),
        "order mismatch"
    );
}

fn plant_strategy() -> impl Strategy<Value = Plant> {
    prop_oneof![
        (-3.0f64..3.0).prop_map(|lk| Plant::second(10f64.powf(lk), 1e-3).unwrap()),
        ((-2.0f64..1.5), (0.0f64..2.0)).prop_map(|(lk, z)| Plant::third(
            10f64.powf(lk) / 5e-4,
            5e-4,
            z
        )
        .unwrap()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn homogeneity_scales_trajectories_and_amplitudes(
        plant in plant_strategy(),
        h in 1e-6f64..1e-4,
        ratio in 0.5f64..8.0,
        lambda in 0.05f64..20.0,
        rk4 in any::<bool>(),
    ) {
        let method = if rk4 {
            Method::Rk4 { dt: plant.time_constant / 25.0, backlash: Rk4Backlash::Clamp }
        } else {
            Method::Exact
        };
        let opts = SimOptions {
            duration: 40.0 * plant.time_constant,
            sample_interval: plant.time_constant / 4.0,
            method,
            ..SimOptions::default()
        };
        let a = simulate(&Scenario::new(plant, h, ratio * h), &opts).unwrap();
        let b = simulate(&Scenario::new(plant, lambda * h, lambda * ratio * h), &opts).unwrap();
        prop_assert_eq!(a.samples.len(), b.samples.len());
        let scale = ratio * h;
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            prop_assert!((sb.x - lambda * sa.x).abs() <= 1e-9 * lambda * scale.max(sa.x.abs()));
            prop_assert!((sb.xk - lambda * sa.xk).abs() <= 1e-9 * lambda * scale.max(sa.x.abs()));
            prop_assert_eq!(sa.mode, sb.mode);
        }
    }

    #[test]
    fn analyses_are_homogeneous(lambda in 0.01f64..100.0, v in 0.017f64..0.04, kt in 4.0f64..200.0) {
        let plant = PhysicalParams::default().third_order(v).unwrap();
        let c1 = analysis::critical(&plant, 1e-5, InitialBacklash::FromBelow, Method::Exact, 1e-12).unwrap();
        let c2 = analysis::critical(&plant, lambda * 1e-5, InitialBacklash::FromBelow, Method::Exact, 1e-12).unwrap();
        let (x1, x2) = (c1.x0_critical.unwrap(), c2.x0_critical.unwrap());
        prop_assert!((x2 / (lambda * x1) - 1.0).abs() < 1e-9, "{} {}", x1, x2);
        let (a1, a2) = (c1.orbit.unwrap().amplitude, c2.orbit.unwrap().amplitude);
        prop_assert!((a2 / (lambda * a1) - 1.0).abs() < 1e-9);
        let p2 = Plant::second(kt / 1e-3, 1e-3).unwrap();
        let l1 = analysis::limit_cycle(&p2, 1e-5, Method::Exact).unwrap().cycle.unwrap();
        let l2 = analysis::limit_cycle(&p2, lambda * 1e-5, Method::Exact).unwrap().cycle.unwrap();
        prop_assert!((l2.amplitude / (lambda * l1.amplitude) - 1.0).abs() < 1e-9);
        prop_assert!((l2.period / l1.period - 1.0).abs() < 1e-9);
    }

    #[test]
    fn random_valid_runs_stay_finite(
        plant in plant_strategy(),
        h in prop_oneof![Just(0.0), 1e-7f64..1e-3],
        x0 in -1e-2f64..1e-2,
        init in 0u8..3,
        rk4 in any::<bool>(),
    ) {
        let initial_backlash = match init {
            0 => InitialBacklash::FromBelow,
            1 => InitialBacklash::FromAbove,
            _ => InitialBacklash::Output(x0 + 0.3 * h),
        };
        let method = if rk4 {
            Method::Rk4 { dt: plant.time_constant / 10.0, backlash: Rk4Backlash::Hold }
        } else {
            Method::Exact
        };
        let scenario = Scenario { plant, backlash: h, x0, initial_backlash, command: hydroservo_sim::Command::None };
        let run = simulate(&scenario, &SimOptions {
            duration: 200.0 * plant.time_constant,
            sample_interval: plant.time_constant,
            method,
            ..SimOptions::default()
        }).unwrap();
        for s in &run.samples {
            prop_assert!(s.t.is_finite() && s.x.is_finite() && s.v.is_finite() && s.a.is_finite() && s.xk.is_finite());
        }
        for e in &run.events {
            prop_assert!(e.t.is_finite() && e.x.is_finite() && e.v.is_finite() && e.a.is_finite());
        }
        if plant.order == Order::Second || plant.is_hurwitz_stable() {
            prop_assert_eq!(run.stop, StopReason::Completed);
        }
    }
}

/// Contract: advancing a run to any time ends, even a hair past an RK4 grid point. (RK4
/// stops at the first grid point ≥ the target up to a rounding slack; at dt = 10 ns the
/// live run's t_end = 0.02 + 2e-18 s once made `advance_to` loop forever.)
#[test]
fn advance_to_ends_just_past_a_grid_point() {
    use hydroservo_sim::simulate::Simulation;
    let plant = PhysicalParams::default().plant(Order::Third, 0.02).unwrap();
    let options = SimOptions {
        duration: 0.05,
        sample_interval: 5e-5,
        method: Method::Rk4 {
            dt: 1e-8,
            backlash: Rk4Backlash::Clamp,
        },
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(Scenario::new(plant, 2e-5, 1e-4), &options).unwrap();
    let mut samples = Vec::new();
    let mut t = 0.0;
    for _ in 0..25 {
        // 0.002 s steps accumulated in floating point, as the live loop does.
        t += 0.002;
        for nudge in [0.0, 2e-18, -2e-18] {
            sim.advance_to(t + nudge, &mut |s| samples.push(s), &mut |_| {});
        }
        let now = sim.current().t;
        assert!(
            (now - t).abs() <= 1e-8,
            "at {now} s after advancing to {t} s"
        );
    }
    // One sample every 5e-5 s, none lost or repeated.
    assert_eq!(samples.len(), 1001, "{} samples", samples.len());
    for (i, s) in samples.iter().enumerate() {
        assert!(
            (s.t - i as f64 * 5e-5).abs() < 1e-12,
            "sample {i} at {} s",
            s.t
        );
    }
}
