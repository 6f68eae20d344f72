//! A joint fit's result from its search's optimum: the shared estimates, each record's
//! own estimates, residuals and notes, the correlation and the shared parameters' Fisher
//! information (SI units).

use nalgebra::DVector;

use super::problem::{Joint, Prepared, rms};
use super::profiling::Profiling;
use super::setup::{Setup, Singles};
use super::{JointFit, JointOptions, Record, RecordFit, Role};
use crate::fit::judge::{Covariance, estimates};
use crate::fit::lm::Polished;
use crate::fit::model::Layout;
use crate::fit::{Estimate, FitError, Key};
use hydroservo_sim::Command;

/// A joint fit's estimates from its search (`runs`: the search's runs), without the
/// profiles, with what the profiles start from.
pub(super) fn assembled(
    records: &[Record],
    options: &JointOptions,
    (setup, best, cov, singles, runs): (Setup, Polished, Covariance, Singles, usize),
) -> Result<Profiling, FitError> {
    let joint = setup.joint();
    let mut notes = singles.notes.clone();
    let mut evaluations = singles.runs + runs;
    let keys = setup.shared_keys();
    let ns = keys.len();
    let p = &best.p;
    let q0: Vec<f64> = p[..=ns].to_vec();
    let (mut scenario, air_ratio) = setup.layout.scenario(&q0).map_err(|e| {
        FitError::NoFit(format!(
            "every start ended outside the model's range ({e}): check the records' units, \
             the order and the initial states of the backlash"
        ))
    })?;
    scenario.command = Command::None;
    let shared = estimates(&setup.layout, keys, p, &cov, joint.closures(p));
    let mut names: Vec<String> = keys.iter().map(|k| k.name().to_string()).collect();
    let mut out = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let one = if let Some(k) = setup.fitted.iter().position(|&j| j == i) {
            for key in setup.extras.keys() {
                names.push(format!("{}[{}]", key.name(), rec.name));
            }
            fitted_record(&setup, &joint, p, &cov, k)
        } else {
            let (one, runs) = validation_record(&setup, &p[..ns], i);
            evaluations += runs;
            one
        };
        notes.extend(record_notes(rec, &setup.prepared[i], &one));
        out.push(RecordFit {
            name: rec.name.clone(),
            role: rec.role,
            ..one
        });
    }
    let fitted_residuals: Vec<f64> = (out.iter())
        .filter(|r| r.role == Role::Fitted)
        .flat_map(|r| r.residuals.iter().copied())
        .collect();
    let validation: Vec<f64> = (out.iter())
        .filter(|r| r.role == Role::Validation)
        .flat_map(|r| r.residuals.iter().copied())
        .collect();
    let round_off = best.cost() <= ROUND_OFF * ROUND_OFF * best.r.len() as f64;
    if options.profile && round_off {
        notes.push(
            "the residuals are at round-off (a record without noise): no profile interval".into(),
        );
    }
    evaluations += joint.runs.get() + cov.runs;
    let fit = JointFit {
        scenario,
        air_ratio,
        shared,
        records: out,
        names,
        correlation: cov.correlation(),
        information: shared_information(&setup.layout, keys, p, &cov),
        profiles: Vec::new(),
        rms: rms(&fitted_residuals),
        validation_rms: (!validation.is_empty()).then(|| rms(&validation)),
        evaluations,
        notes,
    };
    Ok(Profiling {
        setup,
        best,
        cov,
        fit,
        wanted: options.profile && !round_off,
        next: 0,
    })
}

/// A residual (in units of the record's scale) this small is round-off.
const ROUND_OFF: f64 = 1e-12;

/// The estimate of a record's own coordinate j (x0, offset or delay, by the layout).
fn own_estimate(layout: &Layout, p: &[f64], cov: &Covariance, j: usize, key: Key) -> Estimate {
    let std = layout.derivative(key, p[j]).abs() * cov.sd(j);
    let undetermined = cov.null_of[j].then(|| {
        "it moves the response only together with others: the record does not tell them apart"
            .to_string()
    });
    Estimate {
        key,
        value: layout.value(key, p[j]),
        std: (undetermined.is_none() && std.is_finite()).then_some(std),
        undetermined,
    }
}

/// A record's own estimates at coordinates p from `own` on: x0, offset, delay.
fn own_estimates(
    setup: &Setup,
    p: &[f64],
    cov: &Covariance,
    own: usize,
) -> (Estimate, Option<Estimate>, Option<Estimate>) {
    let keys = setup.extras.keys();
    let at = |key: Key| {
        (keys.iter().position(|&k| k == key))
            .map(|i| own_estimate(&setup.layout, p, cov, own + i, key))
    };
    (
        own_estimate(&setup.layout, p, cov, own, Key::X0),
        at(Key::Offset),
        at(Key::Delay),
    )
}

