//! The command the servo follows: x_a(t) (m), the input of the loop of the paper's Fig. 1.
//! The error is x_a − x_k and the loop reads
//!
//! ```text
//! third order:  T²·x''' + 2ζT·x'' + x' = K·(x_a(t) − x_k)
//! second order: T·x''   + x'           = K·(x_a(t) − x_k)
//! ```
//!
//! With no command (x_a ≡ 0) this is the paper's release from x0. A step, a ramp and a
//! sine are each the output of a small linear system, so between switchings of the
//! backlash the loop is still linear, and the exact method stays exact: the response to
//! the command is a particular solution in closed form (`Particular`) added to the
//! constant-forcing propagation.
//!
//! A command is written as one spec string, the same in a link and on the command line
//! ([`Command::parse`], [`Command::spec`]): `none`, `step:A`, `ramp:R`, `sine:A:F` (A in m,
//! R in m/s, F in Hz).

use serde::{Deserialize, Serialize};

use super::{Order, SimError};

/// The largest amplitude of a step or a sine (m): as the model's largest length, a
/// typing error beyond it.
pub const MAX_AMPLITUDE: f64 = 10.0;

/// The largest rate of a ramp (m/s): a typing error beyond it.
pub const MAX_RATE: f64 = 100.0;

/// The highest frequency of a sine (Hz).
pub const MAX_FREQUENCY: f64 = 1e6;

/// A command signal x_a(t), t ≥ 0 (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Command {
    /// No command: x_a ≡ 0, the paper's release from x0.
    #[default]
    None,
    /// x_a = A for t ≥ 0.
    Step {
        /// A (m).
        amplitude: f64,
    },
    /// x_a = R·t.
    Ramp {
        /// R (m/s).
        rate: f64,
    },
    /// x_a = A·sin(2πf·t).
    Sine {
        /// A (m).
        amplitude: f64,
        /// f (Hz).
        frequency: f64,
    },
}

/// Why a command spec could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// Not one of the kinds.
    #[error("“{0}” is not a command: expected none, step:A, ramp:R or sine:A:F (SI units)")]
    UnknownKind(String),
    /// The kind with the wrong number of values.
    #[error("a {kind} command takes {expected} (got “{spec}”)")]
    Values {
        /// The kind.
        kind: &'static str,
        /// What it takes.
        expected: &'static str,
        /// The spec as written.
        spec: String,
    },
    /// A value that is not a number.
    #[error("“{0}” in the command is not a number")]
    NotANumber(String),
    /// The values are numbers but out of range.
    #[error("{0}")]
    Invalid(#[from] SimError),
}

