//! Playing sounds one after another without a click or a gap: what an audio device's
//! callback pulls from (the desktop app's output stream; the page's Web Audio does the same
//! with its own gain ramps).
//!
//! A new sound fades in over [`CROSSFADE`] while the one playing fades out (equal power:
//! the loudness does not dip in between), so that Live follows a slider drag with a run
//! per frame. A sound played in a loop ([`Player::play`] with `looped`) repeats its second
//! half (where a limit cycle has settled) with the same crossfade at each turn. Stopping
//! fades out over the same time.

use super::Sound;
use super::plot::PlotSound;

/// The crossfade between two sounds, at a loop's turn, and at a stop (s).
pub const CROSSFADE: f64 = 0.02;

/// A sound as a loop: what [`Player::play`] repeats and what the page's Web Audio loops
/// (an `AudioBufferSourceNode` with `loop` from [`Looped::from`] to the end), so that the
/// two play the same samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Looped {
    /// The sound up to the loop's turn (before its own end fade), its last
    /// [`CROSSFADE`] mixed with the samples before [`Self::from`] so that the end flows
    /// into the turn without a click.
    pub samples: Vec<f32>,
    /// Where the loop turns back to: the sound's middle, where a limit cycle has settled.
    pub from: usize,
}

impl Looped {
    /// `sound` as a loop of its second half, or `None` when it is too short for one (less
    /// than four crossfades and two end fades).
    pub fn of(sound: &Sound) -> Option<Self> {
        let fade = fade_len(sound.sample_rate);
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a hundredth of a second at an audio rate"
        )]
        let end_fade = (super::FADE * f64::from(sound.sample_rate)).ceil() as usize;
        let n = sound.samples.len();
        if n < 4 * fade + 2 * end_fade {
            return None;
        }
        let (from, end) = (n / 2, n - end_fade);
        let mut samples = sound.samples[..end].to_vec();
        for j in 0..fade {
            // The last `fade` samples before the end, mixed with those before `from`.
            #[allow(clippy::cast_precision_loss, reason = "within a fade's length")]
            let u = (j + 1) as f32 / fade as f32;
            let (gain_out, gain_in) = equal_power(u);
            let at = end - fade + j;
            samples[at] = sound.samples[at] * gain_out + sound.samples[from - fade + j] * gain_in;
        }
        Some(Self { samples, from })
    }
}

/// One sound being played.
#[derive(Debug, Clone)]
struct Voice {
    samples: Vec<f32>,
    /// The next sample to play.
    at: usize,
    /// Where a loop turns back to (`None`: played once).
    loop_from: Option<usize>,
    /// The fade: 0 silent, 1 full; moving by `step` a sample towards `towards`.
    level: f32,
    towards: f32,
    step: f32,
}

impl Voice {
    /// The next sample, with the voice's fade.
    fn next(&mut self) -> Option<f32> {
        let raw = *self.samples.get(self.at)?;
        self.at += 1;
        if let Some(from) = self.loop_from
            && self.at >= self.samples.len()
        {
            self.at = from;
        }
        let s = raw * equal_power(self.level).1;
        self.level = if self.level < self.towards {
            (self.level + self.step).min(self.towards)
        } else {
            (self.level - self.step).max(self.towards)
        };
        Some(s)
    }

    fn silent(&self) -> bool {
        self.level == 0.0 && self.towards == 0.0
    }
}

/// The crossfade's length at `sample_rate` (samples, at least one).
fn fade_len(sample_rate: u32) -> usize {
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a fiftieth of a second at an audio rate"
    )]
    let n = (CROSSFADE * f64::from(sample_rate)).round() as usize;
    n.max(1)
}

/// (fading out, fading in) gains at u ∈ [0, 1] of a crossfade, of constant power.
fn equal_power(u: f32) -> (f32, f32) {
    let (s, c) = (u.clamp(0.0, 1.0) * std::f32::consts::FRAC_PI_2).sin_cos();
    (c, s)
}

/// A plot's stereo sound, played once beside the run's ([`Player::play_plot`]).
#[derive(Debug, Clone)]
struct Stereo {
    left: Vec<f32>,
    right: Vec<f32>,
    at: usize,
}

/// Sounds played one after another (see the module's account), and a plot's sound beside
/// them.
#[derive(Debug, Clone)]
pub struct Player {
    sample_rate: u32,
    voices: Vec<Voice>,
    plot: Option<Stereo>,
    volume: f32,
}

