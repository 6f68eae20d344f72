//! The Fit to data view's state: the record loaded, the fit in progress (advanced a
//! frame's budget at a time, cancellable), its result, and the settings it gives. The
//! computation is the core's [`crate::sim::fit`]; the UI draws what is here.

use super::file::{ReadError, RecordError};
use super::mystery::{HiddenPlant, Judged, Mystery};
use super::progressive::Budget;
use super::settings::{Settings, limits};
use crate::sim::fit::{
    Candidate, Design, Fit, FitError, FitModel, FitOptions, FitWindow, Fitter, JointFit, JointJob,
    JointOptions, Measured, Progress, Record, RecordExtras, Role, RunKind, design,
};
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

/// A further record of the identification lab, fitted with the first or predicted.
#[derive(Debug, Clone, PartialEq)]
pub struct Extra {
    /// The record.
    pub loaded: Loaded,
    /// Fitted with the first, or validation.
    pub role: Role,
}

/// A mystery servo being identified in the lab.
#[derive(Debug, Clone, PartialEq)]
pub struct MysteryLab {
    /// The hidden servo.
    pub mystery: Mystery,
    /// Its code, as the link carries it.
    pub code: String,
    /// The page was opened with the teacher's key.
    pub teacher: bool,
    /// Runs recorded so far.
    pub recorded: u32,
    /// The estimates submitted, judged; the truth is shown with them.
    pub verdict: Option<Vec<Judged>>,
    /// The teacher chose to show the hidden values.
    pub revealed: bool,
}

impl MysteryLab {
    /// Runs the budget still allows.
    pub fn left(&self) -> u32 {
        self.mystery.budget.saturating_sub(self.recorded)
    }

    /// Whether the hidden values may be shown: after a submission, or to the teacher who
    /// asked.
    pub fn shown(&self) -> bool {
        self.verdict.is_some() || self.teacher && self.revealed
    }
}

/// What the identification lab is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LabOptions {
    /// Files opened add to the records instead of replacing them.
    pub adding: bool,
    /// The part of each record compared (s from its first sample).
    pub window: FitWindow,
    /// Fit a sensor offset and a time delay per record.
    pub extras: RecordExtras,
    /// Profile-likelihood intervals of the shared parameters.
    pub profile: bool,
}

/// At most this many records in the lab (the first and the further ones).
pub const MAX_RECORDS: usize = 8;

/// Candidate releases on the design curve.
pub const DESIGN_CANDIDATES: usize = 20;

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
    /// Further records (the lab): files opened while `adding` is on.
    pub extras: Vec<Extra>,
    /// What the lab is asked for.
    pub lab: LabOptions,
    /// What was said of the last file added (the lab is full).
    notice: Option<String>,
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
    commands: Vec<(String, crate::sim::Command)>,
    /// A teacher's mystery servo in the making.
    pub maker: Maker,
    /// The kind of run the design curve compares.
    pub design_kind: RunKind,
}

/// A teacher's mystery servo in the making: the sensor and budget it will have, the key,
/// and the links made.
#[derive(Debug, Clone, PartialEq)]
pub struct Maker {
    /// The sensor's noise (m).
    pub noise: f64,
    /// The sensor's resolution (m).
    pub resolution: f64,
    /// Runs a student may record.
    pub budget: u32,
    /// The teacher's key.
    pub key: String,
    /// The links made (student's, teacher's), as fragments, or why none could be.
    pub made: Option<Result<(String, String), String>>,
}

impl Default for Maker {
    fn default() -> Self {
        Self {
            noise: 0.2e-6,
            resolution: 0.05e-6,
            budget: 5,
            key: String::new(),
            made: None,
        }
    }
}

impl Maker {
    /// Makes the links of a mystery of the servo `settings` sets (h and v, or K, T, ζ by
    /// hand), with this sensor and budget; `nonce` varies the code.
    pub fn make(&mut self, settings: &Settings, nonce: u64) {
        self.made = Some(self.links(settings, nonce));
    }

    fn links(&self, settings: &Settings, nonce: u64) -> Result<(String, String), String> {
        if self.key.trim().is_empty() {
            return Err("choose a teacher's key first: it shows you the values".into());
        }
        let plant = match (settings.order, settings.manual_plant) {
            (Order::Second, _) => HiddenPlant::Second {
                k: settings.gain,
                t: settings.time_constant,
            },
            (Order::Third, true) => HiddenPlant::Third {
                k: settings.gain,
                t: settings.time_constant,
                zeta: settings.zeta,
            },
            (Order::Third, false) => HiddenPlant::Air { v: settings.v },
        };
        if matches!(plant, HiddenPlant::Air { .. })
            && settings.physical != crate::sim::PhysicalParams::default()
        {
            return Err("a mystery by v uses the default physical data: reset them first, or set K, T, ζ by hand".into());
        }
        let m = Mystery::new(
            plant,
            settings.h,
            self.noise,
            self.resolution,
            self.budget,
            self.key.trim(),
        )
        .map_err(|e| e.to_string())?;
        let student = format!("tab=analysis&view=fit&mystery={}", m.encode(nonce));
        let key: String = form_urlencoded::byte_serialize(self.key.trim().as_bytes()).collect();
        let teacher = format!("{student}&teacher={key}");
        Ok((student, teacher))
    }
}

