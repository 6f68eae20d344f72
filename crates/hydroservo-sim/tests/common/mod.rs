//! Shared helpers of the integration tests: the reference data in `tests/data`.

#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use serde_json::Value;

/// The reference figures (paper tables and the independent reference computation).
///
/// # Panics
/// If the file does not parse (a failed test).
pub fn reference() -> Value {
    let text = include_str!("../data/reference.json");
    serde_json::from_str(text).expect("tests/data/reference.json parses")
}

/// |a − b| / |b|.
#[allow(
    dead_code,
    reason = "each test file that shares these uses what it needs"
)]
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// A JSON number.
///
/// # Panics
/// If `v` is not a number (a failed test).
pub fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}
