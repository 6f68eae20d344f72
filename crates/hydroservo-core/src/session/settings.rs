//! What the user has set: the scenario, the integrator and the run length, in SI units,
//! with validation and the conversion into the core's types. Their shareable URL form is
//! in [`super::link`].

use serde::{Deserialize, Serialize};

use hydroservo_sim::{
    Command, InitialBacklash, Method, Order, PhysicalParams, Plant, Rk4Backlash, Scenario,
    SimError, SimOptions,
};

/// How the backlash output x_k(0) is set at the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StartBacklash {
    /// x_k(0) = x0 − h: x0 was reached from below (the paper's choice).
    #[default]
    FromBelow,
    /// x_k(0) = x0 + h: x0 was reached from above.
    FromAbove,
    /// x_k(0) = x0: the play is centred on x0 (the gap is open).
    Centred,
}

impl StartBacklash {
    /// Every choice, in menu order.
    pub const ALL: [Self; 3] = [Self::FromBelow, Self::FromAbove, Self::Centred];

    /// Label for menus.
    pub fn label(self) -> &'static str {
        match self {
            Self::FromBelow => "from below: x_k(0) = x0 − h",
            Self::FromAbove => "from above: x_k(0) = x0 + h",
            Self::Centred => "centred: x_k(0) = x0",
        }
    }

    /// The rule for x_k(0), as an equation.
    pub fn rule(self) -> &'static str {
        match self {
            Self::FromBelow => "x_k(0) = x0 − h",
            Self::FromAbove => "x_k(0) = x0 + h",
            Self::Centred => "x_k(0) = x0",
        }
    }
}

/// The integrator the run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Integrator {
    /// Exact piecewise-linear propagation with located switchings.
    #[default]
    Exact,
    /// The paper's fixed-step RK4.
    Rk4,
}

impl Integrator {
    /// Label for menus.
    pub fn label(self) -> &'static str {
        match self {
            Self::Exact => "exact (matrix exponential)",
            Self::Rk4 => "RK4, fixed step (as in the paper)",
        }
    }
}

/// Valid ranges of the settings (SI). The sliders cover the useful part; the number boxes
/// accept the whole range.
pub mod limits {
    /// Backlash half-width h (m).
    pub const H: (f64, f64) = (0.0, 0.01);
    /// Air volume ratio v (fraction).
    pub const V: (f64, f64) = (0.0, 0.999);
    /// |x0| (m).
    pub const X0: f64 = 0.1;
    /// Simulated duration (s).
    pub const DURATION: (f64, f64) = (1e-4, 10.0);
    /// RK4 step (s).
    pub const DT: (f64, f64) = (1e-8, 1e-3);
    /// Manual gain K (1/s).
    pub const GAIN: (f64, f64) = (1e-3, 1e7);
    /// Manual time constant T (s).
    pub const TIME_CONSTANT: (f64, f64) = (1e-7, 10.0);
    /// Manual damping ratio ζ.
    pub const ZETA: (f64, f64) = (1e-3, 100.0);
}

/// Everything the user sets. SI units: m, s, fractions (v = 0.02 is 2 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Second order (incompressible oil) or third order (compressible).
    pub order: Order,
    /// Backlash half-width h (m).
    pub h: f64,
    /// Air volume ratio v (fraction).
    pub v: f64,
    /// Initial displacement x0 (m).
    pub x0: f64,
    /// Initial backlash state.
    pub start: StartBacklash,
    /// Use `gain`, `time_constant`, `zeta` instead of the values Table 1 gives for v.
    pub manual_plant: bool,
    /// Manual open-loop gain K (1/s).
    pub gain: f64,
    /// Manual time constant T (T2 for the third order) (s).
    pub time_constant: f64,
    /// Manual damping ratio ζ (third order).
    pub zeta: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// RK4 step (s).
    pub dt: f64,
    /// How RK4 applies the backlash inside a step.
    pub rk4_backlash: Rk4Backlash,
    /// Simulated duration (s).
    pub duration: f64,
    /// The physical data that Table 1's formulas turn into K, T, ζ.
    pub physical: PhysicalParams,
    /// The command x_a(t) the servo follows (none: the paper's release from x0).
    pub command: Command,
}

impl Default for Settings {
    /// The paper's third-order case at v = 2 %: h = 20 µm, x0 = 50 µm (inside the
    /// stability region, Fig. 13a).
    fn default() -> Self {
        let runs = hydroservo_sim::paper::PaperValues::Runs.plant();
        Self {
            order: Order::Third,
            h: 20e-6,
            v: 0.02,
            x0: 50e-6,
            start: StartBacklash::FromBelow,
            manual_plant: false,
            gain: runs.gain,
            time_constant: runs.time_constant,
            zeta: runs.zeta,
            integrator: Integrator::Exact,
            dt: 3e-5,
            rk4_backlash: Rk4Backlash::Clamp,
            duration: 0.03,
            physical: PhysicalParams::default(),
            command: Command::None,
        }
    }
}

/// The time scale of the loop's fastest motion (s): T/√(K·T) for the second order (the
/// engaged loop's natural period over 2π), T/∛(K·T) for the third, and never more than T.
pub fn motion_time_scale(plant: &Plant) -> f64 {
    let kt = plant.kt().max(1.0);
    match plant.order {
        Order::Second => plant.time_constant / kt.sqrt(),
        Order::Third => plant.time_constant / kt.cbrt(),
    }
}

/// Most samples a run keeps for display.
pub const MAX_DISPLAY_SAMPLES: f64 = 200_000.0;

