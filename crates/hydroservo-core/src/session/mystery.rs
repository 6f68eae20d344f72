//! The mystery servo: a teacher's link (`mystery=CODE`) hides a plant (h and v, or K, T,
//! ζ and h) and sets the measurement (the sensor's noise and resolution, a budget of
//! runs). A student records runs of it (the hidden plant released from the controls' x0
//! under their command, with the sensor's noise and quantisation), fits them in the Fit
//! view's lab, and submits the estimates: each is judged against the hidden value within
//! the fit's own interval (the 95 % profile interval when it was computed, else ±2σ), and
//! only then is the truth shown. A teacher's key (`teacher=KEY`) shows it at any time.
//!
//! **How the values are hidden, and how strongly.** The code is the mystery as JSON,
//! XOR-ed with a keystream (SplitMix64 from a key built into the program and a random
//! nonce carried in the code), with an FNV-1a checksum, in URL-safe base64. A student who
//! reads the link sees no number, and a code that was edited is refused. It is not
//! secrecy: the page must decode the plant to simulate it, and its source is public, so
//! a student who reads the program or the page's memory can recover the values. It is a
//! sealed envelope, not a safe. The teacher's key is kept only as a 64-bit FNV-1a hash of
//! it in the code; the page shows the truth early when a link's key hashes to it.

use serde::{Deserialize, Serialize};

use crate::fit::{JointFit, Key, Measured};
use hydroservo_sim::{
    Command, InitialBacklash, Method, Order, PhysicalParams, Plant, Scenario, SimError, SimOptions,
    simulate,
};

/// The plant a mystery hides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HiddenPlant {
    /// Third order by the air ratio v (fraction), the physical data the default ones.
    Air {
        /// v.
        v: f64,
    },
    /// Third order by hand.
    Third {
        /// K (1/s).
        k: f64,
        /// T (s).
        t: f64,
        /// ζ.
        zeta: f64,
    },
    /// Second order by hand.
    Second {
        /// K (1/s).
        k: f64,
        /// T (s).
        t: f64,
    },
}

/// A mystery servo.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mystery {
    /// The hidden plant.
    pub plant: HiddenPlant,
    /// The hidden backlash half-width h (m).
    pub h: f64,
    /// The sensor's Gaussian noise, one standard deviation (m).
    pub noise: f64,
    /// The sensor's resolution (m): readings are rounded to it; 0 for none.
    pub resolution: f64,
    /// How many runs a student may record.
    pub budget: u32,
    /// FNV-1a hash of the teacher's key.
    pub tag: u64,
}

/// Why a mystery code or its values were refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MysteryError {
    /// Not a code of this page (cut, edited or of another version).
    #[error("the mystery code is damaged: {0}")]
    Damaged(String),
    /// The values are out of range.
    #[error("the mystery servo is not valid: {0}")]
    Invalid(String),
}

/// A run of `scenario` over `duration` (s) as a sensor gives it: [`RECORD_SAMPLES`]
/// samples of x with Gaussian noise of one σ = `noise` (m, seeded by `seed`), rounded to
/// `resolution` (m; 0 for none). The mystery servo's records, and the Fit view's record
/// to try the lab on.
pub fn sensed(
    scenario: &Scenario,
    duration: f64,
    noise: f64,
    resolution: f64,
    seed: u64,
) -> Result<Measured, SimError> {
    let n = RECORD_SAMPLES;
    let options = SimOptions {
        duration,
        sample_interval: duration / (n - 1) as f64,
        method: Method::Exact,
        ..SimOptions::default()
    };
    let run = simulate(scenario, &options)?;
    let mut gauss = SplitMix(seed ^ 0x5eed);
    let read = |x: f64, gauss: &mut SplitMix| {
        let y = x + noise * gauss.gauss();
        if resolution > 0.0 {
            (y / resolution).round() * resolution
        } else {
            y
        }
    };
    let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    let x: Vec<f64> = run.samples.iter().map(|s| read(s.x, &mut gauss)).collect();
    Measured::new(t, x).map_err(|e| SimError::Invalid(e.to_string()))
}

/// The key built into the program that the keystream starts from.
const PAGE_KEY: u64 = 0x6879_6472_6f73_6572; // "hydroser"

/// The code's format.
const VERSION: u8 = 1;

/// The most samples of a recorded run.
pub const RECORD_SAMPLES: usize = 1500;

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// SplitMix64: the keystream and the sensor's noise.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

fn xor(bytes: &mut [u8], nonce: u64) {
    let mut ks = SplitMix(PAGE_KEY ^ nonce);
    for chunk in bytes.chunks_mut(8) {
        let k = ks.next().to_le_bytes();
        for (b, k) in chunk.iter_mut().zip(k) {
            *b ^= k;
        }
    }
}

