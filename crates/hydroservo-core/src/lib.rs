//! hydroservo's identification and session, with no user interface (the crate
//! `hydroservo-core`, on the engine `hydroservo-sim`).
//!
//! - [`fit`]: identification of h, v (or K, T, ζ) and x0 from measured responses: one
//!   record or several together, honest deviations, profile intervals, experiment design.
//! - [`session`]: the state of one session of the app (settings, shareable links,
//!   presets, the live run, the readouts, the analysis views' jobs, the lessons), still
//!   without any UI dependency.
//! - [`sound`]: the run as sound (Listen, the WAV) and the plots played as pitch.
//! - [`parallel`]: independent items on every core natively (the page runs them in turn).
//!
//! The page builds this crate for size (the web profile in the workspace's Cargo.toml);
//! the engine under it keeps full speed, since it is where the time goes. The app
//! re-exports both modules (`hydroservo::fit`, `hydroservo::session`), and the command
//! line (`hydroservo-cli`) is built on this crate and the engine alone.

pub mod fit;
pub mod parallel;
pub mod session;
pub mod sound;

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
