//! Listen's output in the page: Web Audio. The AudioContext is made at the first press
//! in the page with Listen on (the browsers' autoplay rule), never before. Each sound is
//! an `AudioBuffer` played by its own source through its own gain; a new sound fades in
//! over [`CROSSFADE`] while the others fade out, with the equal-power curves of the core's
//! [`Player`](crate::sound::player::Player), and a loop repeats the core's
//! [`Looped`] samples, so that the page plays what the desktop app and the CLI's WAV do.

use std::f32::consts::FRAC_PI_2;

use web_sys::{
    AudioBufferSourceNode, AudioContext, AudioContextState, AudioScheduledSourceNode, GainNode,
};

use super::AudioError;
use crate::sound::Sound;
use crate::sound::player::{CROSSFADE, Looped};
use crate::sound::plot::PlotSound;

/// Points of a fade's gain curve (Web Audio interpolates between them).
const CURVE_POINTS: usize = 32;

/// One sound playing: its source, its gain, and its fade and position as functions of the
/// context's time.
struct Playing {
    source: AudioBufferSourceNode,
    gain: GainNode,
    /// The context time at which it started, and the offset it started from (s).
    started: f64,
    offset: f64,
    /// The loop's start and end (s), if it loops.
    looped: Option<(f64, f64)>,
    /// The fade: `level` at time `at`, moving towards `towards` at 1/CROSSFADE a second.
    level: f64,
    at: f64,
    towards: f64,
}

impl Playing {
    /// The fade's level at `now`.
    fn level_at(&self, now: f64) -> f64 {
        let moved = (now - self.at).max(0.0) / CROSSFADE;
        if self.towards > self.level {
            (self.level + moved).min(self.towards)
        } else {
            (self.level - moved).max(self.towards)
        }
    }

    /// Where it is in its sound at `now` (s).
    fn position_at(&self, now: f64) -> f64 {
        let p = self.offset + (now - self.started).max(0.0);
        match self.looped {
            Some((from, end)) if p >= end && end > from => from + (p - from) % (end - from),
            _ => p,
        }
    }

    /// Fades towards `towards` from its level at `now`, along the equal-power curve.
    fn fade(&mut self, now: f64, towards: f64) {
        let level = self.level_at(now);
        let param = self.gain.gain();
        let _ = param.cancel_scheduled_values(now);
        let span = (towards - level).abs();
        if span > 0.0 {
            let mut curve: Vec<f32> = (0..=CURVE_POINTS)
                .map(|k| {
                    let u = level + (towards - level) * k as f64 / CURVE_POINTS as f64;
                    (u as f32 * FRAC_PI_2).sin()
                })
                .collect();
            let _ = param.set_value_curve_at_time(&mut curve, now, span * CROSSFADE);
        }
        (self.level, self.at, self.towards) = (level, now, towards);
    }
}

/// The page's audio context and the sounds it plays.
pub struct Output {
    ctx: AudioContext,
    voices: Vec<Playing>,
    volume: GainNode,
    /// A plot's sound playing once, and when it ends (the context's time, s).
    plot: Option<(AudioBufferSourceNode, f64)>,
}

impl Output {
    /// Makes the audio context (at a press in the page), or says why there is none.
    pub fn start() -> Result<Self, AudioError> {
        let ctx = AudioContext::new().map_err(|_| AudioError::Browser("Web Audio"))?;
        let volume = ctx
            .create_gain()
            .map_err(|_| AudioError::Browser("gain node"))?;
        volume
            .connect_with_audio_node(&ctx.destination())
            .map_err(|_| AudioError::Browser("audio output"))?;
        // Made at a press, it runs; were it made suspended, this asks again.
        let _ = ctx.resume();
        Ok(Self {
            ctx,
            voices: Vec::new(),
            volume,
            plot: None,
        })
    }

    /// The context's rate (Hz).
    pub fn sample_rate(&self) -> u32 {
        self.ctx.sample_rate().round() as u32
    }

    /// Plays `sound`, crossfading from what plays: a loop taken up where the last sound
    /// was (Live), or the whole sound once from its start.
    pub fn play(&mut self, sound: &Sound, looped: bool) {
        let now = self.ctx.current_time();
        let from = match self.voices.last() {
            Some(v) if looped && v.towards > 0.0 => v.position_at(now),
            _ => 0.0,
        };
        self.fade_out(now);
        let rate = f64::from(sound.sample_rate);
        let (samples, loop_from) = match Looped::of(sound).filter(|_| looped) {
            Some(l) => (l.samples, Some(l.from)),
            None => (sound.samples.clone(), None),
        };
        if samples.is_empty() {
            return;
        }
        let Some(voice) = self.voice(
            &samples,
            sound.sample_rate,
            now,
            loop_from.map(|f| (f as f64 / rate, samples.len() as f64 / rate)),
            from.min(samples.len() as f64 / rate),
        ) else {
            return;
        };
        self.voices.push(voice);
    }

