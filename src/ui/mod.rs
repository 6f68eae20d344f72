//! The egui layer: draws the session ([`crate::session::Session`]) and forwards the
//! user's input. Nothing here computes physics.
//!
//! Its modules are private; what the tests and benchmarks use is re-exported here, as
//! egui_plot does (the app, the views they draw one by one, the palette and the font).
//!
//! - `app`: the eframe [`App`] and its frame.
//! - `bars`: the top bar (time controls), the tab picker and the status bar.
//! - `audio`: Listen, the run heard (Web Audio in the page, the system's device natively).
//! - `controls`: the control panel and the readouts.
//! - `plots`: the stacked time plots.
//! - `axis`: ticks and labels of every plot (1-2-5 steps, log axes); `legend`: legends
//!   that hide no data; `clip`: lines clipped to the view before they are dashed.
//! - `phase`: the 3D phase-space view and its 2D projections.
//! - `motion`: the hysteresis loop, the return map, the event log and the caption.
//! - `analysis`: the Paper tab, stability map, sweeps, describing function, Fit to data.
//! - `teach`: the lessons' picker and panel, and the question card; `scenes`: the
//!   lecturer's scenes dialog; `keys`: keyboard shortcuts and their overlay; `popup`: the
//!   dialogs and menus.
//! - `data_table`: the run's data as a table to read, opened from its plots.
//! - `embed`: an embedded page's messages from and to its parent page.
//! - `files`: every file that arrives (dropped, chosen); `export`: saving exported files
//!   (a file natively, a download in the browser).
//! - `theme`: fonts, theme and the series' colours.
//! - `web`: what only the browser has (the address bar, its clock, downloads).
//! - `hook`: the page's test hook, the session's report with what the UI knows.

mod a11y;
mod analysis;
mod app;
mod audio;
mod axis;
mod bars;
mod clip;
mod controls;
mod crash;
mod data_table;
mod embed;
mod export;
mod files;
mod hook;
mod keys;
mod legend;
mod motion;
mod phase;
mod plots;
mod popup;
mod scenes;
mod teach;
mod theme;
mod web;

pub use app::App;
pub use crash::install as install_crash_notice;
pub use export::{Note, png_bytes};
pub use hook::{FrameTimes, PageReport, PlotFrame};
pub use keys::{SHORTCUTS, Shortcut};
pub use motion::motion_ui;
pub use phase::{Curve, Drawing, phase_space_ui, projections_ui, view_3d};
pub use plots::{PlotCache, time_view};
pub use theme::{PALETTE, TEXT_FONT_FILE, fonts_with};
#[cfg(any(not(target_arch = "wasm32"), test))]
pub use theme::{TEXT_FONT, fonts};
pub use web::BrowserError;
