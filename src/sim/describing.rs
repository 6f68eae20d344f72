//! The describing function of the backlash and the harmonic-balance prediction.
//!
//! For a backlash of half-width h driven by x = A·sin ωt (A > h), with a = A/h and
//! `b = 1 − 2/a`:
//!
//! ```text
//! Re N = [π/2 + asin(b) + b·√(1 − b²)] / π
//! Im N = −(4/(π·a))·(1 − 1/a)
//! ```
//!
//! Harmonic balance `1 + N(A)·G(jω) = 0` with the linear element G predicts the amplitude
//! and frequency of periodic orbits. It overestimates amplitudes by about 1–3 % and gets
//! periods within about 1 %; in the second-order loop it also has a spurious root near
//! A ≈ h that the exact map does not have.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::{Order, Plant, SimError, roots};

/// N(a) for the amplitude ratio a = A/h > 1.
///
/// ```
/// # use hydroservo::sim::describing::backlash_df;
/// let n = backlash_df(1e6);          // large amplitude: the backlash is transparent
/// assert!((n.re - 1.0).abs() < 1e-3 && n.im.abs() < 1e-5);
/// let n = backlash_df(2.0);
/// assert!((n.re - 0.5).abs() < 1e-12 && (n.im + 1.0 / std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn backlash_df(a: f64) -> Complex<f64> {
    use std::f64::consts::PI;
    if a <= 1.0 {
        return Complex::new(0.0, 0.0);
    }
    let b = 1.0 - 2.0 / a;
    let re = (PI / 2.0 + b.asin() + b * (1.0 - b * b).max(0.0).sqrt()) / PI;
    let im = -(4.0 / (PI * a)) * (1.0 - 1.0 / a);
    Complex::new(re, im)
}

/// −1/N(a), the critical locus of the backlash: where harmonic balance
/// `1 + N(A)·G(jω) = 0` wants the linear element's G(jω) to be for an oscillation of
/// amplitude ratio a = A/h > 1.
///
/// ```
/// # use hydroservo::sim::describing::minus_inverse_df;
/// let m = minus_inverse_df(2.0);                  // N(2) = 1/2 − i/π
/// let n = 0.25 + 1.0 / std::f64::consts::PI.powi(2);
/// assert!((m.re + 0.5 / n).abs() < 1e-12 && (m.im + 1.0 / std::f64::consts::PI / n).abs() < 1e-12);
/// ```
pub fn minus_inverse_df(a: f64) -> Complex<f64> {
    -1.0 / backlash_df(a)
}

/// G(jω) of the nondimensional linear element (ω in rad per τ).
pub fn plant_response(plant: &Plant, omega: f64) -> Complex<f64> {
    let k = plant.kt();
    let s = Complex::new(0.0, omega);
    let den = match plant.order {
        Order::Second => s * (s + 1.0),
        Order::Third => s * (s * s + s * plant.two_zeta() + 1.0),
    };
    Complex::new(k, 0.0) / den
}

/// One harmonic-balance solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Predicted A/h.
    pub amplitude_ratio: f64,
    /// Predicted angular frequency in rad per τ (multiply by 1/T for rad/s).
    pub omega_tau: f64,
    /// Predicted period (s).
    pub period: f64,
    /// Loeb's criterion: the predicted oscillation is stable (amplitude perturbations
    /// decay).
    pub stable: bool,
}

impl Prediction {
    /// Where the Nyquist curve of the element meets the critical locus for this solution:
    /// −1/N(A) at its amplitude, which is G(jω) at its frequency.
    pub fn meeting_point(&self) -> Complex<f64> {
        minus_inverse_df(self.amplitude_ratio)
    }
}

/// The frequency at which G(jω) has the phase −π + φ (φ ∈ (0, π/2) the lag of the
/// backlash), i.e. where it can meet −1/N. With ψ = π/2 − φ:
/// second order `ω = tan ψ`; third order `tan ψ·(1 − ω²) = 2ζω`, whose positive root is
/// `ω = tan ψ / (ζ + √(ζ² + tan²ψ))`.
fn omega_for_lag(plant: &Plant, lag: f64) -> Option<f64> {
    let t = (std::f64::consts::FRAC_PI_2 - lag).tan();
    if !(t.is_finite() && t > 0.0) {
        return None;
    }
    let omega = match plant.order {
        Order::Second => t,
        Order::Third => {
            let z = plant.zeta;
            t / (z + z.hypot(t))
        }
    };
    (omega.is_finite() && omega > 0.0).then_some(omega)
}

/// The residual ln(|G(jω(a))|·|N(a)|) of harmonic balance at a, with ω(a) from the phase
/// condition.
fn residual(plant: &Plant, a: f64) -> Option<(f64, f64)> {
    let n = backlash_df(a);
    let lag = -n.im.atan2(n.re);
    let omega = omega_for_lag(plant, lag)?;
    Some(((plant_response(plant, omega).norm() * n.norm()).ln(), omega))
}

/// All harmonic-balance solutions for a ∈ (1, 1e7), smallest amplitude first.
pub fn predict(plant: &Plant) -> Result<Vec<Prediction>, SimError> {
    let plant = plant.validated()?;
    let mut out = Vec::new();
    let mut a = 1.0 + 1e-6;
    let mut prev: Option<(f64, f64)> = None;
    while a < 1e7 {
        let r = residual(&plant, a).map(|(r, _)| r);
        if let (Some(r), Some((pa, pr))) = (r, prev)
            && r.signum() != pr.signum()
        {
            let f = |x: f64| residual(&plant, x).map_or(f64::NAN, |(r, _)| r);
            if let Ok(root) = roots::brent(f, pa, a, 1e-13 * a, 200)
                && let Some((_, omega)) = residual(&plant, root)
            {
                out.push(Prediction {
                    amplitude_ratio: root,
                    omega_tau: omega,
                    period: 2.0 * std::f64::consts::PI / omega * plant.time_constant,
                    // Loeb: stable if the residual (gain excess) falls with a.
                    stable: r < pr,
                });
            }
        }
        prev = r.map(|r| (a, r));
        a *= 1.05;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: at every harmonic-balance solution, the critical locus meets the
    /// element's Nyquist curve: −1/N(A) = G(jω) to the solver's tolerance.
    #[test]
    fn predictions_sit_where_the_curves_meet() {
        let plants = [
            Plant::third(1000.0, 5.46e-4, 0.2417).unwrap(),
            Plant::third(1500.0, 4e-4, 0.1).unwrap(),
            Plant::second(1000.0, 0.02).unwrap(),
        ];
        for plant in plants {
            let found = predict(&plant).unwrap();
            assert!(!found.is_empty(), "{plant:?}");
            for p in found {
                let g = plant_response(&plant, p.omega_tau);
                let m = p.meeting_point();
                assert!(
                    (g - m).norm() < 1e-6 * m.norm(),
                    "{plant:?}: {g} against {m}"
                );
            }
        }
    }
}
