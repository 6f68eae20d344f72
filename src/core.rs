//! hydroservo's simulation core and session, with no user interface (the crate
//! `hydroservo-core`; the `hydroservo` crate re-exports both modules, so its paths are
//! `hydroservo::sim` and `hydroservo::session`).
//!
//! - [`sim`], the simulation core. It knows nothing of any user interface: it takes
//!   parameters in SI units and returns plain data.
//! - [`session`], the state of one session of the app (settings, shareable links,
//!   presets, the live run, the readouts), still without any UI dependency.
//!
//! It is a crate of its own so that the page builds it at full speed while the UI is
//! built for size (the web profile in Cargo.toml).

pub mod session;
pub mod sim;

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
