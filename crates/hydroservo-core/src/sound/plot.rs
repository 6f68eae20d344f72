//! A plot played as pitch, for a listener who cannot see it (the sonified graphs of PhET's
//! simulations and the accessible-charts libraries).
//!
//! A series (a time plot's values, or the return map's sequence) is played over a few
//! seconds: its value as pitch, from [`PlotSoundOptions::low`] at the series' minimum to
//! [`PlotSoundOptions::high`] at its maximum on a musical (logarithmic) scale; a tick at
//! each reversal (a local extremum); silence where the series is marked as resting (x at
//! rest inside the play); and the stereo pan going from left to right with time.

use std::io::{Seek, Write};

use hydroservo_sim::{Mode, Sample, Trajectory};
use serde::{Deserialize, Serialize};

use super::{SoundError, check_rate_and_volume, write_wav};

/// The tone's level (of full scale).
const TONE: f64 = 0.4;
/// A tick's level (of full scale) and length (s).
const TICK: (f64, f64) = (0.3, 0.006);
/// A tick's pitch (Hz).
const TICK_PITCH: f64 = 2_500.0;
/// How fast the tone goes silent or comes back at a rest (s), without a click.
const GATE: f64 = 0.005;
/// A sample rests where the mode is the gap and |ẋ| is at most this fraction of the run's
/// largest.
const REST_SPEED: f64 = 1e-3;
/// The longest playing of a plot (s).
const MAX_SECONDS: f64 = 60.0;

/// How a plot is played.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlotSoundOptions {
    /// How long the whole series plays (s), at most a minute.
    pub seconds: f64,
    /// Samples per second (Hz).
    pub sample_rate: u32,
    /// The pitch of the series' minimum (Hz).
    pub low: f64,
    /// The pitch of the series' maximum (Hz).
    pub high: f64,
    /// The volume, from 0 to 1.
    pub volume: f64,
}

impl Default for PlotSoundOptions {
    /// Four seconds, 220 to 880 Hz (two octaves, A3 to A5).
    fn default() -> Self {
        Self {
            seconds: 4.0,
            sample_rate: 48_000,
            low: 220.0,
            high: 880.0,
            volume: 1.0,
        }
    }
}

impl PlotSoundOptions {
    fn validated(self) -> Result<Self, SoundError> {
        let bad = |what: String| Err(SoundError::Invalid(what));
        if !(self.seconds.is_finite() && self.seconds >= 0.1 && self.seconds <= MAX_SECONDS) {
            return bad(format!(
                "a plot plays for 0.1 to {MAX_SECONDS:.0} s, not {}",
                self.seconds
            ));
        }
        check_rate_and_volume(self.sample_rate, self.volume)?;
        let nyquist = 0.5 * f64::from(self.sample_rate);
        if !(self.low.is_finite() && self.high.is_finite())
            || self.low < 20.0
            || self.high <= self.low
            || self.high > 0.4 * nyquist
        {
            return bad(format!(
                "the pitch range is from 20 Hz up, high above low and below {:.0} Hz, not \
                 {} to {} Hz",
                0.4 * nyquist,
                self.low,
                self.high
            ));
        }
        Ok(self)
    }
}

/// A plot as stereo sound.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSound {
    /// The left channel.
    pub left: Vec<f32>,
    /// The right channel.
    pub right: Vec<f32>,
    /// The pitch at each sample (Hz): what the value maps to, also where the tone is
    /// silent.
    pub pitch: Vec<f64>,
    /// Samples per second (Hz).
    pub sample_rate: u32,
    /// The ticks' times (s), one per reversal of the series.
    pub ticks: Vec<f64>,
}

impl PlotSound {
    /// Its length (s).
    pub fn seconds(&self) -> f64 {
        self.left.len() as f64 / f64::from(self.sample_rate)
    }

