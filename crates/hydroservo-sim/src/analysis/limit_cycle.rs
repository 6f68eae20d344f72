//! The second-order limit cycle: the fixed point of the half-cycle map A → A', its
//! stability, and the existence threshold K·T > 3.0448.

use super::{Flow, HalfCycle, LimitCycle, LimitCycleReport};
use crate::{Method, Order, Plant, SimError};

/// The second-order limit cycle of K/(s(Ts+1)) with a backlash of half-width `h` (m).
///
/// ```
/// # use hydroservo_sim::{Plant, Method, analysis::limit_cycle};
/// let plant = Plant::second(20.14 / 1e-3, 1e-3).unwrap(); // K·T = 20.14
/// let r = limit_cycle(&plant, 10e-6, Method::Exact).unwrap();
/// let c = r.cycle.unwrap();
/// assert!((c.amplitude / 10e-6 - 4.817).abs() < 1e-3);   // A/h = 4.817
/// assert!(c.stable);
/// ```
pub fn limit_cycle(plant: &Plant, h: f64, method: Method) -> Result<LimitCycleReport, SimError> {
    if plant.order != Order::Second {
        return Err(SimError::Invalid(
            "limit_cycle is the second-order analysis; use critical for the third order".into(),
        ));
    }
    // Bounded as in a scenario: h = 1e308 m made the amplitude overflow to inf.
    SimError::check(
        "backlash h",
        h,
        |h| (0.0..=crate::model::MAX_LENGTH).contains(&h),
        "0 ≤ h ≤ 10 m",
    )?;
    let flow = Flow::new(plant, method)?;
    let kt = plant.kt();
    if h == 0.0 {
        return Ok(LimitCycleReport {
            cycle: None,
            reason: "no backlash (h = 0): the second-order loop is linear and stable, every \
                     motion decays"
                .into(),
            kt,
        });
    }
    let t = plant.time_constant;
    Ok(match flow.second_order_cycle() {
        CycleSearch::Found {
            a,
            tau_half,
            multiplier,
        } => LimitCycleReport {
            cycle: Some(LimitCycle {
                amplitude: a * h,
                period: 2.0 * tau_half * t,
                multiplier,
                stable: multiplier.abs() < 1.0,
            }),
            reason: format!(
                "stable limit cycle: the half-cycle map A → A' has an attracting fixed point \
                 (dA'/dA = {multiplier:.4})"
            ),
            kt,
        },
        CycleSearch::NoReversal => LimitCycleReport {
            cycle: None,
            reason: format!(
                "no limit cycle: after crossing the play the motion does not reverse (the \
                 engaged loop is overdamped, K·T = {kt:.4} ≤ 1/4) and creeps to rest"
            ),
            kt,
        },
        CycleSearch::Decays => LimitCycleReport {
            cycle: None,
            reason: format!(
                "no limit cycle: A' < A for every amplitude, so every oscillation decays into \
                 the play (K·T = {kt:.4} is below the existence threshold K·T = {:.4})",
                limit_cycle_threshold()
            ),
            kt,
        },
    })
}

pub(super) enum CycleSearch {
    Found {
        a: f64,
        tau_half: f64,
        multiplier: f64,
    },
    NoReversal,
    Decays,
}

impl Flow {
    /// A' (h = 1) for the second order, or None if the half-cycle does not end at a minimum.
    fn next_amplitude(&self, a: f64) -> Option<(f64, f64)> {
        match self.half_cycle(a, 0.0) {
            HalfCycle::Next { a, tau, .. } => Some((a, tau)),
            _ => None,
        }
    }

    pub(super) fn second_order_cycle(&self) -> CycleSearch {
        // Scan a = A/h on a geometric grid; the attracting cycle is the largest a where
        // A' − A turns from positive to negative.
        let mut prev: Option<(f64, f64)> = None;
        let mut best = None;
        let mut any_reversal = false;
        let mut a = 1.0 + 1e-3;
        while a < 1e8 {
            if let Some((next, _)) = self.next_amplitude(a) {
                any_reversal = true;
                let g = next - a;
                if let Some((pa, pg)) = prev
                    && pg > 0.0
                    && g <= 0.0
                {
                    best = Some((pa, a));
                }
                prev = Some((a, g));
                // Far above the last crossing A'/A has settled below 1: stop the scan.
                if g < 0.0
                    && next / a < 0.999
                    && best.is_some()
                    && a > 64.0 * best.map_or(0.0, |b: (f64, f64)| b.1)
                {
                    break;
                }
            } else {
                prev = None;
            }
            a *= 1.25;
        }
        if !any_reversal {
            return CycleSearch::NoReversal;
        }
        let Some((lo, hi)) = best else {
            return CycleSearch::Decays;
        };
        let g = |a: f64| self.next_amplitude(a).map_or(f64::NAN, |(n, _)| n - a);
        let Ok(root) = crate::roots::brent(g, lo, hi, 1e-14 * hi, 200) else {
            return CycleSearch::Decays;
        };
        let Some((_, tau_half)) = self.next_amplitude(root) else {
            return CycleSearch::Decays;
        };
        let eps = 1e-6 * root;
        let multiplier = match (
            self.next_amplitude(root + eps),
            self.next_amplitude(root - eps),
        ) {
            (Some((p, _)), Some((m, _))) => (p - m) / (2.0 * eps),
            _ => f64::NAN,
        };
        CycleSearch::Found {
            a: root,
            tau_half,
            multiplier,
        }
    }
}

/// The smallest K·T for which the second-order loop has a limit cycle: 3.0448. It is a
/// constant of the loop (K·T is its only parameter once x is measured in h), so it is
/// kept as found by [`limit_cycle_threshold_search`] rather than searched for at every
/// start (7 ms natively, several times that in the page's first frame); a test checks
/// that the search still finds it.
pub fn limit_cycle_threshold() -> f64 {
    LIMIT_CYCLE_THRESHOLD
}

/// [`limit_cycle_threshold`]'s value, as [`limit_cycle_threshold_search`] finds it.
const LIMIT_CYCLE_THRESHOLD: f64 = 3.044_811_643_877_892_5;

/// The smallest K·T for which the second-order loop has a limit cycle, searched for: a
/// bisection over [1, 10] on whether the exact half-cycle map has an attracting fixed
/// point, to 1e-11.
pub fn limit_cycle_threshold_search() -> f64 {
    let has_cycle = |k: f64| {
        Plant::second(k, 1.0)
            .and_then(|p| Flow::new(&p, Method::Exact))
            .is_ok_and(|f| matches!(f.second_order_cycle(), CycleSearch::Found { .. }))
    };
    let (mut lo, mut hi) = (1.0, 10.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if has_cycle(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}
