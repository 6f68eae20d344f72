//! The run as sound: what the page's Listen plays, the app's and the CLI's WAV, and the
//! plots played as pitch ([`plot`]).
//!
//! The paper's limit cycles have periods of 3–5 ms: 200–300 Hz, in the middle of hearing.
//! [`render`] turns a run into a mono sound at a sample rate, at real time (1 s simulated
//! is 1 s of sound) or slowed by a factor (the pitch falls by that factor):
//!
//! - the quantity heard, x or ẍ ([`Signal`]), interpolated linearly onto the sound's
//!   grid (a run simulated at the sound's own interval, as [`run_for`] makes it, is taken
//!   sample for sample);
//! - its steady part removed by a DC blocker (a one-pole high-pass at [`DC_CUTOFF`] Hz of
//!   the sound), so that a rest position off zero or a step command is not heard and
//!   takes no headroom;
//! - short fades ([`FADE`]) at the start and the end;
//! - one gain for the whole run, so that a run that decays or grows is heard decaying or
//!   growing by its own ratio per cycle: the run's peak at [`HEADROOM`] of full scale or,
//!   for a run that diverged, the peak of its first tenth at [`DIVERGING_START`], so that
//!   it swells;
//! - a diverging run's swell fades out over [`DIVERGENCE_FADE`] (or from half the
//!   ceiling) before it would pass [`CEILING`], and the sound says when ([`Sound::faded_at`]): no sample is ever beyond
//!   full scale;
//! - the volume.
//!
//! Everything here is pure: the page feeds [`Sound::samples`] to Web Audio, the desktop
//! app to its audio device, and [`Sound::write_wav`] writes them as 16-bit PCM, so the
//! page's sound is the one the CLI's WAV is tested by.

use std::io::{Seek, Write};

use hydroservo_sim::{Method, Scenario, SimError, SimOptions, StopReason, Trajectory, simulate};
use serde::{Deserialize, Serialize};

pub mod player;
pub mod plot;

/// The level of a run's peak, as a fraction of full scale (−6 dBFS).
pub const HEADROOM: f64 = 0.5;
/// The level of a diverging run's first tenth (−24 dBFS): its swell has 23 dB to grow
/// before the ceiling.
pub const DIVERGING_START: f64 = 1.0 / 16.0;
/// No sample goes beyond this fraction of full scale: a diverging run fades out before.
pub const CEILING: f64 = 0.9;
/// The fades at the start and the end (s of sound).
pub const FADE: f64 = 0.01;
/// The fade-out of a diverging run (s of sound).
pub const DIVERGENCE_FADE: f64 = 0.05;
/// The DC blocker's corner frequency (Hz of sound).
pub const DC_CUTOFF: f64 = 5.0;
/// The longest sound (s): ten minutes.
pub const MAX_SECONDS: f64 = 600.0;
/// The slowest playback: a thousand times slower than real time.
pub const MAX_SPEED: f64 = 1000.0;
/// The sample rates accepted (Hz).
pub const SAMPLE_RATES: std::ops::RangeInclusive<u32> = 8_000..=192_000;

/// What a sound is refused for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SoundError {
    /// An option out of its range.
    #[error("{0}")]
    Invalid(String),
    /// The run has too few samples to be heard.
    #[error("a run of {0} samples has nothing to hear: at least two are needed")]
    TooShort(usize),
    /// The sound would be too long.
    #[error(
        "{seconds:.1} s of sound is more than the {MAX_SECONDS:.0} s allowed: shorten the run or its slowing"
    )]
    TooLong {
        /// The sound's length (s).
        seconds: f64,
    },
    /// The run under the sound failed.
    #[error("{0}")]
    Run(#[from] SimError),
    /// The WAV could not be written.
    #[error("could not write the WAV: {0}")]
    Wav(String),
}

/// The quantity heard: the piston's displacement, or its acceleration (closer to what an
/// accelerometer on the cylinder hears).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Signal {
    /// x (m).
    #[default]
    #[serde(rename = "x")]
    X,
    /// ẍ (m/s²).
    #[serde(rename = "z")]
    Z,
}

