//! Listen: the run set up, heard (issue 40). The sound itself is [`crate::sound`]'s; this
//! is what the app asks of it: which sound the settings and the Listen preferences make,
//! kept until either changes, and what the test hook reports of it.
//!
//! The sound of a run is made from the scenario itself at the sound's own interval
//! ([`sound::run_for`]), not from the samples the plots show, so that it is the CLI's
//! `simulate --wav` to the sample. Its length is the run's duration slowed by the factor,
//! at least [`MIN_SECONDS`] (the paper's runs last a few milliseconds: the loop is heard
//! on after the plots stop) and at most [`LIVE_SECONDS`] in the live view (a new sound
//! per frame of a drag) or [`INSTANT_SECONDS`] in the instant one.

use std::cell::OnceCell;

use serde::{Deserialize, Serialize};

use super::choice::ViewMode;
use super::keyed::Keyed;
use super::settings::Settings;
use crate::sound::plot::{PlotSound, PlotSoundOptions};
use crate::sound::{self, MAX_SPEED, Signal, Sound, SoundError, SoundOptions};

/// The shortest sound made (s): a run of a few milliseconds is heard on for this long.
pub const MIN_SECONDS: f64 = 0.5;
/// The longest sound made in the live view, where a drag makes one per frame (s).
pub const LIVE_SECONDS: f64 = 2.0;
/// The longest sound made in the instant view, played whole once (s).
pub const INSTANT_SECONDS: f64 = 30.0;

/// How the run is heard: persisted with the view's preferences, except whether it is on.
/// Listen is off at every start: a browser plays sound only after a press in the page.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ListenPrefs {
    /// The run is heard.
    #[serde(skip)]
    pub on: bool,
    /// What is heard: x, or ẍ (what an accelerometer on the cylinder hears).
    pub quantity: Signal,
    /// How many times slower than real time, 1 to [`MAX_SPEED`]: the pitch falls by it.
    pub slowing: f64,
    /// The volume, 0 to 1 (the device's gain; the sound's samples are made at full level).
    pub volume: f64,
}

impl Default for ListenPrefs {
    fn default() -> Self {
        Self {
            on: false,
            quantity: Signal::X,
            slowing: 1.0,
            volume: 0.8,
        }
    }
}

impl ListenPrefs {
    /// The preferences with an out-of-range slowing or volume (a damaged store) replaced
    /// by usable values.
    #[must_use]
    pub fn sanitized(self) -> Self {
        let d = Self::default();
        Self {
            slowing: if self.slowing.is_finite() {
                self.slowing.clamp(1.0, MAX_SPEED)
            } else {
                d.slowing
            },
            volume: if self.volume.is_finite() {
                self.volume.clamp(0.0, 1.0)
            } else {
                d.volume
            },
            ..self
        }
    }

    /// The options of the sound for an output at `sample_rate` Hz (at full volume).
    pub fn options(&self, sample_rate: u32) -> SoundOptions {
        SoundOptions {
            quantity: self.quantity,
            speed: self.slowing,
            sample_rate,
            volume: 1.0,
        }
    }
}

/// The simulated duration (s) heard for `settings` in `mode` at a slowing of `slowing`.
pub fn heard_duration(settings: &Settings, mode: ViewMode, slowing: f64) -> f64 {
    let longest = match mode {
        ViewMode::Live => LIVE_SECONDS,
        ViewMode::Instant => INSTANT_SECONDS,
    };
    (settings.duration * slowing).clamp(MIN_SECONDS, longest) / slowing
}

/// The sound of `settings` heard with `prefs` at `sample_rate` Hz in `mode`.
pub fn sound_of(
    settings: &Settings,
    prefs: &ListenPrefs,
    mode: ViewMode,
    sample_rate: u32,
) -> Result<Sound, SoundError> {
    let options = prefs.options(sample_rate).validated()?;
    let scenario = settings.scenario()?;
    let run = sound::run_for(
        &scenario,
        heard_duration(settings, mode, options.speed),
        &options,
    )?;
    sound::render(&run, &options)
}

