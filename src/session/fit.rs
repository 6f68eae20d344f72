//! The Fit to data view's state: the record loaded, the fit in progress (advanced a
//! frame's budget at a time, cancellable), its result, and the settings it gives. The
//! computation is the core's [`crate::sim::fit`]; the UI draws what is here.

use super::file::{ReadError, RecordError};
use super::progressive::Budget;
use super::settings::{Settings, limits};
use crate::sim::fit::{Fit, FitError, FitModel, FitOptions, Fitter, Measured, Progress};
use crate::sim::{Order, SimError};

/// Which parameters the view fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FitSet {
    /// Third order: h, v, x0 (K, T2, ζ from v and the settings' physical data).
    #[default]
    ByAir,
    /// Third order: h, K, T, ζ, x0.
    ThirdByHand,
    /// Second order: h, K, T, x0.
    SecondByHand,
}

impl FitSet {
    /// The set's name in the view.
    pub fn label(self) -> &'static str {
        match self {
            Self::ByAir => "third order by v",
            Self::ThirdByHand => "third order: K, T, ζ",
            Self::SecondByHand => "second order: K, T",
        }
    }
}

/// A record read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The file's name.
    pub name: String,
    /// The record.
    pub data: Measured,
}

/// The Fit to data view.
#[derive(Default)]
pub struct FitView {
    /// The parameter set to fit.
    pub set: FitSet,
    loaded: Option<Loaded>,
    /// The last file refused, with why (the record before it is kept).
    refused: Option<(String, RecordError)>,
    job: Option<Fitter>,
    progress: f64,
    result: Option<Result<Fit, FitError>>,
    /// The settings the fit started from (physical data, initial backlash).
    base: Option<Settings>,
    /// The longest single step of the last fit, its finishing included (s).
    longest_step: f64,
    /// The time the last fit's preparation took (s).
    preparing: f64,
}

impl FitView {
    /// Reads a file's bytes as a record. A file that cannot be read is refused with the
    /// line and the reason, and what was loaded before stays.
    pub fn load(&mut self, name: &str, bytes: &[u8]) -> Result<usize, RecordError> {
        match Measured::from_bytes(bytes) {
            Ok(data) => {
                let n = data.len();
                self.loaded = Some(Loaded {
                    name: name.to_owned(),
                    data,
                });
                self.refused = None;
                self.job = None;
                self.result = None;
                Ok(n)
            }
            Err(e) => {
                let e = RecordError::Data(e);
                self.refused = Some((name.to_owned(), e.clone()));
                Err(e)
            }
        }
    }

    /// Says that the file `name` could not be read; what was loaded before stays.
    pub fn refuse(&mut self, name: &str, why: ReadError) {
        self.refused = Some((name.to_owned(), RecordError::Read(why)));
    }

    /// The record loaded.
    pub fn loaded(&self) -> Option<&Loaded> {
        self.loaded.as_ref()
    }

    /// The last file refused and why, in words ("run.csv was not loaded: …").
    pub fn refused(&self) -> Option<String> {
        self.refused
            .as_ref()
            .map(|(name, e)| format!("{name} was not loaded: {e}"))
    }

    /// Why the last file was refused.
    pub fn refusal(&self) -> Option<&RecordError> {
        self.refused.as_ref().map(|(_, e)| e)
    }

    /// Starts fitting the record with the set chosen, from `settings`' physical data and
    /// initial backlash. A record or options the fit refuses give the result at once.
    pub fn start(&mut self, settings: &Settings) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let model = match self.set {
            FitSet::ByAir => FitModel::ThirdByAir(settings.physical),
            FitSet::ThirdByHand => FitModel::ThirdByHand,
            FitSet::SecondByHand => FitModel::SecondByHand,
        };
        let options = FitOptions {
            model,
            initial_backlash: settings.initial_backlash(),
            ..FitOptions::default()
        };
        self.base = Some(*settings);
        self.progress = 0.0;
        self.longest_step = 0.0;
        let start = web_time::Instant::now();
        let job = Fitter::new(&loaded.data, &options);
        self.preparing = start.elapsed().as_secs_f64();
        match job {
            Ok(job) => {
                self.job = Some(job);
                self.result = None;
            }
            Err(e) => {
                self.job = None;
                self.result = Some(Err(e));
            }
        }
    }

    /// Stops the fit in progress.
    pub fn cancel(&mut self) {
        if self.job.take().is_some() {
            self.result = Some(Err(FitError::Cancelled));
        }
    }

    /// A fit is in progress.
    pub fn running(&self) -> bool {
        self.job.is_some()
    }

    /// The fraction of the fit done (0–1).
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// Advances the fit by about the budget's time; whether there is more to do.
    pub fn advance(&mut self, budget: Budget) -> bool {
        let start = web_time::Instant::now();
        loop {
            let Some(job) = &mut self.job else {
                return false;
            };
            let step = web_time::Instant::now();
            let p = job.step();
            if p == Progress::Done
                && let Some(job) = self.job.take()
            {
                self.result = Some(job.finish());
            }
            self.longest_step = self.longest_step.max(step.elapsed().as_secs_f64());
            self.progress = p.fraction();
            if p == Progress::Done {
                return false;
            }
            if budget
                .seconds
                .is_none_or(|s| start.elapsed().as_secs_f64() >= s)
            {
                return true;
            }
        }
    }

    /// The longest single step of the last fit (its finishing included) and the time
    /// its preparation took (s): what one frame of the fit may cost at most.
    pub fn step_times(&self) -> (f64, f64) {
        (self.longest_step, self.preparing)
    }

    /// The last fit's result.
    pub fn result(&self) -> Option<&Result<Fit, FitError>> {
        self.result.as_ref()
    }

    /// The settings of the fitted scenario: the fitted h and x0, the fitted v (or K, T, ζ
    /// by hand), the order, and a duration as long as the record; the rest as the fit
    /// started from. Refused when a fitted value is outside what the controls accept.
    pub fn fitted_settings(&self) -> Option<Result<Settings, SimError>> {
        let fit = self.result.as_ref()?.as_ref().ok()?;
        let base = self.base?;
        let plant = fit.scenario.plant;
        let duration = self
            .loaded
            .as_ref()
            .map_or(base.duration, |l| l.data.duration())
            .clamp(limits::DURATION.0, limits::DURATION.1);
        let mut s = Settings {
            order: plant.order,
            h: fit.scenario.backlash,
            x0: fit.scenario.x0,
            duration,
            ..base
        };
        if let Some(v) = fit.air_ratio {
            s.manual_plant = false;
            s.v = v;
        } else {
            s.manual_plant = true;
            s.gain = plant.gain;
            s.time_constant = plant.time_constant;
            if plant.order == Order::Third {
                s.zeta = plant.zeta;
            }
        }
        Some(s.validated())
    }
}