    /// A voice of `samples` started at `now` from `offset` (s), fading in.
    fn voice(
        &self,
        samples: &[f32],
        rate: u32,
        now: f64,
        looped: Option<(f64, f64)>,
        offset: f64,
    ) -> Option<Playing> {
        let buffer = self
            .ctx
            .create_buffer(1, samples.len() as u32, rate as f32)
            .ok()?;
        buffer.copy_to_channel(samples, 0).ok()?;
        let source = self.ctx.create_buffer_source().ok()?;
        source.set_buffer(Some(&buffer));
        if let Some((from, end)) = looped {
            source.set_loop(true);
            source.set_loop_start(from);
            source.set_loop_end(end);
        }
        let gain = self.ctx.create_gain().ok()?;
        gain.gain().set_value(0.0);
        source.connect_with_audio_node(&gain).ok()?;
        gain.connect_with_audio_node(&self.volume).ok()?;
        source.start_with_when_and_grain_offset(now, offset).ok()?;
        let mut v = Playing {
            source,
            gain,
            started: now,
            offset,
            looped,
            level: 0.0,
            at: now,
            towards: 0.0,
        };
        v.fade(now, 1.0);
        Some(v)
    }

    /// Fades out every voice from `now` and lets go of those already silent.
    fn fade_out(&mut self, now: f64) {
        self.voices.retain(|v| {
            let done = v.level_at(now) == 0.0 && v.towards == 0.0
                || v.looped.is_none()
                    && v.position_at(now) > v.source.buffer().map_or(0.0, |b| b.duration());
            if done {
                let _ = AudioScheduledSourceNode::stop_with_when(&v.source, now);
                let _ = v.gain.disconnect();
            }
            !done
        });
        for v in &mut self.voices {
            if v.towards > 0.0 {
                v.fade(now, 0.0);
                let _ = AudioScheduledSourceNode::stop_with_when(&v.source, now + CROSSFADE);
            }
        }
    }

    /// Plays a plot's stereo sound once from its start, beside the run's, in place of the
    /// plot playing (a plot's sound starts and ends silent).
    pub fn play_plot(&mut self, sound: &PlotSound) {
        if let Some((source, _)) = self.plot.take() {
            let node: &AudioScheduledSourceNode = source.as_ref();
            let _ = node.stop();
        }
        let rate = sound.sample_rate as f32;
        let Ok(buffer) = self.ctx.create_buffer(2, sound.left.len() as u32, rate) else {
            return;
        };
        if buffer.copy_to_channel(&sound.left, 0).is_err()
            || buffer.copy_to_channel(&sound.right, 1).is_err()
        {
            return;
        }
        let Ok(source) = self.ctx.create_buffer_source() else {
            return;
        };
        source.set_buffer(Some(&buffer));
        if source.connect_with_audio_node(&self.volume).is_err() {
            return;
        }
        let node: &AudioScheduledSourceNode = source.as_ref();
        if node.start().is_ok() {
            let end = self.ctx.current_time() + sound.seconds();
            self.plot = Some((source, end));
        }
    }

    /// Whether a plot's sound plays.
    pub fn plot_playing(&self) -> bool {
        self.plot
            .as_ref()
            .is_some_and(|(_, end)| self.ctx.current_time() < *end)
    }

    /// Fades out the run's sound.
    pub fn stop(&mut self) {
        let now = self.ctx.current_time();
        self.fade_out(now);
    }

    /// The volume, 0 to 1.
    pub fn set_volume(&mut self, volume: f32) {
        let param = self.volume.gain();
        if (param.value() - volume).abs() > 1e-4 {
            param.set_value(volume);
        }
    }

    /// Whether anything is heard or fading.
    pub fn playing(&self) -> bool {
        let now = self.ctx.current_time();
        self.voices.iter().any(|v| {
            v.level_at(now) > 0.0
                && (v.looped.is_some()
                    || v.position_at(now) < v.source.buffer().map_or(0.0, |b| b.duration()))
        })
    }

    /// The context's state: `running`, `suspended` or `closed`.
    pub fn state(&self) -> &'static str {
        match self.ctx.state() {
            AudioContextState::Running => "running",
            AudioContextState::Suspended => "suspended",
            _ => "closed",
        }
    }
}
