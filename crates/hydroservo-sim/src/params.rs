//! Physical data of the servomechanism and the linear element it gives.
//!
//! The paper's Table 1 maps the air volume ratio v to the time constant T2, the damping
//! ratio ζ and the open-loop gain K of the third-order linear element
//! K/(s(T2²s² + 2ζT2s + 1)). With `K_Q = K_Q0/√(1−v)` (orifice flow ∝ ρ^−½, mixture density
//! ≈ (1−v)ρ0) and `D = B·K_Q + A10²·K_p`:
//!
//! ```text
//! K    = A10·K_Q·K_p / D
//! T2²  = m·V·β·K_p   / D
//! 2ζ   = (m·K_Q + B·V·β·K_p) / (D·T2)
//! β(v) = β0·(1 + r·p_a·E0/p0²) / (1 + r·p_a/p0),   r = v/(1−v),   E0 = 1/β0
//! ```
//!
//! β is the isothermal compressibility of the air–oil mixture at the working pressure p0.
//! The OCR'd paper garbles these formulas and misprints two data: the defaults here
//! (m = 20 kg, β0 = 5e-10 m²/N) are the values that reproduce Table 1 to its printed
//! precision; the paper prints "m = 2 kg" and "β0 = 5·10⁻⁸ m²/N". See [`crate::paper`].

use serde::{Deserialize, Serialize};

use super::SimError;
use super::roots;

/// The physical data of the servomechanism (the paper's "illustrative example", a copying
/// shaper with a two-edge valve and a single-rod cylinder). All fields SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PhysicalParams {
    /// Working (supply) pressure p0 (Pa). Paper: 20 bar.
    pub supply_pressure: f64,
    /// Larger piston area A10 (m²). The smaller area is A0 = A10/2; the formulas of
    /// Table 1 contain only A10 = 2·A0. Paper: 4e-3 m².
    pub piston_area: f64,
    /// Reduced mass of the moving parts m (kg). Paper prints 2 kg; 20 kg reproduces Table 1.
    pub mass: f64,
    /// Largest oil volume of the cylinder V (m³). Paper: 2.4e-4 m³.
    pub cylinder_volume: f64,
    /// Compressibility of pure oil β0 (m²/N = 1/Pa). Paper prints 5e-8; 5e-10 (bulk modulus
    /// 2 GPa) reproduces Table 1.
    pub oil_compressibility: f64,
    /// Viscous friction coefficient B (N·s/m). Paper: 1000.
    pub viscous_friction: f64,
    /// Atmospheric pressure p_a (Pa), at which the air volume ratio v is measured.
    pub atmospheric_pressure: f64,
    /// Negative overlap of the control valve ε0 (m). Paper: 100 µm. Sets the pressure gain
    /// K_p = p0/ε0.
    pub valve_overlap: f64,
    /// Speed amplification factor of the valve D0 (1/s). Paper: 1e3. Sets the flow gain
    /// K_Q0 = D0·A10.
    pub speed_gain: f64,
}

impl Default for PhysicalParams {
    /// The values that reproduce the paper's Table 1 (physics notes §2).
    fn default() -> Self {
        Self {
            supply_pressure: 2e6,
            piston_area: 4e-3,
            mass: 20.0,
            cylinder_volume: 2.4e-4,
            oil_compressibility: 5e-10,
            viscous_friction: 1000.0,
            atmospheric_pressure: 1e5,
            valve_overlap: 1e-4,
            speed_gain: 1e3,
        }
    }
}

/// Order of the linear element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Order {
    /// Incompressible oil: K/(s(Ts+1)).
    Second,
    /// Compressible oil: K/(s(T²s² + 2ζTs + 1)).
    Third,
}

impl Order {
    /// 2 or 3.
    pub fn number(self) -> u8 {
        match self {
            Self::Second => 2,
            Self::Third => 3,
        }
    }

    /// From 2 or 3.
    pub fn from_number(n: u8) -> Result<Self, SimError> {
        match n {
            2 => Ok(Self::Second),
            3 => Ok(Self::Third),
            _ => Err(SimError::Invalid(format!("order must be 2 or 3, got {n}"))),
        }
    }
}

/// The linear element of the loop: gain, time constant and (third order) damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    /// Second or third order.
    pub order: Order,
    /// Open-loop (velocity) gain K (1/s).
    pub gain: f64,
    /// Time constant T (s): T of K/(s(Ts+1)), or T2 of the third-order element.
    pub time_constant: f64,
    /// Damping ratio ζ (dimensionless). Unused for the second order.
    pub zeta: f64,
}

