//! The loop: a linear element with a hysteresis backlash (play operator) of half-width h
//! in its feedback path.
//!
//! Third order: `T²·x''' + 2ζT·x'' + x' + K·x_k = 0`; second order: `T·x'' + x' + K·x_k = 0`.
//! `x` is the controlled position and `x_k` the output of the backlash whose input is `x`.
//! The backlash has three modes:
//! - [`Mode::Up`]: pushed from below, `x_k = x − h`, while `x' ≥ 0`;
//! - [`Mode::Down`]: pushed from above, `x_k = x + h`, while `x' ≤ 0`;
//! - [`Mode::Gap`]: the play is open, `x_k` constant, while `|x − x_k| < h`.
//!
//! Up or Down → Gap at a reversal of `x`; Gap → Up when `x − x_k` reaches `+h`, Gap → Down
//! when it reaches `−h`. The output `x_k` is continuous, so the state (x, x', x'') is
//! continuous across every switching.
//!
//! The paper's Dirac-impulse input is the initial state `x(0) = x0`, `x'(0) = x''(0) = 0`
//! with the backlash arrived at x0 from below, `x_k(0) = x0 − h` ([`InitialBacklash::FromBelow`],
//! the default). The initial backlash state changes the results a lot (the critical x0 at
//! v = 2 % is 5.655·h from below but 4.262·h from above), so it is always a parameter.

use serde::{Deserialize, Serialize};

use super::command::Command;

use super::{Plant, SimError};

/// The mode of the backlash.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Mode {
    /// Engaged from below: `x_k = x − h`.
    Up,
    /// Engaged from above: `x_k = x + h`.
    Down,
    /// Play open: `x_k` held.
    Gap,
}

impl Mode {
    /// A short lowercase name: "up", "down", "gap".
    pub fn name(self) -> &'static str {
        match self {
            Self::Up => "up",
            Self::Down => "down",
            Self::Gap => "gap",
        }
    }
}

/// The initial state of the backlash.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum InitialBacklash {
    /// `x_k(0) = x0 − h`: x0 was reached from below (the paper's choice, confirmed by its
    /// Table 4).
    #[default]
    FromBelow,
    /// `x_k(0) = x0 + h`: x0 was reached from above.
    FromAbove,
    /// `x_k(0) = x0`: the play is centred on x0 (the gap is open).
    Centred,
    /// `x_k(0)` given (m), within `[x0 − h, x0 + h]`.
    Output(f64),
}

/// Everything that defines one run: the plant, the backlash and the initial state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// The linear element.
    pub plant: Plant,
    /// Half-width of the backlash h (m). Zero means no backlash (a linear loop).
    pub backlash: f64,
    /// Initial displacement x0 (m); the initial velocity and acceleration are zero.
    pub x0: f64,
    /// Initial state of the backlash.
    pub initial_backlash: InitialBacklash,
    /// The command x_a(t) the loop follows ([`Command::None`]: the paper's release).
    #[serde(default)]
    pub command: Command,
}

/// The largest |h| and |x0| accepted (m). The model is homogeneous, so this only guards
/// against values that are certainly typing errors.
pub const MAX_LENGTH: f64 = 10.0;

impl Scenario {
    /// A scenario with the paper's initial backlash state (from below).
    pub fn new(plant: Plant, backlash: f64, x0: f64) -> Self {
        Self {
            plant,
            backlash,
            x0,
            initial_backlash: InitialBacklash::FromBelow,
            command: Command::None,
        }
    }

    /// The same scenario following `command`.
    #[must_use]
    pub fn with_command(self, command: Command) -> Self {
        Self { command, ..self }
    }

    /// Checks the scenario: a valid plant, 0 ≤ h ≤ 10 m, |x0| ≤ 10 m, an initial
    /// backlash output within `[x0 − h, x0 + h]`, and a valid command.
    pub fn validated(self) -> Result<Self, SimError> {
        self.plant.validated()?;
        self.command.validated()?;
        SimError::check(
            "backlash h",
            self.backlash,
            |h| (0.0..=MAX_LENGTH).contains(&h),
            "0 ≤ h ≤ 10 m",
        )?;
        SimError::check("x0", self.x0, |x| x.abs() <= MAX_LENGTH, "|x0| ≤ 10 m")?;
        if let InitialBacklash::Output(xk) = self.initial_backlash {
            SimError::check("x_k(0)", xk, |_| true, "")?;
            let tol = 1e-12 * (self.backlash + self.x0.abs());
            if (xk - self.x0).abs() > self.backlash + tol {
                return Err(SimError::Invalid(format!(
                    "x_k(0) = {xk} m is outside [x0 − h, x0 + h] = [{}, {}] m",
                    self.x0 - self.backlash,
                    self.x0 + self.backlash
                )));
            }
        }
        Ok(self)
    }

    /// The initial backlash output `x_k(0)` (m).
    pub fn initial_output(&self) -> f64 {
        match self.initial_backlash {
            InitialBacklash::FromBelow => self.x0 - self.backlash,
            InitialBacklash::FromAbove => self.x0 + self.backlash,
            InitialBacklash::Centred => self.x0,
            InitialBacklash::Output(xk) => xk,
        }
    }

    /// The length scale of the run, max(h, |x0|, the command's length) (m; see
    /// [`Command::length_scale`]), or 1 m if all are zero.
    pub fn length_scale(&self) -> f64 {
        let s = self
            .backlash
            .max(self.x0.abs())
            .max(self.command.length_scale(self.plant.gain));
        if s > 0.0 { s } else { 1.0 }
    }
}
