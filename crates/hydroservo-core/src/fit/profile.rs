//! Profile-likelihood intervals: for one parameter held at values on each side of its
//! estimate, the others polished again, the rise of the cost Δχ² = (S − Ŝ)/σ² (σ² the
//! residual variance at the optimum). The 68 % interval is where Δχ² ≤ 1, the 95 % one
//! where Δχ² ≤ 3.84 (one parameter's χ²). Unlike ±σ it follows a curved or one-sided
//! cost (a play near zero, a ratio near its bound) and does not depend on a derivative at
//! one point of a cost that can be rough at small scales.

use serde::Serialize;

use super::Key;
use super::judge::{Covariance, Objective};
use super::lm::polish;

/// Δχ² of the 68 % and 95 % intervals of one parameter.
pub const LEVEL_68: f64 = 1.0;
/// See [`LEVEL_68`].
pub const LEVEL_95: f64 = 3.841_458_820_694_124;

/// The profile's steps from the estimate, in units of the parameter's σ.
const LADDER: [f64; 14] = [
    0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.5, 8.0, 10.0, 13.0, 16.0, 20.0,
];

/// Levenberg–Marquardt's patience and tolerance at a profile's point.
const PATIENCE: usize = 8;
const TOL: f64 = 1e-8;

/// The profile of one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// Which parameter.
    pub key: Key,
    /// Its estimate (SI).
    pub value: f64,
    /// The 68 % interval's ends (SI); `None` where the profile stays below the level as
    /// far as it was followed (20 σ, or the parameter's bound: then the bound).
    pub lo68: Option<f64>,
    /// See `lo68`.
    pub hi68: Option<f64>,
    /// The 95 % interval's ends (SI).
    pub lo95: Option<f64>,
    /// See `lo95`.
    pub hi95: Option<f64>,
    /// The profile: (value in SI, Δχ²), in increasing value, the estimate among them.
    pub points: Vec<(f64, f64)>,
    /// Where the profile and ±σ disagree, or the profile found a lower cost.
    pub notes: Vec<String>,
}

/// What a profile needs of the fit.
pub(super) struct Optimum<'a, 'f> {
    /// The objective (residuals at coordinates).
    pub f: &'a Objective<'f>,
    /// The optimum's coordinates and cost.
    pub p: &'a [f64],
    pub cost: f64,
    /// The covariance there.
    pub cov: &'a Covariance,
}

