//! The Fit to data view's state, a part of the session like the bench and the view: the
//! record loaded, the fit in progress (advanced a frame's budget at a time, cancellable),
//! its result and the settings it gives; the identification lab around it (`lab.rs`:
//! further records, options, the joint fit, the design) and the mystery servo in the lab
//! with the teacher's maker (`classroom.rs`). Its fields are private: the UI asks through
//! its verbs and draws what they give. The computation is the core's [`crate::fit`].

mod classroom;
mod lab;
mod trial;

pub use classroom::{Maker, MysteryLab, MysteryLinks};
pub use lab::{DESIGN_CANDIDATES, Extra, LabError, LabOptions, MAX_RECORDS};
pub use trial::trial_command;

use super::file::{ReadError, RecordError};
use super::progressive::Budget;
use super::settings::{Settings, limits};
use crate::fit::{
    Design, Fit, FitError, FitModel, FitOptions, Fitter, JointFit, JointJob, JointOptions,
    Measured, Progress, RunKind,
};
use hydroservo_sim::{Order, SimError};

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
    set: FitSet,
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
    /// Further records (the lab): files opened while `adding` is on.
    extras: Vec<Extra>,
    /// What the lab is asked for.
    lab: LabOptions,
    /// Why the last action of the lab was refused (the lab is full, a mystery's button).
    notice: Option<LabError>,
    /// The options of the last fit.
    options: Option<FitOptions>,
    /// The joint fit is to follow the first record's own fit.
    joint_pending: bool,
    /// The joint fit under way, a part a frame.
    joint_job: Option<Box<JointJob>>,
    joint: Option<Result<JointFit, FitError>>,
    design: Option<Result<Design, FitError>>,
    mystery: Option<MysteryLab>,
    /// The commands records were made under, by name (a mystery's recorded runs).
    commands: Vec<(String, hydroservo_sim::Command)>,
    /// A teacher's mystery servo in the making, and the links made last.
    maker: Maker,
    made: Option<Result<MysteryLinks, LabError>>,
    /// The kind of run the design curve compares.
    design_kind: RunKind,
    /// Records "Try it" made for the lab (0 once a file replaced them).
    trial: usize,
}

impl FitView {
    /// The parameter set to fit.
    pub fn set(&self) -> FitSet {
        self.set
    }

    /// Chooses the parameter set of the next fit (the result shown stays until then).
    pub fn choose_set(&mut self, set: FitSet) {
        self.set = set;
    }

    /// Reads a file's bytes as a record: the first, or (the lab adding) a further one. A
    /// file that cannot be read is refused with the line and the reason, and what was
    /// loaded before stays; a record the full lab cannot take is said in the notice.
    /// The samples read.
    pub fn load(&mut self, name: &str, bytes: &[u8]) -> Result<usize, RecordError> {
        match Measured::from_bytes(bytes) {
            Ok(data) => {
                let n = data.len();
                if !(self.lab.adding && self.loaded.is_some()) {
                    // A file of one's own replaces the records tried.
                    self.trial = 0;
                }
                // The file was read: an earlier refusal goes; a full lab says so in the
                // notice, and the fit shown stays.
                self.refused = None;
                let _taken = self.add(Loaded {
                    name: name.to_owned(),
                    data,
                });
                Ok(n)
            }
            Err(e) => {
                let e = RecordError::Data(e);
                self.refused = Some((name.to_owned(), e.clone()));
                Err(e)
            }
        }
    }

    /// The fit and the lab's results go: they were of the records before.
    fn forget_fit(&mut self) {
        self.job = None;
        self.result = None;
        self.forget_lab_results();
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
        // A mystery servo's v acts through the default physical data.
        let physical = if self.mystery.is_some() {
            hydroservo_sim::PhysicalParams::default()
        } else {
            settings.physical
        };
        let model = match self.set {
            FitSet::ByAir => FitModel::ThirdByAir(physical),
            FitSet::ThirdByHand => FitModel::ThirdByHand,
            FitSet::SecondByHand => FitModel::SecondByHand,
        };
        let options = FitOptions {
            model,
            initial_backlash: settings.initial_backlash(),
            command: self.command_of(&loaded.name),
            ..FitOptions::default()
        };
        self.base = Some(*settings);
        self.options = Some(options);
        let start = web_time::Instant::now();
        let job = Fitter::new(&loaded.data, &options);
        self.preparing = start.elapsed().as_secs_f64();
        self.forget_lab_results();
        self.joint_pending = self.wants_joint();
        self.progress = 0.0;
        self.longest_step = 0.0;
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
        self.joint_pending = false;
        if self.joint_job.take().is_some() {
            self.joint = Some(Err(FitError::Cancelled));
        }
    }

    /// A fit is in progress (the lab's joint fit included).
    pub fn running(&self) -> bool {
        self.job.is_some() || self.joint_pending || self.joint_job.is_some()
    }

    /// The lab's joint fit is under way (the first record's own fit has ended).
    pub fn joint_running(&self) -> bool {
        self.job.is_none() && (self.joint_pending || self.joint_job.is_some())
    }

    /// The fraction of the fit done (0–1).
    pub fn progress(&self) -> f64 {
        self.progress
    }

    /// Advances the fit by about the budget's time; whether there is more to do.
    pub fn advance(&mut self, budget: Budget) -> bool {
        let start = web_time::Instant::now();
        if self.job.is_none() && self.joint_pending {
            // The lab's joint fit, from the first record's own fit.
            self.joint_pending = false;
            if let (Some(Ok(single)), Some(options)) = (&self.result, self.options) {
                let joint = JointOptions {
                    fit: options,
                    extras: self.lab.extras,
                    profile: self.lab.profile,
                };
                let mut singles = vec![None; 1 + self.extras.len()];
                singles[0] = Some(single.clone());
                self.joint_job = Some(Box::new(JointJob::new(self.records(), joint, singles)));
                self.progress = 0.0;
            }
        }
        if self.job.is_none() {
            // Parts until the budget is spent: the search's polishes and covariances, then
            // each profile.
            let Some(job) = &mut self.joint_job else {
                return false;
            };
            loop {
                let step = web_time::Instant::now();
                let more = job.step();
                self.progress = job.fraction();
                self.longest_step = self.longest_step.max(step.elapsed().as_secs_f64());
                if !more {
                    if let Some(job) = self.joint_job.take() {
                        self.joint = Some(job.finish());
                    }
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
                return self.joint_pending;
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
        self.base?;
        Some(self.settings_of(&fit.scenario, fit.air_ratio, fit.scenario.x0))
    }

    /// The settings of a fitted plant and h released from x0, as `fitted_settings` says.
    fn settings_of(
        &self,
        scenario: &hydroservo_sim::Scenario,
        air_ratio: Option<f64>,
        x0: f64,
    ) -> Result<Settings, SimError> {
        let base = self.base.unwrap_or_default();
        let plant = scenario.plant;
        let duration = self
            .loaded
            .as_ref()
            .map_or(base.duration, |l| l.data.duration())
            .clamp(limits::DURATION.0, limits::DURATION.1);
        let mut s = Settings {
            order: plant.order,
            h: scenario.backlash,
            x0,
            duration,
            ..base
        };
        if let Some(v) = air_ratio {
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
        s.validated()
    }
}
