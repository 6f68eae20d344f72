//! Contract: no input makes the app or the CLI panic, hang or show a NaN.
//!
//! - Fuzzing (proptest, many cases): any link text, and any command line built from the
//!   CLI's own words with good, extreme and malformed values, gives a scenario or output,
//!   or a clear error: never a panic, and no NaN or infinity in what is printed.
//! - Extreme but valid parameters (h → 0, v → 0.999, x0 = 0, huge K·T, the longest
//!   run at the smallest RK4 step), each a test: the app's frames do bounded work, the
//!   readouts and the run are finite, and what cannot be computed says why.
//! - The app leaves an error state (a diverged run, a bad link) without a reload.

// Native only: it drives the app through kittest.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use hydroservo::App;
use hydroservo::session::INSTANT_CALLS_PER_FRAME;
use hydroservo::session::run::MAX_RK4_STEPS_PER_CALL;
use hydroservo::session::{Link, Settings};
use hydroservo::session::{Prefs, ViewMode};
use hydroservo_cli::{CliError, run_args};
use proptest::prelude::*;

/// Cases of each fuzz target (the closing note of issue 6 reports them).
const LINK_CASES: u32 = 20_000;
const APP_LINK_CASES: u32 = 2_000;
const CLI_CASES: u32 = 3_000;

/// "NaN" or "inf" as a word: a number that should not be printed.
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .any(|w| matches!(w, "NaN" | "nan" | "inf" | "Infinity"))
}

/// `cases` cases from a fixed seed, so that CI explores the same cases every run and a
/// failure can be replayed (`HYDROSERVO_FUZZ_SEED=<u64>` explores others); shrinking is
/// bounded, since a failing sweep takes a while to rerun.
fn config(cases: u32) -> ProptestConfig {
    let seed = std::env::var("HYDROSERVO_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x6879_6472_6f73_6572);
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    }
}

/// A value for a link key or a CLI flag: mostly plausible, often extreme or malformed.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::sample::select(vec![
            "0", "1", "2", "3", "-1", "0.02", "2e-5", "1e-4", "1.4e-4", "0.999", "1e-9",
            "1e-3", "5", "10", "0.5", "1e7", "3e-5", "1e-8",
        ])
        .prop_map(str::to_owned),
        2 => prop::sample::select(vec![
            "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "1e400",
            "", " ", "abc", "1e", "0x10", "--", "1,5", "١", "∞", "1.0.0", "+", "-0", "9".repeat(400).leak(),
        ])
        .prop_map(str::to_owned),
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
        1 => "[ -~]{0,12}",
    ]
}

