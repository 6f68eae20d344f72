//! Experiment design: for the current estimate of a fit, the one-sigma deviations of the
//! shared parameters (h, v, or K, T, ζ) predicted after one more run, for each of a set of
//! candidate runs (releases from a range of x0, steps of a range of sizes, sines over a
//! range of frequencies), from the Fisher information.
//!
//! The information the records already give is the fit's ([`JointFit::information`]:
//! JᵀJ/σ² with the records' own x0 and offsets marginalised, in every direction, so that
//! a combination one record fixes, K·(x0 − h) inside the play, is kept). A candidate adds
//! JᵀJ / σ², J the derivatives of its simulated response at the estimate (central
//! differences) with respect to the shared parameters and its own x0, σ the noise of the
//! records; its x0 is marginalised too (the Schur complement), since a new run's release
//! position is fitted like the others'. The predicted covariance is the inverse of the
//! sum. It is the linearised prediction: it assumes the estimate is near the truth, and
//! it cannot see a cost that is rough at small scales (see `judge`).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::model::{Layout, Times, respond};
use super::{FitError, FitModel, JointFit, Key, Role};
use hydroservo_sim::{Command, InitialBacklash};

/// A candidate next run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    /// Its release position (m); 0 for a commanded run from rest at the origin.
    pub x0: f64,
    /// Its command.
    pub command: Command,
}

/// The kinds of candidate runs a design compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunKind {
    /// Releases from x0 over the range (m).
    #[default]
    Release,
    /// Steps of a size over the range (m), from rest at 0.
    Step,
    /// Sines of a given amplitude at frequencies over the range (Hz), from rest at 0.
    Sine,
}

impl RunKind {
    /// The candidates of this kind at `values` (x0 or the step's size in m, the sine's
    /// frequency in Hz), a sine of `amplitude` (m).
    pub fn candidates(self, values: &[f64], amplitude: f64) -> Vec<Candidate> {
        values
            .iter()
            .map(|&v| match self {
                Self::Release => Candidate {
                    x0: v,
                    command: Command::None,
                },
                Self::Step => Candidate {
                    x0: 0.0,
                    command: Command::Step { amplitude: v },
                },
                Self::Sine => Candidate {
                    x0: 0.0,
                    command: Command::Sine {
                        amplitude,
                        frequency: v,
                    },
                },
            })
            .collect()
    }
}

/// A candidate's predicted deviations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Predicted {
    /// The run.
    pub candidate: Candidate,
    /// The value it is placed at on the design curve (x0 or size in m, frequency in Hz).
    pub at: f64,
    /// The shared parameters' predicted one-sigma deviations after it (SI), in the order
    /// of the fit's shared estimates; `None` where the records and the run together still
    /// do not determine the parameter.
    pub sigma: Vec<(Key, Option<f64>)>,
}

impl Predicted {
    /// The predicted deviation of one parameter.
    pub fn sigma_of(&self, key: Key) -> Option<f64> {
        self.sigma
            .iter()
            .find(|(k, _)| *k == key)
            .and_then(|(_, s)| *s)
    }
}

/// A design: the deviations now and after each candidate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// The shared parameters' deviations from the records alone (SI).
    pub now: Vec<(Key, Option<f64>)>,
    /// Per candidate, in the order given.
    pub predicted: Vec<Predicted>,
    /// The candidate that shrinks σ_h most (its index), if any determines h.
    pub best: Option<usize>,
    /// The noise a run is assumed to have (m): the fitted records' residual RMS.
    pub noise: f64,
    /// The runs' duration (s) and sample interval (s): the first fitted record's.
    pub duration: f64,
    /// See `duration`.
    pub interval: f64,
}

/// A direction with information below this fraction of the largest is undetermined.
const NULL: f64 = 1e-10;

