//! The egui layer: draws the session state ([`crate::session`]) and forwards the user's
//! input. Nothing here computes physics.
//!
//! - [`app`]: the eframe [`App`], panels, live loop, persistence and the shareable link.
//! - [`controls`]: the control panel and the readouts.
//! - [`plots`]: the stacked time plots.
//! - [`phase_view`]: the 3D phase-space view and its 2D projections.
//! - [`analysis_view`]: the Paper tab, stability map, sweeps and describing function.
//! - [`export`]: saving exported files (a file natively, a download in the browser).
//! - [`hook`]: the page's test hook, a report of what the app shows.

pub mod analysis_view;
pub mod app;
pub mod controls;
pub mod export;
pub mod hook;
pub mod phase_view;
pub mod plots;

pub use app::{App, Prefs, ViewMode};
