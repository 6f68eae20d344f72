//! Contract (issue 24, the core): the servo follows a command x_a(t) (a step, a ramp, a
//! sine) with the exact method exact and RK4 converging to it.
//! - With no play (h = 0) the loop is linear: the sine's steady state is the closed loop
//!   K/(s(T²s² + 2ζTs + 1) + K) (or K/(s(Ts + 1) + K)) in gain to 1e-6 and in phase to
//!   1e-4°; the step settles on A and the ramp lags by R/K; the second order's step
//!   response is its closed form.
//! - With play, the exact method agrees with an integrator written here from the
//!   equations alone (fixed-step RK4 with the play operator at each stage, at a step
//!   of T/4000), and the library's RK4 converges to it as its step shrinks.
//! - No command, or a step of 0, is the paper's run bit for bit; samples and events carry
//!   x_a; a ramp that is followed does not count as a divergence however far it goes.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

use hydroservo_sim::{
    Command, EventKind, Method, Order, Plant, Rk4Backlash, Sample, Scenario, SimOptions,
    StopReason, simulate,
};

/// A stable third-order element (Table 1's formulas at v = 1 %: 2ζ − K·T = +0.08).
fn third() -> Plant {
    Plant::third(992.56, 4.72e-4, 0.549_256 / 2.0).unwrap()
}

/// A second-order element (K·T = 0.5).
fn second() -> Plant {
    Plant::second(1000.0, 5e-4).unwrap()
}

fn run(plant: Plant, h: f64, x0: f64, command: Command, duration: f64, dt: f64) -> Vec<Sample> {
    simulate(
        &Scenario::new(plant, h, x0).with_command(command),
        &SimOptions {
            duration,
            sample_interval: dt,
            max_samples: 10_000_000,
            ..SimOptions::default()
        },
    )
    .unwrap()
    .samples
}

/// The closed loop without play at f (Hz): its complex gain x/x_a.
fn closed_loop(p: &Plant, f: f64) -> (f64, f64) {
    let w = std::f64::consts::TAU * f;
    let (k, t, z) = (p.gain, p.time_constant, p.zeta);
    // s = jω: D(s) = s·(T²s² + 2ζTs + 1) for the third order, s·(Ts + 1) for the second.
    let (re, im) = match p.order {
        Order::Third => (-2.0 * z * t * w * w, w - t * t * w * w * w),
        Order::Second => (-t * w * w, w),
    };
    // G = K / (D + K).
    let (dr, di) = (re + k, im);
    let den = dr * dr + di * di;
    (k * dr / den, -k * di / den)
}

/// The fundamental of x over the last `periods` whole periods of a sine of f (Hz): its
/// gain and phase (rad) against x_a = A·sin(2πft).
fn fundamental(samples: &[Sample], amplitude: f64, f: f64, periods: f64) -> (f64, f64) {
    let t_end = samples.last().unwrap().t;
    let t0 = t_end - periods / f;
    let w = std::f64::consts::TAU * f;
    let (mut s, mut c) = (0.0, 0.0);
    let window: Vec<&Sample> = samples.iter().filter(|p| p.t >= t0 - 1e-12).collect();
    // The trapezoid rule over whole periods of a smooth periodic signal is spectrally
    // accurate.
    for pair in window.windows(2) {
        let dt = pair[1].t - pair[0].t;
        for (wgt, p) in [(0.5, pair[0]), (0.5, pair[1])] {
            s += wgt * dt * p.x * (w * p.t).sin();
            c += wgt * dt * p.x * (w * p.t).cos();
        }
    }
    let span = window.last().unwrap().t - window[0].t;
    let (b, a) = (2.0 * s / span, 2.0 * c / span);
    (b.hypot(a) / amplitude, a.atan2(b))
}