impl Signal {
    /// Its name in links, reports and the CLI: `x` or `z`.
    pub fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Z => "z",
        }
    }

    /// The quantity named `x` (or `displacement`) or `z` (or `acceleration`).
    pub fn parse(name: &str) -> Result<Self, SoundError> {
        match name.trim() {
            "x" | "displacement" => Ok(Self::X),
            "z" | "acceleration" => Ok(Self::Z),
            other => Err(SoundError::Invalid(format!(
                "no quantity “{other}” to hear: x (the displacement) or z (the acceleration)"
            ))),
        }
    }

    fn of(self, s: &hydroservo_sim::Sample) -> f64 {
        match self {
            Self::X => s.x,
            Self::Z => s.a,
        }
    }
}

/// How a run is heard.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SoundOptions {
    /// What is heard.
    pub quantity: Signal,
    /// How many times slower than real time the run is played, from 1 (real time) to
    /// [`MAX_SPEED`]; the pitch falls by the same factor.
    pub speed: f64,
    /// Samples per second of the sound (Hz), in [`SAMPLE_RATES`].
    pub sample_rate: u32,
    /// The volume, from 0 (silent) to 1.
    pub volume: f64,
}

impl Default for SoundOptions {
    fn default() -> Self {
        Self {
            quantity: Signal::X,
            speed: 1.0,
            sample_rate: 48_000,
            volume: 1.0,
        }
    }
}

impl SoundOptions {
    /// The options, or the first that is out of its range, named.
    pub fn validated(self) -> Result<Self, SoundError> {
        if !(self.speed.is_finite() && (1.0..=MAX_SPEED).contains(&self.speed)) {
            return Err(SoundError::Invalid(format!(
                "the slowing factor is from 1 (real time) to {MAX_SPEED:.0}, not {}",
                self.speed
            )));
        }
        check_rate_and_volume(self.sample_rate, self.volume)?;
        Ok(self)
    }

    /// The interval of the run's samples that fall one on each sample of the sound (s).
    pub fn run_interval(&self) -> f64 {
        1.0 / (f64::from(self.sample_rate) * self.speed)
    }
}

/// The checks that a run's sound and a plot's share: a rate in [`SAMPLE_RATES`], a volume
/// from 0 to 1.
pub(crate) fn check_rate_and_volume(sample_rate: u32, volume: f64) -> Result<(), SoundError> {
    if !SAMPLE_RATES.contains(&sample_rate) {
        return Err(SoundError::Invalid(format!(
            "the sample rate is from {} to {} Hz, not {sample_rate}",
            SAMPLE_RATES.start(),
            SAMPLE_RATES.end(),
        )));
    }
    if !(volume.is_finite() && (0.0..=1.0).contains(&volume)) {
        return Err(SoundError::Invalid(format!(
            "the volume is from 0 to 1, not {volume}"
        )));
    }
    Ok(())
}

/// A run as sound: mono samples in [−1, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct Sound {
    /// The samples, at [`Self::sample_rate`]; none beyond [`CEILING`] in magnitude.
    pub samples: Vec<f32>,
    /// Samples per second (Hz).
    pub sample_rate: u32,
    /// The options it was made with.
    pub options: SoundOptions,
    /// The largest |sample|.
    pub peak: f32,
    /// Whether the run diverged.
    pub diverged: bool,
    /// When the sound faded out because the run's swell would have passed the ceiling
    /// (s of sound), if it did.
    pub faded_at: Option<f64>,
}

impl Sound {
    /// Its length (s).
    pub fn seconds(&self) -> f64 {
        self.samples.len() as f64 / f64::from(self.sample_rate)
    }

    /// The samples as 16-bit PCM (full scale 32767).
    pub fn pcm16(&self) -> Vec<i16> {
        self.samples.iter().map(|&s| pcm16(s)).collect()
    }

    /// Writes the sound as a 16-bit PCM mono WAV.
    pub fn write_wav<W: Write + Seek>(&self, out: W) -> Result<(), SoundError> {
        write_wav(out, self.sample_rate, 1, self.samples.iter().copied())
    }
}