impl Player {
    /// A player for an output at `sample_rate` Hz, silent.
    pub fn new(sample_rate: u32) -> Self {
        Self {
            sample_rate,
            voices: Vec::new(),
            plot: None,
            volume: 1.0,
        }
    }

    /// The output's rate (Hz).
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Plays `sound` from its sample `from` (the same moment of the new run as the old
    /// one was at, in Live; 0 for a run played whole), crossfading from what plays now.
    /// `looped` repeats its second half. A sound of another rate than the output's is
    /// refused (false).
    pub fn play(&mut self, sound: &Sound, from: usize, looped: bool) -> bool {
        if sound.sample_rate != self.sample_rate || sound.samples.is_empty() {
            return false;
        }
        #[allow(
            clippy::cast_precision_loss,
            reason = "a fade of a few thousand samples"
        )]
        let step = 1.0 / fade_len(self.sample_rate) as f32;
        for v in &mut self.voices {
            v.towards = 0.0;
            v.step = step;
        }
        self.voices.retain(|v| !v.silent());
        let (samples, loop_from) = match Looped::of(sound).filter(|_| looped) {
            Some(l) => (l.samples, Some(l.from)),
            None => (sound.samples.clone(), None),
        };
        self.voices.push(Voice {
            at: from.min(samples.len() - 1),
            samples,
            loop_from,
            level: 0.0,
            towards: 1.0,
            step,
        });
        true
    }

    /// Plays a plot's sound once from its start, beside the run's sound, in place of the
    /// plot playing (a plot's sound starts and ends silent: no click). A sound of another
    /// rate than the output's is refused (false).
    pub fn play_plot(&mut self, sound: &PlotSound) -> bool {
        if sound.sample_rate != self.sample_rate || sound.left.is_empty() {
            return false;
        }
        self.plot = Some(Stereo {
            left: sound.left.clone(),
            right: sound.right.clone(),
            at: 0,
        });
        true
    }

    /// Whether a plot's sound plays.
    pub fn plot_playing(&self) -> bool {
        self.plot.is_some()
    }

    /// Fades out the run's sound (a plot's plays on to its end).
    pub fn stop(&mut self) {
        for v in &mut self.voices {
            v.towards = 0.0;
        }
    }

    /// The volume, 0 to 1 (applied at once: a slider's change is small from a sample to
    /// the next).
    pub fn set_volume(&mut self, volume: f32) {
        self.volume = if volume.is_finite() {
            volume.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    /// Whether the run's sound is heard or fading.
    pub fn playing(&self) -> bool {
        !self.voices.is_empty()
    }

    /// Where the sound started last is now (its sample), if it still plays.
    pub fn position(&self) -> Option<usize> {
        self.voices.last().filter(|v| v.towards > 0.0).map(|v| v.at)
    }

    /// Fills `out` (mono) with what plays: the device's callback. A plot's stereo sound is
    /// mixed down.
    pub fn fill(&mut self, out: &mut [f32]) {
        self.fill_frames(out, 1);
    }

    /// Fills `out`, frames of `channels` interleaved samples, with what plays: the run's
    /// sound in every channel, a plot's left and right in the first two (mixed down on a
    /// mono output).
    pub fn fill_frames(&mut self, out: &mut [f32], channels: usize) {
        let channels = channels.max(1);
        for frame in out.chunks_mut(channels) {
            let mut s = 0.0;
            for v in &mut self.voices {
                s += v.next().unwrap_or(0.0);
            }
            let (l, r) = match &mut self.plot {
                Some(p) if p.at < p.left.len() => {
                    let lr = (p.left[p.at], p.right[p.at]);
                    p.at += 1;
                    lr
                }
                _ => (0.0, 0.0),
            };
            match frame {
                [only] => *only = (s + 0.5 * (l + r)) * self.volume,
                [first, second, rest @ ..] => {
                    *first = (s + l) * self.volume;
                    *second = (s + r) * self.volume;
                    rest.fill(s * self.volume);
                }
                [] => {}
            }
        }
        // A voice that ended or faded out is done, and so is a plot played to its end.
        self.voices
            .retain(|v| !v.silent() && (v.loop_from.is_some() || v.at < v.samples.len()));
        if self.plot.as_ref().is_some_and(|p| p.at >= p.left.len()) {
            self.plot = None;
        }
    }
}
