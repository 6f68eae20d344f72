//! The simulation core: physical parameters, the loop model, two integrators and the
//! analyses of the paper.
//!
//! This is the crate `hydroservo-sim` (`crates/hydroservo-sim`), the bottom floor: it
//! depends on no other crate of the project and knows nothing of a user interface. The
//! page builds it at full speed (opt-level 3) while everything above it is built for size.
//! `hydroservo-core` (the fit and the session) and `hydroservo-cli` build on it; the app
//! re-exports it as `hydroservo::sim`.
//!
//! Units are SI throughout (m, s, Pa, kg). Internally the integrators work in the
//! nondimensional time τ = t/T, where T is the time constant of the linear element
//! (T2 for the third-order loop), so that every coefficient is of order one; conversions
//! happen at the boundary ([`Sample`], [`Event`]).
//!
//! Layout:
//! - [`params`]: physical data, the Table 1 formulas v → (T2, ζ, K), the Hurwitz boundary.
//! - [`model`]: the loop (second or third order) with the backlash in its feedback path;
//!   [`command`]: the command x_a(t) it follows (none, a step, a ramp, a sine).
//! - [`exact`] and [`rk4`]: the exact piecewise-linear propagator and the paper's RK4.
//! - [`simulate`](mod@simulate): trajectories with samples, an event log and a divergence guard;
//!   [`trajectory`]: what a run is asked for and gives (options, samples, events).
//! - [`analysis`]: limit cycles, critical initial displacement, critical amplitude.
//! - [`describing`]: the describing-function (harmonic balance) prediction.
//! - [`sweep`]: the same analyses over ranges of h, v and K·T.
//! - The fit (identification of h, v or K, T, ζ, and x0 from measured responses) is
//!   `hydroservo_core::fit`, a floor above this one.
//! - [`paper`]: the paper's printed tables as data, and their reproduction.
//! - [`speed`]: the core's speed figures, timed alike natively and in WebAssembly.

pub mod analysis;
pub mod command;
pub mod describing;
mod engine;
mod error;
pub mod exact;
pub mod model;
pub mod paper;
pub mod params;
pub mod rk4;
pub mod roots;
pub mod simulate;
pub mod speed;
pub mod sweep;
pub mod trajectory;

pub use command::Command;
pub use error::SimError;
pub use model::{InitialBacklash, Mode, Scenario};
pub use params::{Order, PhysicalParams, Plant};
pub use simulate::{
    Event, EventKind, Method, Rk4Backlash, Sample, SimOptions, StopReason, Trajectory, simulate,
};

// The unit tests also run on wasm32, in headless Chromium (scripts/test-wasm.sh).
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
