//! Contract (issue 27): Table 4 after its first minimum is the model printed by the paper's
//! output clock. The emulation of the paper's program (`sim::paper::table4`) puts every
//! row from the second reversal on at its label, fits K, 2ζ and T2 to the rows from either
//! the runs' values or Table 1's row to the same optimum, within print precision in x, and
//! finds the typos; the alternatives (no clock, a single offset, another step, a held
//! feedback) do not reproduce the table. The reference figures are the printed table and
//! the team's notes on it (`tests/data/reference.json`, each with its source).

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{num, reference, rel};
use hydroservo_sim::paper::table4::{
    CLOCK_ELEMENT, ClockFit, LABELS_ELEMENT, PAPER_STEP, RowLine, TABLE4_DURATION, TABLE4_RUN,
    clock, element, emulate, emulate_with_step, fit_at_labels, fit_clock, match_rows, print_lines,
    table4_run_by, x_is_typo,
};
use hydroservo_sim::paper::{PaperValues, TABLE4};
use hydroservo_sim::{
    InitialBacklash, Method, Rk4Backlash, Scenario, SimOptions, analysis, simulate,
};

/// The largest |Δx| (µm) of `rows` at their lines, the x typos left out.
fn max_dx(rows: &[RowLine]) -> f64 {
    rows.iter()
        .filter(|m| !x_is_typo(m.row))
        .map(|m| (m.line.sample.x * 1e6 - TABLE4[m.row][1]).abs())
        .fold(0.0, f64::max)
}

fn fit() -> &'static ClockFit {
    clock().expect("the clock")
}

/// The printed table in the code is the one copied in the test data.
#[test]
fn the_table_is_as_printed() {
    let printed = &reference()["table4"]["rows"];
    let rows = printed.as_array().expect("rows");
    assert_eq!(rows.len(), TABLE4.len());
    for (r, want) in TABLE4.iter().zip(rows) {
        for k in 0..4 {
            assert_eq!(r[k], num(&want[k]), "{r:?}");
        }
    }
}

/// The fit recovers the notes' element from the runs' values and from Table 1's row
/// alike, and fits every row (but the x typos) to print precision in x (the 0.01 µm the
/// table prints, and the notes' 0.027 µm: within 0.03), ẋ to 0.006·10⁻² m/s, ẍ to
/// 0.12 m/s².
#[test]
fn the_fit_recovers_the_element_from_the_rows() {
    let notes = &reference()["table4_clock_notes"];
    let f = fit();
    let p = f.plant;
    assert!(rel(p.gain, num(&notes["K"])) < 1e-4, "K = {}", p.gain);
    assert!(
        rel(p.two_zeta(), num(&notes["two_zeta"])) < 1e-4,
        "2ζ = {}",
        p.two_zeta()
    );
    assert!(
        rel(p.time_constant, num(&notes["T2"])) < 1e-5,
        "T2 = {}",
        p.time_constant
    );
    assert!(f.max_dx < 0.03, "max |Δx| = {} µm", f.max_dx);
    assert!(f.max_dv < 0.006, "max |Δẋ| = {}", f.max_dv);
    assert!(f.max_da < 0.12, "max |Δẍ| = {}", f.max_da);
    // The app's element is the fit's, found again here from the runs' values (the fit is
    // too slow for a frame of the page; `clock()` uses the element it found).
    let again = fit_clock(&PaperValues::Runs.plant()).expect("the fit from the runs' values");
    for (a, b) in [
        (again.plant.gain, CLOCK_ELEMENT[0]),
        (again.plant.two_zeta(), CLOCK_ELEMENT[1]),
        (again.plant.time_constant, CLOCK_ELEMENT[2]),
    ] {
        assert!(rel(a, b) < 1e-9, "the fit gives {a}, the app keeps {b}");
    }
    assert_eq!(again.plant, element(CLOCK_ELEMENT).validated().unwrap());
    let other = fit_clock(&PaperValues::Table1.plant()).expect("the fit from Table 1's row");
    assert!(
        rel(other.plant.gain, p.gain) < 1e-6,
        "{} {}",
        other.plant.gain,
        p.gain
    );
    assert!(rel(other.plant.two_zeta(), p.two_zeta()) < 1e-6);
    assert!(rel(other.plant.time_constant, p.time_constant) < 1e-7);
    // With the runs' values unchanged, the clock alone leaves 0.65 µm.
    let (h, x0) = TABLE4_RUN;
    let runs = match_rows(&emulate(&PaperValues::Runs.plant(), h, x0, TABLE4_DURATION).unwrap());
    let d = max_dx(&runs);
    assert!(
        (d - num(&notes["runs_values_max_dx_um"])).abs() < 0.01,
        "{d}"
    );
}

