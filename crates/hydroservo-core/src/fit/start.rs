//! Starting values from the record itself, and the grid of starts the global search
//! screens.
//!
//! While |x| is large against h the loop is nearly linear (x_k ≈ x ∓ h), so the first
//! oscillations show the closed loop's complex poles −σ ± iω: ω from the spacing of the
//! zero crossings, σ from the ratio of successive peaks. The third-order closed loop
//! `T²s³ + 2ζTs² + s + K` then has one real pole p left free:
//! `(s − p)(s² + 2σs + ρ²)` with ρ² = σ² + ω² gives 1/T² = ρ² − 2σp, 2ζ/T = 2σ − p and
//! K/T² = −pρ² ([`third_from_poles`]), so one scan over p replaces a scan over three
//! parameters.
//! The second-order loop `Ts² + s + K` has no free pole: its family is scanned over K·T
//! at the measured ω. The air ratio v is scanned directly. The play h, which the linear
//! part does not show, is scanned on a geometric grid; x0 is the first sample.

use super::model::Layout;
use super::{FitModel, Key};

/// What the record shows before any fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// The first sample (m): the release position x0.
    pub x0: f64,
    /// The largest |x| (m).
    pub scale: f64,
    /// Standard deviation of the measurement noise (m), from the fourth differences.
    pub noise: f64,
    /// Zero crossings found (with a band against noise).
    pub crossings: usize,
    /// Angular frequency of the oscillation (rad/s), from the crossings; without two
    /// crossings, 1 / (the time to cover half the way from x0 to the end).
    pub omega: f64,
    /// Growth rate of the envelope (1/s, negative when it decays), from the peaks.
    pub growth: f64,
    /// The oscillation's period (s), when the record crosses zero at least twice.
    pub period: Option<f64>,
    /// |x0| and then the largest |x| of each half-cycle between crossings (m).
    pub peaks: Vec<f64>,
}

impl Features {
    /// What in the record may have led a fit out of the model's range, and what to try:
    /// for an error's words. `duration` and `spacing` are the record's (s).
    pub fn advice(&self, duration: f64, spacing: f64) -> String {
        let mut said = Vec::new();
        if self.crossings < 2 {
            said.push(format!(
                "the record crosses zero {} time(s), so it shows no oscillation to fix K, T and \
                 ζ: try a longer record, a larger x0, or the second order",
                self.crossings
            ));
        }
        if let Some(p) = self.period {
            if p < 4.0 * spacing {
                said.push(format!(
                    "its oscillation ({p:.3e} s a period) is sampled fewer than four times a \
                     period ({spacing:.3e} s apart): check the unit of t (s, ms?)"
                ));
            }
            if p > duration {
                said.push(format!(
                    "its period ({p:.3e} s) is longer than the record ({duration:.3e} s): a \
                     longer record"
                ));
            }
        }
        let growth = (self.growth * duration).exp();
        if growth > 100.0 {
            said.push(format!(
                "it grows about {growth:.0}-fold: a real servo saturates first; end the record \
                 (or the window) before it does"
            ));
        }
        if said.is_empty() {
            "check the units of t and x, the order, and the initial state of the backlash".into()
        } else {
            said.join("; ")
        }
    }

