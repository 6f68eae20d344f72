//! hydroservo: a hydraulic positional servomechanism with hysteresis backlash and
//! air-in-oil compressibility, after Tran Van Dac's "Digital simulation of hydraulic
//! positional servomechanism considering the hysteresis backlash and the hydraulic fluid
//! compressibility".
//!
//! Three layers:
//! - [`sim`], the simulation core. It knows nothing of any user interface: it takes
//!   parameters in SI units and returns plain data.
//! - [`session`], the state of one session of the app (settings, shareable links,
//!   presets, the live run, the readouts), still without any UI dependency.
//! - [`ui`], the egui/eframe app drawn over the session, for the web and the desktop.
//!
//! The first two are the crate `hydroservo-core` (its root is `src/core.rs`, its manifest
//! `core/Cargo.toml`), whose `sim` is the crate `hydroservo-sim` (the engine, root
//! `src/sim/mod.rs`, manifest `sim/Cargo.toml`) with the fit added. The page builds the
//! engine at full speed and the rest, this crate too, for size.
//!
//! `cli` is the command-line program `hydroservo-cli` over the first two, compiled natively
//! only: the page carries no command-line parser.

#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
pub use hydroservo_core::{session, sim};
pub mod ui;

pub use ui::App;

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
