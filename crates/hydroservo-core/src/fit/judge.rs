//! The third step of the fit: judging the optimum. One-sigma deviations from a secant
//! Jacobian at the optimum, scaled by the residual variance, `σ² (JᵀJ)⁻¹`; a parameter
//! the record cannot determine (a direction of JᵀJ with no curvature, or σ larger than
//! the value) is named with the reason instead; and notes on what the fit could not
//! explain.
//!
//! **Why a secant over the uncertainty, not a tangent.** The cost is rough at the
//! nanometre scale where a late engagement of the backlash grazes the play: a record that
//! rests in the play after a few cycles has a switching whose time moves like √(x0 − x0*)
//! near its appearance, and the response's derivative there is that of one dimple. A
//! tangent Jacobian (a step of 1e-5 of a coordinate) described the dimple, and on such a
//! record (v = 1.9 %, h = 12 µm, x0 = 50 µm resting for its last 40 %, 1,500 samples,
//! noise 0.2 µm) the estimates were off their truth by up to 50 of its σ, while the true
//! parameters' cost was within the χ²(3) spread of the fit's. So the Jacobian is taken
//! along the principal directions of a first, tangent one, each with central differences
//! over the step at which the cost has risen by [`SECANT_RISE`] σ² (three deviations):
//! the slope of the cost's envelope over the range where the estimate can lie. On a
//! smooth cost it is the tangent. Further rounds take the new principal directions until
//! the curvatures along them settle.

use nalgebra::{DMatrix, DVector};

use super::model::{Layout, Response, Times, residuals};
use super::start::Features;
use super::{Estimate, Key};
use hydroservo_sim::Scenario;

/// A singular value of the Jacobian below this fraction of the largest is a direction
/// the record does not determine (the finite differences resolve about 1e-6).
const NULL_DIRECTION: f64 = 1e-5;

/// A parameter with a component above this in a direction the record does not determine
/// is undetermined.
const NULL_COMPONENT: f64 = 1e-3;

/// The rise of the cost (in units of the residual variance σ²) over which the secant
/// Jacobian is taken: 9 σ², three deviations along each principal direction.
pub(super) const SECANT_RISE: f64 = 9.0;

/// Over a doubling of the secant's step the cost's rise must grow this much (a
/// parabola's: 4) for the rise to be the envelope's rather than a dimple's wall.
const GROWTH: f64 = 2.5;

/// A residual RMS (in units of the record's scale) below which the residuals are
/// round-off: a record without noise.
const ROUND_OFF: f64 = 1e-9;

/// Rounds of the secant Jacobian after the tangent one, at most (they stop when the
/// principal curvatures have settled to a tenth).
const SECANT_ROUNDS: usize = 3;

/// Residuals at coordinates: the objective a Jacobian, a polish or a profile works on.
pub(super) type Objective<'a> = dyn Fn(&[f64]) -> DVector<f64> + 'a;

/// The covariance of the coordinates at an optimum and the directions the data do not
/// determine.
#[derive(Debug, Clone)]
pub(super) struct Covariance {
    /// Covariance of the coordinates, σ² (JᵀJ)⁻¹ over the determined directions.
    pub cov: DMatrix<f64>,
    /// Per coordinate: it has a component in a direction the data do not determine.
    pub null_of: Vec<bool>,
    /// The residual variance σ² (cost over the degrees of freedom).
    pub s2: f64,
    /// The information JᵀJ / σ² of the coordinates (every direction, determined or not).
    pub info: DMatrix<f64>,
    /// Runs of the objective made.
    pub runs: usize,
}

impl Covariance {
    /// The one-sigma deviation of coordinate j.
    pub fn sd(&self, j: usize) -> f64 {
        self.cov[(j, j)].max(0.0).sqrt()
    }

