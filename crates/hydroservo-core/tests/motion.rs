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

use hydroservo_core::session::motion::{growth_per_cycle, hysteresis_path, map_points, reversals};
use hydroservo_core::session::{Run, Session, Settings};
use hydroservo_sim::analysis::{self, return_map};
use hydroservo_sim::{EventKind, InitialBacklash, Method, Mode, Order, simulate};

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
            let e = session.bench_mut().step_to_next_event().expect("an event");
            assert_eq!(e.kind, expected.kind, "event {i}");
            let rel = (e.t - expected.t).abs() / expected.t;
            assert!(
                rel <= 1e-12,
                "event {i}: t = {} against {}",
                e.t,
                expected.t
            );
            let rel_now = (session.bench().run().time() - e.t).abs() / e.t;
            assert!(
                rel_now <= 1e-12,
                "the run stands at the event: {}",
                session.bench().run().time()
            );
            assert_eq!(session.bench().cursor(), Some(e.t));
            let last = session.bench().run().current().expect("a sample");
            assert!(
                (last.x - e.x).abs() <= 1e-12 * e.x.abs().max(s.h),
                "x at the event"
            );
        }
        let back = session
            .bench_mut()
            .step_to_previous_event()
            .expect("an event before");
        assert_eq!(
            back.t.to_bits(),
            whole.events[10].t.to_bits(),
            "the 11th event again"
        );
        assert!(!session.bench().run().playing());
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
    for p in pts.iter().skip(1).map(|m| m.p) {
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
/// engaged reversal and of the latest one before it on the same side with one on the other
/// side between them, computed here from `simulate`'s events; it says "grows" for a
/// growing run and "decays" for a decaying one. The third-order loop near v* at a small x0
/// turns inside the play and comes back to the same edge before it dies out (two maxima
/// in a row): a ratio of every other reversal read that as growth (×1.65 beside "dies out
/// inside the play"); the cycle is from minimum to minimum there. (That loop is below v*,
/// so it has no critical x0 to be measured against.)
#[test]
fn the_caption_says_what_the_reversals_say() {
    let creeping = Settings {
        v: 0.0132,
        x0: 100e-6,
        duration: 0.2,
        ..Settings::default()
    };
    let cases = [
        // (settings, the word, two reversals on one side in a row, above v*)
        (
            Settings {
                x0: 140e-6,
                ..third()
            },
            "grows",
            false,
            true,
        ),
        (
            Settings {
                x0: 80e-6,
                ..third()
            },
            "decays",
            false,
            true,
        ),
        (creeping, "decays", true, false),
    ];
    for (s, word, creeps, unstable_linear) in cases {
        let (scenario, options) = s.run_setup().expect("valid");
        let whole = simulate(&scenario, &options).expect("runs");
        // (t, |x|, at a maximum) of the engaged reversals.
        let engaged: Vec<(f64, f64, bool)> = whole
            .events
            .iter()
            .filter_map(|e| match e.kind {
                EventKind::Reversal { from } => Some((e.t, e.x.abs(), from == Mode::Up)),
                _ => None,
            })
            .collect();
        let n = engaged.len();
        assert!(n >= 3, "{n} reversals");
        let same_side_in_a_row = engaged.windows(2).any(|w| w[0].2 == w[1].2);
        assert_eq!(same_side_in_a_row, creeps, "{engaged:?}");
        let last = engaged[n - 1];
        let other = engaged[..n - 1]
            .iter()
            .rposition(|r| r.2 != last.2)
            .expect("a reversal on the other side");
        let before = engaged[..other]
            .iter()
            .rev()
            .find(|r| r.2 == last.2)
            .expect("a cycle before");
        let ratio = last.1 / before.1;
        let mut session = Session::new(s);
        session.bench_mut().run_mut().run_to_end();
        let (g, period) =
            growth_per_cycle(&reversals(session.bench().run().events())).expect("growth");
        assert!((g / ratio - 1.0).abs() < 1e-12, "{g} against {ratio}");
        assert!((period - (last.0 - before.0)).abs() < 1e-15);
        let caption = session.bench_mut().caption().join(" ");
        assert!(
            caption.contains(&format!("{word} ×{g:.4} a cycle")),
            "{caption}"
        );
        // Above v* the fate is told against the critical x0; below it every run decays.
        assert_eq!(
            caption.contains("critical x0"),
            unstable_linear,
            "{caption}"
        );
        // The run's return map: half cycles only, from one side to the other.
        let points = map_points(&reversals(session.bench().run().events()), s.h);
        let half_cycles = engaged.windows(2).filter(|w| w[0].2 != w[1].2).count();
        assert_eq!(points.len(), half_cycles);
        let follows: Vec<bool> = (1..n)
            .filter(|&i| engaged[i - 1].2 != engaged[i].2)
            .map(|i| i >= 2 && engaged[i - 2].2 != engaged[i - 1].2)
            .collect();
        assert_eq!(
            points.iter().map(|m| m.follows).collect::<Vec<_>>(),
            follows
        );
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
