//! Contract: the analyses give the reference values of the independent computation
//! (critical x0 and critical amplitude of the third-order loop at v = 2 %, second-order
//! limit cycles), say why when there is nothing to find, and decide runs exactly as the
//! plain definition (|x| > 1e3·h diverged, |x_k| < 1e-4·h at a reversal converged) does.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

// On wasm32 these tests run in headless Chromium through wasm-bindgen-test (see
// scripts/test-wasm.sh), so WebAssembly's floating point is checked, not assumed.
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{num, reference, rel};
use hydroservo_sim::analysis::{self, Fate};
use hydroservo_sim::{
    InitialBacklash, Method, PhysicalParams, Plant, Rk4Backlash, Scenario, describing, paper,
};

fn third(k: f64, t2: f64, two_zeta: f64) -> Plant {
    Plant::third(k, t2, 0.5 * two_zeta).unwrap()
}

#[test]
fn third_order_critical_values_at_v_2_percent() {
    let r = reference();
    for case in r["independent"]["third_order_v2"].as_array().unwrap() {
        let plant = third(num(&case["K"]), num(&case["T2"]), num(&case["two_zeta"]));
        let h = 20e-6;
        let c = analysis::critical(&plant, h, InitialBacklash::FromBelow, Method::Exact, 1e-10)
            .unwrap();
        let x0 = c.x0_critical.unwrap() / h;
        let orbit = c.orbit.unwrap();
        let a = orbit.amplitude / h;
        // The reference gives 6 digits for two rows and 4 for the other.
        let digits = num(&case["x0c_over_h"]).to_string().len();
        let tol = if digits >= 7 { 1e-4 } else { 1e-3 };
        assert!(
            rel(x0, num(&case["x0c_over_h"])) < tol,
            "x0_c/h = {x0} for {case}"
        );
        assert!(
            rel(a, num(&case["a_star_over_h"])) < tol,
            "A*/h = {a} for {case}"
        );
        let p = orbit.period / plant.time_constant;
        assert!(rel(p, num(&case["period_over_t2"])) < 1e-3, "P/T2 = {p}");
        assert!(!orbit.stable, "the critical orbit is unstable");
        let mods: Vec<f64> = orbit
            .multipliers
            .iter()
            .map(|(re, im)| re.hypot(*im))
            .collect();
        assert!(
            mods.iter().any(|m| *m > 1.0) && mods.iter().any(|m| *m < 1.0),
            "{mods:?}"
        );
        assert!(
            x0 > a,
            "the run from x0_c passes through the orbit's amplitude"
        );
    }
}

#[test]
fn initial_backlash_from_above_changes_the_critical_x0() {
    let r = reference();
    let plant = third(997.55, 5.467e-4, 0.485438);
    let c = analysis::critical(
        &plant,
        1e-5,
        InitialBacklash::FromAbove,
        Method::Exact,
        1e-9,
    )
    .unwrap();
    let x0 = c.x0_critical.unwrap() / 1e-5;
    assert!(
        rel(
            x0,
            num(&r["independent"]["x0c_over_h_from_above_table1_row"])
        ) < 1e-3,
        "{x0}"
    );
}

#[test]
fn tables_5_and_6_within_the_papers_scatter() {
    // The paper's runs (K = 1000, 2ζ = 0.483438) give Tables 5 and 6 to 0.3 %.
    let r = reference();
    let (t5, t6) = paper::tables5_6(paper::PaperValues::Runs).unwrap();
    for (rows, printed) in [(&t5.rows, &r["table5"]), (&t6.rows, &r["table6"])] {
        for pair in printed.as_array().unwrap() {
            let h = num(&pair[0]);
            let row = rows.iter().find(|row| row.key == h).unwrap();
            let c = row.values[0].computed.unwrap();
            assert!(rel(c, num(&pair[1])) < 3e-3, "h = {h}: {c} vs {}", pair[1]);
        }
    }
}