    /// Writes it as a 16-bit PCM stereo WAV.
    pub fn write_wav<W: Write + Seek>(&self, out: W) -> Result<(), SoundError> {
        let frames = self.left.iter().zip(&self.right);
        write_wav(out, self.sample_rate, 2, frames.flat_map(|(&l, &r)| [l, r]))
    }
}

/// Which of a run's curves a time plot shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimePlot {
    /// x (m).
    X,
    /// ẋ (m/s).
    V,
    /// ẍ (m/s²).
    A,
    /// The backlash output x_k (m).
    Xk,
}

impl TimePlot {
    /// Every time plot, in the order the time view shows them.
    pub const ALL: [Self; 4] = [Self::X, Self::V, Self::A, Self::Xk];

    /// The plot's name: `x(t)`, `y(t)` (ẋ), `z(t)` (ẍ), `x_k(t)`.
    pub fn name(self) -> &'static str {
        match self {
            Self::X => "x(t)",
            Self::V => "y(t)",
            Self::A => "z(t)",
            Self::Xk => "x_k(t)",
        }
    }

    /// Its name in a link or a report: `x`, `v`, `a`, `xk`.
    pub fn key(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::V => "v",
            Self::A => "a",
            Self::Xk => "xk",
        }
    }

    /// The factor from SI and the unit its values are said in (µm, mm/s, m/s²).
    pub fn unit(self) -> (f64, &'static str) {
        match self {
            Self::X | Self::Xk => (1e6, "µm"),
            Self::V => (1e3, "mm/s"),
            Self::A => (1.0, "m/s²"),
        }
    }

    fn of(self, s: &Sample) -> f64 {
        match self {
            Self::X => s.x,
            Self::V => s.v,
            Self::A => s.a,
            Self::Xk => s.xk,
        }
    }
}

/// A run's time plot of `curve` as sound: silent where x rests inside the play (the gap
/// with |ẋ| at most a thousandth of the run's largest).
pub fn run_plot(
    run: &Trajectory,
    curve: TimePlot,
    options: &PlotSoundOptions,
) -> Result<PlotSound, SoundError> {
    samples_plot(&run.samples, curve, options)
}

/// [`run_plot`] of a run's samples (the run shown, as far as it has gone).
pub fn samples_plot(
    samples: &[Sample],
    curve: TimePlot,
    options: &PlotSoundOptions,
) -> Result<PlotSound, SoundError> {
    let values: Vec<f64> = samples.iter().map(|s| curve.of(s)).collect();
    let fastest = samples.iter().fold(0.0_f64, |m, s| m.max(s.v.abs()));
    let resting: Vec<bool> = samples
        .iter()
        .map(|s| s.mode == Mode::Gap && s.v.abs() <= REST_SPEED * fastest)
        .collect();
    series(&values, &resting, options)
}

/// Where a series reverses: the indices at which its slope changes sign (flat stretches
/// skipped), one tick each.
fn reversals(values: impl IntoIterator<Item = f64>) -> impl Iterator<Item = usize> {
    let mut slope = 0.0_f64;
    let mut last = None;
    values.into_iter().enumerate().filter_map(move |(i, v)| {
        let d = v - last.replace(v)?;
        if d == 0.0 {
            return None;
        }
        let turned = slope != 0.0 && d.signum() != slope;
        slope = d.signum();
        turned.then_some(i - 1)
    })
}

/// What playing a time plot will let a listener hear, in words (the plot's description
/// says it): the pitch range and the values at its ends, the reversals' ticks, the
/// silences, the pan. One pass over the samples, no sound made. `None` for fewer than two
/// samples or a non-finite value.
pub fn plot_words(
    samples: &[Sample],
    curve: TimePlot,
    options: &PlotSoundOptions,
) -> Option<String> {
    // The description is made again each frame while a run grows: no copy of the series.
    let values = || samples.iter().map(|s| curve.of(s));
    if samples.len() < 2 || values().any(|v| !v.is_finite()) {
        return None;
    }
    let (lo, hi) = values().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (scale, unit) = curve.unit();
    Some(format!(
        "Listening plays {} as pitch over {:.0} s: {:.0} Hz at its lowest ({:.3} {unit}) up \
         to {:.0} Hz at its highest ({:.3} {unit}); a tick at each of its {} reversals; \
         silent while x rests inside the play; from the left to the right with time.",
        curve.name(),
        options.seconds,
        options.low,
        lo * scale,
        options.high,
        hi * scale,
        reversals(values()).count(),
    ))
}