/// A record's fit from its residuals (the objective's: weighted, in the scale's units).
fn record_fit(
    setup: &Setup,
    i: usize,
    r: &DVector<f64>,
    (x0, offset, delay): (Estimate, Option<Estimate>, Option<Estimate>),
) -> RecordFit {
    let prep = &setup.prepared[i];
    let (from, to) = setup.windows[i];
    let residuals: Vec<f64> = r
        .iter()
        .map(|e| -e * setup.layout.scale / prep.weight)
        .collect();
    let fitted = prep.x[from..to]
        .iter()
        .zip(&residuals)
        .map(|(d, e)| d - e)
        .collect();
    RecordFit {
        name: String::new(),
        role: Role::Fitted,
        x0,
        offset,
        delay,
        samples: (from, to),
        times: prep.times.t[from..to].to_vec(),
        rms: rms(&residuals),
        noise: prep.noise,
        fitted,
        residuals,
    }
}

/// Fitted record k (of the fitted ones) at the joint optimum.
fn fitted_record(
    setup: &Setup,
    joint: &Joint<'_>,
    p: &[f64],
    cov: &Covariance,
    k: usize,
) -> RecordFit {
    let (q, extra) = joint.coordinates(p, k);
    let r = joint.record(k, &q, extra);
    record_fit(
        setup,
        setup.fitted[k],
        &r,
        own_estimates(setup, p, cov, joint.own(k)),
    )
}

/// Validation record i: the shared coordinates held, its own x0 (from its first sample)
/// and offset polished. Returns its fit and the runs made.
fn validation_record(setup: &Setup, shared: &[f64], i: usize) -> (RecordFit, usize) {
    let (best, cov, runs) = setup.own(i, shared);
    let mut one = record_fit(setup, i, &best.r, own_estimates(setup, &best.p, &cov, 0));
    one.role = Role::Validation;
    (one, runs)
}

/// What to say of one record: residuals far above its noise, a growth by orders of
/// magnitude within its window.
fn record_notes(rec: &Record, prep: &Prepared, one: &RecordFit) -> Vec<String> {
    let mut notes = Vec::new();
    if one.rms > 3.0 * prep.noise {
        notes.push(format!(
            "record {}: its residual RMS ({:.3e} m) is {:.0} times its noise ({:.1e} m): the \
             model does not explain it (another servo, the other order, an offset of the \
             sensor, a disturbance: a window can leave a part out)",
            rec.name,
            one.rms,
            one.rms / prep.noise,
            prep.noise
        ));
    }
    let peak = |xs: &[f64]| xs.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let w = &prep.x[one.samples.0..one.samples.1];
    let tenth = (w.len() / 10).max(1);
    let (early, late) = (peak(&w[..tenth]), peak(&w[w.len() - tenth..]));
    if late > 100.0 * early.max(prep.noise) {
        notes.push(format!(
            "record {} grows {:.0}-fold within its window: a real servo would reach its stroke \
             or its pressure limit first; end the window before it does",
            rec.name,
            late / early.max(prep.noise)
        ));
    }
    notes
}

/// The information of the shared coordinates with the others marginalised (the Schur
/// complement, over the others' determined directions), in SI units.
fn shared_information(layout: &Layout, keys: &[Key], p: &[f64], cov: &Covariance) -> Vec<Vec<f64>> {
    let ns = keys.len();
    let n = cov.info.nrows();
    let ss = cov.info.view((0, 0), (ns, ns)).into_owned();
    let marginal = if n > ns {
        let sr = cov.info.view((0, ns), (ns, n - ns)).into_owned();
        let rr = cov.info.view((ns, ns), (n - ns, n - ns)).into_owned();
        let tol = 1e-12 * rr.norm();
        match rr.pseudo_inverse(tol) {
            Ok(rr_inv) => &ss - &sr * rr_inv * sr.transpose(),
            Err(_) => ss,
        }
    } else {
        ss
    };
    (0..ns)
        .map(|i| {
            (0..ns)
                .map(|j| {
                    let di = layout.derivative(keys[i], p[i]);
                    let dj = layout.derivative(keys[j], p[j]);
                    marginal[(i, j)] / (di * dj)
                })
                .collect()
        })
        .collect()
}
