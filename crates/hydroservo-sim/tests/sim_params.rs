//! Contract: the Table 1 formulas reproduce every printed entry of Table 1 to 5e-4
//! relative except three documented misprints, which match their corrected values; the
//! Hurwitz boundary is v* = 1.533 %; bad physical input is refused with a clear error.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

// On wasm32 these tests run in headless Chromium through wasm-bindgen-test (see
// scripts/test-wasm.sh), so WebAssembly's floating point is checked, not assumed.
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;
#[cfg(target_arch = "wasm32")]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use common::{num, reference, rel};
use hydroservo_sim::{Order, PhysicalParams, Plant, SimError, paper};

#[test]
fn table1_entries_within_5e_4_except_misprints() {
    let r = reference();
    let phys = PhysicalParams::default();
    let rows = r["table1"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    for row in rows {
        let v = num(&row[0]);
        let (t2, two_zeta, k) = (num(&row[1]) * 1e-4, num(&row[2]), num(&row[3]));
        let p = phys.third_order(v / 100.0).unwrap();
        if v != 1.48 {
            assert!(
                rel(p.time_constant, t2) < 5e-4,
                "T2 at v = {v} %: {}",
                p.time_constant
            );
        }
        if v != 2.0 && v != 1.48 {
            assert!(
                rel(p.two_zeta(), two_zeta) < 5e-4,
                "2ζ at v = {v} %: {}",
                p.two_zeta()
            );
        }
        if v != 1.2 {
            assert!(rel(p.gain, k) < 5e-4, "K at v = {v} %: {}", p.gain);
        }
    }
}

#[test]
fn table1_misprints_match_their_corrected_values() {
    let r = reference();
    let m = &r["table1"]["misprints"];
    let phys = PhysicalParams::default();
    let p2 = phys.third_order(0.02).unwrap();
    assert!(
        rel(p2.two_zeta(), num(&m["two_zeta_2pct"])) < 1e-5,
        "{}",
        p2.two_zeta()
    );
    // The printed value is off by far more than the tolerance: it is a misprint.
    assert!(rel(p2.two_zeta(), 0.485438) > 4e-3);
    let p12 = phys.third_order(0.012).unwrap();
    assert!(rel(p12.gain, num(&m["k_1_2pct"])) < 1e-5, "{}", p12.gain);
    // The "1.48 %" row is the formula at v = 1.4796 %: all three columns to 2e-4.
    let rows = r["table1"]["rows"].as_array().unwrap();
    let row = &rows[8];
    let p = phys.third_order(num(&m["v_of_148_row"])).unwrap();
    assert!(rel(p.time_constant, num(&row[1]) * 1e-4) < 2e-4);
    assert!(rel(p.two_zeta(), num(&row[2])) < 2e-4);
    assert!(rel(p.gain, num(&row[3])) < 2e-4);
}

#[test]
fn paper_tab_table1_comes_from_the_model() {
    // Changing a physical parameter changes the reproduced numbers.
    let base = paper::table1(&PhysicalParams::default()).unwrap();
    let heavier = paper::table1(&PhysicalParams {
        mass: 25.0,
        ..PhysicalParams::default()
    })
    .unwrap();
    let t = |r: &paper::Reproduction| r.rows[5].values[0].computed.unwrap();
    assert!(rel(t(&heavier), t(&base)) > 0.05);
    assert!(base.max_rel_error() < 5e-4);
    assert!(heavier.max_rel_error() > 1e-2);
}

#[test]
fn hurwitz_boundary_is_1_533_percent() {
    let v = PhysicalParams::default()
        .hurwitz_boundary()
        .unwrap()
        .unwrap();
    assert!((v * 100.0 - 1.533).abs() < 0.002, "v* = {} %", v * 100.0);
    let phys = PhysicalParams::default();
    assert!(phys.third_order(v - 1e-6).unwrap().is_hurwitz_stable());
    assert!(!phys.third_order(v + 1e-6).unwrap().is_hurwitz_stable());
    // At the paper's 1.48 % the margin is still positive.
    let m = phys.third_order(0.0148).unwrap().hurwitz_margin();
    assert!((m - 0.0075).abs() < 2e-4, "margin at 1.48 %: {m}");
}

#[test]
fn incompressible_limit() {
    let r = reference();
    let p = PhysicalParams::default().second_order(0.0).unwrap();
    assert_eq!(p.order, Order::Second);
    assert!(rel(p.gain, num(&r["independent"]["incompressible"]["K"])) < 1e-5);
    assert!(
        rel(
            p.time_constant,
            num(&r["independent"]["incompressible"]["T"])
        ) < 1e-3
    );
    // It is the β → 0 limit of the third order: T = lim 2ζ·T2.
    let tiny = PhysicalParams {
        oil_compressibility: 1e-16,
        ..PhysicalParams::default()
    }
    .third_order(0.0)
    .unwrap();
    assert!(rel(tiny.two_zeta() * tiny.time_constant, p.time_constant) < 1e-6);
}

#[test]
fn bad_input_is_a_clear_error() {
    let phys = PhysicalParams::default();
    for v in [1.0, 1.5, -0.01, f64::NAN, f64::INFINITY] {
        let e = phys.third_order(v).unwrap_err();
        assert!(e.to_string().contains("air volume ratio"), "{e}");
    }
    let bad = PhysicalParams { mass: -1.0, ..phys };
    assert!(matches!(
        bad.third_order(0.01),
        Err(SimError::OutOfRange { name: "mass m", .. })
    ));
    assert!(Plant::third(1000.0, 5e-4, -0.1).is_err());
    assert!(Plant::second(f64::NAN, 5e-4).is_err());
    assert!(Plant::second(1000.0, 0.0).is_err());
}