impl Mystery {
    /// A mystery of this plant and h, measured with this noise and resolution, within a
    /// budget of runs; `teacher_key` opens it early.
    pub fn new(
        plant: HiddenPlant,
        h: f64,
        noise: f64,
        resolution: f64,
        budget: u32,
        teacher_key: &str,
    ) -> Result<Self, MysteryError> {
        Self {
            plant,
            h,
            noise,
            resolution,
            budget,
            tag: fnv1a(teacher_key.as_bytes()),
        }
        .validated()
    }

    /// Checks the values: a plant the simulator takes, 0 ≤ h ≤ 10 mm, noise and
    /// resolution in [0, 1 mm], a budget of 1 to 100 runs.
    pub fn validated(self) -> Result<Self, MysteryError> {
        let bad = |what: String| Err(MysteryError::Invalid(what));
        self.scenario(0.0, Command::None)
            .map_err(|e| MysteryError::Invalid(e.to_string()))?;
        if !(self.h.is_finite() && (0.0..=1e-2).contains(&self.h)) {
            return bad(format!("h = {} m: expected 0 to 10 mm", self.h));
        }
        for (name, v) in [("noise", self.noise), ("resolution", self.resolution)] {
            if !(v.is_finite() && (0.0..=1e-3).contains(&v)) {
                return bad(format!("{name} = {v} m: expected 0 to 1 mm"));
            }
        }
        if !(1..=100).contains(&self.budget) {
            return bad(format!(
                "a budget of {} runs: expected 1 to 100",
                self.budget
            ));
        }
        Ok(self)
    }

    /// The hidden plant as the simulator's.
    pub fn hidden_plant(&self) -> Result<Plant, SimError> {
        match self.plant {
            HiddenPlant::Air { v } => PhysicalParams::default().third_order(v),
            HiddenPlant::Third { k, t, zeta } => Plant::third(k, t, zeta),
            HiddenPlant::Second { k, t } => Plant::second(k, t),
        }
    }

    /// The hidden scenario released from x0 under a command (from below, as the paper's).
    pub fn scenario(&self, x0: f64, command: Command) -> Result<Scenario, SimError> {
        Scenario {
            plant: self.hidden_plant()?,
            backlash: self.h,
            x0,
            initial_backlash: InitialBacklash::FromBelow,
            command,
        }
        .validated()
    }

    /// The link's code (URL-safe base64, no padding).
    pub fn encode(&self, nonce: u64) -> String {
        use base64::Engine as _;
        let mut body = serde_json::to_vec(self).unwrap_or_default();
        let sum = fnv1a(&body);
        xor(&mut body, nonce);
        let mut out = vec![VERSION];
        out.extend_from_slice(&nonce.to_le_bytes());
        out.extend_from_slice(&sum.to_le_bytes());
        out.extend_from_slice(&body);
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(out)
    }

    /// Reads a link's code; a cut, edited or foreign one is refused.
    pub fn decode(code: &str) -> Result<Self, MysteryError> {
        use base64::Engine as _;
        let damaged = |why: &str| MysteryError::Damaged(why.to_owned());
        if code.len() > 4096 {
            return Err(damaged("it is longer than any code this page makes"));
        }
        let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(code.trim())
            .map_err(|_| damaged("it is not URL-safe base64"))?;
        if bytes.len() < 17 || bytes[0] != VERSION {
            return Err(damaged("it is not a code of this version of the page"));
        }
        let nonce = u64::from_le_bytes(bytes[1..9].try_into().unwrap_or_default());
        let sum = u64::from_le_bytes(bytes[9..17].try_into().unwrap_or_default());
        let mut body = bytes[17..].to_vec();
        xor(&mut body, nonce);
        if fnv1a(&body) != sum {
            return Err(damaged(
                "its checksum does not match (a character was changed or lost)",
            ));
        }
        let m: Self = serde_json::from_slice(&body).map_err(|e| damaged(&e.to_string()))?;
        m.validated()
    }

    /// Whether `key` is the teacher's.
    pub fn is_teacher(&self, key: &str) -> bool {
        fnv1a(key.as_bytes()) == self.tag
    }

    /// The parameter set a fit of its records uses.
    pub fn order(&self) -> Order {
        match self.plant {
            HiddenPlant::Second { .. } => Order::Second,
            _ => Order::Third,
        }
    }

    /// A run of the hidden servo as its sensor gives it: released from x0 under the
    /// command for `duration` (s), [`RECORD_SAMPLES`] samples, with the noise (seeded by
    /// `seed`) and rounded to the resolution.
    pub fn record(
        &self,
        x0: f64,
        command: Command,
        duration: f64,
        seed: u64,
    ) -> Result<Measured, SimError> {
        let scenario = self.scenario(x0, command)?;
        sensed(&scenario, duration, self.noise, self.resolution, seed)
    }