impl Plant {
    /// A second-order element K/(s(Ts+1)).
    pub fn second(gain: f64, time_constant: f64) -> Result<Self, SimError> {
        Self {
            order: Order::Second,
            gain,
            time_constant,
            zeta: 0.0,
        }
        .validated()
    }

    /// A third-order element K/(s(T²s² + 2ζTs + 1)).
    pub fn third(gain: f64, time_constant: f64, zeta: f64) -> Result<Self, SimError> {
        Self {
            order: Order::Third,
            gain,
            time_constant,
            zeta,
        }
        .validated()
    }

    /// Checks every field: K > 0, T > 0, ζ ≥ 0 (third order), all finite, and the
    /// nondimensional gain K·T within [1e-9, 1e9] (beyond that the loop is not a model of
    /// anything and the numbers lose meaning).
    pub fn validated(self) -> Result<Self, SimError> {
        SimError::positive("K", self.gain)?;
        SimError::positive("T", self.time_constant)?;
        if self.order == Order::Third {
            SimError::check(
                "zeta",
                self.zeta,
                |z| (0.0..=1e3).contains(&z),
                "0 ≤ ζ ≤ 1000",
            )?;
        }
        SimError::check(
            "K·T",
            self.gain * self.time_constant,
            |k| (1e-9..=1e9).contains(&k),
            "1e-9 ≤ K·T ≤ 1e9",
        )?;
        Ok(self)
    }

    /// 2ζ, the form Table 1 prints.
    pub fn two_zeta(&self) -> f64 {
        2.0 * self.zeta
    }

    /// The nondimensional gain k = K·T that, with ζ, fixes the shape of every solution.
    pub fn kt(&self) -> f64 {
        self.gain * self.time_constant
    }

    /// Hurwitz margin 2ζ − K·T of `T²s³ + 2ζTs² + s + K` (third order): positive iff the
    /// loop without backlash is asymptotically stable. The second-order loop
    /// `Ts² + s + K` is always stable: its margin is reported as +∞.
    pub fn hurwitz_margin(&self) -> f64 {
        match self.order {
            Order::Second => f64::INFINITY,
            Order::Third => self.two_zeta() - self.kt(),
        }
    }

    /// Whether the loop without backlash is asymptotically stable.
    pub fn is_hurwitz_stable(&self) -> bool {
        self.hurwitz_margin() > 0.0
    }
}

/// The mixture and valve quantities behind one row of Table 1.
struct Mixture {
    flow_gain: f64,
    compressibility: f64,
    denominator: f64,
}

impl PhysicalParams {
    /// Checks that every field is finite and positive.
    pub fn validated(self) -> Result<Self, SimError> {
        SimError::positive("supply pressure p0", self.supply_pressure)?;
        SimError::positive("piston area A10", self.piston_area)?;
        SimError::positive("mass m", self.mass)?;
        SimError::positive("cylinder volume V", self.cylinder_volume)?;
        SimError::positive("oil compressibility beta0", self.oil_compressibility)?;
        SimError::positive("viscous friction B", self.viscous_friction)?;
        SimError::positive("atmospheric pressure p_a", self.atmospheric_pressure)?;
        SimError::positive("valve overlap eps0", self.valve_overlap)?;
        SimError::positive("speed gain D0", self.speed_gain)?;
        Ok(self)
    }

    /// Pressure gain of the valve K_p = p0/ε0 (Pa/m).
    pub fn pressure_gain(&self) -> f64 {
        self.supply_pressure / self.valve_overlap
    }

    /// Flow gain of the valve for pure oil K_Q0 = D0·A10 (m²/s).
    pub fn flow_gain_pure(&self) -> f64 {
        self.speed_gain * self.piston_area
    }

    /// Compressibility β(v) of the air–oil mixture at p0 (1/Pa): isothermal air at the
    /// working pressure plus pure oil.
    ///
    /// ```
    /// # use hydroservo_sim::PhysicalParams;
    /// let p = PhysicalParams::default();
    /// assert_eq!(p.mixture_compressibility(0.0).unwrap(), p.oil_compressibility);
    /// assert!(p.mixture_compressibility(0.02).unwrap() > p.oil_compressibility);
    /// ```
    pub fn mixture_compressibility(&self, v: f64) -> Result<f64, SimError> {
        let v = check_air_ratio(v)?;
        let p = self.validated()?;
        let r = v / (1.0 - v);
        let e0 = 1.0 / p.oil_compressibility;
        let p0 = p.supply_pressure;
        let pa = p.atmospheric_pressure;
        Ok(p.oil_compressibility * (1.0 + r * pa * e0 / (p0 * p0)) / (1.0 + r * pa / p0))
    }

