//! The unit tests of the paper's reproduction: K·T for an amplitude ratio, Table 3 as
//! meant.

use super::*;
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

/// Contract: the K·T found for a ratio gives a limit cycle of that ratio, to the
/// search's 1e-12 in K·T (so 1e-9 in A/h at most), over ratios from near the
/// threshold to far above the paper's; ratios out of range are refused.
#[test]
fn kt_for_ratio_gives_the_asked_cycle() {
    for ratio in [1.5, 4.0, 48.1339, 700.0] {
        let kt = kt_for_ratio(ratio).unwrap();
        let a = analysis::limit_cycle(&Plant::second(kt, 1.0).unwrap(), 1.0, Method::Exact)
            .unwrap()
            .cycle
            .unwrap()
            .amplitude;
        assert!((a - ratio).abs() < 1e-9 * ratio, "A/h = {a} for {ratio}");
    }
    assert!(kt_for_ratio(1.0).is_err());
    assert!(kt_for_ratio(f64::NAN).is_err());
}

/// Contract: Table 3 as meant is ten times the printed amplitudes, and so read it is
/// the model's limit cycle at K·T ≈ 1488 to 1 % on every row (as printed it is off by
/// a factor of ten).
#[test]
fn table3_is_meant_ten_times_larger() {
    let plant = second_order_runs().unwrap();
    for ([h, printed], [h2, meant]) in TABLE3.into_iter().zip(table3_as_meant()) {
        assert_eq!((h, meant), (h2, printed * TABLE3_MISPRINT));
        let model = analysis::limit_cycle(&plant, h * 1e-6, Method::Exact)
            .unwrap()
            .cycle
            .unwrap()
            .amplitude
            * 1e6;
        assert!(
            (meant - model).abs() < 0.01 * model,
            "h = {h}: {meant} against {model}"
        );
        assert!((printed - model).abs() > 0.5 * model, "h = {h}");
    }
}
