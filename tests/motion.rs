//! Contract (issue 15): the views that explain the motion tell the truth about the run.
//! The event log is the simulation's; stepping to the next switching lands on the event
//! (exactly, with the exact method); the hysteresis path stays in the play's band; the
//! return map's fixed point is the limit cycle or the critical orbit; the caption's growth
//! per cycle is the ratio of the reversal amplitudes; the literal axes' jerk is the
//! derivative of the acceleration.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use hydroservo::session::motion::{growth_per_cycle, hysteresis_path, map_points, reversals};
use hydroservo::session::{Run, Session, Settings};
use hydroservo::sim::analysis::{self, return_map};
use hydroservo::sim::{EventKind, InitialBacklash, Method, Order, simulate};

/// The third-order default at a growing x0, and the second-order limit cycle at K·T = 20.14.
fn third() -> Settings {
    Settings {
        x0: 140e-6,
        duration: 0.02,
        ..Settings::default()
    }
}

fn second() -> Settings {
    Settings {
        order: Order::Second,
        manual_plant: true,
        gain: 20140.0,
        time_constant: 1e-3,
        h: 1e-5,
        x0: 2e-4,
        duration: 0.05,
        ..Settings::default()
    }
}

/// Contract: the run's event log equals the events of `simulate` for the same scenario.
#[test]
fn the_event_log_is_the_simulations() {
    for s in [third(), second()] {
        let mut run = Run::new(s);
        run.run_to_end();
        let (scenario, options) = s.run_setup().expect("valid");
        let whole = simulate(&scenario, &options).expect("runs");
        assert!(whole.events.len() > 10, "{} events", whole.events.len());
        assert_eq!(run.events(), whole.events.as_slice());
    }
}

/// Contract: each step to the next switching stops on the next event of the run, at its
/// time to 1e-12 relative, with the run's time there; the previous one goes back to the
/// event before.
#[test]
fn stepping_lands_on_the_switchings() {
    for s in [third(), second()] {
        let (scenario, options) = s.run_setup().expect("valid");
        let whole = simulate(&scenario, &options).expect("runs");
        let mut session = Session::new(s);
        for (i, expected) in whole.events.iter().take(12).enumerate() {
            let e = session.step_to_next_event().expect("an event");
            assert_eq!(e.kind, expected.kind, "event {i}");
            let rel = (e.t - expected.t).abs() / expected.t;
            assert!(
                rel <= 1e-12,
                "event {i}: t = {} against {}",
                e.t,
                expected.t
            );
            let rel_now = (session.run().time() - e.t).abs() / e.t;
            assert!(
                rel_now <= 1e-12,
                "the run stands at the event: {}",
                session.run().time()
            );
            assert_eq!(session.cursor(), Some(e.t));
            let last = session.run().current().expect("a sample");
            assert!(
                (last.x - e.x).abs() <= 1e-12 * e.x.abs().max(s.h),
                "x at the event"
            );
        }
        let back = session.step_to_previous_event().expect("an event before");
        assert_eq!(
            back.t.to_bits(),
            whole.events[10].t.to_bits(),
            "the 11th event again"
        );
        assert!(!session.run().playing());
    }
}

/// Contract: every point of the hysteresis path lies in the band |x − x_k| ≤ h, and the
/// pieces follow the mode of their samples.
#[test]
fn the_hysteresis_path_stays_in_the_play() {
    for s in [third(), second()] {
        let mut run = Run::new(s);
        run.run_to_end();
        let path = hysteresis_path(run.samples());
        assert!(path.len() > 4, "{} pieces", path.len());
        let mut points = 0;
        for (_, pts) in &path {
            for p in pts {
                assert!((p[0] - p[1]).abs() <= s.h * (1.0 + 1e-9), "{p:?}");
                points += 1;
            }
        }
        assert!(points >= run.samples().len());
    }
}

