//! The return map on the reversal section, as a curve: the amplitude |x| at the next
//! engaged reversal against the amplitude at this one, in units of h (the half-cycle map
//! of the module's definitions).
//!
//! - Second order: the map A → A' is one-dimensional; the curve is sampled over A, and
//!   its fixed point is the limit cycle ([`super::limit_cycle()`]'s own root).
//! - Third order: the map is of the plane (A, Z); runs are drawn onto the unstable
//!   manifold of the critical orbit (the saddle's slow direction), on which it acts as a
//!   map of A alone. The curve is that manifold's image, traced by iterating the map from
//!   just beside the orbit along its unstable eigenvector, both ways; its fixed point is
//!   the critical orbit's amplitude A\*/h ([`super::critical()`]'s own orbit).
//!
//! The slope at the fixed point is the multiplier: below 1 in magnitude the cycle
//! attracts (second order), above 1 the orbit repels (third order).

use nalgebra::{Matrix2, Vector2};

use super::limit_cycle::CycleSearch;
use super::{Flow, HalfCycle};
use crate::{Method, Order, Plant, SimError};

/// Points of the second-order curve.
const CURVE_POINTS: usize = 80;
/// Iterations of the third-order map along each branch of the manifold.
const MANIFOLD_STEPS: usize = 80;

/// The return map of a loop, in units of h.
#[derive(Debug, Clone, PartialEq)]
pub struct ReturnMap {
    /// Points (A_n/h, A_n+1/h) along the map, in increasing A_n.
    pub curve: Vec<[f64; 2]>,
    /// The fixed point A/h: the limit cycle (second order) or the critical orbit (third
    /// order), if there is one.
    pub fixed: Option<f64>,
    /// dA_n+1/dA_n at the fixed point (the multiplier; the unstable one for the third
    /// order).
    pub slope: Option<f64>,
}

/// The return map of `plant` on the reversal section (see the module's docs).
pub fn return_map(plant: &Plant, method: Method) -> Result<ReturnMap, SimError> {
    let flow = Flow::new(plant, method)?;
    Ok(match plant.order {
        Order::Second => second_order(&flow),
        Order::Third => third_order(&flow, plant),
    })
}

/// A → A' over a geometric grid up to three times the cycle (or 100 h without one).
fn second_order(flow: &Flow) -> ReturnMap {
    let (fixed, slope) = match flow.second_order_cycle() {
        CycleSearch::Found { a, multiplier, .. } => (Some(a), Some(multiplier)),
        _ => (None, None),
    };
    let top = fixed.map_or(100.0, |a| 3.0 * a);
    let lo: f64 = 1.0 + 1e-3;
    let curve = (0..CURVE_POINTS)
        .filter_map(|i| {
            let a = lo * (top / lo).powf(i as f64 / (CURVE_POINTS - 1) as f64);
            match flow.half_cycle(a, 0.0) {
                HalfCycle::Next { a: next, .. } => Some([a, next]),
                _ => None,
            }
        })
        .collect();
    ReturnMap {
        curve,
        fixed,
        slope,
    }
}

/// The map along the unstable manifold of the critical orbit.
fn third_order(flow: &Flow, plant: &Plant) -> ReturnMap {
    let Some(orbit) = flow.saddle_orbit(plant) else {
        return ReturnMap {
            curve: Vec::new(),
            fixed: None,
            slope: None,
        };
    };
    let p = orbit.p;
    let ev = orbit.jacobian.complex_eigenvalues();
    let unstable = if ev[0].re.abs() >= ev[1].re.abs() {
        ev[0].re
    } else {
        ev[1].re
    };
    let mut curve = vec![[p.x, p.x]];
    if ev[0].im == 0.0 {
        let dir = eigenvector(&orbit.jacobian, unstable);
        for sign in [1.0, -1.0] {
            let mut q = p + dir * (sign * 1e-3 * p.x);
            for _ in 0..MANIFOLD_STEPS {
                let HalfCycle::Next { a, z, .. } = flow.half_cycle(q.x, q.y) else {
                    break;
                };
                // Out to ten times the orbit (the plot's range) or into the play.
                if !(a > 1.0 && a < 10.0 * p.x) {
                    break;
                }
                curve.push([q.x, a]);
                q = Vector2::new(a, z);
            }
        }
    }
    curve.sort_by(|a, b| a[0].total_cmp(&b[0]));
    ReturnMap {
        curve,
        fixed: Some(p.x),
        slope: (ev[0].im == 0.0).then_some(unstable),
    }
}

/// A unit eigenvector of the real eigenvalue `lambda` of `m`, oriented to increase A.
fn eigenvector(m: &Matrix2<f64>, lambda: f64) -> Vector2<f64> {
    let a = m - Matrix2::identity() * lambda;
    let v = if a[(0, 1)].abs() > a[(0, 0)].abs() {
        Vector2::new(1.0, -a[(0, 0)] / a[(0, 1)])
    } else if a[(0, 0)] != 0.0 {
        Vector2::new(-a[(0, 1)] / a[(0, 0)], 1.0)
    } else {
        Vector2::new(1.0, 0.0)
    }
    .normalize();
    if v.x < 0.0 { -v } else { v }
}