    /// Reads the features of a record (times from 0, s; displacements, m).
    pub fn of(t: &[f64], x: &[f64]) -> Self {
        let n = x.len();
        let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // Fourth differences: a smooth response sampled finely contributes (ω·dt)⁴ of its
        // amplitude, white noise √70 times its σ; the median ignores the few samples
        // around a switching's kink.
        let mut d4: Vec<f64> = x
            .windows(5)
            .map(|w| (w[4] - 4.0 * w[3] + 6.0 * w[2] - 4.0 * w[1] + w[0]).abs())
            .collect();
        let mid = d4.len() / 2;
        let noise = if d4.is_empty() {
            0.0
        } else {
            // Median of |d| / 0.6745 is the σ of Gaussian d.
            *d4.select_nth_unstable_by(mid, f64::total_cmp).1 / 0.6745 / 70.0_f64.sqrt()
        };
        let band = (3.0 * noise).max(0.02 * scale);
        // Crossings of zero (the reference) with a band: the sign is +1 above +band,
        // −1 below −band, and held in between.
        let mut sign = 0.0_f64;
        let mut last_i = 0;
        let mut crossings: Vec<f64> = Vec::new();
        let mut peaks: Vec<f64> = vec![x[0].abs()];
        let mut peak = 0.0_f64;
        for i in 0..n {
            let s = if x[i] > band {
                1.0
            } else if x[i] < -band {
                -1.0
            } else {
                0.0
            };
            peak = peak.max(x[i].abs());
            if s != 0.0 {
                if sign != 0.0 && s != sign {
                    // Interpolate the zero between the last sample of the old sign and
                    // this one.
                    let (a, b) = (last_i, i);
                    let mut tz = 0.5 * (t[a] + t[b]);
                    for j in a..b {
                        if x[j].signum() != x[j + 1].signum() && x[j + 1] != x[j] {
                            tz = t[j] + (t[j + 1] - t[j]) * x[j] / (x[j] - x[j + 1]);
                            break;
                        }
                    }
                    if !crossings.is_empty() {
                        peaks.push(peak);
                    }
                    crossings.push(tz);
                    peak = 0.0;
                }
                sign = s;
                last_i = i;
            }
        }
        let (omega, growth, period) = if crossings.len() >= 2 {
            let mut halves: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
            let m = halves.len() / 2;
            let half = *halves.select_nth_unstable_by(m, f64::total_cmp).1;
            let omega = std::f64::consts::PI / half;
            // The first ratios of successive peaks, where the loop is most nearly linear.
            let ratios: Vec<f64> = peaks
                .windows(2)
                .take(3)
                .filter(|w| w[0] > 0.0 && w[1] > 0.0)
                .map(|w| (w[1] / w[0]).ln() / half)
                .collect();
            let growth = if ratios.is_empty() {
                0.0
            } else {
                ratios.iter().sum::<f64>() / ratios.len() as f64
            };
            (omega, growth, Some(2.0 * half))
        } else {
            // No oscillation: a time scale from the time to cover half the way to the end.
            let target = 0.5 * (x[0] + x[n - 1]);
            let up = x[n - 1] > x[0];
            let i = x
                .iter()
                .position(|&v| if up { v >= target } else { v <= target })
                .unwrap_or(n / 2)
                .max(1);
            (1.0 / t[i].max(t[n - 1] / n as f64), 0.0, None)
        };
        Self {
            x0: x[0],
            scale: if scale > 0.0 { scale } else { 1.0 },
            noise,
            crossings: crossings.len(),
            omega,
            growth,
            period,
            peaks,
        }
    }

    /// The envelope's growth rate (1/s) if the play is `h`: the linear part sees the
    /// excursion beyond the play, so the first ratios are of (peak − h), taken while the
    /// peaks are above 1.5·h; the raw rate when there are none.
    pub fn growth_with(&self, h: f64) -> f64 {
        let Some(period) = self.period else {
            return self.growth;
        };
        let ratios: Vec<f64> = self
            .peaks
            .windows(2)
            .take_while(|w| w[1] > 1.5 * h)
            .take(3)
            .map(|w| ((w[1] - h) / (w[0] - h)).ln() / (0.5 * period))
            .collect();
        if ratios.is_empty() {
            self.growth
        } else {
            ratios.iter().sum::<f64>() / ratios.len() as f64
        }
    }
}

/// The closed loop's oscillating pole pair of a third-order element, as (σ, ω) with the
/// poles at −σ ± iω, from the eigenvalues of the companion matrix of
/// `s³ + (2ζ/T)s² + s/T² + K/T²`; `None` when all three poles are real.
pub fn closed_loop_pair(k: f64, t: f64, zeta: f64) -> Option<(f64, f64)> {
    let (a2, a1, a0) = (2.0 * zeta / t, 1.0 / (t * t), k / (t * t));
    let companion = nalgebra::Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -a0, -a1, -a2);
    companion
        .complex_eigenvalues()
        .iter()
        .find(|z| z.im > 1e-9 * z.norm())
        .map(|z| (-z.re, z.im))
}