/// Contract: the return map's fixed point is the limit cycle's amplitude (second order)
/// and the critical orbit's (third order), to 1e-9; its slope says stable (|k| < 1) and
/// unstable (k > 1); the curve crosses the diagonal there.
#[test]
fn the_return_maps_fixed_point_is_the_cycle_or_the_orbit() {
    let p2 = second().plant().expect("plant");
    let map = return_map(&p2, Method::Exact).expect("map");
    let cycle = analysis::limit_cycle(&p2, 1.0, Method::Exact)
        .expect("cycle")
        .cycle
        .expect("a cycle at K·T = 20.14");
    let a = map.fixed.expect("a fixed point");
    assert!(
        (a / cycle.amplitude - 1.0).abs() <= 1e-9,
        "{a} against {}",
        cycle.amplitude
    );
    assert!(
        map.slope.expect("a slope").abs() < 1.0,
        "the cycle attracts"
    );
    let p3 = third().plant().expect("plant");
    let map = return_map(&p3, Method::Exact).expect("map");
    let orbit = analysis::critical(&p3, 1.0, InitialBacklash::FromBelow, Method::Exact, 1e-6)
        .expect("critical")
        .orbit
        .expect("an orbit");
    let a = map.fixed.expect("a fixed point");
    assert!(
        (a / orbit.amplitude - 1.0).abs() <= 1e-9,
        "{a} against {}",
        orbit.amplitude
    );
    assert!(map.slope.expect("a slope") > 1.0, "the orbit repels");
    for m in [return_map(&p2, Method::Exact).expect("map"), map] {
        let a = m.fixed.expect("fixed");
        let below = m.curve.iter().rfind(|p| p[0] < a * 0.98).expect("below");
        let above = m.curve.iter().find(|p| p[0] > a * 1.02).expect("above");
        assert!(
            (below[1] - below[0]).signum() != (above[1] - above[0]).signum(),
            "the curve crosses the diagonal at the fixed point: {below:?} {above:?}"
        );
    }
    // The run's own reversals lie on the second-order map's curve.
    let mut run = Run::new(second());
    run.run_to_end();
    let pts = map_points(&reversals(run.events()), 1e-5);
    let flow_curve = return_map(&p2, Method::Exact).expect("map").curve;
    for p in pts.iter().skip(1) {
        let near = flow_curve
            .windows(2)
            .find(|w| w[0][0] <= p[0] && p[0] <= w[1][0]);
        if let Some(w) = near {
            let f = (p[0] - w[0][0]) / (w[1][0] - w[0][0]);
            let on = w[0][1] + f * (w[1][1] - w[0][1]);
            assert!((on - p[1]).abs() < 2e-2 * p[1], "{p:?} against {on}");
        }
    }
}

/// Contract: the caption's growth per cycle is the ratio of the amplitudes of the last
/// engaged reversal and of the one a cycle before, computed here from `simulate`'s
/// events; it says "grows" for a growing run and "decays" for a decaying one.
#[test]
fn the_caption_says_what_the_reversals_say() {
    for (x0, word) in [(140e-6, "grows"), (80e-6, "decays")] {
        let s = Settings { x0, ..third() };
        let (scenario, options) = s.run_setup().expect("valid");
        let whole = simulate(&scenario, &options).expect("runs");
        let engaged: Vec<(f64, f64)> = whole
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Reversal { .. }))
            .map(|e| (e.t, e.x.abs()))
            .collect();
        let n = engaged.len();
        assert!(n >= 3, "{n} reversals");
        let ratio = engaged[n - 1].1 / engaged[n - 3].1;
        let mut session = Session::new(s);
        session.run_mut().run_to_end();
        let (g, period) = growth_per_cycle(&reversals(session.run().events())).expect("growth");
        assert!((g / ratio - 1.0).abs() < 1e-12, "{g} against {ratio}");
        assert!((period - (engaged[n - 1].0 - engaged[n - 3].0)).abs() < 1e-15);
        let caption = session.caption().join(" ");
        assert!(
            caption.contains(&format!("{word} ×{g:.4} a cycle")),
            "{caption}"
        );
        assert!(caption.contains("critical x0"), "{caption}");
    }
}

/// Contract: the literal axes' jerk is the time derivative of the acceleration: the
/// samples' jerk integrates to their change of ẍ (trapezoid rule, inside each mode).
#[test]
fn the_jerk_is_the_derivative_of_the_acceleration() {
    for s in [third(), second()] {
        let mut run = Run::new(Settings {
            duration: 0.005,
            ..s
        });
        run.run_to_end();
        let plant = s.plant().expect("plant");
        let samples = run.samples();
        let mut checked = 0;
        for w in samples.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.mode != b.mode {
                continue;
            }
            let integral = 0.5 * (a.jerk(&plant) + b.jerk(&plant)) * (b.t - a.t);
            let scale = a.a.abs().max(b.a.abs()).max(1e-9);
            assert!(
                (integral - (b.a - a.a)).abs() < 2e-2 * scale,
                "t = {}: {integral} against {}",
                a.t,
                b.a - a.a
            );
            checked += 1;
        }
        assert!(checked > 100);
    }
}