impl Command {
    /// The kinds, as a spec names them.
    pub const KINDS: [&'static str; 4] = ["none", "step", "ramp", "sine"];

    /// The kind's name in a spec.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Step { .. } => "step",
            Self::Ramp { .. } => "ramp",
            Self::Sine { .. } => "sine",
        }
    }

    /// x_a at t (s), in m.
    ///
    /// ```
    /// # use hydroservo_sim::Command;
    /// let c = Command::Sine { amplitude: 1e-4, frequency: 50.0 };
    /// assert!((c.at(0.005) - 1e-4).abs() < 1e-18);
    /// assert_eq!(Command::Ramp { rate: 0.01 }.at(0.5), 0.005);
    /// ```
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Self::None => 0.0,
            Self::Step { amplitude } => amplitude,
            Self::Ramp { rate } => rate * t,
            Self::Sine {
                amplitude,
                frequency,
            } => amplitude * (std::f64::consts::TAU * frequency * t).sin(),
        }
    }

    /// dx_a/dt at t (s), in m/s.
    pub fn rate_at(&self, t: f64) -> f64 {
        match *self {
            Self::None | Self::Step { .. } => 0.0,
            Self::Ramp { rate } => rate,
            Self::Sine {
                amplitude,
                frequency,
            } => {
                let w = std::f64::consts::TAU * frequency;
                amplitude * w * (w * t).cos()
            }
        }
    }

    /// Whether x_a changes with time (a ramp or a sine).
    pub fn varies(&self) -> bool {
        matches!(self, Self::Ramp { .. } | Self::Sine { .. })
    }

    /// The length the command moves the loop by (m): |A| for a step or a sine, |R|/K (the
    /// ramp's velocity error) for a ramp with gain `gain` (1/s); 0 without a command.
    pub fn length_scale(&self, gain: f64) -> f64 {
        match *self {
            Self::None => 0.0,
            Self::Step { amplitude } | Self::Sine { amplitude, .. } => amplitude.abs(),
            Self::Ramp { rate } => rate.abs() / gain.abs().max(f64::MIN_POSITIVE),
        }
    }

    /// Checks the values: |A| ≤ 10 m, |R| ≤ 100 m/s, 0 < f ≤ 1 MHz, each finite.
    pub fn validated(self) -> Result<Self, SimError> {
        match self {
            Self::None => {}
            Self::Step { amplitude } => {
                SimError::check(
                    "command amplitude",
                    amplitude,
                    |a| a.abs() <= MAX_AMPLITUDE,
                    "|A| ≤ 10 m",
                )?;
            }
            Self::Ramp { rate } => {
                SimError::check(
                    "command rate",
                    rate,
                    |r| r.abs() <= MAX_RATE,
                    "|R| ≤ 100 m/s",
                )?;
            }
            Self::Sine {
                amplitude,
                frequency,
            } => {
                SimError::check(
                    "command amplitude",
                    amplitude,
                    |a| a.abs() <= MAX_AMPLITUDE,
                    "|A| ≤ 10 m",
                )?;
                SimError::check(
                    "command frequency",
                    frequency,
                    |f| f > 0.0 && f <= MAX_FREQUENCY,
                    "0 < f ≤ 1 MHz",
                )?;
            }
        }
        Ok(self)
    }

    /// The command as a spec (`sine:0.0001:50`): its values in Rust's shortest round-trip
    /// form, so that [`Self::parse`] gives it back exactly.
    pub fn spec(&self) -> String {
        match *self {
            Self::None => "none".to_owned(),
            Self::Step { amplitude } => format!("step:{amplitude}"),
            Self::Ramp { rate } => format!("ramp:{rate}"),
            Self::Sine {
                amplitude,
                frequency,
            } => format!("sine:{amplitude}:{frequency}"),
        }
    }

    /// Reads a spec: `none`, `step:A`, `ramp:R`, `sine:A:F` (SI units), and checks it
    /// ([`Self::validated`]).
    ///
    /// ```
    /// # use hydroservo_sim::Command;
    /// let c = Command::parse("sine:1e-4:50").unwrap();
    /// assert_eq!(c, Command::Sine { amplitude: 1e-4, frequency: 50.0 });
    /// assert_eq!(Command::parse(&c.spec()), Ok(c));
    /// assert!(Command::parse("sine:1e-4").is_err());
    /// assert!(Command::parse("sine:1e-4:-5").is_err());
    /// ```
    pub fn parse(spec: &str) -> Result<Self, CommandError> {
        let spec = spec.trim();
        let mut parts = spec.split(':');
        let kind = parts.next().unwrap_or_default().trim();
        let values: Vec<&str> = parts.map(str::trim).collect();
        let numbers = |n: usize, kind: &'static str, expected: &'static str| {
            if values.len() != n {
                return Err(CommandError::Values {
                    kind,
                    expected,
                    spec: spec.to_owned(),
                });
            }
            values
                .iter()
                .map(|v| {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| CommandError::NotANumber((*v).to_owned()))
                })
                .collect::<Result<Vec<f64>, _>>()
        };
        let command = match kind {
            "none" => {
                numbers(0, "none", "no value")?;
                Self::None
            }
            "step" => Self::Step {
                amplitude: numbers(1, "step", "one value, its amplitude A (m)")?[0],
            },
            "ramp" => Self::Ramp {
                rate: numbers(1, "ramp", "one value, its rate R (m/s)")?[0],
            },
            "sine" => {
                let v = numbers(2, "sine", "two values, A (m) and f (Hz)")?;
                Self::Sine {
                    amplitude: v[0],
                    frequency: v[1],
                }
            }
            other => return Err(CommandError::UnknownKind(other.to_owned())),
        };
        Ok(command.validated()?)
    }

    /// The command in the nondimensional time τ = t/T of the engines, for a loop of time
    /// constant `t_scale` (s).
    pub(crate) fn nondimensional(&self, t_scale: f64) -> NdCommand {
        match *self {
            Self::None => NdCommand::None,
            Self::Step { amplitude } => NdCommand::Step { a: amplitude },
            Self::Ramp { rate } => NdCommand::Ramp {
                rho: rate * t_scale,
            },
            Self::Sine {
                amplitude,
                frequency,
            } => NdCommand::Sine {
                a: amplitude,
                w: std::f64::consts::TAU * frequency * t_scale,
            },
        }
    }
}

/// A command in τ: x_a(τ) in m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) enum NdCommand {
    #[default]
    None,
    Step {
        a: f64,
    },
    /// x_a = ρ·τ.
    Ramp {
        rho: f64,
    },
    /// x_a = a·sin(ω·τ).
    Sine {
        a: f64,
        w: f64,
    },
}

