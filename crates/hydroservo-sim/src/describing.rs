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
//!
//! Driven by a command x_a = A·sin ωt, the loop's harmonic balance for x = X·sin(ωt + φ)
//! is `X·e^{jφ}·(1 + G·N(X/h)) = G·A`, so X solves `X·|1 + G·N(X/h)| = |G|·A` and the
//! closed loop's describing gain is `G/(1 + G·N)` ([`forced`]). Where the motion stays
//! within the play (X ≤ h) N is 0: the backlash output stands still and x follows the
//! open loop, X = |G|·A. Several roots at one frequency are the jump: the response
//! leaps between branches as the frequency sweeps past a fold ([`jump_frequencies`]).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::{Order, Plant, SimError, roots};

/// N(a) for the amplitude ratio a = A/h > 1.
///
/// ```
/// # use hydroservo_sim::describing::backlash_df;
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
/// # use hydroservo_sim::describing::minus_inverse_df;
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

/// A phase (rad) wrapped into (−300°, 60°]: the third-order loop's lag approaches 270° at
/// high frequency, and the lead the play gives at low frequency (x_k lags x, so x leads
/// x_a) stays below 60° unless the motion barely exceeds the play.
///
/// ```
/// # use hydroservo_sim::describing::wrap_phase;
/// let deg = |d: f64| d.to_radians();
/// assert!((wrap_phase(deg(124.0)) - deg(-236.0)).abs() < 1e-12);
/// assert!((wrap_phase(deg(-10.0)) - deg(-10.0)).abs() < 1e-12);
/// assert!((wrap_phase(deg(-400.0)) - deg(-40.0)).abs() < 1e-12);
/// ```
pub fn wrap_phase(phase: f64) -> f64 {
    use std::f64::consts::TAU;
    let top = 60f64.to_radians();
    top - (top - phase).rem_euclid(TAU)
}

/// One harmonic-balance solution of the loop driven by a sine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForcedSolution {
    /// X/A: the fundamental's amplitude over the command's.
    pub gain: f64,
    /// The fundamental's phase against the command (rad; negative: x lags), wrapped by
    /// [`wrap_phase`].
    pub phase: f64,
    /// X/h (∞ without play).
    pub amplitude_ratio: f64,
    /// Whether the branch can be seen: `X·|1 + G·N|` grows with X through the root (a
    /// slightly larger response is pulled back). The middle root of three is not. This
    /// is the jump's criterion only: a loop unstable on its own (a third order beyond its
    /// critical amplitude) grows whatever this says.
    pub stable: bool,
}

/// The harmonic-balance residual X·|1 + G·N(X/h)| − |G|·A at X (m).
fn forced_residual(g: Complex<f64>, h: f64, amplitude: f64, x: f64) -> f64 {
    let n = if h > 0.0 {
        backlash_df(x / h)
    } else {
        Complex::new(1.0, 0.0)
    };
    x * (1.0 + g * n).norm() - g.norm() * amplitude
}

