//! Speed of the simulation core: `cargo bench --bench core`.
//!
//! - RK4 and exact steps per second on the third-order model (v = 2 %);
//! - one `critical` computation at v = 2 % to 1e-9 relative, one second-order
//!   limit-cycle computation, twenty periods of an exact run (with the RK4 steps, the
//!   cases of `hydroservo_sim::speed`, which the page and the CLI time too);
//! - the analysis views: the whole Paper tab, the K·T fit, a 50-value stability map;
//! - identification: a fit to 1,500 samples for each parameter set.

#![allow(clippy::unwrap_used)] // Benchmark inputs are fixed and valid.
#![allow(missing_docs)] // criterion_group! generates undocumented functions.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydroservo_sim::{
    InitialBacklash, Method, Plant, Rk4Backlash, Scenario, SimOptions, analysis, simulate, speed,
};

fn plant() -> Plant {
    Plant::third(997.55, 5.467e-4, 0.5 * 0.485438).unwrap()
}

fn steps(c: &mut Criterion) {
    let p = plant();
    // A run below critical that keeps oscillating for a while, then settles.
    let scenario = Scenario::new(p, 20e-6, 100e-6);
    let n_steps: u64 = 200_000;
    let dt = p.time_constant / 20.0;
    let mut g = c.benchmark_group("integrate");
    g.throughput(Throughput::Elements(n_steps));
    let rk4 = speed_case("rk4 steps (T/20)");
    assert_eq!(rk4.work, Some(n_steps as u32));
    g.bench_function(rk4.name, |b| b.iter(|| rk4.run().unwrap()));
    // A run that keeps oscillating: the linear loop (h = 0) just inside the Hurwitz
    // boundary, reversing every ~70 steps, so events are as frequent as in a live run.
    let sustained = Scenario::new(
        hydroservo_sim::PhysicalParams::default()
            .third_order(0.0152)
            .unwrap(),
        0.0,
        100e-6,
    );
    g.bench_function("rk4 steps (T/20), sustained oscillation", |b| {
        let opts = SimOptions {
            duration: dt * n_steps as f64,
            sample_interval: dt * 1000.0,
            method: Method::Rk4 {
                dt,
                backlash: Rk4Backlash::Clamp,
            },
            ..SimOptions::default()
        };
        b.iter(|| simulate(black_box(&sustained), &opts).unwrap());
    });
    // The exact method's step is 0.25/|λ|max ≈ T/4 here: count simulated time in the same
    // units (T/20) so the two figures compare work per simulated time.
    g.bench_function("exact, per T/20 of simulated time", |b| {
        let opts = SimOptions {
            duration: dt * n_steps as f64,
            sample_interval: dt * 1000.0,
            method: Method::Exact,
            ..SimOptions::default()
        };
        b.iter(|| simulate(black_box(&scenario), &opts).unwrap());
    });
    g.finish();
}

/// One of the core's speed cases (`hydroservo_sim::speed`), which the page and the CLI
/// time too: the same workload here and there.
fn speed_case(name: &str) -> speed::Case {
    speed::cases()
        .unwrap()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap()
}

fn analyses(c: &mut Criterion) {
    for name in [
        "critical v=2% tol 1e-9",
        "limit cycle K·T=20.14",
        "exact run, 20 periods",
    ] {
        let case = speed_case(name);
        c.bench_function(case.name, |b| b.iter(|| case.run().unwrap()));
    }
    let p3 = Plant::second(1492.0 / 1e-3, 1e-3).unwrap();
    c.bench_function("limit cycle K·T=1492", |b| {
        b.iter(|| analysis::limit_cycle(black_box(&p3), 10e-6, Method::Exact).unwrap());
    });
}

