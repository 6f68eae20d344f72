//! `simulate --wav`: the run as a WAV file (`hydroservo_core::sound`, docs/sound.md).

use std::path::PathBuf;

use clap::Args;
use hydroservo_core::sound::{self, Signal, SoundOptions};
use hydroservo_sim::Scenario;

use super::CliError;

/// The flags of `simulate --wav`.
#[derive(Args)]
pub(super) struct WavArgs {
    /// Also write the run as sound to this WAV file (16-bit PCM, mono): heard from the
    /// exact run sampled at the sound's own rate (whatever --method and --sample say), as
    /// the app's Listen plays it.
    #[arg(long = "wav")]
    pub file: Option<PathBuf>,
    /// What the WAV is: x (the displacement) or z (the acceleration).
    #[arg(long, value_parser = Signal::parse, default_value = "x", requires = "file")]
    pub wav_quantity: Signal,
    /// How many times slower than real time the WAV plays the run, from 1 to 1000 (the
    /// pitch falls by as much).
    #[arg(long, default_value_t = 1.0, requires = "file")]
    pub wav_speed: f64,
    /// The WAV's sample rate (Hz), from 8000 to 192000.
    #[arg(long, default_value_t = 48_000, requires = "file")]
    pub wav_rate: u32,
}

/// The run of `scenario` for `t_end` (s) as sound, written to the WAV file `--wav` names
/// (if it names one); a note of what was written.
pub(super) fn write(
    a: &WavArgs,
    scenario: &Scenario,
    t_end: f64,
) -> Result<Option<String>, CliError> {
    let Some(path) = &a.file else {
        return Ok(None);
    };
    let options = SoundOptions {
        quantity: a.wav_quantity,
        speed: a.wav_speed,
        sample_rate: a.wav_rate,
        volume: 1.0,
    };
    let refused = |e: sound::SoundError| CliError::Input(format!("--wav: {e}"));
    let run = sound::run_for(scenario, t_end, &options).map_err(refused)?;
    let heard = sound::render(&run, &options).map_err(refused)?;
    let file = std::fs::File::create(path)
        .map_err(|e| CliError::Input(format!("--wav: cannot create {}: {e}", path.display())))?;
    heard
        .write_wav(std::io::BufWriter::new(file))
        .map_err(refused)?;
    let diverged = heard.faded_at.map_or(String::new(), |at| {
        format!("; the run diverged: its sound fades out at {at:.3} s")
    });
    Ok(Some(format!(
        "wrote {}: {:.3} s of {} at {} Hz, slowed {}×, peak {:.1} dBFS{diverged}",
        path.display(),
        heard.seconds(),
        options.quantity.name(),
        options.sample_rate,
        options.speed,
        20.0 * f64::from(heard.peak).max(1e-10).log10()
    )))
}