impl NdCommand {
    /// x_a(τ).
    #[inline]
    pub fn value(&self, tau: f64) -> f64 {
        match *self {
            Self::None => 0.0,
            Self::Step { a } => a,
            Self::Ramp { rho } => rho * tau,
            Self::Sine { a, w } => a * (w * tau).sin(),
        }
    }

    /// dx_a/dτ.
    #[inline]
    pub fn rate(&self, tau: f64) -> f64 {
        match *self {
            Self::None | Self::Step { .. } => 0.0,
            Self::Ramp { rho } => rho,
            Self::Sine { a, w } => a * w * (w * tau).cos(),
        }
    }

    /// Whether x_a changes with τ.
    pub fn varies(&self) -> bool {
        matches!(self, Self::Ramp { .. } | Self::Sine { .. })
    }

    /// x_a of a command that does not change with τ (0 without one, a for a step);
    /// `None` for a ramp or a sine. What the integrators' paths for such a command hold
    /// fixed.
    pub fn held(&self) -> Option<f64> {
        match *self {
            Self::None => Some(0.0),
            Self::Step { a } => Some(a),
            Self::Ramp { .. } | Self::Sine { .. } => None,
        }
    }

    /// The angular frequency (rad per τ) of a sine, else 0.
    pub fn omega(&self) -> f64 {
        match *self {
            Self::Sine { w, .. } => w,
            _ => 0.0,
        }
    }
}

/// A particular solution of one mode of the loop driven by k·x_a(τ): the state
/// p(τ) = (x, x_τ, x_ττ) that satisfies the mode's equation with the command as its only
/// input. The full motion is this plus the mode's constant-forcing motion.
///
/// - A ramp x_a = ρ·(τ0 + σ), σ = τ − τ0 (its constant part ρ·τ0 goes with the forcing):
///   engaged, x_p = ρσ − ρ/k (the velocity error); in the gap (no feedback) third order
///   x_p = kρ(σ²/2 − 2ζσ), second order x_p = kρ(σ²/2 − σ).
/// - A sine x_a = a·sin(ωτ): x_p = Im(G(jω)·a·e^{jωτ}) with G = k/(D + k) engaged and
///   k/D in the gap, D(s) = s³ + 2ζs² + s (third order) or s² + s (second).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Particular {
    /// No varying command (none or a step): p ≡ 0.
    Zero,
    /// A ramp, from τ0: p(σ) = c0 + c1·σ + c2·σ² per component.
    Ramp { tau0: f64, c: [[f64; 3]; 3] },
    /// A sine: p(τ) = re·sin(ωτ) + im·cos(ωτ) per component.
    Sine { w: f64, re: [f64; 3], im: [f64; 3] },
}

impl Particular {
    /// The particular solution of the mode with feedback `engaged` of the loop
    /// (`order`, k, 2ζ) driven by `cmd`, for a ramp counted from `tau0`. A sine exactly
    /// at a resonance of the mode (the loop on its stability boundary) gets an amplitude
    /// beyond any bound: the run stops as diverged.
    pub fn new(
        order: Order,
        k: f64,
        two_zeta: f64,
        engaged: bool,
        cmd: NdCommand,
        tau0: f64,
    ) -> Self {
        let third = order == Order::Third;
        match cmd {
            NdCommand::None | NdCommand::Step { .. } => Self::Zero,
            NdCommand::Ramp { rho } => {
                // Rows: x, x_τ, x_ττ; columns: the coefficients of 1, σ, σ².
                let c = if engaged {
                    [[-rho / k, rho, 0.0], [rho, 0.0, 0.0], [0.0; 3]]
                } else {
                    let lag = if third { two_zeta } else { 1.0 };
                    let kr = k * rho;
                    [
                        [0.0, -lag * kr, 0.5 * kr],
                        [-lag * kr, kr, 0.0],
                        [if third { kr } else { 0.0 }, 0.0, 0.0],
                    ]
                };
                Self::Ramp { tau0, c }
            }
            NdCommand::Sine { a, w } => {
                use nalgebra::Complex;
                let s = Complex::new(0.0, w);
                let d = if third {
                    s * s * s + s * s * two_zeta + s
                } else {
                    s * s + s
                };
                let den = if engaged { d + k } else { d };
                let den = if den.norm() > 0.0 {
                    den
                } else {
                    Complex::new(f64::MIN_POSITIVE, 0.0)
                };
                // x_p = Im(g·e^{jωτ}), its derivatives Im((jω)^n·g·e^{jωτ}).
                let g = Complex::new(k * a, 0.0) / den;
                let derivs = [g, s * g, s * s * g];
                let mut re = [0.0; 3];
                let mut im = [0.0; 3];
                for (n, z) in derivs.iter().enumerate() {
                    // Im((zr + i zi)(cos + i sin)) = zr·sin + zi·cos.
                    re[n] = z.re;
                    im[n] = z.im;
                }
                if !third {
                    re[2] = 0.0;
                    im[2] = 0.0;
                }
                Self::Sine { w, re, im }
            }
        }
    }