    /// The correlation matrix (0 where a coordinate has no deviation).
    pub fn correlation(&self) -> Vec<Vec<f64>> {
        let n = self.cov.nrows();
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let d = self.sd(i) * self.sd(j);
                        if d > 0.0 {
                            (self.cov[(i, j)] / d).clamp(-1.0, 1.0)
                        } else {
                            f64::from(u8::from(i == j))
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// The covariance at optimum `p` (residuals `r` there) of objective `f`, with the secant
/// Jacobian of the module's documentation.
pub(super) fn covariance(f: &Objective<'_>, p: &[f64], r: &DVector<f64>) -> Covariance {
    let n = p.len();
    let m = r.len();
    let dof = m.saturating_sub(n).max(1);
    let c0 = r.norm_squared();
    let s2 = c0 / dof as f64;
    let mut runs = 0;
    let mut jac = DMatrix::zeros(m, n);
    for j in 0..n {
        let d = 1e-5 * p[j].abs().max(1.0);
        let mut plus = p.to_vec();
        let mut minus = p.to_vec();
        plus[j] += d;
        minus[j] -= d;
        jac.set_column(j, &((f(&plus) - f(&minus)) / (2.0 * d)));
        runs += 2;
    }
    let level = SECANT_RISE * s2;
    for _ in 0..SECANT_ROUNDS {
        // Residuals at round-off (a record without noise): the cost's rise is round-off
        // too, and the tangent is the Jacobian.
        if s2.sqrt() < ROUND_OFF {
            break;
        }
        let svd = jac.clone().svd(false, true);
        let Some(vt) = svd.v_t else { break };
        let mut along = DMatrix::zeros(m, n);
        for k in 0..n {
            let u: Vec<f64> = vt.row(k).iter().copied().collect();
            let sk = svd.singular_values[k];
            // A direction the data do not determine keeps its tangent: a secant along it
            // would go as far as the coordinates' unit and find the curvature of a
            // different response there (a play that closes, h through 0).
            if sk <= NULL_DIRECTION * svd.singular_values.max() {
                along.set_column(k, &(&jac * vt.row(k).transpose()));
                continue;
            }
            // From the step at which the tangent predicts a sixteenth of the rise, doubled
            // until the cost has risen so far and has grown at least 2.5-fold over the
            // last doubling (a parabola's is 4-fold; a dimple's wall rises and then stays),
            // at most a whole unit of the coordinates, where the scale of the record lies.
            let mut d = if sk > 0.0 {
                (level.sqrt() / (4.0 * sk)).min(0.5)
            } else {
                0.5
            };
            let at = |d: f64| -> Vec<f64> { p.iter().zip(&u).map(|(c, e)| c + d * e).collect() };
            let mut rise_of = |d: f64| {
                let (rp, rm) = (f(&at(d)), f(&at(-d)));
                runs += 2;
                (
                    0.5 * (rp.norm_squared() + rm.norm_squared()) - c0,
                    (rp - rm) / (2.0 * d),
                )
            };
            let (mut before, _) = rise_of(0.5 * d);
            loop {
                let (rise, slope) = rise_of(d);
                along.set_column(k, &slope);
                if rise >= level && rise >= GROWTH * before || d >= 1.0 {
                    break;
                }
                before = rise;
                d = (2.0 * d).min(1.0);
            }
        }
        let next = along * &vt;
        // Settled: the principal curvatures moved by less than a tenth.
        let before = svd.singular_values;
        let after = next.singular_values();
        jac = next;
        if (before.iter().zip(after.iter())).all(|(b, a)| (a - b).abs() <= 0.1 * b.abs()) {
            break;
        }
    }
    let info = jac.transpose() * &jac / s2.max(f64::MIN_POSITIVE);
    let svd = jac.svd(false, true);
    let smax = svd.singular_values.max();
    let vt = svd.v_t.unwrap_or_else(|| DMatrix::identity(n, n));
    let mut null_of = vec![false; n];
    let mut cov = DMatrix::zeros(n, n);
    for k in 0..svd.singular_values.len() {
        let s = svd.singular_values[k];
        let row = vt.row(k);
        if s <= NULL_DIRECTION * smax || s == 0.0 {
            // Any parameter this direction moves is undetermined: a combination of it
            // with the others leaves the response as it is. (The finite differences
            // leave components of about 1e-6 on the others.)
            for j in 0..n {
                if row[j].abs() > NULL_COMPONENT {
                    null_of[j] = true;
                }
            }
        } else {
            cov += row.transpose() * row * (s2 / (s * s));
        }
    }
    Covariance {
        cov,
        null_of,
        s2,
        info,
        runs,
    }
}

/// The estimates of `keys` at coordinates `p` (their first `keys.len()`), from their
/// covariance; `closures` is the switchings the fitted run makes (none: the play never
/// closes, the reason a plant's parameter goes undetermined).
pub(super) fn estimates(
    layout: &Layout,
    keys: &[Key],
    p: &[f64],
    cov: &Covariance,
    closures: usize,
) -> Vec<Estimate> {
    let together: Vec<&str> = keys
        .iter()
        .zip(&cov.null_of)
        .filter(|(_, n)| **n)
        .map(|(k, _)| k.name())
        .collect();
    keys.iter()
        .enumerate()
        .map(|(j, &key)| {
            let value = layout.value(key, p[j]);
            let std = layout.derivative(key, p[j]).abs() * cov.sd(j);
            let undetermined = if cov.null_of[j] {
                Some(if closures == 0 && key != Key::X0 {
                    format!(
                        "the record never closes the play (no switching of the backlash), so \
                         {} move the response only together",
                        together.join(" and ")
                    )
                } else {
                    format!(
                        "{} move the response only together: the record does not tell them apart",
                        together.join(" and ")
                    )
                })
            } else if !std.is_finite() || std > value.abs() && key != Key::X0 {
                Some(format!(
                    "its deviation ({std:.2e}) is larger than the value: the record hardly \
                     depends on it"
                ))
            } else {
                None
            };
            Estimate {
                key,
                value,
                std: undetermined.is_none().then_some(std),
                undetermined,
            }
        })
        .collect()
}

/// The deviations at the optimum of one record, and the parameters it does not
/// determine. Returns the estimates and the covariance.
pub(super) fn judge(
    layout: &Layout,
    times: &Times,
    x: &[f64],
    p: &[f64],
    r: &DVector<f64>,
    resp: &Response,
) -> (Vec<Estimate>, Covariance) {
    let f = |q: &[f64]| residuals(layout, times, x, q).0;
    let cov = covariance(&f, p, r);
    (estimates(layout, layout.keys, p, &cov, resp.closures), cov)
}

/// What to say of a finished fit: a residual well above the record's noise, a run that
/// diverges, a parameter at its bound.
pub(super) fn notes(
    f: &Features,
    rms: f64,
    scenario: &Scenario,
    air_ratio: Option<f64>,
    resp: &Response,
) -> Vec<String> {
    let mut notes = Vec::new();
    let floor = f.noise.max(1e-6 * f.scale);
    if rms > 3.0 * floor {
        notes.push(format!(
            "the residual RMS ({rms:.3e} m) is {:.0} times the noise the record shows \
             ({:.1e} m): the model does not explain all of the record (another initial \
             state of the backlash, an offset of the sensor, the other order?)",
            rms / floor,
            f.noise
        ));
    }
    if resp.diverged {
        notes.push("the fitted run diverges within the record".into());
    }
    if let Some(v) = air_ratio {
        if v <= 1e-6 {
            notes.push(
                "v is at its bound 0 (pure oil): its deviation is the linearisation's at the \
                 bound"
                    .into(),
            );
        }
        if v >= 0.95 {
            notes.push("v is at the search's bound 0.95".into());
        }
    }
    if scenario.backlash <= 1e-9 * f.scale {
        notes.push("h is at zero: the record shows no play".into());
    }
    notes
}