/// The analysis views' work: the whole Paper tab (every table and figure; the K·T fit of
/// the second-order element to Fig. 8 is cached after its first use, which is the presets'
/// first frame, so it is measured on its own, as is the fit of Table 4's clock), and the stability map's 50 v values (one
/// `critical` each).
fn studies(c: &mut Criterion) {
    use hydroservo_core::session::studies;
    use hydroservo_sim::{PhysicalParams, paper};
    let mut g = c.benchmark_group("analysis views");
    g.bench_function("Paper tab, all parts", |b| {
        b.iter(|| {
            let mut job = studies::paper_tab(PhysicalParams::default(), paper::PaperValues::Runs);
            job.run_to_end();
            assert!(job.results().iter().all(Result::is_ok));
        });
    });
    g.bench_function("K·T fit to Fig. 8 (once: the presets' first frame)", |b| {
        b.iter(|| paper::kt_for_ratio(black_box(paper::FIG8_RATIO)).unwrap());
    });
    // Table 4's clock: the fit of K, 2ζ, T2 to the rows (too slow for a frame: the app keeps
    // the element it finds, which the tests fit again) and one emulation of the paper's
    // program, which the Paper tab and the lesson's step run.
    g.bench_function("Table 4 clock fit (tests only)", |b| {
        b.iter(|| paper::table4::fit_clock(&black_box(paper::PaperValues::Runs).plant()).unwrap());
    });
    g.bench_function("Table 4 clock emulation", |b| {
        let (h, x0) = paper::table4::TABLE4_RUN;
        let plant = paper::PaperValues::Runs.plant();
        b.iter(|| paper::table4::emulate(&plant, h, x0, paper::table4::TABLE4_DURATION).unwrap());
    });
    // The run in words (a screen reader's descriptions of the plots), made again whenever
    // the run grows: the 2 s run of the instant-drag figures, 82,000 samples.
    g.bench_function("the run in words, 82 000 samples", |b| {
        use hydroservo_core::session::{Run, Settings, describe};
        let mut run = Run::new(Settings {
            duration: 2.0,
            ..Settings::default()
        });
        run.run_to_end();
        b.iter(|| describe::describe(black_box(&run)));
    });
    g.bench_function("stability map, 50 v", |b| {
        let phys = PhysicalParams::default();
        let lo = phys.hurwitz_boundary().unwrap().unwrap() * 1.02;
        b.iter(|| {
            let mut job = studies::v_sweep(
                phys,
                studies::spaced(lo, 0.05, 50, true),
                InitialBacklash::FromBelow,
            );
            job.run_to_end();
            assert!(job.results().iter().all(|(_, r)| r.is_ok()));
        });
    });
    g.finish();
}

/// Following a command: one sine run of 40 periods (exact method, 64 samples a period),
/// a Bode diagram of 30 frequencies at one amplitude (each simulated to its periodic
/// steady state, with the describing function beside it), and the describing function's
/// harmonic balance at one frequency.
fn commands(c: &mut Criterion) {
    use hydroservo_sim::analysis::forced;
    use hydroservo_sim::{Command, describing};
    // The stable third-order loop at v = 1 %.
    let plant = Plant::third(992.568, 4.7206e-4, 0.274_628).unwrap();
    let h = 20e-6;
    let mut g = c.benchmark_group("commands");
    g.bench_function("sine run, 40 periods at 100 Hz", |b| {
        let scenario = Scenario::new(plant, h, 0.0).with_command(Command::Sine {
            amplitude: 4e-5,
            frequency: 100.0,
        });
        let opts = SimOptions {
            duration: 0.4,
            sample_interval: 0.01 / 64.0,
            ..SimOptions::default()
        };
        b.iter(|| simulate(black_box(&scenario), &opts).unwrap());
    });
    for ratio in [5.0, 20.0] {
        g.bench_function(
            format!("Bode, 30 frequencies 8–1350 Hz, A = {ratio}·h"),
            |b| {
                let scenario = Scenario::new(plant, h, 0.0);
                let fs = forced::log_frequencies(8.0, 1350.0, 30).unwrap();
                b.iter(|| {
                    for &f in &fs {
                        forced::bode_row(&scenario, ratio * h, f, Method::Exact).unwrap();
                    }
                });
            },
        );
    }
    g.bench_function("describing function, forced, one frequency", |b| {
        b.iter(|| describing::forced(black_box(&plant), h, h, 305.0).unwrap());
    });
    g.finish();
}

