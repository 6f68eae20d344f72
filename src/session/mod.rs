//! The state of one session of the app, with no UI. [`Session`] holds it and owns every
//! computation the app makes; the egui layer ([`crate::ui`]) only draws it and forwards
//! the user's input, so all of the behaviour here is tested natively without a window.
//!
//! - What the user sets: [`settings`] (the scenario, validated), [`prefs`] (how it is
//!   shown), [`link`] (both as a shareable URL fragment), [`presets`] (the paper's cases).
//! - What is computed: [`live`] (the run shown, advanced frame by frame), [`readouts`]
//!   (limit cycle, critical values), [`pinned`] (runs kept for comparison), [`motion`]
//!   (reversals, hysteresis path, caption, ghosts), [`analysis`]
//!   (the analysis views' jobs) over [`studies`] (progressive computations and the
//!   studies' ranges), exported as [`table`]s (CSV).
//! - For drawing: [`decimate`] (thinning of time series) and [`phase`] (the axonometric
//!   camera, axis scaling, dash splitting and thinning of the phase-space view).
//! - Teaching: [`scene`] (scenes and sequences, their file and link codec), [`lessons`]
//!   (the app's own sequences), [`teach`] (following a sequence, predictions and their
//!   verdicts).
//! - [`keyed`]: the one caching rule (a value kept with the key it was computed for).

pub mod analysis;
pub mod decimate;
pub mod fit;
pub mod keyed;
pub mod lessons;
pub mod link;
pub mod live;
pub mod motion;
pub mod phase;
pub mod pinned;
pub mod prefs;
pub mod presets;
pub mod readouts;
pub mod scene;
pub mod settings;
mod state;
pub mod studies;
pub mod table;
pub mod teach;

pub use link::{AnalysisView, Link, LinkError, Tab};
pub use live::{Run, Status};
pub use prefs::{PhaseAxes, PhaseOptions, Prefs, ViewMode};
pub use readouts::Readouts;
pub use settings::{Integrator, Settings, StartBacklash};
pub use state::{INSTANT_CALLS_PER_FRAME, MAX_FRAME_DT, Session, Stored, THIS_RUN, sample_at};
