//! How the user looks at the run, persisted with the settings: the view mode (live or
//! instant), the slow-motion factor, the plots' options, the tab shown, the 3D view's
//! camera and how the run is heard. Plain data, no UI.

use serde::{Deserialize, Serialize};

use super::bench::Driving;
use super::choice::{Pace, PhaseAxes, Tab, ViewMode};
use super::listen::ListenPrefs;
use super::phase::Camera;
use super::settings::motion_time_scale;
use hydroservo_sim::Plant;

/// Slowest and fastest speed factors offered (simulated seconds per real second).
pub const SPEED_RANGE: (f64, f64) = (1e-6, 1.0);

/// The 3D phase-space view's camera and drawing options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
#[allow(
    clippy::struct_excessive_bools,
    reason = "each is a checkbox of the view"
)]
pub struct PhaseOptions {
    /// The camera.
    pub camera: Camera,
    /// Draw the trajectories' shadows on the three base planes.
    pub shadows: bool,
    /// Draw the bounding box.
    pub bounding_box: bool,
    /// Fade the far pieces.
    pub depth_cue: bool,
    /// Draw the switching surface ẋ = 0 and mark where the play closes.
    pub surface: bool,
    /// Which derivatives are plotted.
    pub axes: PhaseAxes,
}

impl Default for PhaseOptions {
    fn default() -> Self {
        Self {
            camera: Camera::isometric(),
            shadows: true,
            bounding_box: true,
            depth_cue: true,
            surface: false,
            axes: PhaseAxes::Paper,
        }
    }
}

/// View preferences, persisted with the settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
#[allow(
    clippy::struct_excessive_bools,
    reason = "each is a checkbox of the views"
)]
pub struct Prefs {
    /// Simulated seconds per real second in the live view (within [`SPEED_RANGE`]).
    pub speed: f64,
    /// Live or instant.
    pub mode: ViewMode,
    /// A parameter change continues the motion in progress instead of restarting it.
    pub keep_running: bool,
    /// Draw x_k(t) over x(t).
    pub show_xk: bool,
    /// Draw the following error x_a − x over x(t), when the run follows a command.
    pub show_error: bool,
    /// While playing, the plots follow the last `window` seconds.
    pub rolling: bool,
    /// Rolling window length (s); `None` picks 60 time scales of the loop's motion.
    pub window: Option<f64>,
    /// What the central area shows.
    pub tab: Tab,
    /// The phase-space view's camera and options.
    pub phase: PhaseOptions,
    /// While a slider is dragged, the runs it replaces stay drawn, fading.
    pub ghosts: bool,
    /// The projector look: light, high contrast, thicker lines.
    pub projector: bool,
    /// The high-contrast look: white on black, every control outlined (it wins over the
    /// projector look when both are on). The page turns it on at the start when the system
    /// asks for more contrast.
    pub high_contrast: bool,
    /// The scale of text and lines (egui's zoom factor), within [`SCALE_RANGE`].
    pub scale: f32,
    /// Listen: the run heard (off at every start).
    pub listen: ListenPrefs,
}

/// Smallest and largest scale of text and lines offered.
pub const SCALE_RANGE: (f32, f32) = (1.0, 2.5);

/// The speed factor (simulated s per real s) of a pace for the loop `plant`: about a
/// quarter, one or four of its oscillations a second (the oscillation's time taken as
/// 2π times [`motion_time_scale`]), within [`SPEED_RANGE`].
pub fn pace_speed(pace: Pace, plant: &Plant) -> f64 {
    let per_second = match pace {
        Pace::Slow => 0.25,
        Pace::Normal => 1.0,
        Pace::Fast => 4.0,
    };
    let period = 2.0 * std::f64::consts::PI * motion_time_scale(plant);
    (per_second * period).clamp(SPEED_RANGE.0, SPEED_RANGE.1)
}

impl Default for Prefs {
    /// Live at 0.01 (10 ms of motion per second), x_k shown, rolling window, time plots
    /// beside the isometric 3D view.
    fn default() -> Self {
        Self {
            speed: 0.01,
            mode: ViewMode::Live,
            keep_running: false,
            show_xk: true,
            show_error: false,
            rolling: true,
            window: None,
            tab: Tab::Both,
            phase: PhaseOptions::default(),
            ghosts: true,
            projector: false,
            high_contrast: false,
            scale: 1.0,
            listen: ListenPrefs::default(),
        }
    }
}

impl Prefs {
    /// What of these preferences drives the bench's run.
    pub fn driving(&self) -> Driving {
        Driving {
            mode: self.mode,
            keep_running: self.keep_running,
            ghosts: self.ghosts,
            speed: self.speed,
        }
    }

    /// The preferences with an out-of-range speed or window (a damaged store) replaced
    /// by usable values.
    #[must_use]
    pub fn sanitized(self) -> Self {
        Self {
            speed: if self.speed.is_finite() {
                self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1)
            } else {
                Self::default().speed
            },
            window: self.window.filter(|w| w.is_finite() && *w > 0.0),
            scale: if self.scale.is_finite() {
                self.scale.clamp(SCALE_RANGE.0, SCALE_RANGE.1)
            } else {
                1.0
            },
            listen: self.listen.sanitized(),
            ..self
        }
    }
}