impl Settings {
    /// The linear element: Table 1's at v, or the manual one.
    pub fn plant(&self) -> Result<Plant, SimError> {
        if self.manual_plant {
            match self.order {
                Order::Second => Plant::second(self.gain, self.time_constant),
                Order::Third => Plant::third(self.gain, self.time_constant, self.zeta),
            }
        } else {
            self.physical.validated()?.plant(self.order, self.v)
        }
    }

    /// Checks every field against [`limits`], naming the first bad one, and that they
    /// make a plant and a run the app can draw.
    pub fn validated(self) -> Result<Self, SimError> {
        let s = self.fields_checked()?;
        s.options_for(&s.plant()?)?;
        Ok(s)
    }

    /// Checks every field against [`limits`] and the command, naming the first bad one.
    fn fields_checked(self) -> Result<Self, SimError> {
        use limits::{DT, DURATION, GAIN, H, TIME_CONSTANT, V, X0, ZETA};
        let range = |name: &'static str, x: f64, (lo, hi): (f64, f64), what: &'static str| {
            SimError::check(name, x, |x| (lo..=hi).contains(&x), what)
        };
        range("backlash h", self.h, H, "0 ≤ h ≤ 10 mm")?;
        range("air volume ratio v", self.v, V, "0 ≤ v ≤ 99.9 %")?;
        range("x0", self.x0, (-X0, X0), "|x0| ≤ 100 mm")?;
        range(
            "duration",
            self.duration,
            DURATION,
            "0.1 ms ≤ duration ≤ 10 s",
        )?;
        range("RK4 step", self.dt, DT, "10 ns ≤ dt ≤ 1 ms")?;
        range("gain K", self.gain, GAIN, "1e-3 ≤ K ≤ 1e7 1/s")?;
        range(
            "time constant T",
            self.time_constant,
            TIME_CONSTANT,
            "0.1 µs ≤ T ≤ 10 s",
        )?;
        range("damping ratio ζ", self.zeta, ZETA, "0.001 ≤ ζ ≤ 100")?;
        self.command.validated()?;
        Ok(self)
    }

    /// The initial backlash state for the core: the family of starts (each a rule for
    /// x_k(0) given x0), which is what the run uses and what the critical x0 is of.
    pub fn initial_backlash(&self) -> InitialBacklash {
        match self.start {
            StartBacklash::FromBelow => InitialBacklash::FromBelow,
            StartBacklash::FromAbove => InitialBacklash::FromAbove,
            StartBacklash::Centred => InitialBacklash::Centred,
        }
    }

    /// The scenario to run.
    pub fn scenario(&self) -> Result<Scenario, SimError> {
        self.scenario_of(self.plant()?)
    }

    /// The scenario to run with the plant these settings make, computed once.
    fn scenario_of(&self, plant: Plant) -> Result<Scenario, SimError> {
        Scenario {
            plant,
            backlash: self.h,
            x0: self.x0,
            initial_backlash: self.initial_backlash(),
            command: self.command,
        }
        .validated()
    }

    /// The integrator for the core.
    pub fn method(&self) -> Method {
        match self.integrator {
            Integrator::Exact => Method::Exact,
            Integrator::Rk4 => Method::Rk4 {
                dt: self.dt,
                backlash: self.rk4_backlash,
            },
        }
    }

    /// Options of a displayed run: the output interval is a twentieth of the loop's
    /// fastest time scale ([`motion_time_scale`]) and a fortieth of a sine command's
    /// period, coarsened so that a run never exceeds [`MAX_DISPLAY_SAMPLES`] samples (a
    /// sine that then has fewer than four samples a period is refused by the core); for a
    /// sine, then shortened to divide the period.
    pub fn options_for(&self, plant: &Plant) -> Result<SimOptions, SimError> {
        let mut fine = motion_time_scale(plant) / 20.0;
        if let Command::Sine { frequency, .. } = self.command {
            fine = fine.min(1.0 / (40.0 * frequency));
            // The samples a run keeps: a sine too fast for them over the whole duration.
            let periods = self.duration * frequency;
            if periods * 4.0 > MAX_DISPLAY_SAMPLES {
                return Err(SimError::Invalid(format!(
                    "a sine command of {frequency} Hz over {} s is {periods:.0} periods, more \
                     than the {} samples a run keeps can draw at four a period: shorten the \
                     duration to at most {:.3e} s or lower the frequency",
                    self.duration,
                    MAX_DISPLAY_SAMPLES,
                    MAX_DISPLAY_SAMPLES / (4.0 * frequency)
                )));
            }
        }
        let mut interval = fine.max(self.duration / MAX_DISPLAY_SAMPLES);
        if let Command::Sine { frequency, .. } = self.command {
            // A whole number of intervals a period, so that one period's samples fall where
            // the one before's did and the steady state is judged sample against sample.
            let period = 1.0 / frequency;
            interval = period / (period / interval).floor().max(1.0);
        }
        SimOptions {
            duration: self.duration,
            sample_interval: interval,
            method: self.method(),
            ..SimOptions::default()
        }
        .validated(plant.time_constant)
    }

    /// The scenario and options together, validated.
    pub fn run_setup(&self) -> Result<(Scenario, SimOptions), SimError> {
        // The plant once: the checks of `validated` need it, and so do the scenario and
        // the options.
        let s = self.fields_checked()?;
        let plant = s.plant()?;
        let options = s.options_for(&plant)?;
        Ok((s.scenario_of(plant)?, options))
    }
}