/// What a sound is made for: the settings, what is heard and how, the view's mode and the
/// output's rate.
type SoundKey = (Settings, Signal, u64, ViewMode, u32);

/// A sound made, with its serial number and its frequency once asked for.
#[derive(Debug)]
struct Made {
    serial: u64,
    sound: Result<Sound, SoundError>,
    frequency: OnceCell<Option<f64>>,
}

/// The sound the app plays, kept with what it was made for; a new sound (a new run, a
/// change of quantity or slowing) carries a new serial number, so that the player knows
/// when to crossfade.
#[derive(Debug, Default)]
pub struct Listening {
    sound: Keyed<SoundKey, Made>,
    made: u64,
    sample_rate: Option<u32>,
}

impl Listening {
    /// The sound of `settings` with `prefs` in `mode` at `sample_rate` Hz, and its serial
    /// number: made when any of them changed since the last call, else the one kept.
    pub fn sound(
        &mut self,
        settings: &Settings,
        prefs: &ListenPrefs,
        mode: ViewMode,
        sample_rate: u32,
    ) -> (u64, &Result<Sound, SoundError>) {
        let key = (
            *settings,
            prefs.quantity,
            prefs.slowing.to_bits(),
            mode,
            sample_rate,
        );
        self.sample_rate = Some(sample_rate);
        let count = &mut self.made;
        let m = self.sound.get_or_compute(key, || {
            *count += 1;
            Made {
                serial: *count,
                sound: sound_of(settings, prefs, mode, sample_rate),
                frequency: OnceCell::new(),
            }
        });
        (m.serial, &m.sound)
    }

    /// The sound kept, if any (whatever it was made for).
    pub fn kept(&self) -> Option<&Result<Sound, SoundError>> {
        self.sound.value().map(|m| &m.sound)
    }

    /// What the test hook reports for `prefs`: the sound kept and, once `settled` (no drag
    /// making a sound per frame), its frequency (computed once per sound), at the output's
    /// rate last asked for (48 kHz before any).
    pub fn report(&self, prefs: &ListenPrefs, settled: bool) -> AudioReport {
        let made = self.sound.value().filter(|_| prefs.on);
        let sound = made.map(|m| &m.sound);
        let ok = sound.and_then(|s| s.as_ref().ok());
        AudioReport {
            on: prefs.on,
            quantity: prefs.quantity.name(),
            speed: prefs.slowing,
            sample_rate: self.sample_rate.unwrap_or(48_000),
            seconds: ok.map_or(0.0, Sound::seconds),
            peak: ok.map_or(0.0, |s| s.peak),
            frequency: made.filter(|_| settled).and_then(|m| {
                *m.frequency
                    .get_or_init(|| m.sound.as_ref().ok()?.frequency())
            }),
            diverged: ok.is_some_and(|s| s.diverged),
            faded_at: ok.and_then(|s| s.faded_at),
            error: sound
                .and_then(|s| s.as_ref().err())
                .map(ToString::to_string),
            context: "none".to_owned(),
            plot: None,
            heard: false,
        }
    }
}

/// What the test hook reports of Listen (`report().audio`); the UI adds whether the
/// output has started (`context`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AudioReport {
    /// Listen is on.
    pub on: bool,
    /// `x` or `z`.
    pub quantity: &'static str,
    /// The slowing factor (1 is real time).
    pub speed: f64,
    /// The output's sample rate (Hz).
    pub sample_rate: u32,
    /// The length of the sound made (s), 0 when there is none.
    pub seconds: f64,
    /// Its largest |sample| (full scale 1), 0 when there is none.
    pub peak: f32,
    /// The frequency heard (Hz): the spectrum's peak over the sound's settled part; `None`
    /// for a silent sound or none.
    pub frequency: Option<f64>,
    /// The run under the sound diverged.
    pub diverged: bool,
    /// When its sound faded out for that (s of sound).
    pub faded_at: Option<f64>,
    /// Why there is no sound (the core's words), if there is none while Listen is on.
    pub error: Option<String>,
    /// The output (filled by the UI): `none` before it started, `running` or `suspended`
    /// (the page's audio context), `unavailable: …` with why.
    pub context: String,
    /// Whether the output plays the sound now (filled by the UI).
    pub heard: bool,
    /// The plot listened to last (filled by the UI), if one was.
    pub plot: Option<PlotHeard>,
}