/// The profile of coordinate `j` (parameter `key`, its SI value from the coordinate by
/// `value`; `bounded`: the coordinate's value is even in it, h = |c|·scale, v = c², so
/// the profile stops at 0) and the runs of the objective it made.
pub(super) fn profile(
    opt: &Optimum<'_, '_>,
    j: usize,
    key: Key,
    value: &dyn Fn(f64) -> f64,
    bounded: bool,
) -> (Profile, usize) {
    let pj = opt.p[j];
    let sd = opt.cov.sd(j);
    let sd = if sd.is_finite() && sd > 0.0 {
        sd
    } else {
        1e-3 * pj.abs().max(1.0)
    };
    let mut runs = 0;
    let sides = [1.0, -1.0].map(|sign| {
        let (side, used) = walk(opt, j, sign * sd, bounded);
        runs += used;
        side
    });
    let v = value(pj);
    // Side 0 goes up in the coordinate: up in the value too, unless the coordinate is
    // below 0 (h = |c|·scale).
    let up = value(pj + sd) >= v;
    let ends = |level: f64| {
        let (a, b) = (
            end(&sides[0], level).map(|d| value(pj + d)),
            end(&sides[1], level).map(|d| value(pj + d)),
        );
        if up { (b, a) } else { (a, b) }
    };
    let (lo68, hi68) = ends(LEVEL_68);
    let (lo95, hi95) = ends(LEVEL_95);
    let mut points: Vec<(f64, f64)> = (sides.iter())
        .flat_map(|s| s.points.iter())
        .map(|&(d, r)| (value(pj + d), r))
        .chain(std::iter::once((v, 0.0)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let sigma = (value(pj + sd) - value(pj - sd)).abs() / 2.0;
    let mut profile = Profile {
        key,
        value: v,
        lo68,
        hi68,
        lo95,
        hi95,
        points,
        notes: Vec::new(),
    };
    profile.notes = notes(&profile, sigma);
    (profile, runs)
}

/// One side of a profile: (step from the estimate in the coordinate, Δχ²) outwards, and
/// whether it ended at the coordinate's bound 0.
struct Side {
    points: Vec<(f64, f64)>,
    at_bound: bool,
}

/// Follows the profile of coordinate j from the optimum in steps of `unit` (σ, signed)
/// along [`LADDER`] until Δχ² is past the 95 % level (or the bound): the side and the
/// runs made.
fn walk(opt: &Optimum<'_, '_>, j: usize, unit: f64, bounded: bool) -> (Side, usize) {
    let n = opt.p.len();
    let s2 = opt.cov.s2.max(f64::MIN_POSITIVE);
    let pj = opt.p[j];
    let free: Vec<usize> = (0..n).filter(|&k| k != j).collect();
    let steps: Vec<f64> = (free.iter())
        .map(|&k| (0.3 * opt.cov.sd(k)).max(1e-6 * opt.p[k].abs().max(1.0)))
        .collect();
    // The others start on the ridge the covariance predicts, from the last point.
    let ridge: Vec<f64> = (0..n)
        .map(|k| {
            if opt.cov.cov[(j, j)] > 0.0 {
                opt.cov.cov[(k, j)] / opt.cov.cov[(j, j)]
            } else {
                0.0
            }
        })
        .collect();
    let mut side = Side {
        points: Vec::new(),
        at_bound: false,
    };
    let mut runs = 0;
    let mut previous: Vec<f64> = opt.p.to_vec();
    for &t in &LADDER {
        let mut delta = t * unit;
        // h = |c| and v = c²: past 0 the coordinate repeats the values before it.
        if bounded && pj != 0.0 && (pj + delta) * pj <= 0.0 {
            delta = -pj;
            side.at_bound = true;
        }
        let moved = delta - (previous[j] - pj);
        let start: Vec<f64> = (previous.iter().zip(&ridge))
            .map(|(c, slope)| c + slope * moved)
            .collect();
        let mut start = start;
        start[j] = pj + delta;
        let polished = polish(opt.f, &start, &free, &steps, PATIENCE, TOL);
        runs += polished.runs;
        let rise = (polished.cost() - opt.cost) / s2;
        side.points.push((delta, rise));
        previous = polished.p;
        if side.at_bound || rise > LEVEL_95 + 1.0 && t >= 1.0 {
            break;
        }
    }
    (side, runs)
}

/// Where a side crosses `level` (the step from the estimate): past the outermost point
/// below it, interpolated in √Δχ² (linear in the step for a parabola); the bound when the
/// side stays below the level to it; `None` when it stays below as far as followed.
fn end(side: &Side, level: f64) -> Option<f64> {
    let pts = &side.points;
    let inner = pts.iter().rposition(|&(_, r)| r < level);
    let (d0, r0) = inner.map_or((0.0, 0.0), |i| pts[i]);
    match inner.map_or(pts.first(), |i| pts.get(i + 1)) {
        Some(&(d1, r1)) => {
            let (a, b) = (r0.max(0.0).sqrt(), r1.max(0.0).sqrt());
            let w = if b > a {
                (level.sqrt() - a) / (b - a)
            } else {
                1.0
            };
            Some(d0 + w.clamp(0.0, 1.0) * (d1 - d0))
        }
        None if side.at_bound => Some(pts.last().map_or(0.0, |p| p.0)),
        None => None,
    }
}

/// Where the profile and ±σ disagree, or the profile found a lower cost than the fit.
fn notes(p: &Profile, sigma: f64) -> Vec<String> {
    let mut notes = Vec::new();
    let lowest = p.points.iter().map(|p| p.1).fold(0.0, f64::min);
    if lowest < -LEVEL_68 {
        notes.push(format!(
            "the profile found a cost {:.1} σ² below the fit's: the fit stopped in a dimple of \
             a cost that is rough at small scales; the profile's interval is the one to use",
            -lowest
        ));
    }
    let v = p.value;
    if let (Some(lo), Some(hi)) = (p.lo68, p.hi68) {
        let half = (hi - lo) / 2.0;
        let (below, above) = (v - lo, hi - v);
        if sigma > 0.0 && !(0.67..=1.5).contains(&(half / sigma)) {
            notes.push(format!(
                "the 68 % profile interval is {:.2} times as wide as ±σ: the cost is not the \
                 parabola σ assumes there; the profile's interval is the one to use",
                half / sigma
            ));
        } else if below > 0.0 && above > 0.0 && !(0.5..=2.0).contains(&(above / below)) {
            notes.push(format!(
                "the 68 % profile interval is one-sided ({below:.2e} below, {above:.2e} above \
                 the estimate): ±σ does not describe it"
            ));
        }
    } else {
        notes.push(format!(
            "the profile stays below Δχ² = 1 on a side as far as it was followed: {} is bounded \
             only on one side by the record",
            p.key.name()
        ));
    }
    notes
}
