//! Listen (issue 40): the run set up, heard. The session makes the sound
//! ([`crate::session::Session::sound`], the core's `sound`); this plays it on the
//! platform's output: Web Audio in the page ([`web`]), the system's audio device natively
//! ([`native`], cpal). In the live view the sound loops its settled half and follows a
//! slider drag with a crossfade per new run; in the instant view each new run is played
//! whole, once.
//!
//! The page makes its audio context at the first press in the page with Listen on (the
//! browsers' autoplay rule), never before; a machine without audio says so in the control
//! and nothing else changes.

mod controls;
#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(not(target_arch = "wasm32"))]
use native::Output;
#[cfg(target_arch = "wasm32")]
use web::Output;

pub use controls::listen_controls;

use crate::session::listen::PlotHeard;
use crate::session::{Session, ViewMode};
use crate::sound::plot::{PlotSoundOptions, TimePlot};

/// Why there is no sound output.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AudioError {
    /// The machine has no output device.
    #[cfg(not(target_arch = "wasm32"))]
    #[error("this machine has no audio output device")]
    NoDevice,
    /// The device refused a step of opening it.
    #[cfg(not(target_arch = "wasm32"))]
    #[error("the audio device {what}: {why}")]
    Device {
        /// What it would not do.
        what: &'static str,
        /// Its words.
        why: String,
    },
    /// The browser lacks a part of Web Audio.
    #[cfg(target_arch = "wasm32")]
    #[error("this browser cannot play sound (no {0})")]
    Browser(&'static str),
}

/// The sound's output, started at the first press with Listen on.
#[derive(Default)]
pub struct Audio {
    /// `None` until started; then the output, or why there is none.
    output: Option<Result<Box<Output>, AudioError>>,
    /// The serial number of the sound playing (the session's).
    playing: Option<u64>,
    /// Why the sound set up cannot be made, if it cannot (the core's words).
    refused: Option<String>,
    /// The plot listened to last, and why it could not be heard if it could not.
    plot: Option<Result<PlotHeard, PlotError>>,
}