/// The clock's labels: from the second reversal on (detected at 4.375 ms, the first at
/// 2.530 ms) every row is printed at its label but "4.50", the 4.625 ms line; the rows
/// labelled 3.00, 3.50 and 4.00 are the lines of 3.030, 3.530 and 4.030 ms.
#[test]
fn the_clock_prints_the_rows_at_their_labels() {
    let notes = &reference()["table4_clock_notes"];
    let f = fit();
    let at = |label: f64| {
        f.rows
            .iter()
            .find(|m| TABLE4[m.row][0] == label)
            .unwrap_or_else(|| panic!("no line for {label}"))
    };
    for (label, printed_ms) in [(3.00, 3.030), (3.50, 3.530), (4.00, 4.030), (4.50, 4.625)] {
        let m = at(label);
        assert!(!m.label_agrees, "{label}");
        assert!(
            (m.line.t * 1e3 - printed_ms).abs() < 1e-9,
            "{label}: {}",
            m.line.t
        );
    }
    let first = at(3.00);
    assert!(
        (first.line.t * 1e3
            - 0.25 * first.line.count as f64
            - num(&notes["first_reversal_detected_ms"]))
        .abs()
            < 1e-9
    );
    let second = at(5.12);
    assert!(
        (second.line.t * 1e3
            - 0.25 * second.line.count as f64
            - num(&notes["second_reversal_detected_ms"]))
        .abs()
            < 1e-9
    );
    for m in &f.rows {
        let label = TABLE4[m.row][0];
        if label <= 2.5 || label > 4.6 {
            assert!(m.label_agrees, "{label} printed at {} ms", m.line.t * 1e3);
        }
    }
    assert_eq!(f.labels_agree(), TABLE4.len() - 4);
}

/// The parameters alone, the rows at their labels: the app's element for that explanation
/// is the fit's, and it leaves the rows after the first minimum more than 4 µm off.
#[test]
fn the_parameters_alone_do_not_reproduce_the_table() {
    let p = fit_at_labels(&PaperValues::Runs.plant()).unwrap();
    for (a, b) in [
        (p.gain, LABELS_ELEMENT[0]),
        (p.two_zeta(), LABELS_ELEMENT[1]),
        (p.time_constant, LABELS_ELEMENT[2]),
    ] {
        assert!(rel(a, b) < 1e-9, "the fit gives {a}, the app keeps {b}");
    }
    let e = hydroservo_sim::paper::table4::explanations().unwrap();
    assert!(e.parameters > 4.0, "{e:?}");
    assert!(e.integrator > 4.0, "{e:?}");
    assert!(e.clock < 0.03, "{e:?}");
}

/// The typos: x(5.12) is +20.63 µm (the sign), x(13.13) is −32.17 µm (the decimal point).
#[test]
fn the_typos_are_what_the_clock_says() {
    let notes = &reference()["table4_clock_notes"];
    let f = fit();
    let x = |label: f64| {
        f.rows
            .iter()
            .find(|m| TABLE4[m.row][0] == label)
            .map(|m| m.line.sample.x * 1e6)
            .unwrap()
    };
    assert!(
        (x(5.12) - num(&notes["x_at_5_12_um"])).abs() < 0.02,
        "{}",
        x(5.12)
    );
    assert!(
        (x(13.13) - num(&notes["x_at_13_13_um"])).abs() < 0.02,
        "{}",
        x(13.13)
    );
    assert!(x_is_typo(10) && x_is_typo(25) && !x_is_typo(9));
}