    /// The hidden values a fit estimates: h and v, or h, K, T (and ζ).
    pub fn truths(&self) -> Vec<(Key, f64)> {
        let mut out = vec![(Key::H, self.h)];
        match self.plant {
            HiddenPlant::Air { v } => out.push((Key::V, v)),
            HiddenPlant::Third { k, t, zeta } => {
                out.extend([(Key::K, k), (Key::T, t), (Key::Zeta, zeta)]);
            }
            HiddenPlant::Second { k, t } => out.extend([(Key::K, k), (Key::T, t)]),
        }
        out
    }

    /// Judges a fit's shared estimates against the hidden values, each within its own
    /// interval: the 95 % profile interval when the fit has one, else ±2σ.
    pub fn judge(&self, f: &JointFit) -> Vec<Judged> {
        self.truths()
            .into_iter()
            .map(|(key, truth)| {
                let e = f.shared.iter().find(|e| e.key == key);
                let p = f.profiles.iter().find(|p| p.key == key);
                let interval = match (p, e.and_then(|e| e.std.map(|s| (e.value, s)))) {
                    (Some(p), _) if p.lo95.is_some() || p.hi95.is_some() => Some((
                        p.lo95.unwrap_or(f64::NEG_INFINITY),
                        p.hi95.unwrap_or(f64::INFINITY),
                    )),
                    (_, Some((v, s))) => Some((v - 2.0 * s, v + 2.0 * s)),
                    _ => None,
                };
                Judged {
                    key,
                    estimate: e.map(|e| e.value),
                    truth,
                    interval,
                    inside: interval.is_some_and(|(lo, hi)| lo <= truth && truth <= hi),
                }
            })
            .collect()
    }
}

/// One estimate judged against the hidden value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Judged {
    /// Which parameter.
    pub key: Key,
    /// The estimate (SI), if the fit has one.
    pub estimate: Option<f64>,
    /// The hidden value (SI).
    pub truth: f64,
    /// The interval it was judged within (SI), if the fit determined the parameter.
    pub interval: Option<(f64, f64)>,
    /// Whether the hidden value is inside it.
    pub inside: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mystery() -> Mystery {
        Mystery::new(
            HiddenPlant::Air { v: 0.0137 },
            17.3e-6,
            0.2e-6,
            0.05e-6,
            4,
            "owl",
        )
        .unwrap()
    }

    #[test]
    fn a_code_reads_back_and_shows_no_value() {
        let m = mystery();
        let code = m.encode(42);
        assert_eq!(Mystery::decode(&code), Ok(m));
        // The values' digits are not in the code, nor in its base64 of the plain JSON.
        for digits in ["0137", "17.3", "1.73e-5", "owl"] {
            assert!(!code.contains(digits), "{digits} in {code}");
        }
        assert_ne!(m.encode(43), code, "another nonce, another code");
        assert!(m.is_teacher("owl") && !m.is_teacher("cat"));
    }

    #[test]
    fn a_damaged_code_is_refused() {
        let code = mystery().encode(7);
        let mut edited: Vec<char> = code.chars().collect();
        let i = edited.len() - 5;
        edited[i] = if edited[i] == 'A' { 'B' } else { 'A' };
        let edited: String = edited.into_iter().collect();
        for bad in [&edited[..], &code[..code.len() - 3], "", "!!!", "AAAA"] {
            let e = Mystery::decode(bad).unwrap_err();
            assert!(matches!(e, MysteryError::Damaged(_)), "{bad}: {e}");
        }
        let e = Mystery::new(HiddenPlant::Air { v: 0.0137 }, 1.0, 0.0, 0.0, 4, "k").unwrap_err();
        assert!(e.to_string().contains("h = 1 m"), "{e}");
        let e = Mystery::new(HiddenPlant::Air { v: 0.0137 }, 1e-5, 0.0, 0.0, 0, "k").unwrap_err();
        assert!(e.to_string().contains("budget"), "{e}");
    }

    #[test]
    fn a_record_has_the_sensors_noise_and_resolution() {
        let m = mystery();
        let a = m.record(80e-6, Command::None, 0.03, 1).unwrap();
        let b = m.record(80e-6, Command::None, 0.03, 2).unwrap();
        assert_eq!(a.len(), RECORD_SAMPLES);
        // Readings are multiples of the resolution.
        for x in &a.x {
            let k = x / m.resolution;
            assert!((k - k.round()).abs() < 1e-6, "{x}");
        }
        // Two seeds differ by noise of √2 σ (the quantisation adds δ²/6 to the variance).
        let d: Vec<f64> = a.x.iter().zip(&b.x).map(|(p, q)| p - q).collect();
        let sd = (d.iter().map(|e| e * e).sum::<f64>() / d.len() as f64).sqrt();
        let expected = (2.0 * (m.noise.powi(2) + m.resolution.powi(2) / 12.0)).sqrt();
        assert!((sd / expected - 1.0).abs() < 0.1, "{sd} against {expected}");
    }
}
