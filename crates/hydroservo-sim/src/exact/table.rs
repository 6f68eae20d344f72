//! The exact method's tables of one mode: the maps exp(M·δ) at δ = Δ·2^(up − i), built
//! once per linear element, and a step by them.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// One map of a table, q ↦ Φ·q + γ·f.
///
/// A whole product is nalgebra's. The binary search also asks for single components (the
/// one or two an event depends on, before the rest of a state it keeps): [`Map::row`]
/// writes one out with nalgebra's sums in nalgebra's order (`Matrix3 * Vector3` adds the
/// columns' terms one by one, then `+ γ·f`), so that every number is the one the whole
/// product gives, to the bit (a test below compares them).
#[derive(Debug, Clone, Copy)]
pub(super) struct Map {
    phi: Matrix3<f64>,
    gamma: Vector3<f64>,
}

impl Map {
    fn new(phi: &Matrix3<f64>, gamma: &Vector3<f64>) -> Self {
        Self {
            phi: *phi,
            gamma: *gamma,
        }
    }

    /// Component `i` of Φ·s + γ·f, summed as nalgebra sums the whole product.
    #[inline]
    pub(super) fn row(&self, i: usize, s: &[f64; 3], f: f64) -> f64 {
        let p = &self.phi;
        (p[(i, 0)] * s[0] + p[(i, 1)] * s[1]) + p[(i, 2)] * s[2] + self.gamma[i] * f
    }

    /// Φ·s + γ·f, by nalgebra.
    #[inline]
    pub(super) fn apply(&self, s: &[f64; 3], f: f64) -> [f64; 3] {
        let v = self.phi * Vector3::from(*s) + self.gamma * f;
        [v.x, v.y, v.z]
    }
}

/// Levels of the table: δ_52 = Δ·2⁻⁵² is below the rounding of τ for any τ ≥ Δ.
const LEVELS: usize = 53;

/// The maps of one mode (engaged or gap) at δ_i = base·2^(up − i), i = 0 … up + 52:
/// `up` doubling levels above the base step (built by squaring) and 52 halvings below.
#[derive(Debug, Clone)]
pub(super) struct ModeTable {
    pub(super) base: f64,
    pub(super) up: usize,
    maps: Vec<Map>,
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
        // (Φ, γ) by level, then written out as maps.
        let mut pairs: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::with_capacity(up + LEVELS);
        let norm = m.abs().row_sum().max();
        for j in 0..LEVELS {
            let delta = base * 0.5_f64.powi(j as i32);
            let md = m * delta;
            let e = if norm * delta < 1.0 / 1024.0 {
                taylor_exp(&md)
            } else {
                md.exp()
            };
            pairs.push((
                e.fixed_view::<3, 3>(0, 0).into_owned(),
                e.fixed_view::<3, 1>(0, 3).into_owned(),
            ));
        }
        // Doublings: Φ(2δ) = Φ(δ)², γ(2δ) = Φ(δ)·γ(δ) + γ(δ).
        for _ in 0..up {
            let (p, g) = pairs[0];
            pairs.insert(0, (p * p, p * g + g));
        }
        let deltas = (0..pairs.len())
            .map(|i| base * 2.0_f64.powi(up as i32 - i as i32))
            .collect();
        let maps = pairs.iter().map(|(p, g)| Map::new(p, g)).collect();
        Self {
            base,
            up,
            maps,
            deltas,
        }
    }

    #[inline]
    pub(super) fn levels(&self) -> usize {
        self.maps.len()
    }

    #[inline]
    pub(super) fn delta(&self, level: usize) -> f64 {
        self.deltas[level]
    }

    #[inline]
    pub(super) fn apply(&self, level: usize, s: &[f64; 3], f: f64) -> [f64; 3] {
        self.maps[level].apply(s, f)
    }

    /// The binary search down the table of a run without a varying command, from `s`:
    /// the last state before the event within (0, `span`] and its time. `keep(map, s)`
    /// is the state after `map` from `s` if that state is not past the event, else None;
    /// it computes the components the event depends on first, so that a state past it
    /// (about half of them) costs one or two rows of the product instead of three.
    #[inline]
    pub(super) fn search(
        &self,
        s: &[f64; 3],
        span: f64,
        keep: impl Fn(&Map, &[f64; 3]) -> Option<[f64; 3]>,
    ) -> ([f64; 3], f64) {
        let mut s = *s;
        let mut t = 0.0;
        // The levels of a step at least `span` would land past it from t = 0, and t is 0
        // until a level is taken: they are skipped (the gap's forty doublings, which every
        // search of a closure went through).
        let first = self.first_below(span);
        for (map, &d) in self.maps[first..].iter().zip(&self.deltas[first..]) {
            if t + d < span
                && let Some(next) = keep(map, &s)
            {
                s = next;
                t += d;
            }
        }
        (s, t)
    }

    /// The first level whose step is below `span` (the steps fall by halves).
    #[inline]
    pub(super) fn first_below(&self, span: f64) -> usize {
        self.deltas.partition_point(|&d| d >= span)
    }

    /// Advances by `delta ≤ base` using the binary digits of delta/base.
    ///
    /// The levels above delta are skipped by a binary search of their steps (which fall
    /// by halves): a sampled run's most frequent call here is the hair of τ's rounding
    /// that a full step left to its sample, which needs only the last few levels.
    pub(super) fn advance(&self, s: &[f64; 3], f: f64, delta: f64) -> [f64; 3] {
        let mut s = *s;
        let mut left = delta;
        let first = self.up + self.deltas[self.up..].partition_point(|&d| d > left);
        for (map, &d) in self.maps[first..].iter().zip(&self.deltas[first..]) {
            if d <= left {
                s = map.apply(&s, f);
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

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Vector3};

    use super::Map;

    /// The written-out product is nalgebra's to the bit (what keeps every exact run's
    /// numbers, and the CLI's golden outputs, as they were).
    #[test]
    fn a_map_computes_what_nalgebra_computes_to_the_bit() {
        // A small deterministic generator: values of every sign and many magnitudes.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            #[allow(clippy::cast_precision_loss, reason = "a test's random numbers")]
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            (u - 0.5) * 10f64.powi(((x % 13) as i32) - 6)
        };
        for _ in 0..2000 {
            let phi = Matrix3::from_fn(|_, _| next());
            let gamma = Vector3::from_fn(|_, _| next());
            let s = [next(), next(), next()];
            let f = next();
            let want = phi * Vector3::from(s) + gamma * f;
            let got = Map::new(&phi, &gamma).apply(&s, f);
            for i in 0..3 {
                assert_eq!(
                    got[i].to_bits(),
                    want[i].to_bits(),
                    "{phi} {gamma} {s:?} {f}"
                );
            }
        }
    }
}