/// A series as sound. `resting` (empty, or one per value) marks the values played as
/// silence. Non-finite values are refused.
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss,
    reason = "sample counts and positions: finite, non-negative, at most a minute at the rate"
)]
pub fn series(
    values: &[f64],
    resting: &[bool],
    options: &PlotSoundOptions,
) -> Result<PlotSound, SoundError> {
    let options = options.validated()?;
    if values.len() < 2 {
        return Err(SoundError::TooShort(values.len()));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(SoundError::Invalid(format!(
            "value {i} of the series is {}: a plot of finite values is heard",
            values[i]
        )));
    }
    if !resting.is_empty() && resting.len() != values.len() {
        return Err(SoundError::Invalid(format!(
            "{} rest marks for {} values",
            resting.len(),
            values.len()
        )));
    }
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let rate = f64::from(options.sample_rate);
    let n = (options.seconds * rate).round() as usize;
    let last = (values.len() - 1) as f64;
    let octaves = (options.high / options.low).log2();
    let pitch_of = |v: f64| {
        // A constant series plays at the middle of the range.
        let u = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        options.low * (octaves * u).exp2()
    };
    let ticks: Vec<f64> = reversals(values.iter().copied())
        .map(|i| i as f64 / last * options.seconds)
        .collect();
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    let mut pitch = Vec::with_capacity(n);
    // The gate rises from silence at the start (no click), and falls at the end.
    let (mut phase, mut gate) = (0.0_f64, 0.0_f64);
    let end_fade = GATE * rate;
    let gate_step = (-1.0 / (GATE * rate)).exp();
    let tick_len = TICK.1 * rate;
    let mut next_tick = 0;
    let mut tick_at = f64::NEG_INFINITY;
    for k in 0..n {
        let u = if n > 1 {
            k as f64 / (n - 1) as f64
        } else {
            0.0
        };
        let p = u * last;
        let i = (p.floor() as usize).min(values.len() - 2);
        let frac = p - i as f64;
        let v = values[i] + frac * (values[i + 1] - values[i]);
        let f = pitch_of(v);
        pitch.push(f);
        let rests = !resting.is_empty() && resting[i] && resting[i + 1];
        let target = if rests { 0.0 } else { 1.0 };
        gate = target + (gate - target) * gate_step;
        phase = (phase + std::f64::consts::TAU * f / rate) % std::f64::consts::TAU;
        let t = k as f64 / rate;
        while next_tick < ticks.len() && ticks[next_tick] <= t {
            tick_at = k as f64;
            next_tick += 1;
        }
        let since = k as f64 - tick_at;
        let tick = if since < tick_len {
            let env = 1.0 - since / tick_len;
            TICK.0 * env * env * (std::f64::consts::TAU * TICK_PITCH * since / rate).sin()
        } else {
            0.0
        };
        let ending = ((n - 1 - k) as f64 / end_fade).min(1.0);
        let s = (TONE * gate * phase.sin() + tick) * ending * options.volume;
        // Equal-power pan, left to right with time.
        let (to_right, to_left) = (u * std::f64::consts::FRAC_PI_2).sin_cos();
        left.push((s * to_left) as f32);
        right.push((s * to_right) as f32);
    }
    Ok(PlotSound {
        left,
        right,
        pitch,
        sample_rate: options.sample_rate,
        ticks,
    })
}