proptest! {
    #![proptest_config(config(LINK_CASES))]

    /// Contract: any text is a link's scenario (valid, every number finite) or an error
    /// with a message.
    #[test]
    fn any_text_is_a_scenario_or_an_error(text in prop_oneof![
        ".{0,300}",
        prop::collection::vec(
            (prop::sample::select(vec![
                "order", "h", "v", "x0", "start", "manual", "k", "t", "zeta", "method", "dt",
                "rk4", "duration", "tab", "view", "x", "", "h ", "%68",
            ]), value()),
            0..8,
        )
        .prop_map(|pairs| pairs
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join("&")),
    ]) {
        match Settings::from_query(&text, &Settings::default()) {
            Ok(s) => {
                prop_assert!(s.validated().is_ok());
                for x in [s.h, s.v, s.x0, s.duration, s.dt, s.gain, s.time_constant, s.zeta] {
                    prop_assert!(x.is_finite(), "{text:?} gave {x}");
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

proptest! {
    #![proptest_config(config(APP_LINK_CASES))]

    /// Contract: the app opens any link: its settings then are valid; a link it could
    /// read in full opens exactly its scenario without a notice, and one it could not
    /// leaves a notice (issue 17: the keys it could read are kept, the others named).
    #[test]
    fn the_app_opens_any_link(pairs in prop::collection::vec(
        (prop::sample::select(vec![
            "order", "h", "v", "x0", "start", "method", "dt", "duration", "tab", "view", "zz",
        ]), value()),
        0..6,
    )) {
        let link = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join("&");
        let mut app = App::with_settings(Settings::default());
        app.session_mut().open_link(&link);
        prop_assert!(app.session().bench().settings().validated().is_ok());
        let base = Link { settings: Settings::default(), ..Link::default() };
        match Link::parse(&link, &base) {
            Ok(read) => {
                prop_assert!(app.session().view().notice().is_none(), "{}", link);
                prop_assert_eq!(*app.session().bench().settings(), read.settings, "{}", link);
            }
            Err(e) => {
                let notice = app.session().view().notice().unwrap_or_default().to_owned();
                prop_assert!(notice.contains(&e.to_string()), "{}: {} not in {}", link, e, notice);
            }
        }
        app.session_mut().advance_run(1.0 / 60.0);
        prop_assert!(app.session().bench().run().samples().iter().all(|s| s.x.is_finite() && s.v.is_finite()));
    }
}

/// Every subcommand of the CLI, and one it does not have.
const SUBCOMMANDS: [&str; 10] = [
    "params",
    "table1",
    "hurwitz",
    "simulate",
    "limit-cycle",
    "critical",
    "reproduce",
    "sweep",
    "map",
    "nonsense",
];
/// Every flag of the CLI: those of each subcommand and the physical data.
fn all_flags() -> Vec<&'static str> {
    let mut all: Vec<&'static str> = SUBCOMMANDS
        .iter()
        .flat_map(|sub| own_flags(sub))
        .chain(PHYS)
        .collect();
    all.sort_unstable();
    all.dedup();
    all
}

/// A value for a CLI flag. Counts and durations stay small enough that a valid command
/// runs in milliseconds; everything else is as in [`value`].
fn cli_value(flag: &str) -> BoxedStrategy<String> {
    let pick = |v: &[&'static str]| prop::sample::select(v.to_vec()).prop_map(str::to_owned);
    match flag {
        "--n" => pick(&["0", "1", "2", "3", "-1", "abc", "1e9", "10001", "nan"]).boxed(),
        "--t-end" => pick(&["1e-3", "0.002", "0", "-1", "nan", "inf", "1e308", "abc"]).boxed(),
        "--dt" | "--sample" => {
            pick(&["1e-5", "3e-5", "0", "-1", "nan", "1e308", "1e-308", "abc"]).boxed()
        }
        "--v" => pick(&[
            "0.02", "0.01", "0.05", "0.015", "0", "0.999", "1", "-1", "nan", "abc",
        ])
        .boxed(),
        "--x0" => pick(&["1e-4", "1.4e-4", "5e-4", "0", "-1e-4", "1e308", "nan", "x"]).boxed(),
        "--order" => pick(&["2", "3", "3", "4", "x"]).boxed(),
        "--tol" => pick(&["1e-6", "1e-3", "0", "-1", "nan", "2", "abc"]).boxed(),
        "--method" => pick(&["exact", "rk4", "euler", ""]).boxed(),
        "--rk4-backlash" => pick(&["clamp", "hold", "x"]).boxed(),
        "--format" => pick(&["csv", "json", "xml"]).boxed(),
        "--initial" => pick(&["below", "above", "centre"]).boxed(),
        "--over" => pick(&["kt", "v", "h"]).boxed(),
        "--values" => pick(&["runs", "table1", "x"]).boxed(),
        "--h" => pick(&[
            "2e-5",
            "1e-9",
            "0",
            "-2e-5",
            "nan",
            "1e308",
            "2e-5,4e-5",
            "a,b",
        ])
        .boxed(),
        _ => value().boxed(),
    }
}

/// The physical-data flags every subcommand with physical data takes.
const PHYS: [&str; 9] = [
    "--p0",
    "--area",
    "--mass",
    "--volume",
    "--beta0",
    "--friction",
    "--pa",
    "--overlap",
    "--speed-gain",
];

/// The flags of one subcommand (besides the physical data), so that many generated
/// command lines are accepted and run.
fn own_flags(sub: &str) -> Vec<&'static str> {
    match sub {
        "params" => vec!["--v"],
        "simulate" => vec![
            "--order",
            "--v",
            "--k",
            "--t",
            "--two-zeta",
            "--h",
            "--x0",
            "--xk0",
            "--t-end",
            "--dt",
            "--sample",
            "--method",
            "--rk4-backlash",
            "--format",
        ],
        "limit-cycle" => vec!["--order", "--v", "--k", "--t", "--h", "--method", "--dt"],
        "critical" => vec![
            "--order",
            "--v",
            "--k",
            "--t",
            "--two-zeta",
            "--h",
            "--initial",
            "--method",
            "--dt",
            "--tol",
        ],
        "reproduce" => vec!["--values"],
        "sweep" => vec!["--over", "--from", "--to", "--n", "--initial"],
        "map" => vec!["--v-from", "--v-to", "--n", "--h", "--initial"],
        _ => vec![],
    }
}

/// The flags a subcommand needs (each given 9 times in 10).
fn required_flags(sub: &str) -> Vec<&'static str> {
    match sub {
        "params" => vec!["--v"],
        "simulate" => vec!["--v", "--h", "--x0", "--t-end"],
        "limit-cycle" => vec!["--order", "--v", "--h"],
        "critical" => vec!["--v", "--h"],
        "sweep" => vec!["--over"],
        _ => vec![],
    }
}

/// A command line: a subcommand, its needed flags, then flags drawn from its own (3 in 4) or from all of
/// the CLI's, each with a value or (1 in 4) without, then maybe one switch. Sweeps and
/// maps get a small `--n` first: their default of 50 rows is tested in tests/analysis.rs.
fn command_line() -> impl Strategy<Value = Vec<String>> {
    prop::sample::select(SUBCOMMANDS.to_vec()).prop_flat_map(|sub| {
        let own: Vec<&'static str> = own_flags(sub).into_iter().chain(PHYS).collect();
        let flag = prop_oneof![
            3 => prop::sample::select(own),
            1 => prop::sample::select(all_flags()),
        ];
        let required = required_flags(sub)
            .into_iter()
            .map(|f| (Just(f), cli_value(f), prop::bool::weighted(0.9)))
            .collect::<Vec<_>>();
        (
            Just(sub),
            required,
            prop::sample::select(vec!["2", "3", "1", "0", "x"]),
            prop::collection::vec(
                flag.prop_flat_map(|f| (Just(f), cli_value(f), prop::bool::weighted(0.75))),
                0..4,
            ),
            prop::sample::select(vec![
                "", "", "", "--json", "--log", "--help", "-V", "--bogus",
            ]),
        )
            .prop_map(|(sub, required, n, flags, extra)| {
                let mut args = vec![sub.to_owned()];
                if matches!(sub, "sweep" | "map") {
                    args.extend(["--n".to_owned(), n.to_owned()]);
                }
                for (flag, value, given) in required {
                    if given {
                        args.extend([flag.to_owned(), value]);
                    }
                }
                for (flag, value, with_value) in flags {
                    args.push(flag.to_owned());
                    if with_value {
                        args.push(value);
                    }
                }
                if !extra.is_empty() {
                    args.push(extra.to_owned());
                }
                args
            })
    })
}

proptest! {
    #![proptest_config(config(CLI_CASES))]

    /// Contract: any command line gives output without NaN or infinity, or an error with
    /// a message; never a panic.
    #[test]
    fn any_command_line_is_output_or_an_error(args in command_line()) {
        match run_args(&args) {
            Ok(out) => prop_assert!(!has_non_finite(&out), "{args:?} printed a non-finite number:\n{out}"),
            Err(CliError::Usage(m) | CliError::Input(m)) => prop_assert!(!m.trim().is_empty(), "{args:?}"),
            Err(e @ CliError::Row { .. }) => prop_assert!(!e.to_string().trim().is_empty(), "{args:?}"),
            Err(CliError::Sim(e)) => prop_assert!(!e.to_string().trim().is_empty(), "{args:?}"),
            Err(CliError::Fit(e)) => prop_assert!(!e.to_string().trim().is_empty(), "{args:?}"),
        }
    }
}

/// The app at `link` in view `mode`, as the page opens it, after `frames` frames of 1/60 s.
fn app_at(link: &str, mode: ViewMode, frames: usize) -> Harness<'static, App> {
    let link = link.to_owned();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(move |cc| {
            let mut app = App::new(cc);
            let prefs = Prefs {
                mode,
                ..*app.session().view().prefs()
            };
            app.session_mut().set_prefs(prefs);
            app.session_mut().open_link(&link);
            app
        });
    for _ in 0..frames {
        h.step();
    }
    h
}

/// Checks what an extreme case must give: the link was read, the run and the readouts
/// hold only finite numbers, and the readouts say why when they have nothing.
fn assert_sane(h: &mut Harness<'static, App>, case: &str) {
    let ctx = h.ctx.clone();
    let app = h.state_mut();
    assert_eq!(
        app.session().view().notice(),
        None,
        "{case}: the link was refused"
    );
    for s in app.session().bench().run().samples() {
        assert!(
            [s.t, s.x, s.v, s.a, s.xk].iter().all(|x| x.is_finite()),
            "{case}: a non-finite sample {s:?}"
        );
    }
    let report = app.report(&ctx);
    match &report.session.readouts {
        Ok(v) => {
            let numbers = v
                .cycle
                .into_iter()
                .flatten()
                .chain(v.x0_critical)
                .chain(v.critical_orbit.into_iter().flatten());
            for x in numbers {
                assert!(x.is_finite() && x > 0.0, "{case}: readout {x}");
            }
            assert!(!v.fate.is_empty(), "{case}");
        }
        Err(e) => assert!(
            !e.to_string().is_empty(),
            "{case}: an error without a message"
        ),
    }
    assert!(report.session.run.time.is_finite(), "{case}");
}

/// Contract: h → 0 (1 nm, and h = 0, the linear loop) runs and reads out.
#[test]
fn tiny_backlash() {
    for link in [
        "order=3&h=1e-9&v=0.02&x0=1e-4",
        "order=2&h=1e-9&v=0.02&x0=1e-4",
        "order=3&h=0&v=0.02&x0=1e-4",
        "order=2&h=0&v=0&x0=1e-4",
    ] {
        let mut h = app_at(link, ViewMode::Live, 20);
        assert_sane(&mut h, link);
        assert!(
            h.state().session().bench().run().time() > 0.0,
            "{link}: the run did not move"
        );
    }
}

/// Contract: v at its upper limit 99.9 % (a very soft, strongly unstable oil column)
/// runs and reads out, in both views.
#[test]
fn air_ratio_at_its_limit() {
    for mode in [ViewMode::Live, ViewMode::Instant] {
        let link = "order=3&h=2e-5&v=0.999&x0=1e-4";
        let mut h = app_at(link, mode, 10);
        assert_sane(&mut h, link);
        let p = h
            .state()
            .session()
            .bench()
            .settings()
            .plant()
            .expect("a plant at v = 0.999");
        assert!(p.hurwitz_margin() < 0.0, "v = 0.999 is past v*");
    }
}

/// Contract: x0 = 0 is a valid start: with the backlash arrived from below (x_k = −h) the
/// piston moves by about h and settles, and the readouts still give the critical values
/// and the limit cycle.
#[test]
fn zero_initial_displacement() {
    for link in [
        "order=3&h=2e-5&v=0.02&x0=0",
        "order=2&h=2e-5&v=0&x0=0&manual=1&k=2000&t=0.01",
    ] {
        let mut h = app_at(link, ViewMode::Instant, 2);
        assert_sane(&mut h, link);
        let run = h.state().session().bench().run();
        assert!(run.finished(), "{link}: {:?}", run.status());
        assert!(
            run.samples().iter().all(|s| s.x.abs() <= 10.0 * 2e-5),
            "{link}"
        );
    }
}

/// Contract: a huge K·T (K = 10⁷ 1/s, T = 10 s: K·T = 10⁸) gives finite results in both
/// orders; the live frames stay within their work limit.
#[test]
fn huge_loop_gain() {
    for link in [
        "order=2&h=2e-5&x0=1e-4&manual=1&k=1e7&t=10&duration=10",
        "order=3&h=2e-5&x0=1e-4&manual=1&k=1e7&t=10&zeta=0.5&duration=10",
        "order=2&h=2e-5&x0=1e-4&manual=1&k=1e7&t=1e-7&duration=0.01",
    ] {
        let mut h = app_at(link, ViewMode::Live, 10);
        assert_sane(&mut h, link);
    }
}

/// Contract: the longest run at the smallest RK4 step (10 s at 10 ns: 10⁹ steps) keeps
/// every frame bounded. Live, a frame does at most one call's work; pinning it computes a
/// bounded part; the instant view computes it over many frames, each at most
/// [`INSTANT_CALLS_PER_FRAME`] calls, and the app still answers the controls meanwhile.
#[test]
fn longest_run_at_the_smallest_step() {
    let link = "order=3&h=2e-5&v=0.02&x0=1e-4&method=rk4&dt=1e-8&duration=10";
    let per_call = MAX_RK4_STEPS_PER_CALL * 1e-8;
    let mut live = app_at(link, ViewMode::Live, 0);
    let mut last = 0.0;
    for _ in 0..5 {
        live.step();
        let t = live.state().session().bench().run().time();
        assert!(
            t - last <= per_call * (1.0 + 1e-9),
            "a live frame advanced {} s",
            t - last
        );
        last = t;
    }
    assert_sane(&mut live, link);
    // Pinning it computes a bounded part, and says so.
    let s = *live.state().session().bench().settings();
    live.state_mut().session_mut().bench_mut().pin("long", s);
    let pinned = live
        .state()
        .session()
        .bench()
        .pinned()
        .last()
        .expect("pinned");
    assert!(pinned.name.starts_with("long (first "), "{}", pinned.name);

    // Switched to the instant view once built: the harness steps a new app until it stops
    // asking for frames, which this run does only after about 1250 of them.
    let mut instant = app_at(link, ViewMode::Live, 0);
    let prefs = Prefs {
        mode: ViewMode::Instant,
        ..*instant.state().session().view().prefs()
    };
    instant.state_mut().session_mut().set_prefs(prefs);
    let mut last = instant.state().session().bench().run().time();
    assert!(last > 0.0, "the instant view starts computing at once");
    for _ in 0..5 {
        instant.step();
        let t = instant.state().session().bench().run().time();
        let bound = INSTANT_CALLS_PER_FRAME as f64 * per_call;
        assert!(
            t > last && t - last <= bound * (1.0 + 1e-9),
            "an instant frame advanced {} s",
            t - last
        );
        last = t;
    }
    assert!(
        !instant.state().session().bench().run().finished(),
        "10⁹ steps cannot be done in 6 frames"
    );
    assert_sane(&mut instant, link);
    // The controls still answer: a new setting replaces the long run at once.
    let mut s = *instant.state().session().bench().settings();
    s.integrator = hydroservo::session::Integrator::Exact;
    s.duration = 0.02;
    instant.state_mut().session_mut().set_settings(s);
    instant.step();
    assert!(
        instant.state().session().bench().run().finished(),
        "{:?}",
        instant.state().session().bench().run().status()
    );
}

/// Contract: the app leaves an error state without a reload: a diverged run is replaced
/// by the next setting's, and a bad link leaves a notice that the next good one clears.
#[test]
fn recovers_from_errors_without_a_reload() {
    let mut h = app_at(
        "order=3&h=2e-5&v=0.02&x0=5e-4&duration=0.2",
        ViewMode::Instant,
        2,
    );
    let status = h.state().session().bench().run().status();
    assert!(
        matches!(status, hydroservo::session::Status::Diverged(_)),
        "{status:?}"
    );
    let mut s = *h.state().session().bench().settings();
    s.x0 = 5e-5;
    h.state_mut().session_mut().set_settings(s);
    h.step();
    let status = h.state().session().bench().run().status();
    assert_eq!(status, hydroservo::session::Status::Completed, "{status:?}");
    assert_sane(&mut h, "after the diverged run");

    h.state_mut().session_mut().open_link("order=3&h=nan");
    assert!(
        h.state().session().view().notice().is_some(),
        "a bad link leaves a notice"
    );
    h.step();
    h.state_mut().session_mut().open_link("order=2&h=3e-5");
    h.step();
    assert_eq!(
        h.state().session().view().notice(),
        None,
        "a good link clears the notice"
    );
    assert_eq!(h.state().session().bench().settings().h, 3e-5);
    assert!(h.state().session().bench().run().time() > 0.0);
}