/// A sample in [−1, 1] as 16-bit PCM.
#[allow(
    clippy::cast_possible_truncation,
    reason = "clamped to ±32767 first, then rounded"
)]
fn pcm16(s: f32) -> i16 {
    (s.clamp(-1.0, 1.0) * 32767.0).round() as i16
}

/// Writes interleaved samples of `channels` channels as 16-bit PCM (hound).
pub(crate) fn write_wav<W: Write + Seek>(
    out: W,
    sample_rate: u32,
    channels: u16,
    samples: impl Iterator<Item = f32>,
) -> Result<(), SoundError> {
    let spec = hound::WavSpec {
        channels,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let wav = |e: hound::Error| SoundError::Wav(e.to_string());
    let mut writer = hound::WavWriter::new(out, spec).map_err(wav)?;
    for s in samples {
        writer.write_sample(pcm16(s)).map_err(wav)?;
    }
    writer.finalize().map_err(wav)
}

/// The run of `scenario` for `duration` (s) that [`render`] hears sample for sample: by
/// the exact method, sampled at the sound's own interval ([`SoundOptions::run_interval`]).
pub fn run_for(
    scenario: &Scenario,
    duration: f64,
    options: &SoundOptions,
) -> Result<Trajectory, SoundError> {
    let options = options.validated()?;
    check_length(duration * options.speed)?;
    let sim = SimOptions {
        duration,
        sample_interval: options.run_interval(),
        method: Method::Exact,
        max_samples: usize::MAX,
        ..SimOptions::default()
    };
    Ok(simulate(scenario, &sim)?)
}

fn check_length(seconds: f64) -> Result<(), SoundError> {
    if seconds.is_finite() && seconds <= MAX_SECONDS {
        Ok(())
    } else {
        Err(SoundError::TooLong { seconds })
    }
}

/// The run as sound (see the module's account of what is done to it).
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss,
    reason = "sample counts and positions: finite, non-negative and below MAX_SECONDS times the rate"
)]
pub fn render(run: &Trajectory, options: &SoundOptions) -> Result<Sound, SoundError> {
    let options = options.validated()?;
    let samples = &run.samples;
    if samples.len() < 2 {
        return Err(SoundError::TooShort(samples.len()));
    }
    let (t0, t1) = (samples[0].t, samples[samples.len() - 1].t);
    let seconds = (t1 - t0) * options.speed;
    check_length(seconds)?;
    let rate = f64::from(options.sample_rate);
    let n = (seconds * rate + 1e-9).floor() as usize + 1;
    // The sound's sample k is the run at t0 + k·dt.
    let dt = 1.0 / (rate * options.speed);
    let value = |i: usize| {
        let v = options.quantity.of(&samples[i]);
        if v.is_finite() { v } else { 0.0 }
    };
    let mut i = 0;
    let mut raw = Vec::with_capacity(n);
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        while i + 2 < samples.len() && samples[i + 1].t <= t {
            i += 1;
        }
        let (a, b) = (&samples[i], &samples[i + 1]);
        let u = if b.t > a.t {
            ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        raw.push(value(i) + u * (value(i + 1) - value(i)));
    }
    // The DC blocker y[k] = q[k] − q[k−1] + r·y[k−1], from rest at the first value.
    let r = (-std::f64::consts::TAU * DC_CUTOFF / rate).exp();
    let mut prev = raw[0];
    let mut y = 0.0;
    for q in &mut raw {
        y = *q - prev + r * y;
        prev = *q;
        *q = y;
    }
    // The fades first, so that the level is set on what is heard.
    let fade_len = ((FADE * rate) as usize).clamp(1, n.div_ceil(2));
    for j in 0..fade_len {
        let g = fade(j as f64 / fade_len as f64);
        raw[j] *= g;
        raw[n - 1 - j] *= g;
    }
    let diverged = matches!(run.stop, StopReason::Diverged { .. });
    let (reference_end, level) = if diverged {
        (n.div_ceil(10), DIVERGING_START)
    } else {
        (n, HEADROOM)
    };
    let reference = raw[..reference_end]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let gain = if reference > 0.0 && reference.is_finite() {
        level / reference
    } else {
        0.0
    };
    for v in &mut raw {
        *v *= gain;
    }
    // A swell that would pass the ceiling fades out before it, to silence.
    let mut faded_at = None;
    if let Some(over) = raw.iter().position(|v| v.abs() > CEILING) {
        // The fade ends where the ceiling would be passed and begins DIVERGENCE_FADE
        // before, or where the swell passed half the ceiling if that was later: the swell
        // is heard up to half the ceiling at least.
        let half = raw
            .iter()
            .position(|v| v.abs() > 0.5 * CEILING)
            .unwrap_or(over);
        let start = over
            .saturating_sub(((DIVERGENCE_FADE * rate) as usize).max(1))
            .max(half);
        let len = (over - start).max(1);
        for (j, v) in raw[start..over].iter_mut().enumerate() {
            *v *= fade(1.0 - j as f64 / len as f64);
        }
        raw[over..].fill(0.0);
        faded_at = Some(over as f64 / rate);
    }
    let out: Vec<f32> = raw.iter().map(|v| (v * options.volume) as f32).collect();
    let peak = out.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
    Ok(Sound {
        samples: out,
        sample_rate: options.sample_rate,
        options,
        peak,
        diverged,
        faded_at,
    })
}

