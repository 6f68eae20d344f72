//! The egui layer: draws the session state ([`crate::session`]) and forwards the user's
//! input. Nothing here computes physics.
//!
//! - [`app`]: the eframe [`App`], panels, live loop, persistence and the shareable link.
//! - [`controls`]: the control panel and the readouts.
//! - [`plots`]: the stacked time plots.

pub mod app;
pub mod controls;
pub mod plots;

pub use app::{App, Prefs, ViewMode};