/// Predicts the deviations after each candidate run for the fit `f` of the parameter set
/// `model` (with `side`, the backlash's initial state), each candidate at its `at` value.
/// Fails when the fit determines no shared parameter to start from or a run cannot be
/// simulated.
pub fn design(
    f: &JointFit,
    model: FitModel,
    side: InitialBacklash,
    candidates: &[(f64, Candidate)],
) -> Result<Design, FitError> {
    let first = (f.records.iter())
        .find(|r| r.role == Role::Fitted)
        .ok_or_else(|| FitError::Options("the fit has no fitted record".into()))?;
    let n_samples = first.samples.1.max(2);
    let keys: Vec<Key> = f.shared.iter().map(|e| e.key).collect();
    let ns = keys.len();
    // The scale: the largest |x| of the fit and the candidates.
    let scale = (f.records.iter())
        .flat_map(|r| r.fitted.iter().map(|x| x.abs()))
        .chain(
            candidates
                .iter()
                .map(|(_, c)| c.x0.abs() + c.command.length_scale(1.0)),
        )
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let noise = f.rms.max(1e-9 * scale);
    // The first fitted record's duration (to its window's end) and mean spacing.
    let duration = first.times.last().copied().unwrap_or(0.0);
    let interval = duration / (n_samples - 1) as f64;
    if interval.is_nan() || interval <= 0.0 {
        return Err(FitError::Options(
            "the fitted record has no duration".into(),
        ));
    }
    let layout = Layout::new(model, side, scale, interval);
    let shared: Vec<f64> = (f.shared.iter())
        .map(|e| match e.key {
            Key::V => layout.coordinate(Key::V, f.air_ratio.unwrap_or(e.value)),
            k => layout.coordinate(k, e.value),
        })
        .collect();
    // The information the records give now, in the coordinates.
    let info_now = DMatrix::from_fn(ns, ns, |i, j| {
        f.information[i][j]
            * layout.derivative(keys[i], shared[i])
            * layout.derivative(keys[j], shared[j])
    });
    // Central differences over the estimates' deviations, where the records tell them
    // (the secant of `judge`: a cost rough at small scales), else over 1e-5 of the value.
    let steps: Vec<f64> = (f.shared.iter().zip(&shared))
        .map(|(e, &c)| {
            let floor = 1e-5 * c.abs().max(1e-2);
            e.std.map_or(floor, |s| {
                (s / layout.derivative(e.key, c).abs()).max(floor)
            })
        })
        // A run's own x0 over the deviation of the first record's.
        .chain(std::iter::once(
            first.x0.std.map_or(1e-5, |s| s / scale).max(1e-7),
        ))
        .collect();
    let times = Times::new(
        &(0..n_samples)
            .map(|k| k as f64 * interval)
            .collect::<Vec<_>>(),
    );
    let sigmas = |info: &DMatrix<f64>| -> Vec<(Key, Option<f64>)> {
        let cov = pseudo_inverse(info);
        keys.iter()
            .enumerate()
            .map(|(j, &k)| {
                let s = cov.as_ref().map(|c| c[(j, j)].max(0.0).sqrt());
                (
                    k,
                    s.filter(|s| s.is_finite())
                        .map(|s| s * layout.derivative(k, shared[j]).abs()),
                )
            })
            .collect()
    };
    let now = sigmas(&info_now);
    // Each candidate's runs alone, on every core natively (each with a layout of its own:
    // its run tables are a cache of one thread); the first failure in order is the error,
    // as one after another. The page makes them in turn on the one layout.
    #[cfg(not(target_arch = "wasm32"))]
    let jacobians = crate::parallel::map(candidates, |&(_, candidate)| {
        let layout = Layout::new(model, side, scale, interval);
        candidate_jacobian(&layout, &times, &shared, &steps, candidate)
    });
    #[cfg(target_arch = "wasm32")]
    let jacobians = (candidates.iter())
        .map(|&(_, candidate)| candidate_jacobian(&layout, &times, &shared, &steps, candidate));
    let mut predicted = Vec::new();
    for (&(at, candidate), jac) in candidates.iter().zip(jacobians) {
        let jac = jac?;
        let info = with_candidate(&info_now, &jac, noise / scale);
        predicted.push(Predicted {
            candidate,
            at,
            sigma: sigmas(&info),
        });
    }
    let best = (predicted.iter().enumerate())
        .filter_map(|(i, p)| p.sigma_of(Key::H).map(|s| (i, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i);
    Ok(Design {
        now,
        predicted,
        best,
        noise,
        duration,
        interval,
    })
}

/// The information over the shared parameters after a candidate run whose Jacobian over
/// (shared, its own x0) is `jac`, its residuals' deviation `noise` (in units of the
/// scale): the present information plus the run's, its x0 marginalised (a Schur
/// complement).
fn with_candidate(info_now: &DMatrix<f64>, jac: &DMatrix<f64>, noise: f64) -> DMatrix<f64> {
    let ns = info_now.nrows();
    let full = jac.transpose() * jac / noise.powi(2);
    let xx = full[(ns, ns)];
    let mut info = info_now.clone();
    for i in 0..ns {
        for j in 0..ns {
            let schur = if xx > 0.0 {
                full[(i, ns)] * full[(ns, j)] / xx
            } else {
                0.0
            };
            info[(i, j)] += full[(i, j)] - schur;
        }
    }
    info
}

/// The inverse of an information matrix over its determined directions, `None` when it
/// determines none; an undetermined direction leaves the parameters in it at infinity.
fn pseudo_inverse(info: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = info.nrows();
    let eig = info.clone().symmetric_eigen();
    let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    if top <= 0.0 {
        return None;
    }
    let mut cov = DMatrix::zeros(n, n);
    for k in 0..n {
        let l = eig.eigenvalues[k];
        let u = eig.eigenvectors.column(k);
        let w = if l > NULL * top {
            1.0 / l
        } else {
            f64::INFINITY
        };
        for i in 0..n {
            for j in 0..n {
                let c = u[i] * u[j];
                if c.abs() > 1e-12 {
                    cov[(i, j)] += w * c;
                }
            }
        }
    }
    Some(cov)
}

/// The derivatives (in the scale's units) of a candidate's response at the estimate with
/// respect to the shared coordinates and its x0 (steps `steps`, in that order), by
/// central differences.
fn candidate_jacobian(
    layout: &Layout,
    times: &Times,
    shared: &[f64],
    steps: &[f64],
    candidate: Candidate,
) -> Result<DMatrix<f64>, FitError> {
    layout.command.set(candidate.command);
    let base: Vec<f64> = (shared.iter().copied())
        .chain(std::iter::once(layout.coordinate(Key::X0, candidate.x0)))
        .collect();
    let run = |p: &[f64]| -> Result<DVector<f64>, FitError> {
        let (scenario, _) = layout.scenario(p).map_err(FitError::Model)?;
        let resp = respond(&scenario, times, &layout.tables)?;
        Ok(DVector::from_iterator(
            resp.x.len(),
            resp.x.iter().map(|x| x / layout.scale),
        ))
    };
    let n = base.len();
    let m = times.t.len();
    let mut jac = DMatrix::zeros(m, n);
    for j in 0..n {
        let d = steps
            .get(j)
            .copied()
            .unwrap_or(1e-5 * base[j].abs().max(1e-2));
        let (mut plus, mut minus) = (base.clone(), base.clone());
        plus[j] += d;
        minus[j] -= d;
        jac.set_column(j, &((run(&plus)? - run(&minus)?) / (2.0 * d)));
    }
    Ok(jac)
}
