//! hydroservo: a hydraulic positional servomechanism with hysteresis backlash and
//! air-in-oil compressibility, after Tran Van Dac's "Digital simulation of hydraulic
//! positional servomechanism considering the hysteresis backlash and the hydraulic fluid
//! compressibility".
//!
//! Three floors, each a crate of its own (the two below in `crates/`, this one at the top),
//! each knowing only the ones below:
//! - [`sim`], the engine (the crate `hydroservo-sim`). It knows nothing of any user
//!   interface: it takes parameters in SI units and returns plain data.
//! - [`fit`] and [`session`] (the crate `hydroservo-core`): identification from measured
//!   responses, and the state of one session of the app (settings, shareable links,
//!   presets, the live run, the readouts), still without any UI dependency; [`sound`]
//!   (the same crate): a run as sound, what Listen plays.
//! - [`ui`], this crate: the egui/eframe app drawn over the session, for the web and the
//!   desktop.
//!
//! The command line, `hydroservo-cli`, is a crate of its own on the first two floors
//! (`crates/hydroservo-cli`), so that it compiles no GUI.
//!
//! The page builds the engine at full speed and the rest, this crate too, for size.

pub use hydroservo_core::{fit, session, sound};
pub use hydroservo_sim as sim;
pub mod ui;

pub use ui::App;

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