    /// p at τ.
    #[inline]
    pub fn at(&self, tau: f64) -> [f64; 3] {
        match self {
            Self::Zero => [0.0; 3],
            Self::Ramp { tau0, c } => {
                let sg = tau - tau0;
                [0, 1, 2].map(|i| c[i][0] + sg * (c[i][1] + sg * c[i][2]))
            }
            Self::Sine { w, re, im } => {
                let (sn, cs) = (w * tau).sin_cos();
                [0, 1, 2].map(|i| re[i] * sn + im[i] * cs)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: every spec reads back to the command it was written from; bad specs are
    /// refused by what is wrong.
    #[test]
    fn specs_round_trip_and_refuse() {
        for c in [
            Command::None,
            Command::Step { amplitude: -2.5e-5 },
            Command::Ramp { rate: 1e-3 },
            Command::Sine {
                amplitude: 1e-4,
                frequency: 123.456,
            },
        ] {
            assert_eq!(Command::parse(&c.spec()), Ok(c), "{}", c.spec());
        }
        assert!(matches!(
            Command::parse("square:1"),
            Err(CommandError::UnknownKind(_))
        ));
        assert!(matches!(
            Command::parse("step"),
            Err(CommandError::Values { kind: "step", .. })
        ));
        assert!(matches!(
            Command::parse("ramp:fast"),
            Err(CommandError::NotANumber(_))
        ));
        assert!(matches!(
            Command::parse("sine:1e-4:0"),
            Err(CommandError::Invalid(_))
        ));
        assert!(matches!(
            Command::parse("step:NaN"),
            Err(CommandError::NotANumber(_))
        ));
        assert!(matches!(
            Command::parse("step:11"),
            Err(CommandError::Invalid(_))
        ));
    }

    /// Contract: each particular solution satisfies its mode's equation: the residual of
    /// x''' + 2ζx'' + x' (+ k·x engaged) − k·x_a (third order; second likewise), by
    /// finite differences of p, is at rounding level.
    #[test]
    fn particular_solutions_satisfy_their_modes() {
        let (k, tz) = (0.55, 0.48);
        for order in [Order::Third, Order::Second] {
            for engaged in [true, false] {
                for cmd in [
                    NdCommand::Ramp { rho: 2e-6 },
                    NdCommand::Sine { a: 3e-5, w: 0.7 },
                    NdCommand::Sine { a: 3e-5, w: 7.0 },
                ] {
                    let tau0 = 1.3;
                    let p = Particular::new(order, k, tz, engaged, cmd, tau0);
                    // The input the particular carries: the ramp's part from τ0.
                    let input = |tau: f64| match cmd {
                        NdCommand::Ramp { rho } => rho * (tau - tau0),
                        _ => cmd.value(tau),
                    };
                    for tau in [1.3, 2.0, 5.5] {
                        let s = p.at(tau);
                        let d = 1e-4;
                        let ds = |t: f64| p.at(t);
                        let (sp, sm) = (ds(tau + d), ds(tau - d));
                        // The components are each other's derivatives.
                        let x1 = (sp[0] - sm[0]) / (2.0 * d);
                        assert!((x1 - s[1]).abs() < 1e-9 * (1.0 + s[1].abs()), "{order:?}");
                        let fb = if engaged { k * s[0] } else { 0.0 };
                        let residual = match order {
                            Order::Third => {
                                let x3 = (sp[2] - sm[2]) / (2.0 * d);
                                x3 + tz * s[2] + s[1] + fb - k * input(tau)
                            }
                            Order::Second => {
                                let x2 = (sp[1] - sm[1]) / (2.0 * d);
                                x2 + s[1] + fb - k * input(tau)
                            }
                        };
                        let scale = k * input(tau).abs().max(1e-5);
                        assert!(
                            residual.abs() < 1e-6 * scale,
                            "{order:?} engaged {engaged} {cmd:?} at {tau}: {residual}"
                        );
                    }
                }
            }
        }
    }
}