/// The third-order element whose closed loop has the poles −σ ± iω and p (< 0):
/// `(s − p)(s² + 2σs + ρ²) = s³ + (2σ − p)s² + (ρ² − 2σp)s − pρ²` against
/// `s³ + (2ζ/T)s² + s/T² + K/T²`. Returns (K, T, ζ) when they are positive.
pub fn third_from_poles(sigma: f64, omega: f64, p: f64) -> Option<(f64, f64, f64)> {
    let rho2 = sigma * sigma + omega * omega;
    let a1 = rho2 - 2.0 * sigma * p;
    let a2 = 2.0 * sigma - p;
    let a0 = -p * rho2;
    if a1 <= 0.0 || a2 <= 0.0 || a0 <= 0.0 {
        return None;
    }
    let t = 1.0 / a1.sqrt();
    Some((a0 * t * t, t, 0.5 * a2 * t))
}

/// One start of the global search: coordinates and the index of its structural family
/// member (the pole, K·T or v), so that the starts polished are not all one family's.
#[derive(Debug, Clone)]
pub(super) struct Start {
    pub p: Vec<f64>,
    pub family: usize,
}

fn geometric(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo * (hi / lo).powf(i as f64 / (n - 1).max(1) as f64))
}

/// Values of each structural family member, as the (K, T, ζ) or v they give.
enum Member {
    Hand { k: f64, t: f64, zeta: f64 },
    Air { v: f64 },
}

fn members(model: &FitModel, f: &Features, h: f64) -> Vec<Member> {
    let omega = f.omega;
    // The envelope's rate with this play, kept within what an oscillation can show.
    let sigma = (-f.growth_with(h)).clamp(-0.5 * omega, 0.5 * omega);
    match model {
        // The crossings need not be the linear loop's oscillation: a loop whose linear
        // part is overdamped still reverses, at the pace the play sets. So each set also
        // has a coarse grid around the record's time scale 1/ω, beside the family the
        // poles give.
        FitModel::ThirdByAir(phys) => {
            let mut vs = air_members(phys, omega, sigma);
            vs.extend(std::iter::once(0.0).chain(geometric(5e-4, 0.3, 14)));
            vs.sort_unstable_by(f64::total_cmp);
            vs.dedup_by(|a, b| (*a - *b).abs() <= 1e-3 * b.abs());
            vs.into_iter().map(|v| Member::Air { v }).collect()
        }
        FitModel::ThirdByHand => {
            let rho = sigma.hypot(omega);
            // The backlash's delay lowers the frequency a little: a second family at a
            // higher ω.
            let poles = [1.0, 1.1]
                .into_iter()
                .flat_map(|w| geometric(0.05, 40.0, 12).map(move |c| (w, c)))
                .filter_map(|(w, c)| third_from_poles(sigma, w * omega, -c * rho))
                .map(|(k, t, zeta)| Member::Hand { k, t, zeta });
            let coarse = geometric(0.3, 3.0, 3).flat_map(move |kw| {
                geometric(0.01, 1.0, 3).flat_map(move |tw| {
                    [0.15, 0.6].into_iter().map(move |zeta| Member::Hand {
                        k: kw * omega,
                        t: tw / omega,
                        zeta,
                    })
                })
            });
            // And the elements Table 1's formulas give for the paper's servo over v: the
            // kind of loop this model is for.
            let phys = hydroservo_sim::PhysicalParams::default();
            let table1 = std::iter::once(0.0)
                .chain(geometric(5e-4, 0.3, 14))
                .filter_map(move |v| phys.third_order(v).ok())
                .map(|p| Member::Hand {
                    k: p.gain,
                    t: p.time_constant,
                    zeta: p.zeta,
                });
            poles.chain(coarse).chain(table1).collect()
        }
        FitModel::SecondByHand => {
            // Ts² + s + K: ω² = K/T − 1/(4T²); with q = K·T, T = √(q − ¼)/ω.
            let poles = [1.0, 1.1]
                .into_iter()
                .flat_map(|w| geometric(0.5, 1e5, 16).map(move |q| (w, q)))
                .map(|(w, q): (f64, f64)| {
                    let t = (q - 0.25).max(0.05).sqrt() / (w * omega);
                    Member::Hand {
                        k: q / t,
                        t,
                        zeta: 0.0,
                    }
                });
            let coarse = geometric(0.3, 3.0, 3).flat_map(move |kw| {
                geometric(0.01, 1.0, 3).map(move |tw| Member::Hand {
                    k: kw * omega,
                    t: tw / omega,
                    zeta: 0.0,
                })
            });
            poles.chain(coarse).collect()
        }
    }
}

