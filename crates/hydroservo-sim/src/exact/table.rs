//! The exact method's tables of one mode: the maps exp(M·δ) at δ = Δ·2^(up − i), built
//! once per linear element, and a step by them.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// Levels of the table: δ_52 = Δ·2⁻⁵² is below the rounding of τ for any τ ≥ Δ.
const LEVELS: usize = 53;

/// The maps of one mode (engaged or gap) at δ_i = base·2^(up − i), i = 0 … up + 52:
/// `up` doubling levels above the base step (built by squaring) and 52 halvings below.
#[derive(Debug, Clone)]
pub(super) struct ModeTable {
    pub(super) base: f64,
    pub(super) up: usize,
    phi: Vec<Matrix3<f64>>,
    gamma: Vec<Vector3<f64>>,
    /// δ_i = base·2^(up − i): exact powers of two times the base, kept rather than
    /// recomputed (a `powi` per level per step was a third of a long run's time).
    deltas: Vec<f64>,
}

impl ModeTable {
    #[allow(
        clippy::cast_possible_wrap,
        reason = "levels are below up + LEVELS, a small constant"
    )]
    pub(super) fn new(a: &Matrix3<f64>, forcing_row: usize, base: f64, up: usize) -> Self {
        let mut m = Matrix4::<f64>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
        m[(forcing_row, 3)] = 1.0;
        let mut phi = Vec::with_capacity(up + LEVELS);
        let mut gamma = Vec::with_capacity(up + LEVELS);
        let norm = m.abs().row_sum().max();
        for j in 0..LEVELS {
            let delta = base * 0.5_f64.powi(j as i32);
            let md = m * delta;
            let e = if norm * delta < 1.0 / 1024.0 {
                taylor_exp(&md)
            } else {
                md.exp()
            };
            phi.push(e.fixed_view::<3, 3>(0, 0).into_owned());
            gamma.push(e.fixed_view::<3, 1>(0, 3).into_owned());
        }
        // Doublings: Φ(2δ) = Φ(δ)², γ(2δ) = Φ(δ)·γ(δ) + γ(δ).
        for _ in 0..up {
            let (p, g) = (phi[0], gamma[0]);
            phi.insert(0, p * p);
            gamma.insert(0, p * g + g);
        }
        let deltas = (0..phi.len())
            .map(|i| base * 2.0_f64.powi(up as i32 - i as i32))
            .collect();
        Self {
            base,
            up,
            phi,
            gamma,
            deltas,
        }
    }

    #[inline]
    pub(super) fn levels(&self) -> usize {
        self.phi.len()
    }

    #[inline]
    pub(super) fn delta(&self, level: usize) -> f64 {
        self.deltas[level]
    }

    #[inline]
    pub(super) fn apply(&self, level: usize, s: &[f64; 3], f: f64) -> [f64; 3] {
        let v = self.phi[level] * Vector3::from(*s) + self.gamma[level] * f;
        [v.x, v.y, v.z]
    }

    /// Advances by `delta ≤ base` using the binary digits of delta/base.
    pub(super) fn advance(&self, s: &[f64; 3], f: f64, delta: f64) -> [f64; 3] {
        let mut s = *s;
        let mut left = delta;
        for j in self.up..self.levels() {
            let d = self.delta(j);
            if d <= left {
                s = self.apply(j, &s, f);
                left -= d;
            }
        }
        s
    }
}

/// Doubling levels of the gap table: steps up to 2⁴⁰ base steps, for the slow creep of x
/// across the play when the backlash output is nearly zero.
pub(super) const GAP_DOUBLINGS: usize = 40;

/// exp(X) by its Taylor series, for ‖X‖ < 2⁻¹⁰ (8 terms: truncation below 1e-30).
fn taylor_exp(x: &Matrix4<f64>) -> Matrix4<f64> {
    let mut sum = Matrix4::identity();
    let mut term = Matrix4::identity();
    for n in 1..=8 {
        term = term * x / f64::from(n);
        sum += term;
    }
    sum
}