/// Contract: with no play the sine's steady state is the linear closed loop.
#[test]
fn without_play_a_sine_gives_the_closed_loop() {
    for (plant, f, duration) in [
        (third(), 80.0, 1.0),
        (second(), 300.0, 0.2),
        (third(), 400.0, 1.0),
    ] {
        let amplitude = 1e-4;
        let command = Command::Sine {
            amplitude,
            frequency: f,
        };
        let dt = 1.0 / (f * 200.0);
        let samples = run(plant, 0.0, 0.0, command, duration, dt);
        let (gain, phase) = fundamental(&samples, amplitude, f, 4.0);
        let (re, im) = closed_loop(&plant, f);
        let (g0, p0) = (re.hypot(im), im.atan2(re));
        assert!(
            (gain - g0).abs() < 1e-6 * g0,
            "{:?} at {f} Hz: gain {gain} against {g0}",
            plant.order
        );
        assert!(
            (phase - p0).to_degrees().abs() < 1e-4,
            "{:?} at {f} Hz: phase {} against {}°",
            plant.order,
            phase.to_degrees(),
            p0.to_degrees()
        );
        assert!(
            samples
                .iter()
                .all(|s| (s.xa - command.at(s.t)).abs() < 1e-15)
        );
    }
}

/// Contract: with no play a step settles on A, a ramp lags by R/K, and the second-order
/// step response is its closed form A·(1 − e^{−t/2T}(cos ωt + sin ωt/(2ωT))).
#[test]
fn without_play_step_and_ramp_are_their_closed_forms() {
    let amplitude = 5e-5;
    for plant in [third(), second()] {
        let s = run(plant, 0.0, 0.0, Command::Step { amplitude }, 0.5, 1e-4);
        let last = s.last().unwrap();
        assert!(
            (last.x - amplitude).abs() < 1e-9 * amplitude,
            "{:?}: {}",
            plant.order,
            last.x
        );
        let rate = 2e-3;
        let r = run(plant, 0.0, 0.0, Command::Ramp { rate }, 0.5, 1e-4);
        let last = r.last().unwrap();
        let lag = rate * last.t - last.x;
        assert!(
            (lag - rate / plant.gain).abs() < 1e-8 * rate / plant.gain,
            "{:?}: lag {lag} against {}",
            plant.order,
            rate / plant.gain
        );
    }
    // T·x'' + x' + K·x = K·A: roots −1/(2T) ± jω, ω = √(K/T − 1/(4T²)).
    let p = second();
    let (k, t) = (p.gain, p.time_constant);
    let w = (k / t - 0.25 / (t * t)).sqrt();
    let s = run(p, 0.0, 0.0, Command::Step { amplitude }, 0.02, 1e-5);
    for smp in &s {
        let decay = (-smp.t / (2.0 * t)).exp();
        let want =
            amplitude * (1.0 - decay * ((w * smp.t).cos() + (w * smp.t).sin() / (2.0 * w * t)));
        assert!(
            (smp.x - want).abs() < 1e-12 + 1e-10 * amplitude,
            "at {}: {} against {want}",
            smp.t,
            smp.x
        );
    }
}