/// Identification: a fit to 1,500 noisy samples (30 ms, σ = 0.3 µm) for each parameter
/// set, from the record alone (screening, polishing, deviations).
fn identification(c: &mut Criterion) {
    use hydroservo_core::fit::{
        FitModel, FitOptions, JointOptions, Measured, Record, RunKind, design, fit, fit_records,
    };
    use hydroservo_sim::InitialBacklash;
    use hydroservo_sim::PhysicalParams;
    let record = |scenario: &Scenario, duration: f64| {
        let n = 1500;
        let opts = SimOptions {
            duration,
            sample_interval: duration / f64::from(n - 1),
            ..SimOptions::default()
        };
        let run = simulate(scenario, &opts).unwrap();
        // A fixed pseudo-random noise (a sine of a large argument is spread enough).
        let x = run
            .samples
            .iter()
            .enumerate()
            .map(|(i, s)| s.x + 0.3e-6 * (1e4 * (i as f64 + 0.5)).sin())
            .collect();
        Measured::new(run.samples.iter().map(|s| s.t).collect(), x).unwrap()
    };
    let third = Scenario::new(
        PhysicalParams::default().third_order(0.012).unwrap(),
        20e-6,
        100e-6,
    );
    let hand = Scenario::new(Plant::third(1100.0, 4.5e-4, 0.28).unwrap(), 12e-6, 80e-6);
    let second = Scenario::new(Plant::second(900.0, 0.02).unwrap(), 5e-6, 60e-6);
    let mut g = c.benchmark_group("fit, 1 500 samples");
    for (name, scenario, duration, model) in [
        (
            "third order by v",
            third,
            0.03,
            FitModel::ThirdByAir(PhysicalParams::default()),
        ),
        ("third order by hand", hand, 0.03, FitModel::ThirdByHand),
        ("second order by hand", second, 0.3, FitModel::SecondByHand),
    ] {
        let data = record(&scenario, duration);
        let options = FitOptions {
            model,
            ..FitOptions::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| fit(black_box(&data), &options).unwrap());
        });
    }
    // Three releases of one servo (x0 = 100, −70 and 40 µm) fitted together, without and
    // with the profiles of h and v.
    let plant = PhysicalParams::default().third_order(0.012).unwrap();
    let records: Vec<Record> = [100e-6, -70e-6, 40e-6]
        .iter()
        .enumerate()
        .map(|(i, &x0)| {
            Record::new(
                format!("r{i}"),
                record(&Scenario::new(plant, 20e-6, x0), 0.03),
            )
        })
        .collect();
    g.bench_function("joint fit of 3 records (third order by v)", |b| {
        b.iter(|| fit_records(black_box(&records), &JointOptions::default()).unwrap());
    });
    let profiled = JointOptions {
        profile: true,
        ..JointOptions::default()
    };
    g.bench_function("joint fit of 3 records with the profiles of h and v", |b| {
        b.iter(|| fit_records(black_box(&records), &profiled).unwrap());
    });
    g.bench_function("one record with the profiles of h and v", |b| {
        b.iter(|| fit_records(black_box(&records[..1]), &profiled).unwrap());
    });
    lab_parts(&mut g, &records, profiled);
    // The design curve over 20 releases from x0 = 20 to 200 µm after the first record.
    let one = fit_records(&records[..1], &JointOptions::default()).unwrap();
    let values: Vec<f64> = (0..20).map(|i| 20e-6 + 9e-6 * f64::from(i)).collect();
    let candidates: Vec<_> = values
        .iter()
        .copied()
        .zip(RunKind::Release.candidates(&values, 0.0))
        .collect();
    let model = FitModel::ThirdByAir(PhysicalParams::default());
    g.bench_function("design curve over 20 candidate releases", |b| {
        b.iter(|| {
            design(
                black_box(&one),
                model,
                InitialBacklash::FromBelow,
                &candidates,
            )
            .unwrap()
        });
    });
    g.finish();
}

/// The app's lab, a part a frame (`JointJob`) after the first record's own fit: its whole
/// search (part by part), its third part (a covariance, the longest kind) and one
/// profile.
fn lab_parts(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    records: &[hydroservo_core::fit::Record],
    profiled: hydroservo_core::fit::JointOptions,
) {
    use hydroservo_core::fit::{FitOptions, JointJob, fit};
    let single = fit(&records[0].data, &FitOptions::default()).unwrap();
    let job = || {
        JointJob::new(
            records.to_vec(),
            profiled,
            vec![Some(single.clone()), None, None],
        )
    };
    let searched = |parts: Option<usize>| {
        let mut j = job();
        match parts {
            Some(n) => (0..n).for_each(|_| {
                j.step();
            }),
            None => {
                while j.fraction() < 0.5 {
                    j.step();
                }
            }
        }
        j
    };
    g.bench_function("lab of 3 records: the search, from the first's fit", |b| {
        b.iter(|| black_box(searched(None)));
    });
    // Parts: the setup, the starts, the polish from the first fit, then its covariance.
    for (name, before) in [("the covariance", Some(3)), ("one profile", None)] {
        g.bench_function(format!("lab of 3 records: {name}"), |b| {
            b.iter_batched(
                || searched(before),
                |mut j| j.step(),
                criterion::BatchSize::LargeInput,
            );
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = steps, analyses, studies, commands, identification
}
criterion_main!(benches);