/// Why a plot could not be heard.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// There is no sound output.
    #[error(transparent)]
    Output(#[from] AudioError),
    /// The plot has nothing to be heard (the core's words).
    #[error(transparent)]
    Sound(#[from] crate::sound::SoundError),
}

/// The id under which a plot's Listen button leaves its request for the frame's end.
fn plot_request_id() -> egui::Id {
    egui::Id::unique("hydroservo::audio::plot_request")
}

/// A plot asked to be heard.
#[derive(Debug, Clone)]
enum Asked {
    /// A time plot of the run shown.
    Time(TimePlot),
    /// A sequence the UI has (the return map's amplitudes), by its report name.
    Sequence(&'static str, Vec<f64>),
}

/// Asks for `curve`'s plot to be heard (a Listen button or a plot's context menu); the app
/// plays it at the frame's end ([`Audio::play_requested_plot`]).
pub fn ask_plot(ctx: &egui::Context, curve: TimePlot) {
    ctx.data_mut(|d| d.insert_temp(plot_request_id(), Some(Asked::Time(curve))));
}

/// Asks for a sequence of values (the return map's amplitudes), named `name` in the test
/// hook's report, to be heard as a plot.
pub fn ask_sequence(ctx: &egui::Context, name: &'static str, values: Vec<f64>) {
    ctx.data_mut(|d| d.insert_temp(plot_request_id(), Some(Asked::Sequence(name, values))));
}

impl Audio {
    /// One frame: starts the output at a press (`pressed`) once Listen is on, plays each
    /// new sound the session makes, follows the volume, and fades out when Listen goes off.
    pub fn frame(&mut self, session: &mut Session, pressed: bool) {
        let listen = session.view().prefs().listen;
        if !listen.on {
            if self.playing.take().is_some()
                && let Some(Ok(out)) = &mut self.output
            {
                out.stop();
            }
            self.refused = None;
            return;
        }
        // Natively there is no autoplay rule: the output opens with Listen.
        if self.output.is_none() && (pressed || cfg!(not(target_arch = "wasm32"))) {
            self.output = Some(Output::start().map(Box::new));
        }
        let Some(Ok(out)) = &mut self.output else {
            return;
        };
        out.set_volume(listen.volume as f32);
        let looped = session.view().prefs().mode == ViewMode::Live;
        match session.sound(out.sample_rate()) {
            Some((serial, Ok(sound))) => {
                self.refused = None;
                if self.playing != Some(serial) {
                    out.play(sound, looped);
                    self.playing = Some(serial);
                }
            }
            Some((serial, Err(e))) => {
                if self.playing.take().is_some() {
                    out.stop();
                }
                self.playing = Some(serial);
                self.refused = Some(e.to_string());
            }
            None => {}
        }
    }

    /// Plays the plot asked for in this frame, if one was ([`ask_plot`]): the run shown
    /// as pitch over a few seconds, in stereo, beside the run's own sound. The press that
    /// asked starts the output (in the page, the audio context) if it has not started.
    pub fn play_requested_plot(&mut self, ctx: &egui::Context, session: &Session) {
        let Some(asked) = ctx
            .data_mut(|d| d.remove_temp::<Option<Asked>>(plot_request_id()))
            .flatten()
        else {
            return;
        };
        let output = self
            .output
            .get_or_insert_with(|| Output::start().map(Box::new));
        self.plot = Some(match output {
            Ok(out) => {
                let (name, (options, sound)) = match asked {
                    Asked::Time(curve) => {
                        (curve.key(), session.plot_sound(curve, out.sample_rate()))
                    }
                    Asked::Sequence(name, values) => {
                        let options = PlotSoundOptions {
                            sample_rate: out.sample_rate(),
                            ..Default::default()
                        };
                        (
                            name,
                            (options, crate::sound::plot::series(&values, &[], &options)),
                        )
                    }
                };
                sound.map_err(PlotError::from).map(|sound| {
                    out.play_plot(&sound);
                    PlotHeard::of(name, &sound, &options)
                })
            }
            Err(why) => Err(why.clone().into()),
        });
        ctx.request_repaint();
    }

    /// The plot listened to last (for the test hook), whether it still plays.
    pub fn plot_heard(&self) -> Option<PlotHeard> {
        let Some(Ok(heard)) = &self.plot else {
            return None;
        };
        let playing = matches!(&self.output, Some(Ok(out)) if out.plot_playing());
        Some(PlotHeard {
            playing,
            ..heard.clone()
        })
    }

    /// Why the plot asked for last could not be heard, if it could not.
    fn plot_refused(&self) -> Option<&PlotError> {
        match &self.plot {
            Some(Err(why)) => Some(why),
            _ => None,
        }
    }

    /// The output's state for the test hook: `none` before it started, `running` or
    /// `suspended` (the page's context), or `unavailable` with why.
    pub fn state(&self) -> String {
        match &self.output {
            None => "none".to_owned(),
            Some(Ok(out)) => out.state().to_owned(),
            Some(Err(why)) => format!("unavailable: {why}"),
        }
    }

    /// Whether the sound is heard now (or fading).
    pub fn heard(&self) -> bool {
        matches!(&self.output, Some(Ok(out)) if out.playing())
    }

    /// What the Listen control says beside it: why nothing is heard, if nothing is (or why
    /// the plot asked for last could not be).
    pub fn why_silent(&self, on: bool) -> Option<String> {
        if let Some(why) = self.plot_refused() {
            return Some(format!("No sound for the plot: {why}"));
        }
        if !on {
            return None;
        }
        match &self.output {
            None => Some("Press anywhere in the page to start the sound".to_owned()),
            Some(Err(why)) => Some(format!("No sound: {why}")),
            Some(Ok(_)) => self.refused.as_ref().map(|e| format!("No sound: {e}")),
        }
    }
}