    fn mixture(&self, v: f64) -> Result<Mixture, SimError> {
        let compressibility = self.mixture_compressibility(v)?;
        let flow_gain = self.flow_gain_pure() / (1.0 - v).sqrt();
        let a = self.piston_area;
        let denominator = self.viscous_friction * flow_gain + a * a * self.pressure_gain();
        Ok(Mixture {
            flow_gain,
            compressibility,
            denominator,
        })
    }

    /// The third-order linear element at air volume ratio `v` (a fraction in [0, 1), not
    /// percent): Table 1 (T2, ζ, K).
    ///
    /// ```
    /// # use hydroservo_sim::PhysicalParams;
    /// let plant = PhysicalParams::default().third_order(0.02).unwrap();
    /// assert!((plant.time_constant - 5.467e-4).abs() < 1e-7); // Table 1: 5.467e-4 s
    /// assert!((plant.gain - 997.55).abs() < 0.1);             // Table 1: 997.55 1/s
    /// ```
    pub fn third_order(&self, v: f64) -> Result<Plant, SimError> {
        let mix = self.mixture(v)?;
        let kp = self.pressure_gain();
        let gain = self.piston_area * mix.flow_gain * kp / mix.denominator;
        let t2 =
            (self.mass * self.cylinder_volume * mix.compressibility * kp / mix.denominator).sqrt();
        let two_zeta = (self.mass * mix.flow_gain
            + self.viscous_friction * self.cylinder_volume * mix.compressibility * kp)
            / (mix.denominator * t2);
        Plant::third(gain, t2, 0.5 * two_zeta)
    }

    /// The second-order element K/(s(Ts+1)) of the incompressible limit β → 0 at air ratio
    /// `v` (which then only changes the flow gain through the density): T = m·K_Q/D, the
    /// limit of 2ζ·T2. At v = 0: K = 987.65 1/s, T = 2.469e-4 s. The paper prints K = 957,
    /// T = 2.39e-4 s for this case (same K/T = A10·K_p/m, flow gain 3.1 % lower; its source
    /// is not given).
    pub fn second_order(&self, v: f64) -> Result<Plant, SimError> {
        let mix = self.mixture(v)?;
        let gain = self.piston_area * mix.flow_gain * self.pressure_gain() / mix.denominator;
        let t = self.mass * mix.flow_gain / mix.denominator;
        Plant::second(gain, t)
    }

    /// The element of the given order at air ratio `v`.
    pub fn plant(&self, order: Order, v: f64) -> Result<Plant, SimError> {
        match order {
            Order::Second => self.second_order(v),
            Order::Third => self.third_order(v),
        }
    }

    /// The air volume ratio v* at which the third-order loop without backlash loses
    /// stability (Hurwitz margin 2ζ − K·T2 = 0), the smallest such v in [0, 0.999], or
    /// `None` if the margin keeps its sign on that range.
    ///
    /// With the defaults v* = 1.5328 %; the paper states 1.48 % (see [`crate::paper`]).
    pub fn hurwitz_boundary(&self) -> Result<Option<f64>, SimError> {
        let margin = |v: f64| self.third_order(v).map(|p| p.hurwitz_margin());
        // The margin is smooth in v; scan for the first sign change, then refine.
        let grid = 400;
        let v_max = 0.999;
        let mut lo = 0.0;
        let mut m_lo = margin(lo)?;
        for i in 1..=grid {
            let hi = v_max * f64::from(i) / f64::from(grid);
            let m_hi = margin(hi)?;
            if m_lo == 0.0 {
                return Ok(Some(lo));
            }
            if m_lo.signum() != m_hi.signum() {
                let root = roots::brent(|v| margin(v).unwrap_or(f64::NAN), lo, hi, 1e-15, 200)?;
                return Ok(Some(root));
            }
            lo = hi;
            m_lo = m_hi;
        }
        Ok(None)
    }
}

/// Checks an air volume ratio: finite, 0 ≤ v < 1 (a fraction, not percent).
pub fn check_air_ratio(v: f64) -> Result<f64, SimError> {
    SimError::check(
        "air volume ratio v",
        v,
        |v| (0.0..1.0).contains(&v),
        "0 ≤ v < 1 (a fraction: 0.02 is 2 %)",
    )
}