/// What does not reproduce the table: the rows at their labels (no clock), any single
/// offset of them, another step of the same clock, a feedback held over each step.
#[test]
fn the_alternatives_do_not_reproduce_the_table() {
    let f = fit();
    let p = f.plant;
    let (h, x0) = TABLE4_RUN;
    let fine = simulate(
        &Scenario::new(p, h, x0),
        &SimOptions {
            duration: 0.0182,
            sample_interval: 1e-6,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let x_at = |t: f64| fine.samples[(t / 1e-6).round() as usize].x * 1e6;
    let worst = |offset: f64| {
        (0..TABLE4.len())
            .filter(|&r| !x_is_typo(r) && TABLE4[r][0] > 2.6)
            .map(|r| (x_at(TABLE4[r][0] * 1e-3 + offset) - TABLE4[r][1]).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(0.0) > 4.0, "at the labels: {}", worst(0.0));
    let best = (-100..=100)
        .map(|i| worst(f64::from(i) * 1e-6))
        .fold(f64::INFINITY, f64::min);
    assert!(best > 3.0, "a single offset: {best}");
    // The same clock at other steps.
    let agree_at = |step: f64| {
        match_rows(&emulate_with_step(&p, h, x0, TABLE4_DURATION, step).unwrap())
            .iter()
            .filter(|m| m.label_agrees)
            .count()
    };
    let paper = agree_at(PAPER_STEP);
    for step in [2.5e-6, 1e-5, 2.5e-5] {
        assert!(
            agree_at(step) + 3 <= paper,
            "{step}: {} of {paper}",
            agree_at(step)
        );
    }
    // RK4 at the paper's step: with the play operator at each stage it is the model's
    // motion; with the feedback held over each step it is not the table's.
    let rk4 = |backlash| {
        let method = Method::Rk4 {
            dt: PAPER_STEP,
            backlash,
        };
        let run = table4_run_by(&p, method).unwrap();
        match_rows(&print_lines(&run.samples, 50))
    };
    assert!(max_dx(&rk4(Rk4Backlash::Clamp)) < 0.03);
    let held = rk4(Rk4Backlash::Hold);
    assert!(max_dx(&held) > 1.0, "{}", max_dx(&held));
    assert!(held.iter().filter(|m| m.label_agrees).count() + 5 < f.labels_agree());
}

/// With the fitted element, Table 4's run is the paper's critical run: x0_c/h = 5.505
/// (Table 5), and A*/h as the notes have it (3.2459, not Table 6's 3.2575).
#[test]
fn the_fitted_element_puts_table4_at_the_critical_x0() {
    let notes = &reference()["table4_clock_notes"];
    let c = analysis::critical(
        &fit().plant,
        20e-6,
        InitialBacklash::FromBelow,
        Method::Exact,
        1e-9,
    )
    .unwrap();
    let x0c = c.x0_critical.unwrap() / 20e-6;
    assert!((x0c - 5.505).abs() < 1e-3, "x0_c/h = {x0c}");
    assert!(
        (x0c - num(&notes["x0c_over_h"])).abs() < 5e-4,
        "x0_c/h = {x0c}"
    );
    let a = c.orbit.unwrap().amplitude / 20e-6;
    assert!(
        (a - num(&notes["a_star_over_h"])).abs() < 1e-3,
        "A*/h = {a}"
    );
    assert!((a - 3.2575).abs() > 0.01, "A*/h = {a}");
    // The run's own reversals from the third on are the notes' 3.243–3.249 h, beside
    // A*/h: the run stays on the critical orbit.
    let (h, x0) = TABLE4_RUN;
    let run = simulate(
        &Scenario::new(fit().plant, h, x0),
        &SimOptions {
            duration: TABLE4_DURATION,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let amplitudes: Vec<f64> = run
        .events
        .iter()
        .filter(|e| e.t > 5e-3 && matches!(e.kind, hydroservo_sim::EventKind::Reversal { .. }))
        .map(|e| e.x.abs() / h)
        .collect();
    assert!(amplitudes.len() >= 6, "{amplitudes:?}");
    for r in &amplitudes {
        assert!((3.243..3.249).contains(r), "{amplitudes:?}");
        assert!((r - a).abs() < 0.005, "{amplitudes:?} against {a}");
    }
}
