//! The state of one session of the app, with no UI. [`Session`] holds it and owns every
//! computation the app makes; the egui layer (`hydroservo_core::ui`) only draws it and forwards
//! the user's input, so all of the behaviour here is tested natively without a window.
//!
//! [`Session`] is a thin front over three parts, each owning its state and its verbs:
//! - [`bench`](mod@bench): the scenario set up and what is made of it: [`settings`] (validated),
//!   [`run`] (the run shown, live or instant), [`readouts`] (limit cycle, critical values),
//!   [`pinned`] (runs kept for comparison), [`motion`] (reversals, hysteresis path,
//!   caption, ghosts), the cursor.
//! - [`view`]: how it is looked at: [`prefs`] (tab, mode, speed, plot and 3D options,
//!   look), the panels, [`analysis`] (the analysis views, their jobs over [`studies`] and
//!   [`progressive`] computations, and [`fit`], the Fit to data view), the notice.
//! - [`teach`]: the sequence followed (a lesson of [`lessons`], a lecture, a shared one),
//!   the questions' answer key, the lecturer's scenes; over [`scene`] (scenes and
//!   sequences, their file and link codec).
//!
//! Around them: [`link`] (the shareable URL fragment), [`choice`] (the short lists picked
//! from), [`presets`] (the paper's cases), [`file`](mod@file) (files that arrive), [`report`] (what
//! the page's test hook reports), [`table`] (CSV exports), [`decimate`] and [`phase`]
//! (thinning, the axonometric camera, dash splitting), and [`keyed`], the one caching
//! rule (a value kept with the key it was computed for).

pub mod analysis;
pub mod bench;
pub mod choice;
pub mod decimate;
pub mod describe;
pub mod embed;
pub mod file;
pub mod fit;
pub mod keyed;
pub mod lessons;
pub mod link;
pub mod listen;
pub mod motion;
pub mod mystery;
pub mod phase;
pub mod pinned;
pub mod prefs;
pub mod presets;
pub mod progressive;
pub mod readouts;
pub mod report;
pub mod run;
pub mod scene;
pub mod settings;
mod state;
pub mod studies;
pub mod table;
pub mod teach;
pub mod tracking;
pub mod view;

pub use bench::{Bench, Driving, INSTANT_CALLS_PER_FRAME, MAX_FRAME_DT, THIS_RUN};
pub use choice::{AnalysisView, Pace, PhaseAxes, Tab, ViewMode};
pub use link::{Link, LinkError};
pub use prefs::{PhaseOptions, Prefs};
pub use readouts::Readouts;
pub use run::{Run, Status, sample_at};
pub use settings::{Integrator, Settings, StartBacklash};
pub use state::{Session, Stored};
pub use teach::Teaching;
pub use view::View;