impl FitView {
    /// Reads a file's bytes as a record. A file that cannot be read is refused with the
    /// line and the reason, and what was loaded before stays.
    pub fn load(&mut self, name: &str, bytes: &[u8]) -> Result<usize, RecordError> {
        match Measured::from_bytes(bytes) {
            Ok(data) => {
                let n = data.len();
                self.add(Loaded {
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

    /// Takes a record in: the first, or (adding) a further one, up to [`MAX_RECORDS`]
    /// (beyond, the notice says so). Whether it was taken.
    fn add(&mut self, loaded: Loaded) -> bool {
        self.notice = None;
        if self.lab.adding && self.loaded.is_some() {
            if 1 + self.extras.len() >= MAX_RECORDS {
                self.notice = Some(format!(
                    "{} was not added: the lab holds {MAX_RECORDS} records; remove one first",
                    loaded.name
                ));
                return false;
            }
            self.extras.push(Extra {
                loaded,
                role: Role::Fitted,
            });
        } else {
            self.loaded = Some(loaded);
            self.extras.clear();
        }
        self.job = None;
        self.result = None;
        self.forget_lab_results();
        true
    }

    /// The joint fit and the design go, and a joint fit under way stops: they were of the
    /// records, commands or options before.
    fn forget_lab_results(&mut self) {
        self.joint = None;
        self.joint_job = None;
        self.design = None;
    }

    /// Opens a mystery servo (its link's code; `teacher`: opened with the teacher's key):
    /// the records so far go, files and recorded runs add to the lab, the profile
    /// intervals are on, and the parameter set is the mystery's.
    pub fn open_mystery(&mut self, mystery: Mystery, code: &str, teacher: bool) {
        *self = Self::default();
        self.lab.adding = true;
        // Judged within the profile intervals, which follow a rough or one-sided cost.
        self.lab.profile = true;
        self.set = match mystery.plant {
            HiddenPlant::Air { .. } => FitSet::ByAir,
            HiddenPlant::Third { .. } => FitSet::ThirdByHand,
            HiddenPlant::Second { .. } => FitSet::SecondByHand,
        };
        self.mystery = Some(MysteryLab {
            mystery,
            code: code.to_owned(),
            teacher,
            recorded: 0,
            verdict: None,
            revealed: false,
        });
    }

    /// The mystery servo being identified, if any.
    pub fn mystery(&self) -> Option<&MysteryLab> {
        self.mystery.as_ref()
    }

    /// Leaves the mystery servo (its records stay, as any records).
    pub fn close_mystery(&mut self) {
        self.mystery = None;
    }

    /// Records a run of the mystery servo from the controls' x0 and command over their
    /// duration, as its sensor gives it, into the lab; refused in words past the budget
    /// or for a run the servo cannot make. Returns the record's name.
    pub fn record_mystery(&mut self, settings: &Settings) -> Result<String, String> {
        let Some(m) = &self.mystery else {
            return Err("no mystery servo is open".into());
        };
        if m.left() == 0 {
            return Err(format!("the budget of {} runs is spent", m.mystery.budget));
        }
        if m.verdict.is_some() {
            return Err("the estimates were submitted: the lab is closed".into());
        }
        let n = m.recorded + 1;
        let seed = u64::from(n)
            ^ m.code
                .bytes()
                .fold(0u64, |h, b| h.rotate_left(5) ^ u64::from(b));
        let data = m
            .mystery
            .record(settings.x0, settings.command, settings.duration, seed)
            .map_err(|e| format!("this run cannot be recorded: {e}"))?;
        let command = if settings.command == crate::sim::Command::None {
            String::new()
        } else {
            format!(", {}", settings.command.spec())
        };
        let name = format!("run {n} (x0 = {:.1} µm{command})", settings.x0 * 1e6);
        if !self.add(Loaded {
            name: name.clone(),
            data,
        }) {
            return Err(self.notice.clone().unwrap_or_default());
        }
        if let Some(m) = &mut self.mystery {
            m.recorded = n;
        }
        // The record carries its command for the fit.
        self.commands.retain(|(k, _)| *k != name);
        self.commands.push((name.clone(), settings.command));
        Ok(name)
    }

    /// Submits the lab's joint fit for judging against the hidden values (which are then
    /// shown); refused in words without a joint fit.
    pub fn submit(&mut self) -> Result<(), String> {
        let Some(Ok(f)) = &self.joint else {
            return Err("fit the records first: the lab judges the fit of all of them".into());
        };
        let verdict = match &self.mystery {
            Some(m) => m.mystery.judge(f),
            None => return Err("no mystery servo is open".into()),
        };
        if let Some(m) = &mut self.mystery {
            m.verdict = Some(verdict);
        }
        Ok(())
    }

    /// Shows the hidden values to the teacher (nothing for a student).
    pub fn reveal(&mut self) {
        if let Some(m) = self.mystery.as_mut().filter(|m| m.teacher) {
            m.revealed = true;
        }
    }

    /// Says something in the view's notice (a refusal of the mystery's buttons).
    pub fn say(&mut self, words: String) {
        self.notice = Some(words);
    }

    /// What was said of the last file added, if it was not.
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// Removes further record i; the lab's results go (they were of the records before).
    pub fn remove(&mut self, i: usize) {
        if i < self.extras.len() {
            self.extras.remove(i);
            self.forget_lab_results();
        }
    }

    /// Whether the fit is the lab's: several records, a window, offsets or profiles.
    pub fn wants_joint(&self) -> bool {
        let l = &self.lab;
        !self.extras.is_empty()
            || l.window != FitWindow::default()
            || l.extras != RecordExtras::default()
            || l.profile
            || self.mystery.is_some()
    }

    /// Says the command the record of this name was made under (a spec as the links write
    /// it: none, step:A, ramp:R, sine:A:F); a spec that cannot be read is refused in words
    /// and the command stays. The lab's results go (they were of the command before).
    pub fn set_command(&mut self, name: &str, spec: &str) -> Result<(), String> {
        let command = crate::sim::Command::parse(spec).map_err(|e| e.to_string())?;
        if self.command_of(name) != command {
            self.commands.retain(|(k, _)| k != name);
            self.commands.push((name.to_owned(), command));
            self.forget_lab_results();
        }
        Ok(())
    }

    /// The command the record of this name was made under (none for a file, unless one
    /// was said).
    pub fn command_of(&self, name: &str) -> crate::sim::Command {
        (self.commands.iter())
            .find(|(n, _)| n == name)
            .map_or(crate::sim::Command::None, |(_, c)| *c)
    }

    /// The lab's records: the first (fitted) and the further ones, each with the window.
    pub fn records(&self) -> Vec<Record> {
        let first = self.loaded.iter().map(|l| (l, Role::Fitted));
        let more = self.extras.iter().map(|e| (&e.loaded, e.role));
        first
            .chain(more)
            .map(|(l, role)| Record {
                name: l.name.clone(),
                data: l.data.clone(),
                role,
                window: self.lab.window,
                command: self.command_of(&l.name),
                initial: None,
            })
            .collect()
    }

    /// The lab's joint fit, once made.
    pub fn joint(&self) -> Option<&Result<JointFit, FitError>> {
        self.joint.as_ref()
    }

    /// The design curve, once made.
    pub fn design(&self) -> Option<&Result<Design, FitError>> {
        self.design.as_ref()
    }

    /// Makes the design curve after the joint fit: the σ of the shared parameters after
    /// one more run of the kind `design_kind`, for [`DESIGN_CANDIDATES`] runs: releases
    /// from x0 (or steps of a size) from a fifth to 2.5 times the largest |x0| of the
    /// records (the first's sign); sines of half that amplitude at frequencies from 0.3 to
    /// 3 times the fitted closed loop's (geometric).
    pub fn make_design(&mut self) {
        let (Some(Ok(f)), Some(options)) = (&self.joint, self.options) else {
            return;
        };
        let largest = (f.records.iter())
            .map(|r| r.x0.value.abs())
            .fold(0.0, f64::max)
            .max(1e-9);
        let sign = f.records.first().map_or(1.0, |r| r.x0.value.signum());
        let n = DESIGN_CANDIDATES;
        let w = |i: usize| i as f64 / (n - 1) as f64;
        let kind = self.design_kind;
        let values: Vec<f64> = match kind {
            RunKind::Sine => {
                let p = f.scenario.plant;
                let omega =
                    crate::sim::fit::start::closed_loop_pair(p.gain, p.time_constant, p.zeta)
                        .map_or(1.0 / p.time_constant, |(_, w)| w);
                let f0 = omega / std::f64::consts::TAU;
                (0..n).map(|i| f0 * 0.3 * 10f64.powf(w(i))).collect()
            }
            _ => (0..n)
                .map(|i| sign * largest * (0.2 + 2.3 * w(i)))
                .collect(),
        };
        let candidates: Vec<(f64, Candidate)> = (values.iter().copied())
            .zip(kind.candidates(&values, 0.5 * largest))
            .collect();
        self.design = Some(design(
            f,
            options.model,
            options.initial_backlash,
            &candidates,
        ));
    }

    /// The settings of the lab's fitted plant released from x0 under a command (the first
    /// record's x0 and no command when `None`): for "run this next", the design's best
    /// run.
    pub fn joint_settings(&self, run: Option<Candidate>) -> Option<Result<Settings, SimError>> {
        let f = self.joint.as_ref()?.as_ref().ok()?;
        let run = match run {
            Some(c) => c,
            None => Candidate {
                x0: f.records.first()?.x0.value,
                command: crate::sim::Command::None,
            },
        };
        Some(
            self.settings_of(&f.scenario, f.air_ratio, run.x0)
                .and_then(|s| {
                    Settings {
                        command: run.command,
                        ..s
                    }
                    .validated()
                }),
        )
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
            crate::sim::PhysicalParams::default()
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
        scenario: &crate::sim::Scenario,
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