/// Every harmonic-balance solution of `plant`'s loop, backlash half-width `h` (m), driven
/// by a sine of `amplitude` (m, > 0) at `frequency` (Hz): smallest response first.
///
/// Without play the one solution is the linear closed loop G/(1 + G):
///
/// ```
/// # use hydroservo_sim::{Plant, describing::{forced, plant_response}};
/// let plant = Plant::third(992.56, 4.72e-4, 0.2746).unwrap();
/// let f = 150.0;
/// let s = forced(&plant, 0.0, 1e-4, f).unwrap();
/// let g = plant_response(&plant, std::f64::consts::TAU * f * plant.time_constant);
/// let cl = g / (1.0 + g);
/// assert_eq!(s.len(), 1);
/// assert!((s[0].gain - cl.norm()).abs() < 1e-12);
/// assert!((s[0].phase - hydroservo_sim::describing::wrap_phase(cl.arg())).abs() < 1e-12);
/// ```
pub fn forced(
    plant: &Plant,
    h: f64,
    amplitude: f64,
    frequency: f64,
) -> Result<Vec<ForcedSolution>, SimError> {
    let plant = plant.validated()?;
    if !(amplitude.is_finite() && amplitude > 0.0) {
        return Err(SimError::Invalid(format!(
            "the command's amplitude must be positive and finite (got {amplitude} m)"
        )));
    }
    if !(frequency.is_finite() && frequency > 0.0) {
        return Err(SimError::Invalid(format!(
            "the command's frequency must be positive and finite (got {frequency} Hz)"
        )));
    }
    if !(h.is_finite() && h >= 0.0) {
        return Err(SimError::Invalid(format!(
            "the backlash half-width must be ≥ 0 and finite (got {h} m)"
        )));
    }
    let g = plant_response(
        &plant,
        std::f64::consts::TAU * frequency * plant.time_constant,
    );
    let solution = |x: f64| {
        let n = if h > 0.0 {
            backlash_df(x / h)
        } else {
            Complex::new(1.0, 0.0)
        };
        let cl = g / (1.0 + g * n);
        // The slope of the residual through the root, by a difference of 1e-6 of X.
        let d = 1e-6 * x;
        let stable =
            forced_residual(g, h, amplitude, x + d) > forced_residual(g, h, amplitude, x - d);
        ForcedSolution {
            gain: cl.norm(),
            phase: wrap_phase(cl.arg()),
            amplitude_ratio: if h > 0.0 { x / h } else { f64::INFINITY },
            stable,
        }
    };
    if h == 0.0 {
        let x = (g / (1.0 + g)).norm() * amplitude;
        return Ok(vec![solution(x)]);
    }
    let mut out = Vec::new();
    // Within the play: the open loop, if it stays there.
    let open = g.norm() * amplitude;
    if open <= h {
        out.push(solution(open));
    }
    // Beyond it: scan X/h from 1 to far past the largest the balance allows, a root in
    // every change of sign.
    let linear = (g / (1.0 + g)).norm() * amplitude;
    let top = 1e4 * (open.max(linear).max(h) / h);
    let f = |a: f64| forced_residual(g, h, amplitude, a * h);
    let mut a = 1.0;
    let mut fa = f(a);
    while a < top {
        let b = (a * 1.01).max(a + 1e-9);
        let fb = f(b);
        if fa == 0.0 && a > 1.0 {
            out.push(solution(a * h));
        } else if fa * fb < 0.0
            && let Ok(root) = roots::brent(f, a, b, 1e-14 * b, 200)
        {
            out.push(solution(root * h));
        }
        (a, fa) = (b, fb);
    }
    Ok(out)
}

/// The frequencies (Hz) in [`from`, `to`] where the number of harmonic-balance solutions
/// changes (folds of the response curve: where a sweep jumps), located by bisection to a
/// part in 1e9. Scanned at `points` log-spaced frequencies; folds closer together than a
/// step of the scan can be missed.
pub fn jump_frequencies(
    plant: &Plant,
    h: f64,
    amplitude: f64,
    from: f64,
    to: f64,
    points: usize,
) -> Result<Vec<f64>, SimError> {
    if !(from > 0.0 && to > from && to.is_finite()) || points < 2 {
        return Err(SimError::Invalid(format!(
            "the frequency range must satisfy 0 < from < to (got {from} to {to} Hz, {points} points)"
        )));
    }
    let ratio = (to / from).powf(1.0 / (points - 1) as f64);
    let scan = (0..points)
        .map(|i| {
            let f = if i + 1 == points {
                to
            } else {
                from * ratio.powf(i as f64)
            };
            Ok((f, forced(plant, h, amplitude, f)?.len()))
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    jumps_along(plant, h, amplitude, &scan)
}

/// The jumps along a scan already made: (frequency in Hz, number of solutions) in
/// increasing frequency; each change of the count located by bisection to a part in 1e9.
pub fn jumps_along(
    plant: &Plant,
    h: f64,
    amplitude: f64,
    scan: &[(f64, usize)],
) -> Result<Vec<f64>, SimError> {
    let mut out = Vec::new();
    for pair in scan.windows(2) {
        let ((mut lo, n_lo), (mut hi, n_hi)) = (pair[0], pair[1]);
        if n_lo == n_hi {
            continue;
        }
        while hi - lo > 1e-9 * hi {
            let m = (lo * hi).sqrt();
            if forced(plant, h, amplitude, m)?.len() == n_lo {
                lo = m;
            } else {
                hi = m;
            }
        }
        out.push(0.5 * (lo + hi));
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
