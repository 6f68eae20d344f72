//! hydroservo's simulation core and session, with no user interface (the crate
//! `hydroservo-core`; the `hydroservo` crate re-exports both modules, so its paths are
//! `hydroservo::sim` and `hydroservo::session`).
//!
//! - [`sim`], the simulation core. It knows nothing of any user interface: it takes
//!   parameters in SI units and returns plain data.
//! - [`session`], the state of one session of the app (settings, shareable links,
//!   presets, the live run, the readouts), still without any UI dependency.
//!
//! Three crates build in the page at their own optimisation (the web profile in
//! Cargo.toml): `hydroservo-sim` (the engine, at full speed), this one (the session and
//! the fit, for size, with the engine's speed kept where it runs) and `hydroservo` (the
//! UI, for size).

pub mod session;

/// The simulation core: the crate `hydroservo-sim` (the engine and the analyses, built at
/// full speed in the page) with the fit added here (built for size; it runs on a button,
/// not every frame).
pub mod sim {
    pub use hydroservo_sim::*;

    pub mod fit;
}

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