impl Sound {
    /// The frequency heard (Hz): the spectrum's highest peak over the sound's second half
    /// (a limit cycle settled there), its last quarter of a second at most (the scan's
    /// cost grows with the square of the length), from 20 Hz to 5 kHz; `None` for a
    /// silent one.
    pub fn frequency(&self) -> Option<f64> {
        let rate = f64::from(self.sample_rate);
        let n = self.samples.len();
        let quarter = self.sample_rate as usize / 4;
        dominant_frequency(
            &self.samples[(n / 2).max(n.saturating_sub(quarter))..],
            rate,
            20.0,
            5_000.0_f64.min(0.45 * rate),
        )
    }
}

/// The frequency (Hz) of the highest peak between `lo` and `hi` of the spectrum of
/// `samples` (at `rate` Hz) under a Hann window: a scan at every bin of the transform
/// (the window's main lobe is two bins wide on each side, so the best bin is within one
/// of the peak), then a golden-section search within a bin of the best. For a periodic
/// sound, its fundamental if that is its loudest harmonic. `None` if there are fewer than
/// 16 samples, the range is empty, or the sound is silent.
pub fn dominant_frequency(samples: &[f32], rate: f64, lo: f64, hi: f64) -> Option<f64> {
    let n = samples.len();
    if n < 16 || !(lo.is_finite() && hi.is_finite() && lo < hi && rate > 0.0) {
        return None;
    }
    let window: Vec<f64> = (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            f64::from(samples[k]) * (0.5 - 0.5 * (std::f64::consts::TAU * u).cos())
        })
        .collect();
    let power = |f: f64| {
        // Goertzel's recurrence: the transform at any frequency.
        let c = 2.0 * (std::f64::consts::TAU * f / rate).cos();
        let (mut s1, mut s2) = (0.0_f64, 0.0_f64);
        for &v in &window {
            let s0 = v + c * s1 - s2;
            s2 = s1;
            s1 = s0;
        }
        s1 * s1 + s2 * s2 - c * s1 * s2
    };
    let bin = rate / n as f64;
    let (mut best, mut best_power) = (lo, power(lo));
    let mut f = lo + bin;
    while f <= hi {
        let p = power(f);
        if p > best_power {
            (best, best_power) = (f, p);
        }
        f += bin;
    }
    if best_power <= 0.0 {
        return None;
    }
    let (mut a, mut b) = ((best - bin).max(lo), (best + bin).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if power(c) > power(d) {
            b = d;
        } else {
            a = c;
        }
    }
    Some(0.5 * (a + b))
}

/// A raised-cosine fade: 0 at u = 0, 1 at u = 1.
fn fade(u: f64) -> f64 {
    0.5 - 0.5 * (std::f64::consts::PI * u.clamp(0.0, 1.0)).cos()
}