/// An integrator written from the equations alone: fixed-step RK4 of
/// T²x''' + 2ζTx'' + x' = K(x_a − x_k) (or T·x'' + x' = K(x_a − x_k)), the play operator
/// x_k = clamp(c, x − h, x + h) at each stage with c held from the step start and updated
/// at its end, x_k(0) = x0 − h. Returns x at every step end.
fn independent(p: &Plant, h: f64, x0: f64, command: Command, duration: f64, dt: f64) -> Vec<f64> {
    let (k, t, z) = (p.gain, p.time_constant, p.zeta);
    let third = p.order == Order::Third;
    let f = |s: [f64; 3], c: f64, time: f64| {
        let xk = c.clamp(s[0] - h, s[0] + h);
        let input = k * (command.at(time) - xk);
        if third {
            [s[1], s[2], (input - s[1] - 2.0 * z * t * s[2]) / (t * t)]
        } else {
            [s[1], (input - s[1]) / t, 0.0]
        }
    };
    let add =
        |a: [f64; 3], b: [f64; 3], w: f64| [a[0] + w * b[0], a[1] + w * b[1], a[2] + w * b[2]];
    let mut s = [x0, 0.0, 0.0];
    let mut c = x0 - h;
    let n = (duration / dt).round() as usize;
    let mut out = vec![x0];
    for i in 0..n {
        let time = i as f64 * dt;
        let k1 = f(s, c, time);
        let k2 = f(add(s, k1, 0.5 * dt), c, time + 0.5 * dt);
        let k3 = f(add(s, k2, 0.5 * dt), c, time + 0.5 * dt);
        let k4 = f(add(s, k3, dt), c, time + dt);
        for j in 0..3 {
            s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        c = c.clamp(s[0] - h, s[0] + h);
        out.push(s[0]);
    }
    out
}

/// The cases with play: each command kind on both orders.
fn cases() -> Vec<(Plant, f64, f64, Command)> {
    let h = 2e-5;
    vec![
        (third(), h, 0.0, Command::Step { amplitude: 1e-4 }),
        (third(), h, 3e-5, Command::Ramp { rate: 5e-3 }),
        (
            third(),
            h,
            0.0,
            Command::Sine {
                amplitude: 6e-5,
                frequency: 150.0,
            },
        ),
        (second(), h, 0.0, Command::Step { amplitude: -8e-5 }),
        (second(), h, 0.0, Command::Ramp { rate: -4e-3 }),
        (
            second(),
            h,
            1e-5,
            Command::Sine {
                amplitude: 1e-4,
                frequency: 400.0,
            },
        ),
    ]
}

/// Contract: with play, the exact method is the independent integrator's motion to
/// 1e-4 of the motion's size.
#[test]
fn with_play_exact_agrees_with_an_independent_integrator() {
    for (plant, h, x0, command) in cases() {
        let duration = 0.03;
        let dt = plant.time_constant / 4000.0;
        let reference = independent(&plant, h, x0, command, duration, dt);
        let every = 40;
        let exact = run(plant, h, x0, command, duration, dt * every as f64);
        let scale = reference.iter().fold(h, |m, x| m.max(x.abs()));
        let mut worst = 0.0_f64;
        for (i, s) in exact.iter().enumerate() {
            let Some(r) = reference.get(i * every) else {
                break;
            };
            worst = worst.max((s.x - r).abs());
        }
        assert!(
            worst < 1e-4 * scale,
            "{:?} {command:?}: |Δx| up to {worst:e} of {scale:e}",
            plant.order
        );
    }
}

/// Contract: the library's RK4 (play operator at each stage) converges to the exact
/// motion with a command as its step shrinks: the observed order (the slope of the
/// largest error over the step, from T/50 to T/400) is at least 1.
#[test]
fn with_play_rk4_converges_to_exact() {
    for (plant, h, x0, command) in cases() {
        let duration = 0.02;
        let scenario = Scenario::new(plant, h, x0).with_command(command);
        // Both sampled at the same instants: every 10 RK4 steps.
        let error = |steps_per_t: f64| {
            let dt = plant.time_constant / steps_per_t;
            let by = |method| {
                simulate(
                    &scenario,
                    &SimOptions {
                        duration,
                        sample_interval: 10.0 * dt,
                        method,
                        ..SimOptions::default()
                    },
                )
                .unwrap()
                .samples
            };
            let exact = by(Method::Exact);
            let rk4 = by(Method::Rk4 {
                dt,
                backlash: Rk4Backlash::Clamp,
            });
            exact
                .iter()
                .zip(&rk4)
                .map(|(a, b)| {
                    assert!((a.t - b.t).abs() < 1e-9 * duration, "{} {}", a.t, b.t);
                    (a.x - b.x).abs()
                })
                .fold(0.0, f64::max)
        };
        let steps = [50.0, 100.0, 200.0, 400.0];
        let errors: Vec<f64> = steps.map(error).to_vec();
        // The order of convergence: the least-squares slope of log(error) over log(step).
        let (xs, ys): (Vec<f64>, Vec<f64>) = steps
            .iter()
            .zip(&errors)
            .map(|(n, e)| (-n.ln(), e.max(1e-300).ln()))
            .unzip();
        let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
        let slope = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        eprintln!(
            "{:?} {command:?}: errors {errors:?}, order {slope:.2}",
            plant.order
        );
        assert!(
            slope >= 1.0 || errors[3] < 1e-12,
            "{:?} {command:?}: errors {errors:?}, order {slope:.2}",
            plant.order
        );
        assert!(errors[3] < 0.25 * errors[0], "{errors:?}");
    }
}

/// Contract: no command and a step of 0 are the paper's run bit for bit; samples and
/// events carry x_a.
#[test]
fn no_command_is_the_papers_run_and_x_a_rides_along() {
    let p = third();
    let paper = run(p, 2e-5, 1e-4, Command::None, 0.02, 2e-5);
    let zero = run(p, 2e-5, 1e-4, Command::Step { amplitude: 0.0 }, 0.02, 2e-5);
    assert_eq!(paper, zero);
    assert!(paper.iter().all(|s| s.xa == 0.0));
    let command = Command::Sine {
        amplitude: 6e-5,
        frequency: 150.0,
    };
    let t = simulate(
        &Scenario::new(p, 2e-5, 0.0).with_command(command),
        &SimOptions {
            duration: 0.02,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(!t.events.is_empty());
    for e in &t.events {
        assert!((e.xa - command.at(e.t)).abs() < 1e-15, "{e:?}");
    }
    for s in &t.samples {
        assert!((s.xa - command.at(s.t)).abs() < 1e-15, "{s:?}");
    }
}

/// Contract: a ramp the loop follows runs to its end however far it goes (the guard
/// watches x − x_a, not x), while an unstable loop with a command still stops.
#[test]
fn a_followed_ramp_is_not_a_divergence() {
    let t = simulate(
        &Scenario::new(third(), 2e-5, 0.0).with_command(Command::Ramp { rate: 0.05 }),
        &SimOptions {
            duration: 1.0,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert_eq!(t.stop, StopReason::Completed, "{:?}", t.stop);
    assert!(t.samples.last().unwrap().x > 0.04);
    // v = 2 %: 2ζ − K·T < 0, the loop without play is unstable; a step makes it grow.
    let unstable = Plant::third(997.55, 5.467e-4, 0.483_438 / 2.0).unwrap();
    let u = simulate(
        &Scenario::new(unstable, 0.0, 0.0).with_command(Command::Step { amplitude: 1e-4 }),
        &SimOptions {
            duration: 2.0,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(
        matches!(u.stop, StopReason::Diverged { .. }),
        "{:?}",
        u.stop
    );
}

/// Contract: the frequency response by simulation to a periodic steady state is, without
/// play, the closed loop (gain to 1e-6, phase to 1e-4°), at every frequency tried.
#[test]
fn the_simulated_frequency_response_without_play_is_the_closed_loop() {
    use hydroservo_sim::analysis::forced::{SineSteady, frequency_response};
    for plant in [third(), second()] {
        for f in [20.0, 150.0, 700.0] {
            let point = frequency_response(&Scenario::new(plant, 0.0, 0.0), 1e-4, f, Method::Exact)
                .unwrap();
            let SineSteady::Periodic(fund) = point.steady else {
                panic!("{:?} at {f} Hz: {point:?}", plant.order);
            };
            let (re, im) = closed_loop(&plant, f);
            let (g0, p0) = (re.hypot(im), im.atan2(re));
            assert!(
                (fund.gain - g0).abs() < 1e-6 * g0,
                "{:?} {f} Hz: {} against {g0}",
                plant.order,
                fund.gain
            );
            // The same angle: the difference taken round the circle.
            let d = (fund.phase - p0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                d.to_degrees().abs() < 1e-4,
                "{:?} {f} Hz: {}° against {}°",
                plant.order,
                fund.phase.to_degrees(),
                p0.to_degrees()
            );
            assert!(point.periods < 600, "{point:?}");
        }
    }
}

/// Contract: a step settles inside A ± h where the release would die out (x_k creeping
/// towards A by ever slower crossings of the gap), and hunts on the limit cycle about A
/// where the second-order loop has one (K·T > 3.0448).
#[test]
fn a_step_settles_in_its_dead_band_or_hunts() {
    use hydroservo_sim::analysis::forced::{Hunting, hunting, step_report};
    let h = 2e-5;
    let amplitude = 3e-4;
    let scenario = Scenario::new(second(), h, 0.0).with_command(Command::Step { amplitude });
    let run = simulate(
        &scenario,
        &SimOptions {
            duration: 0.1,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let r = step_report(
        &scenario,
        hunting(&scenario).unwrap(),
        &run.samples,
        run.stop == StopReason::Completed,
    )
    .unwrap();
    assert_eq!(r.hunting, Hunting::Settles);
    let last = run.samples.last().unwrap();
    assert!((last.x - amplitude).abs() <= h * (1.0 + 1e-9), "{}", last.x);
    // At rest x_k would be A; the loop gets there by crossings of the gap, each slower
    // (x creeps at K·(A − x_k)) and each leaving a smaller error.
    let errors: Vec<f64> = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Closure { .. }))
        .map(|e| (amplitude - e.xk).abs())
        .chain([(amplitude - last.xk).abs()])
        .collect();
    assert!(errors.len() >= 3, "{errors:?}");
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!((r.residual_error - (amplitude - last.xk)).abs() < 1e-18);
    assert!((r.creep - second().gain * r.residual_error.abs()).abs() < 1e-15);
    let t = r.settling_time.unwrap();
    assert!(
        run.samples
            .iter()
            .filter(|s| s.t >= t)
            .all(|s| (s.x - amplitude).abs() <= h * (1.0 + 1e-9))
    );
    assert!(r.overshoot >= 0.0);
    // K·T = 10: the release has a limit cycle, so the step hunts on it about A.
    let hunter = Plant::second(1e4, 1e-3).unwrap();
    let s2 = Scenario::new(hunter, h, 0.0).with_command(Command::Step { amplitude });
    let run2 = simulate(
        &s2,
        &SimOptions {
            duration: 0.2,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let r2 = step_report(&s2, hunting(&s2).unwrap(), &run2.samples, true).unwrap();
    let lc = hydroservo_sim::analysis::limit_cycle(&hunter, h, Method::Exact)
        .unwrap()
        .cycle
        .unwrap();
    assert_eq!(
        r2.hunting,
        Hunting::Cycles {
            amplitude: lc.amplitude
        }
    );
    assert_eq!(r2.settling_time, None);
    // The run's own swing about A at its end is the cycle's.
    let tail = &run2.samples[run2.samples.len() * 3 / 4..];
    let swing = tail
        .iter()
        .map(|s| (s.x - amplitude).abs())
        .fold(0.0, f64::max);
    assert!(
        (swing - lc.amplitude).abs() < 0.02 * lc.amplitude,
        "{swing} {}",
        lc.amplitude
    );
}

/// Contract: a followed ramp lags by R/K − h·sign R; a loop that hunts sticks and slips
/// on a slow ramp (x reverses while following it).
#[test]
fn a_ramp_lags_by_its_velocity_error_less_the_play() {
    use hydroservo_sim::analysis::forced::ramp_report;
    let h = 2e-5;
    for (plant, rate) in [(second(), 4e-3), (third(), -2e-3)] {
        let scenario = Scenario::new(plant, h, 0.0).with_command(Command::Ramp { rate });
        let run = simulate(
            &scenario,
            &SimOptions {
                duration: 0.3,
                ..SimOptions::default()
            },
        )
        .unwrap();
        let r = ramp_report(&scenario, &run.samples, &run.events).unwrap();
        assert!(
            (r.error - r.expected_error).abs() < 1e-6 * r.expected_error.abs(),
            "{:?}: {} against {}",
            plant.order,
            r.error,
            r.expected_error
        );
        assert!((r.expected_error - (rate / plant.gain - h * rate.signum())).abs() < 1e-18);
        assert_eq!(r.reversals, 0, "{:?}", plant.order);
    }
    let hunting = Plant::second(1e4, 1e-3).unwrap();
    let scenario = Scenario::new(hunting, h, 0.0).with_command(Command::Ramp { rate: 1e-4 });
    let run = simulate(
        &scenario,
        &SimOptions {
            duration: 0.2,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let r = ramp_report(&scenario, &run.samples, &run.events).unwrap();
    assert!(r.reversals > 4, "{r:?}");
}

/// Contract: a sine's run too short to tell is "not settled", an unstable loop's is
/// "unstable".
#[test]
fn a_sine_says_when_it_has_no_steady_state() {
    use hydroservo_sim::analysis::forced::{SineSteady, sine_steady};
    let command = Command::Sine {
        amplitude: 1e-4,
        frequency: 100.0,
    };
    let short = simulate(
        &Scenario::new(third(), 2e-5, 0.0).with_command(command),
        &SimOptions {
            duration: 0.02,
            sample_interval: 1e-4,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(matches!(
        sine_steady(&short.samples, 1e-4, false, 1e-4, 100.0, 1e-6),
        SineSteady::NotSettled { .. }
    ));
    let unstable = Plant::third(997.55, 5.467e-4, 0.483_438 / 2.0).unwrap();
    let run = simulate(
        &Scenario::new(unstable, 0.0, 0.0).with_command(command),
        &SimOptions {
            duration: 2.0,
            sample_interval: 1e-4,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let diverged = matches!(run.stop, StopReason::Diverged { .. });
    assert!(diverged, "{:?}", run.stop);
    assert_eq!(
        sine_steady(&run.samples, 1e-4, diverged, 1e-4, 100.0, 1e-6),
        SineSteady::Unstable
    );
}

/// Contract: well above the play (A = 20·h) the describing function's one solution is the
/// simulated fundamental to 3 % in gain and 3° in phase across the band, for both orders.
/// It departs as A comes down to the play (A = 2·h: the motion spends much of each period
/// crossing the gap, x_k is far from a sine and its harmonics, which the describing
/// function drops, feed back; the response may even repeat only every third period or
/// not at all), and the test shows the departure grows.
#[test]
fn the_describing_function_predicts_the_fundamental_well_above_the_play() {
    use hydroservo_sim::analysis::forced::{SineSteady, frequency_response};
    use hydroservo_sim::describing::forced;
    let h = 2e-5;
    for plant in [third(), second()] {
        let mut worst = [0.0f64; 2];
        for (i, ratio) in [20.0, 2.0].into_iter().enumerate() {
            let a = ratio * h;
            // 700 Hz: above the resonance, where the phase is past −180° and both are
            // wrapped the same way.
            for f in [10.0, 50.0, 100.0, 200.0, 300.0, 700.0] {
                let df = forced(&plant, h, a, f).unwrap();
                assert_eq!(
                    df.len(),
                    1,
                    "{:?} A/h = {ratio} at {f} Hz: {df:?}",
                    plant.order
                );
                let point =
                    frequency_response(&Scenario::new(plant, h, 0.0), a, f, Method::Exact).unwrap();
                let sim = match point.steady {
                    SineSteady::Periodic(sim) => sim,
                    // Near the play the response need not be periodic (the element's own
                    // ringing in the gap moves the reversals from period to period).
                    SineSteady::NotSettled { change } if i == 1 && change > 1e-3 => continue,
                    // Or periodic over three of the command's periods, which the
                    // describing function cannot represent at all.
                    SineSteady::Subharmonic { fundamental, .. } if i == 1 => fundamental,
                    _ => panic!("{:?} A/h = {ratio} at {f} Hz: {point:?}", plant.order),
                };
                let gain = (df[0].gain - sim.gain).abs() / sim.gain;
                let phase = (df[0].phase - sim.phase).to_degrees().abs();
                if i == 0 {
                    assert!(
                        gain < 0.03 && phase < 3.0,
                        "{:?} at {f} Hz: DF {:?}, simulated {sim:?}",
                        plant.order,
                        df[0]
                    );
                }
                worst[i] = worst[i].max(gain);
            }
        }
        assert!(worst[1] > 2.0 * worst[0], "{:?}: {worst:?}", plant.order);
    }
}

/// Contract: where the describing function has three solutions (a command about as large
/// as the play, near the resonance) the loop has two periodic responses and which one it
/// takes depends on where it starts: the jump. Each is within 5 % of a stable branch of
/// the prediction, and they differ by more than a factor of 2.
#[test]
fn inside_the_jump_band_the_loop_has_two_responses() {
    use hydroservo_sim::InitialBacklash;
    use hydroservo_sim::analysis::forced::{SineSteady, frequency_response};
    use hydroservo_sim::describing::{forced, jump_frequencies};
    let h = 2e-5;
    let plant = third();
    let jumps = jump_frequencies(&plant, h, h, 100.0, 1000.0, 200).unwrap();
    assert_eq!(jumps.len(), 2, "{jumps:?}");
    let f = (jumps[0] * jumps[1]).sqrt();
    let df = forced(&plant, h, h, f).unwrap();
    assert_eq!(df.len(), 3, "{df:?}");
    assert_eq!(
        df.iter().map(|s| s.stable).collect::<Vec<_>>(),
        [true, false, true]
    );
    let mut seen = Vec::new();
    for (x0, start) in [
        (0.0, InitialBacklash::FromBelow),
        (1e-4, InitialBacklash::FromAbove),
    ] {
        let mut scenario = Scenario::new(plant, h, x0);
        scenario.initial_backlash = start;
        let point = frequency_response(&scenario, h, f, Method::Exact).unwrap();
        let fund = match point.steady {
            SineSteady::Periodic(fund)
            | SineSteady::Subharmonic {
                fundamental: fund, ..
            } => fund,
            other => panic!("from {x0}: {other:?}"),
        };
        let branch = df
            .iter()
            .filter(|s| s.stable)
            .min_by(|a, b| {
                (a.gain - fund.gain)
                    .abs()
                    .total_cmp(&(b.gain - fund.gain).abs())
            })
            .unwrap();
        assert!(
            (branch.gain - fund.gain).abs() < 0.05 * branch.gain,
            "from {x0}: {fund:?} against {df:?}"
        );
        seen.push(fund.gain);
    }
    let (lo, hi) = (seen[0].min(seen[1]), seen[0].max(seen[1]));
    assert!(hi > 2.0 * lo, "{seen:?}");
}

/// x ≈ c0 + c1·t + b·sin ωt + a·cos ωt by least squares over `samples`: the fundamental's
/// gain over `amplitude` and its phase (rad), with the mean's drift fitted beside it.
fn fitted_fundamental(samples: &[Sample], amplitude: f64, f: f64) -> (f64, f64) {
    let w = std::f64::consts::TAU * f;
    let t0 = samples[0].t;
    let m = nalgebra::DMatrix::from_fn(samples.len(), 4, |i, j| {
        let t = samples[i].t;
        match j {
            0 => 1.0,
            1 => t - t0,
            2 => (w * t).sin(),
            _ => (w * t).cos(),
        }
    });
    let x = nalgebra::DVector::from_iterator(samples.len(), samples.iter().map(|s| s.x));
    let c = m.svd(true, true).solve(&x, 1e-15).unwrap();
    (c[2].hypot(c[3]) / amplitude, c[3].atan2(c[2]))
}

/// Contract: a response smaller than the play never settles in its mean (x_k stands still
/// while x drifts at K·(mean x_a − x_k), nudging x_k ever more slowly), here by a few to
/// 80 % of the motion a period when the harmonics have settled; the frequency response
/// takes that creep out of the fundamental. Its gain and phase equal a least-squares fit
/// of a drifting mean and a sine over the last ten periods of a run ten times longer, to
/// 1e-4 and 0.02°, where a plain Fourier coefficient of the same run is off by more than
/// 5 % or 1°.
#[test]
fn the_mean_creeping_in_the_play_is_not_the_fundamental() {
    use hydroservo_sim::analysis::forced::{SineSteady, frequency_response};
    let plant = third();
    let h = 2e-5;
    for (ratio, f) in [(1.0, 800.0), (2.0, 1000.0)] {
        let a = ratio * h;
        let point = frequency_response(&Scenario::new(plant, h, 0.0), a, f, Method::Exact).unwrap();
        let SineSteady::Periodic(fund) = point.steady else {
            panic!("A/h = {ratio} at {f} Hz: {point:?}");
        };
        let periods = 10.0 * point.periods as f64;
        let dt = 1.0 / (64.0 * f);
        let command = Command::Sine {
            amplitude: a,
            frequency: f,
        };
        let s = run(plant, h, 0.0, command, periods / f, dt);
        let tail = &s[s.len() - 641..];
        let (gain, phase) = fitted_fundamental(tail, a, f);
        let d = (fund.phase - phase + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(
            (fund.gain - gain).abs() < 1e-4 * gain && d.to_degrees().abs() < 0.02,
            "A/h = {ratio} at {f} Hz: {fund:?} against {gain} and {}°",
            phase.to_degrees()
        );
        // The same frequency response without the creep taken out: the plain coefficient
        // over the last period of the run it stopped at.
        let short = run(plant, h, 0.0, command, point.periods as f64 / f, dt);
        let (plain, plain_phase) = fundamental(&short, a, f, 1.0);
        let d = (plain_phase - phase + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(
            (plain - gain).abs() > 0.05 * gain || d.to_degrees().abs() > 1.0,
            "A/h = {ratio} at {f} Hz: the plain coefficient {plain}, {}° is already right",
            plain_phase.to_degrees()
        );
    }
}