/// The air ratios whose closed loop oscillates most nearly as the record does: the local
/// minima, over a fine grid of v, of the mismatch between the loop's pole pair and the
/// measured (σ, ω), for ω itself and for an ω 8 % higher (the play's delay at every
/// reversal lowers the frequency a little). With no oscillation in the record, a coarse
/// grid of v.
fn air_members(phys: &hydroservo_sim::PhysicalParams, omega: f64, sigma: f64) -> Vec<f64> {
    let grid: Vec<f64> = std::iter::once(0.0)
        .chain(geometric(1e-4, 0.9, 160))
        .collect();
    let pairs: Vec<Option<(f64, f64)>> = grid
        .iter()
        .map(|&v| {
            phys.third_order(v)
                .ok()
                .and_then(|p| closed_loop_pair(p.gain, p.time_constant, p.zeta))
        })
        .collect();
    let mut out: Vec<f64> = Vec::new();
    for w in [1.0, 1.08] {
        let mismatch: Vec<f64> = pairs
            .iter()
            .map(|pair| match pair {
                Some((s, o)) => ((o - w * omega) / omega).powi(2) + ((s - sigma) / omega).powi(2),
                None => f64::INFINITY,
            })
            .collect();
        let mut minima: Vec<(f64, f64)> = (0..grid.len())
            .filter(|&i| {
                mismatch[i].is_finite()
                    && (i == 0 || mismatch[i] <= mismatch[i - 1])
                    && (i + 1 == grid.len() || mismatch[i] <= mismatch[i + 1])
            })
            .map(|i| (mismatch[i], grid[i]))
            .collect();
        minima.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.extend(minima.iter().take(3).map(|m| m.1));
    }
    out.sort_unstable_by(f64::total_cmp);
    out.dedup();
    if out.is_empty() {
        out = std::iter::once(0.0)
            .chain(geometric(2e-4, 0.5, 17))
            .collect();
    }
    out
}

/// The starts to screen: every family member × a geometric grid of h, x0 at the first
/// sample.
pub(super) fn starts(layout: &Layout, f: &Features) -> Vec<Start> {
    let hs: Vec<f64> = geometric(2e-3 * f.scale, 0.7 * f.scale, 8).collect();
    let mut out = Vec::new();
    for &h in &hs {
        for (family, m) in members(&layout.model, f, h).into_iter().enumerate() {
            let p = layout
                .keys
                .iter()
                .map(|&key| {
                    let value = match (key, &m) {
                        (Key::H, _) => h,
                        (Key::X0, _) => f.x0,
                        (Key::V, Member::Air { v }) => *v,
                        (Key::K, Member::Hand { k, .. }) => *k,
                        (Key::T, Member::Hand { t, .. }) => *t,
                        (Key::Zeta, Member::Hand { zeta, .. }) => *zeta,
                        _ => f64::NAN,
                    };
                    layout.coordinate(key, value)
                })
                .collect();
            out.push(Start { p, family });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: the element built from three poles has exactly those closed-loop poles
    /// (checked through the characteristic polynomial at each pole).
    #[test]
    fn poles_give_the_element() {
        for (sigma, omega, p) in [(30.0, 1700.0, -900.0), (-12.0, 400.0, -5000.0)] {
            let (k, t, zeta) = third_from_poles(sigma, omega, p).expect("positive");
            let poly = |re: f64, im: f64| {
                let s = nalgebra::Complex::new(re, im);
                s * s * s * t * t + s * s * 2.0 * zeta * t + s + k
            };
            for (re, im) in [(-sigma, omega), (p, 0.0)] {
                let r = poly(re, im).norm();
                assert!(r < 1e-9 * k, "residual {r} at {re}+{im}i");
            }
        }
    }

    /// Contract: the frequency and envelope of a damped sinusoid are read back.
    #[test]
    fn features_of_a_damped_sinusoid() {
        let (sigma, omega) = (20.0, 900.0);
        let t: Vec<f64> = (0..2000).map(|i| f64::from(i) * 2e-5).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| 1e-4 * (-sigma * t).exp() * (omega * t).cos())
            .collect();
        let f = Features::of(&t, &x);
        assert!((f.omega / omega - 1.0).abs() < 0.01, "ω {}", f.omega);
        assert!(
            (f.growth + sigma).abs() < 0.1 * sigma,
            "growth {}",
            f.growth
        );
        assert!(f.noise < 1e-9, "noise {}", f.noise);
        assert_eq!(f.x0, 1e-4);
    }
}
