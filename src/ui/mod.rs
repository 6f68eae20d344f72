//! The egui layer: draws the session ([`crate::session::Session`]) and forwards the
//! user's input. Nothing here computes physics.
//!
//! - [`app`]: the eframe [`App`] and its frame.
//! - [`bars`]: the top bar (time controls), the tab picker and the status bar.
//! - [`controls`]: the control panel and the readouts.
//! - [`plots`]: the stacked time plots.
//! - [`axis`]: ticks and labels of every plot (1-2-5 steps, log axes); [`legend`]:
//!   legends that hide no data; [`clip`]: lines clipped to the view before they are
//!   dashed.
//! - [`phase`]: the 3D phase-space view and its 2D projections.
//! - [`motion`]: the hysteresis loop, the return map, the event log and the caption.
//! - [`analysis`]: the Paper tab, stability map, sweeps and describing function.
//! - [`teach`]: the lessons' picker and panel, and the question card; [`scenes`]: the
//!   lecturer's scenes dialog; [`keys`]: keyboard shortcuts and their overlay.
//! - [`export`]: saving exported files (a file natively, a download in the browser).
//! - [`theme`]: fonts, theme and the series' colours.
//! - [`web`]: what only the browser has (the address bar, its clock, downloads).
//! - [`hook`]: the page's test hook, a report of what the app shows.

pub mod analysis;
pub mod app;
pub mod axis;
pub mod bars;
pub mod clip;
pub mod controls;
pub mod export;
pub mod files;
pub mod hook;
pub mod keys;
pub mod legend;
pub mod motion;
pub mod phase;
pub mod plots;
pub mod popup;
pub mod scenes;
pub mod teach;
pub mod theme;
pub mod web;

pub use app::App;
