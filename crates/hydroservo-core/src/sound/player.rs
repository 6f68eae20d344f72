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

/// The crossfade between two sounds, at a loop's turn, and at a stop (s).
pub const CROSSFADE: f64 = 0.02;

/// One sound being played.
#[derive(Debug, Clone)]
struct Voice {
    samples: Vec<f32>,
    /// The next sample to play.
    at: usize,
    /// Where a loop turns back to (`None`: played once).
    loop_from: Option<usize>,
    /// Where it ends, or where a loop turns (before the sound's own end fade).
    end: usize,
    /// The fade: 0 silent, 1 full; moving by `step` a sample towards `towards`.
    level: f32,
    towards: f32,
    step: f32,
}

impl Voice {
    /// The next sample, with the voice's fade and, at a loop's turn, the crossfade of its
    /// end into the point it turns back to.
    fn next(&mut self, fade_len: usize) -> Option<f32> {
        let n = self.end;
        let raw = match self.loop_from {
            None if self.at < n => self.samples[self.at],
            None => return None,
            Some(from) => {
                // The last `fade_len` samples before the end are mixed with those before
                // `from`, so that the end flows into the turn.
                let into_fade = self.at + fade_len;
                if into_fade >= n && from >= fade_len {
                    #[allow(clippy::cast_precision_loss, reason = "within a fade's length")]
                    let u = (into_fade - n) as f32 / fade_len as f32;
                    let (gain_out, gain_in) = equal_power(u);
                    self.samples[self.at] * gain_out + self.samples[from + self.at - n] * gain_in
                } else {
                    self.samples[self.at]
                }
            }
        };
        self.at += 1;
        if let Some(from) = self.loop_from
            && self.at >= n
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

/// (fading out, fading in) gains at u ∈ [0, 1] of a crossfade, of constant power.
fn equal_power(u: f32) -> (f32, f32) {
    let (s, c) = (u.clamp(0.0, 1.0) * std::f32::consts::FRAC_PI_2).sin_cos();
    (c, s)
}

/// Sounds played one after another (see the module's account).
#[derive(Debug, Clone)]
pub struct Player {
    sample_rate: u32,
    voices: Vec<Voice>,
    volume: f32,
}

impl Player {
    /// A player for an output at `sample_rate` Hz, silent.
    pub fn new(sample_rate: u32) -> Self {
        Self {
            sample_rate,
            voices: Vec::new(),
            volume: 1.0,
        }
    }

    /// The output's rate (Hz).
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    fn fade_len(&self) -> usize {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a fiftieth of a second at an audio rate"
        )]
        let n = (CROSSFADE * f64::from(self.sample_rate)).round() as usize;
        n.max(1)
    }

    /// Plays `sound` from its sample `from` (the same moment of the new run as the old
    /// one was at, in Live; 0 for a run played whole), crossfading from what plays now.
    /// `looped` repeats its second half. A sound of another rate than the output's is
    /// refused (false).
    pub fn play(&mut self, sound: &Sound, from: usize, looped: bool) -> bool {
        if sound.sample_rate != self.sample_rate || sound.samples.is_empty() {
            return false;
        }
        let fade = self.fade_len();
        #[allow(
            clippy::cast_precision_loss,
            reason = "a fade of a few thousand samples"
        )]
        let step = 1.0 / fade as f32;
        for v in &mut self.voices {
            v.towards = 0.0;
            v.step = step;
        }
        self.voices.retain(|v| !v.silent());
        let n = sound.samples.len();
        // A loop turns before the sound's own fade-out, and back to its middle.
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a hundredth of a second at an audio rate"
        )]
        let end_fade = (super::FADE * f64::from(self.sample_rate)).ceil() as usize;
        let loop_from = (looped && n >= 4 * fade + 2 * end_fade).then_some(n / 2);
        let end = if loop_from.is_some() { n - end_fade } else { n };
        self.voices.push(Voice {
            samples: sound.samples.clone(),
            at: from.min(end - 1),
            loop_from,
            end,
            level: 0.0,
            towards: 1.0,
            step,
        });
        true
    }

    /// Fades out what plays.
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

    /// Whether anything is heard or fading.
    pub fn playing(&self) -> bool {
        !self.voices.is_empty()
    }

    /// Where the sound started last is now (its sample), if it still plays.
    pub fn position(&self) -> Option<usize> {
        self.voices.last().filter(|v| v.towards > 0.0).map(|v| v.at)
    }

    /// Fills `out` (mono) with what plays: the device's callback.
    pub fn fill(&mut self, out: &mut [f32]) {
        let fade = self.fade_len();
        for o in out.iter_mut() {
            let mut s = 0.0;
            for v in &mut self.voices {
                s += v.next(fade).unwrap_or(0.0);
            }
            *o = s * self.volume;
        }
        // A voice that ended or faded out is done.
        self.voices
            .retain(|v| !v.silent() && (v.loop_from.is_some() || v.at < v.end));
    }
}