/// x0_c/h by plain bisection on the public classification (no early decisions, no
/// steering by the saddle), h = 10 µm.
fn plain_x0c(
    plant: &Plant,
    init: InitialBacklash,
    method: Method,
    (lo, hi): (f64, f64),
    tol: f64,
) -> f64 {
    let fate = |x0: f64| {
        let mut s = Scenario::new(*plant, 1e-5, x0 * 1e-5);
        s.initial_backlash = init;
        analysis::classify(&s, method).unwrap()
    };
    assert_ne!(fate(lo), Fate::Diverged);
    assert_eq!(fate(hi), Fate::Diverged);
    let (mut lo, mut hi) = (lo, hi);
    while hi - lo > tol * lo {
        let mid = 0.5 * (lo + hi);
        if fate(mid) == Fate::Diverged {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Contract: the critical x0 that `critical` finds (early decisions near the saddle, and
/// a search steered by the runs' approaches to it) is the boundary that plain bisection on
/// the fates of whole runs finds, for every initial backlash, and loops from just past the
/// Hurwitz boundary (v = 1.5328 %) to strongly unstable ones. (The exact integrator: with
/// RK4 the early decisions use the saddle of the half-cycle map, whose steps restart at
/// each reversal, and a whole run's fixed grid puts its boundary 3–5e-7 away at
/// dt = T/270, before and after the steering; `rk4_agrees_with_exact_on_the_critical_values`
/// bounds that.)
#[test]
fn early_classification_agrees_with_the_definition() {
    let phys = PhysicalParams::default();
    for (v, init, method) in [
        (0.016, InitialBacklash::FromBelow, Method::Exact),
        (0.02, InitialBacklash::FromAbove, Method::Exact),
        (0.035, InitialBacklash::FromBelow, Method::Exact),
        (0.05, InitialBacklash::FromBelow, Method::Exact),
        (0.0158, InitialBacklash::FromAbove, Method::Exact),
        (0.025, InitialBacklash::Centred, Method::Exact),
        (0.045, InitialBacklash::FromAbove, Method::Exact),
    ] {
        let plant = phys.third_order(v).unwrap();
        let report = analysis::critical(&plant, 1.0, init, method, 1e-9).unwrap();
        assert!(
            report.diverges_below.is_none(),
            "v = {v}: {}",
            report.reason
        );
        let fast = report.x0_critical.unwrap();
        let plain = plain_x0c(&plant, init, method, (0.5 * fast, 2.0 * fast), 1e-8);
        assert!(
            rel(fast, plain) < 2e-8,
            "v = {v}, {init:?}, {method:?}: fast {fast} plain {plain}"
        );
    }
}

#[test]
fn strongly_unstable_loop_reports_divergence_below_the_threshold() {
    // v = 10 %: runs from x0 < h start engaged in a strongly unstable loop and diverge;
    // the converging x0 are an island around h below x0_c.
    let plant = PhysicalParams::default().third_order(0.1).unwrap();
    let h = 1e-5;
    let r = analysis::critical(&plant, h, InitialBacklash::FromBelow, Method::Exact, 1e-9).unwrap();
    let x0c = r.x0_critical.unwrap();
    let below = r.diverges_below.expect("a diverging x0 below x0_c");
    assert!(below < x0c && r.reason.contains("island"), "{}", r.reason);
    let fate = |x0: f64| analysis::classify(&Scenario::new(plant, h, x0), Method::Exact).unwrap();
    assert_eq!(fate(below), Fate::Diverged);
    assert_eq!(fate(0.999 * x0c), Fate::Converged);
    assert_eq!(fate(1.001 * x0c), Fate::Diverged);
}

#[test]
fn classification_is_monotone_in_x0() {
    let plant = third(1000.0, 5.467e-4, 0.483438);
    let x0c = 5.51627;
    for i in 0..40 {
        let x0 = 1.2 + 0.25 * f64::from(i);
        let fate =
            analysis::classify(&Scenario::new(plant, 1e-5, x0 * 1e-5), Method::Exact).unwrap();
        let expected = if x0 < x0c {
            Fate::Converged
        } else {
            Fate::Diverged
        };
        assert_eq!(fate, expected, "x0 = {x0}");
    }
}

#[test]
fn stable_third_order_has_no_critical_x0() {
    let plant = PhysicalParams::default().third_order(0.01).unwrap();
    let c = analysis::critical(
        &plant,
        1e-5,
        InitialBacklash::FromBelow,
        Method::Exact,
        1e-9,
    )
    .unwrap();
    assert!(c.x0_critical.is_none());
    assert!(c.hurwitz_margin > 0.0);
    assert!(c.reason.contains("stable"), "{}", c.reason);
    // And indeed large initial displacements decay.
    let fate = analysis::classify(&Scenario::new(plant, 1e-5, 5e-3), Method::Exact).unwrap();
    assert_eq!(fate, Fate::Converged);
}

#[test]
fn second_order_limit_cycles() {
    let r = reference();
    for case in r["independent"]["second_order"].as_array().unwrap() {
        let kt = num(&case["kt"]);
        let plant = Plant::second(kt / 2e-4, 2e-4).unwrap();
        let lc = analysis::limit_cycle(&plant, 1e-5, Method::Exact).unwrap();
        let c = lc.cycle.unwrap();
        assert!(
            rel(c.amplitude / 1e-5, num(&case["a_over_h"])) < 2e-4,
            "{kt}: {c:?}"
        );
        assert!(
            rel(c.period / 2e-4, num(&case["period_over_t"])) < 1e-3,
            "{kt}: {c:?}"
        );
        assert!(c.stable && c.multiplier.abs() < 1.0);
    }
}

#[test]
fn papers_own_second_order_values_have_no_limit_cycle() {
    let plant = Plant::second(957.0, 2.39e-4).unwrap();
    let lc = analysis::limit_cycle(&plant, 1e-5, Method::Exact).unwrap();
    assert!(lc.cycle.is_none());
    assert!(lc.reason.contains("no limit cycle"), "{}", lc.reason);
    // Below the existence threshold, but above 1/4: decays, with that reason.
    let lc = analysis::limit_cycle(&Plant::second(3.0, 1.0).unwrap(), 1.0, Method::Exact).unwrap();
    assert!(
        lc.cycle.is_none() && lc.reason.contains("threshold"),
        "{}",
        lc.reason
    );
}

#[test]
fn existence_threshold_is_3_0448() {
    // The search against the independent value, and the value the app keeps against the
    // search (to the search's 1e-11).
    let r = reference();
    let k = analysis::limit_cycle_threshold_search();
    assert!(
        (analysis::limit_cycle_threshold() - k).abs() < 1e-10,
        "kept {} against searched {k}",
        analysis::limit_cycle_threshold()
    );
    assert!(
        (k - num(&r["independent"]["limit_cycle_threshold_kt"])).abs() < 2e-4,
        "{k}"
    );
    let just_above = Plant::second(k * 1.01, 1.0).unwrap();
    assert!(
        analysis::limit_cycle(&just_above, 1.0, Method::Exact)
            .unwrap()
            .cycle
            .is_some()
    );
}

#[test]
fn rk4_agrees_with_exact_on_the_critical_values() {
    // Paper-like step: 0.03 ms, T2/18.
    let plant = third(997.55, 5.467e-4, 0.485438);
    let exact =
        analysis::critical(&plant, 1.0, InitialBacklash::FromBelow, Method::Exact, 1e-9).unwrap();
    let rk4 = analysis::critical(
        &plant,
        1.0,
        InitialBacklash::FromBelow,
        Method::Rk4 {
            dt: 3e-5,
            backlash: Rk4Backlash::Clamp,
        },
        1e-9,
    )
    .unwrap();
    let (xe, xr) = (exact.x0_critical.unwrap(), rk4.x0_critical.unwrap());
    let (ae, ar) = (exact.orbit.unwrap().amplitude, rk4.orbit.unwrap().amplitude);
    assert!(rel(xr, xe) < 1e-3, "x0_c: rk4 {xr} exact {xe}");
    assert!(rel(ar, ae) < 1e-3, "A*: rk4 {ar} exact {ae}");
    // And it converges: a 4× smaller step is 4× closer or better.
    let fine = analysis::critical(
        &plant,
        1.0,
        InitialBacklash::FromBelow,
        Method::Rk4 {
            dt: 7.5e-6,
            backlash: Rk4Backlash::Clamp,
        },
        1e-9,
    )
    .unwrap();
    let af = fine.orbit.unwrap().amplitude;
    assert!((af - ae).abs() < 0.25 * (ar - ae).abs(), "{af} {ar} {ae}");
}

#[test]
fn describing_function_is_close_but_not_exact() {
    let plant = third(997.55, 5.467e-4, 0.485438);
    let df = describing::predict(&plant).unwrap();
    let last = df.last().unwrap();
    let exact = analysis::critical(&plant, 1.0, InitialBacklash::FromBelow, Method::Exact, 1e-9)
        .unwrap()
        .orbit
        .unwrap();
    let e_amp = rel(last.amplitude_ratio, exact.amplitude);
    let e_per = rel(last.period, exact.period);
    assert!(e_amp > 1e-3 && e_amp < 0.03, "DF amplitude error {e_amp}");
    assert!(e_per < 0.01, "DF period error {e_per}");
    // Second order: the spurious root near A ≈ h and the real one.
    let p2 = Plant::second(20.14, 1.0).unwrap();
    let df2 = describing::predict(&p2).unwrap();
    assert!(df2.iter().any(|p| p.amplitude_ratio < 1.1 && !p.stable));
    let real = df2.iter().rfind(|p| p.stable).unwrap();
    assert!(rel(real.amplitude_ratio, 4.817) < 0.03);
}

#[test]
fn second_order_fit_reproduces_table3() {
    // K·T fitted to Fig. 8's ratio gives Table 3 (×10) within its own 0.3 % scatter.
    let t3 = paper::table3().unwrap();
    assert!(t3.max_rel_error() < 3e-3, "{}", t3.max_rel_error());
    let plant = paper::second_order_runs().unwrap();
    assert!((plant.kt() - 1492.0).abs() < 10.0, "{}", plant.kt());
}
