//! The third step of the fit: judging the optimum. One-sigma deviations from a
//! central-difference Jacobian at the optimum, scaled by the residual variance,
//! `σ² (JᵀJ)⁻¹`; a parameter the record cannot determine (a direction of JᵀJ with no
//! curvature, or σ larger than the value) is named with the reason instead; and notes on
//! what the fit could not explain.

use nalgebra::{DMatrix, DVector};

use super::model::{Layout, Response, Times, residuals};
use super::start::Features;
use super::{Estimate, Key};
use crate::sim::Scenario;

/// A singular value of the Jacobian below this fraction of the largest is a direction
/// the record does not determine (the finite differences resolve about 1e-6).
const NULL_DIRECTION: f64 = 1e-5;

/// A parameter with a component above this in a direction the record does not determine
/// is undetermined.
const NULL_COMPONENT: f64 = 1e-3;

/// The deviations at the optimum, and the parameters the record does not determine.
/// Returns the estimates and the model runs made.
pub(super) fn judge(
    layout: &Layout,
    times: &Times,
    x: &[f64],
    p: &[f64],
    r: &DVector<f64>,
    resp: &Response,
) -> (Vec<Estimate>, usize) {
    let n = p.len();
    let m = x.len();
    // Central differences: the Jacobian's accuracy sets the deviations'.
    let mut jac = DMatrix::zeros(m, n);
    for j in 0..n {
        let d = 1e-5 * p[j].abs().max(1.0);
        let mut plus = p.to_vec();
        let mut minus = p.to_vec();
        plus[j] += d;
        minus[j] -= d;
        let rp = residuals(layout, times, x, &plus).0;
        let rm = residuals(layout, times, x, &minus).0;
        jac.set_column(j, &((rp - rm) / (2.0 * d)));
    }
    let dof = m.saturating_sub(n).max(1);
    let s2 = r.norm_squared() / dof as f64;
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
    let together: Vec<&str> = layout
        .keys
        .iter()
        .zip(&null_of)
        .filter(|(_, n)| **n)
        .map(|(k, _)| k.name())
        .collect();
    let estimates = layout
        .keys
        .iter()
        .enumerate()
        .map(|(j, &key)| {
            let value = layout.value(key, p[j]);
            let std = layout.derivative(key, p[j]).abs() * cov[(j, j)].sqrt();
            let undetermined = if null_of[j] {
                Some(if resp.closures == 0 && key != Key::X0 {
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
        .collect();
    (estimates, 2 * n)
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
