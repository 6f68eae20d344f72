//! A record to try the lab on: for someone who has no measured response, the Fit view
//! makes one from the servo the controls set, read by the mystery servo's sensor (its
//! noise and resolution), hides nothing, and takes it as a dropped file. The first press
//! makes the release the controls run and fits it; the next add a step and then a sine to
//! the lab (and so on, until it is full) and fit them all together.

use super::lab::LabError;
use super::{FitSet, FitView, Loaded, Maker};
use crate::session::mystery::sensed;
use crate::session::settings::Settings;
use hydroservo_sim::{Command, Order, SimError};

/// What the next record to try will be, after `made` records so far (0 for the first).
///
/// The first is the controls' own run: released from their x0 under their command. The
/// next are released from the same x0 under a step to half of it, then a sine of half its
/// amplitude at about half the loop's bandwidth, K/(4π) Hz (at least four periods in the
/// run); each pair after that at half the amplitude before. Without an x0 the scale is
/// 10·h (10 µm without play).
pub fn trial_command(settings: &Settings, made: usize) -> Result<Command, SimError> {
    if made == 0 {
        return Ok(settings.command);
    }
    let scale = if settings.x0 == 0.0 {
        10.0 * if settings.h > 0.0 { settings.h } else { 1e-6 }
    } else {
        settings.x0.abs()
    };
    let round = i32::try_from((made - 1) / 2).unwrap_or(i32::MAX);
    let amplitude = 0.5 * scale * 0.5f64.powi(round);
    let command = if made % 2 == 1 {
        Command::Step {
            amplitude: amplitude.copysign(settings.x0),
        }
    } else {
        let k = settings.plant()?.gain;
        let frequency = (k / (4.0 * std::f64::consts::PI)).max(4.0 / settings.duration);
        Command::Sine {
            amplitude,
            frequency,
        }
    };
    command.validated()
}

impl FitView {
    /// Makes a record of the servo `settings` sets, as the mystery servo's sensor reads it
    /// (the maker's default noise and resolution), and takes it in as a dropped file: the
    /// first (which replaces what was loaded) or a further one of the lab (a step, then a
    /// sine: [`trial_command`]). The parameter set becomes the controls' (by v, or K, T, ζ
    /// by hand, or the second order) and the fit starts: of the record alone, or of the
    /// lab's records together. Refused while a mystery servo is open (its runs are the
    /// records then), in a full lab, and for a run the controls cannot make. Returns the
    /// record's name.
    pub fn try_record(&mut self, settings: &Settings) -> Result<String, LabError> {
        if self.mystery.is_some() {
            return Err(LabError::MysteryOpen);
        }
        let made = if self.loaded.is_some() && self.trial > 0 {
            1 + self.extras.len()
        } else {
            0
        };
        let command = trial_command(settings, made).map_err(LabError::Unrecordable)?;
        let scenario = hydroservo_sim::Scenario {
            command,
            ..settings.scenario().map_err(LabError::Unrecordable)?
        };
        let sensor = Maker::default();
        // A seed of its own for each record: the same presses give the same records.
        let seed = 0x7419_u64 ^ (made as u64).wrapping_mul(0x9e37_79b9);
        let data = sensed(
            &scenario,
            settings.duration,
            sensor.noise,
            sensor.resolution,
            seed,
        )
        .map_err(LabError::Unrecordable)?;
        let name = trial_name(made, settings.x0, command);
        // The first replaces the record loaded; the next join it in the lab.
        let mut lab = self.lab;
        lab.adding = made > 0;
        self.set_lab(lab);
        self.add(Loaded {
            name: name.clone(),
            data,
        })?;
        self.commands.retain(|(k, _)| *k != name);
        self.commands.push((name.clone(), command));
        self.trial = made + 1;
        self.set = match (settings.order, settings.manual_plant) {
            (Order::Second, _) => FitSet::SecondByHand,
            (Order::Third, true) => FitSet::ThirdByHand,
            (Order::Third, false) => FitSet::ByAir,
        };
        self.start(settings);
        Ok(name)
    }

    /// How many records the last presses of "Try it" made (0 once a file came).
    pub fn trial_records(&self) -> usize {
        self.trial
    }
}

/// The name of the record `made` (0 for the first), released from x0 under `command`.
fn trial_name(made: usize, x0: f64, command: Command) -> String {
    let x0 = format!("x0 = {:.1} µm", x0 * 1e6);
    match command {
        Command::None => format!("simulated release ({x0})"),
        Command::Step { amplitude } if made > 0 => {
            format!("simulated step ({x0}, to {:.1} µm)", amplitude * 1e6)
        }
        Command::Sine {
            amplitude,
            frequency,
        } if made > 0 => format!(
            "simulated sine ({x0}, {:.1} µm at {frequency:.0} Hz)",
            amplitude * 1e6
        ),
        c => format!("simulated release ({x0}, {})", c.spec()),
    }
}
