//! Listen's output natively: the system's default audio device through cpal, fed by the
//! core's [`Player`] (its crossfades, loops and stop), which the device's callback pulls
//! from on the audio thread.

use std::sync::{Arc, Mutex, PoisonError};

use cpal::traits::{DeviceTrait, HostTrait, StreamTrait};

use super::AudioError;
use crate::sound::Sound;
use crate::sound::player::Player;
use crate::sound::plot::PlotSound;

/// An open output stream and the player it pulls from.
pub struct Output {
    /// Kept open while the output is (dropping it closes the device).
    _stream: cpal::Stream,
    player: Arc<Mutex<Player>>,
    rate: u32,
}

impl Output {
    /// Opens the default output device at its own rate, or says why there is none.
    pub fn start() -> Result<Self, AudioError> {
        let refused = |what: &'static str, why: &dyn std::fmt::Display| AudioError::Device {
            what,
            why: why.to_string(),
        };
        let host = cpal::default_host();
        let device = host.default_output_device().ok_or(AudioError::NoDevice)?;
        let supported = device
            .default_output_config()
            .map_err(|e| refused("cannot play", &e))?;
        let format = supported.sample_format();
        let config: cpal::StreamConfig = supported.into();
        let rate = config.sample_rate.0;
        if !crate::sound::SAMPLE_RATES.contains(&rate) {
            return Err(refused(
                "runs at a rate not played here",
                &format!("{rate} Hz"),
            ));
        }
        let player = Arc::new(Mutex::new(Player::new(rate)));
        let stream = match format {
            cpal::SampleFormat::F32 => build::<f32>(&device, &config, &player),
            cpal::SampleFormat::I16 => build::<i16>(&device, &config, &player),
            cpal::SampleFormat::U16 => build::<u16>(&device, &config, &player),
            cpal::SampleFormat::I32 => build::<i32>(&device, &config, &player),
            other => return Err(refused("has a sample format not played here", &other)),
        }
        .map_err(|e| refused("could not be opened", &e))?;
        stream.play().map_err(|e| refused("would not start", &e))?;
        Ok(Self {
            _stream: stream,
            player,
            rate,
        })
    }

    /// The device's rate (Hz).
    pub fn sample_rate(&self) -> u32 {
        self.rate
    }

    fn player(&self) -> std::sync::MutexGuard<'_, Player> {
        self.player.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Plays `sound`, crossfading from what plays: a loop taken up where the last sound
    /// was (Live), or the whole sound once from its start.
    pub fn play(&mut self, sound: &Sound, looped: bool) {
        let mut p = self.player();
        let from = if looped { p.position().unwrap_or(0) } else { 0 };
        p.play(sound, from, looped);
    }

    /// Plays a plot's stereo sound once, beside the run's.
    pub fn play_plot(&mut self, sound: &PlotSound) {
        self.player().play_plot(sound);
    }

    /// Whether a plot's sound plays.
    pub fn plot_playing(&self) -> bool {
        self.player().plot_playing()
    }

    /// Fades out the run's sound.
    pub fn stop(&mut self) {
        self.player().stop();
    }

    /// The volume, 0 to 1.
    pub fn set_volume(&mut self, volume: f32) {
        self.player().set_volume(volume);
    }

    /// Whether anything is heard or fading.
    pub fn playing(&self) -> bool {
        self.player().playing()
    }

    /// The output's state, as the page's AudioContext names its own.
    #[allow(
        clippy::unused_self,
        reason = "the page's output has a state of its own to read"
    )]
    pub fn state(&self) -> &'static str {
        "running"
    }
}

/// The output stream in the device's sample type: the run's sound in every channel, a
/// plot's left and right in the first two.
fn build<T>(
    device: &cpal::Device,
    config: &cpal::StreamConfig,
    player: &Arc<Mutex<Player>>,
) -> Result<cpal::Stream, cpal::BuildStreamError>
where
    T: cpal::SizedSample + cpal::FromSample<f32>,
{
    let channels = usize::from(config.channels).max(1);
    let player = Arc::clone(player);
    let mut frames: Vec<f32> = Vec::new();
    device.build_output_stream(
        config,
        move |data: &mut [T], _: &cpal::OutputCallbackInfo| {
            frames.resize(data.len(), 0.0);
            player
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .fill_frames(&mut frames, channels);
            for (out, &s) in data.iter_mut().zip(&frames) {
                *out = T::from_sample(s);
            }
        },
        |e| log::warn!("the audio output failed: {e}"),
        None,
    )
}