/// A time plot listened to (Listen to a plot): what its sound maps, for the test hook.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlotHeard {
    /// Which plot: `x`, `v`, `a` or `xk`
    /// ([`TimePlot::key`](crate::sound::plot::TimePlot::key)), or `return_map` (the return
    /// map's sequence of amplitudes).
    pub plot: &'static str,
    /// The sound's length (s).
    pub seconds: f64,
    /// The pitch at the series' lowest and highest values (Hz).
    pub low: f64,
    /// See `low`.
    pub high: f64,
    /// The lowest and highest pitch the sound plays (Hz): `low` and `high` when the
    /// series' extremes are heard.
    pub pitch_range: (f64, f64),
    /// How many reversals tick.
    pub ticks: usize,
    /// Whether it still plays.
    pub playing: bool,
}

impl PlotHeard {
    /// What `sound`, of the plot named `plot` made with `options`, maps.
    pub fn of(plot: &'static str, sound: &PlotSound, options: &PlotSoundOptions) -> Self {
        let pitch_range = sound
            .pitch
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &f| {
                (a.min(f), b.max(f))
            });
        Self {
            plot,
            seconds: sound.seconds(),
            low: options.low,
            high: options.high,
            pitch_range,
            ticks: sound.ticks.len(),
            playing: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: a sound is made once per key and carries a new serial number when the
    /// settings or what is heard change; the volume is not part of it.
    #[test]
    fn a_sound_is_kept_until_what_it_is_made_for_changes() {
        let mut l = Listening::default();
        let s = Settings::default();
        let p = ListenPrefs::default();
        let (a, first) = l.sound(&s, &p, ViewMode::Live, 8_000);
        assert!(first.is_ok(), "{first:?}");
        let (b, _) = l.sound(&s, &ListenPrefs { volume: 0.1, ..p }, ViewMode::Live, 8_000);
        assert_eq!(a, b, "the volume is the device's gain");
        let (c, _) = l.sound(
            &s,
            &ListenPrefs { slowing: 2.0, ..p },
            ViewMode::Live,
            8_000,
        );
        assert_ne!(b, c);
        let moved = Settings {
            x0: s.x0 * 1.5,
            ..s
        };
        let (d, _) = l.sound(
            &moved,
            &ListenPrefs { slowing: 2.0, ..p },
            ViewMode::Live,
            8_000,
        );
        assert_ne!(c, d);
    }

    /// Contract: the heard duration is the run's, slowed, within the live and instant
    /// bounds.
    #[test]
    fn the_heard_duration_is_the_runs_within_bounds() {
        let s = Settings {
            duration: 0.03,
            ..Settings::default()
        };
        assert_eq!(heard_duration(&s, ViewMode::Live, 1.0), MIN_SECONDS);
        assert!((heard_duration(&s, ViewMode::Live, 100.0) - 0.02).abs() < 1e-15);
        assert!((heard_duration(&s, ViewMode::Instant, 100.0) - 0.03).abs() < 1e-15);
        let long = Settings {
            duration: 5.0,
            ..Settings::default()
        };
        assert_eq!(heard_duration(&long, ViewMode::Live, 1.0), LIVE_SECONDS);
        assert_eq!(heard_duration(&long, ViewMode::Instant, 1.0), 5.0);
    }

    /// Contract: a damaged store's slowing and volume come back in range; Listen is never
    /// stored on.
    #[test]
    fn damaged_preferences_are_made_usable_and_listen_starts_off() {
        let p = ListenPrefs {
            on: true,
            slowing: f64::NAN,
            volume: 7.0,
            ..ListenPrefs::default()
        }
        .sanitized();
        assert_eq!((p.slowing, p.volume), (1.0, 1.0));
        let json = serde_json::to_string(&p).expect("serializes");
        assert!(!json.contains("\"on\""), "{json}");
        let back: ListenPrefs = serde_json::from_str(&json).expect("reads");
        assert!(!back.on);
    }
}
