//! The state of one session of the app, with no UI: what the user set ([`settings`]), the
//! paper's cases ([`presets`]), the run being shown ([`live`]), the analysis readouts
//! ([`readouts`]), the thinning of long series for drawing ([`decimate`]) and the geometry
//! of the phase-space view ([`phase`]), and the analysis views' progressive computations
//! and CSV tables ([`studies`]).
//!
//! The egui layer ([`crate::ui`]) only draws these and forwards the user's input, so all
//! of the behaviour here is tested natively without a window.

pub mod decimate;
pub mod live;
pub mod phase;
pub mod presets;
pub mod readouts;
pub mod settings;
pub mod studies;

pub use live::{Run, Status};
pub use readouts::Readouts;
pub use settings::{Integrator, LinkError, Settings, StartBacklash};
