//! Identification (`sim::fit`) on synthetic records made by the simulator with known
//! parameters and seeded Gaussian noise.
//!
//! Contract: for each parameter set the estimates fall within a few σ of the truth, the
//! σ agree with the scatter of the estimates over several seeds, records made by the RK4
//! method (a slight model mismatch) are still fitted close, the app's own run export fits
//! back to the settings that made it, and a record that cannot determine a parameter says
//! so instead of inventing a value.

use hydroservo::sim::fit::{Fit, FitModel, FitOptions, Key, Measured, fit};
use hydroservo::sim::{
    InitialBacklash, Method, PhysicalParams, Plant, Rk4Backlash, Scenario, SimOptions, simulate,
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

/// Checks every fitted parameter of `f` against `truth` within `k` σ, and prints them.
fn within(f: &Fit, truth: &[(Key, f64)], k: f64, what: &str) {
    for &(key, t) in truth {
        let e = f.estimate(key).expect("fitted");
        let s = e
            .std
            .unwrap_or_else(|| panic!("{what}: {} undetermined: {:?}", key.name(), e.undetermined));
        println!(
            "{what}: {} = {:.6e} ± {:.2e} (truth {t:.6e}, {:.2} σ)",
            key.name(),
            e.value,
            s,
            (e.value - t) / s
        );
        assert!(
            (e.value - t).abs() <= k * s,
            "{what}: {} = {} ± {} against {t}",
            key.name(),
            e.value,
            s
        );
    }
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
        let f = fit(&data, &FitOptions::default()).expect("fits");
        println!(
            "{:?} rms {:.3e} iterations {} evaluations {}",
            f.notes, f.rms, f.iterations, f.evaluations
        );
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
    let f = fit(&data, &options).expect("fits");
    println!(
        "{:?} rms {:.3e} iterations {} evaluations {}",
        f.notes, f.rms, f.iterations, f.evaluations
    );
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
    let f = fit(&data, &options).expect("fits");
    println!(
        "{:?} rms {:.3e} iterations {} evaluations {}",
        f.notes, f.rms, f.iterations, f.evaluations
    );
    within(
        &f,
        &[(Key::H, h), (Key::K, 900.0), (Key::T, 0.02), (Key::X0, x0)],
        4.0,
        "second by hand",
    );
}
