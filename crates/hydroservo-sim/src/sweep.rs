//! The analyses over ranges of parameters: amplitude versus h, critical values versus v,
//! limit cycle versus K·T, each with the describing-function prediction beside it.

use serde::{Deserialize, Serialize};

use super::analysis::{self, CriticalReport};
use super::describing;
use super::{InitialBacklash, Method, Order, PhysicalParams, Plant, SimError};

/// Relative tolerance of critical x0 in sweeps.
pub const SWEEP_TOL: f64 = 1e-9;

/// One row of an h sweep (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HRow {
    /// Backlash half-width h (m).
    pub h: f64,
    /// Second order: the limit-cycle amplitude; third order: the critical amplitude A\* (m).
    pub amplitude: Option<f64>,
    /// Third order: the critical initial displacement x0_c (m).
    pub x0_critical: Option<f64>,
    /// Period of the cycle or orbit (s).
    pub period: Option<f64>,
}

/// The amplitude (and, third order, x0_c) for each h. By homogeneity every column is
/// proportional to h; the sweep computes each row independently, so it shows that.
pub fn over_h(
    plant: &Plant,
    hs: &[f64],
    init: InitialBacklash,
    method: Method,
) -> Result<Vec<HRow>, SimError> {
    hs.iter()
        .map(|&h| match plant.order {
            Order::Second => {
                let r = analysis::limit_cycle(plant, h, method)?;
                Ok(HRow {
                    h,
                    amplitude: r.cycle.map(|c| c.amplitude),
                    x0_critical: None,
                    period: r.cycle.map(|c| c.period),
                })
            }
            Order::Third => {
                if h == 0.0 {
                    return Ok(HRow {
                        h,
                        amplitude: Some(0.0),
                        x0_critical: Some(0.0),
                        period: None,
                    });
                }
                let r = analysis::critical(plant, h, init, method, SWEEP_TOL)?;
                Ok(HRow {
                    h,
                    amplitude: r.orbit.map(|o| o.amplitude),
                    x0_critical: r.x0_critical,
                    period: r.orbit.map(|o| o.period),
                })
            }
        })
        .collect()
}

/// One row of a v sweep of the third-order loop, amplitudes in units of h.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VRow {
    /// Air volume ratio (fraction).
    pub v: f64,
    /// T2 (s).
    pub t2: f64,
    /// 2ζ.
    pub two_zeta: f64,
    /// K (1/s).
    pub gain: f64,
    /// Hurwitz margin 2ζ − K·T2.
    pub hurwitz_margin: f64,
    /// x0_c/h (None where the loop is stable or no run diverges).
    pub x0_critical_ratio: Option<f64>,
    /// A\*/h of the unstable orbit.
    pub amplitude_ratio: Option<f64>,
    /// Period of the orbit over T2.
    pub period_ratio: Option<f64>,
    /// The describing-function A\*/h (largest harmonic-balance root).
    pub df_amplitude_ratio: Option<f64>,
    /// The describing-function period over T2.
    pub df_period_ratio: Option<f64>,
}

/// Critical values and the DF prediction for each v, from physical data.
pub fn over_v(
    phys: &PhysicalParams,
    vs: &[f64],
    init: InitialBacklash,
) -> Result<Vec<VRow>, SimError> {
    vs.iter().map(|&v| v_row(phys, v, init)).collect()
}

/// One row of [`over_v`].
pub fn v_row(phys: &PhysicalParams, v: f64, init: InitialBacklash) -> Result<VRow, SimError> {
    let plant = phys.third_order(v)?;
    let t = plant.time_constant;
    let CriticalReport {
        x0_critical, orbit, ..
    } = analysis::critical(&plant, 1.0, init, Method::Exact, SWEEP_TOL)?;
    let df = describing::predict(&plant)?.last().copied();
    Ok(VRow {
        v,
        t2: t,
        two_zeta: plant.two_zeta(),
        gain: plant.gain,
        hurwitz_margin: plant.hurwitz_margin(),
        x0_critical_ratio: x0_critical,
        amplitude_ratio: orbit.map(|o| o.amplitude),
        period_ratio: orbit.map(|o| o.period / t),
        df_amplitude_ratio: df.map(|d| d.amplitude_ratio),
        df_period_ratio: df.map(|d| d.period / t),
    })
}

/// One row of a K·T sweep of the second-order loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KtRow {
    /// K·T.
    pub kt: f64,
    /// Limit-cycle A/h.
    pub amplitude_ratio: Option<f64>,
    /// Period over T.
    pub period_ratio: Option<f64>,
    /// dA'/dA at the cycle.
    pub multiplier: Option<f64>,
    /// The describing-function A/h (largest stable root).
    pub df_amplitude_ratio: Option<f64>,
    /// The describing-function period over T.
    pub df_period_ratio: Option<f64>,
}

/// The second-order limit cycle and its DF prediction for each K·T.
pub fn over_kt(kts: &[f64]) -> Result<Vec<KtRow>, SimError> {
    kts.iter().map(|&kt| kt_row(kt)).collect()
}

/// One row of [`over_kt`].
pub fn kt_row(kt: f64) -> Result<KtRow, SimError> {
    let plant = Plant::second(kt, 1.0)?;
    let r = analysis::limit_cycle(&plant, 1.0, Method::Exact)?;
    let df = describing::predict(&plant)?.into_iter().rfind(|p| p.stable);
    Ok(KtRow {
        kt,
        amplitude_ratio: r.cycle.map(|c| c.amplitude),
        period_ratio: r.cycle.map(|c| c.period),
        multiplier: r.cycle.map(|c| c.multiplier),
        df_amplitude_ratio: df.map(|d| d.amplitude_ratio),
        df_period_ratio: df.map(|d| d.period),
    })
}
