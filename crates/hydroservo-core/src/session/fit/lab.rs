//! The identification lab of the Fit to data view: the further records and their roles,
//! the commands they were made under, the lab's options (adding, window, offsets and
//! delays, profiles), the joint fit's and the design's results, and why a lab's action was
//! refused ([`LabError`]). The computation is the core's [`crate::fit`] (`JointJob`,
//! `design`).

use super::{FitView, Loaded};
use crate::fit::{
    Candidate, Design, FitError, FitWindow, JointFit, Record, RecordExtras, Role, RunKind, design,
};
use crate::session::mystery::MysteryError;
use crate::session::settings::Settings;
use hydroservo_sim::command::CommandError;
use hydroservo_sim::{Command, SimError};

/// At most this many records in the lab (the first and the further ones).
pub const MAX_RECORDS: usize = 8;

/// Candidate releases on the design curve.
pub const DESIGN_CANDIDATES: usize = 20;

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

/// A further record of the identification lab, fitted with the first or predicted.
#[derive(Debug, Clone, PartialEq)]
pub struct Extra {
    /// The record.
    pub loaded: Loaded,
    /// Fitted with the first, or validation.
    pub role: Role,
}

/// Why the lab (or the mystery servo in it, or the teacher's maker) refused an action.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LabError {
    /// The lab holds [`MAX_RECORDS`] records already.
    #[error("{name} was not added: the lab holds {MAX_RECORDS} records; remove one first")]
    Full {
        /// The record's name.
        name: String,
    },
    /// A record to try while a mystery servo is open (its recorded runs are the lab's
    /// records then).
    #[error("a mystery servo is open: record its runs instead")]
    MysteryOpen,
    /// A mystery's action without a mystery servo open.
    #[error("no mystery servo is open")]
    NoMystery,
    /// The mystery's budget of runs is spent.
    #[error("the budget of {budget} runs is spent")]
    BudgetSpent {
        /// The runs the mystery allows.
        budget: u32,
    },
    /// The estimates were submitted: nothing more is recorded or judged.
    #[error("the estimates were submitted: the lab is closed")]
    Submitted,
    /// The run the controls set cannot be recorded from the hidden servo.
    #[error("this run cannot be recorded: {0}")]
    Unrecordable(SimError),
    /// Submitting without a joint fit of the records.
    #[error("fit the records first: the lab judges the fit of all of them")]
    NoJointFit,
    /// A record's command could not be read.
    #[error("{0}")]
    Command(#[from] CommandError),
    /// The teacher's maker without a key.
    #[error("choose a teacher's key first: it shows you the values")]
    NoKey,
    /// A mystery by v with physical data other than the defaults (the students' page
    /// simulates it with the defaults).
    #[error(
        "a mystery by v uses the default physical data: reset them first, or set K, T, ζ by hand"
    )]
    PhysicalData,
    /// The mystery's values were refused.
    #[error("{0}")]
    Mystery(#[from] MysteryError),
}

impl FitView {
    /// What the lab is asked for.
    pub fn lab(&self) -> LabOptions {
        self.lab
    }

    /// Asks the lab for `options`. A change of what the joint fit computes (the window,
    /// the offsets and delays, the profiles) forgets its results, which were of the
    /// options before; `adding` only says where the next file goes.
    pub fn set_lab(&mut self, options: LabOptions) {
        let computed = |o: LabOptions| LabOptions { adding: false, ..o };
        if computed(options) != computed(self.lab) {
            self.forget_lab_results();
        }
        self.lab = options;
    }

    /// Sets the window compared (s from each record's first sample; `None` for its start
    /// or end), as [`set_lab`](Self::set_lab) does.
    pub fn set_window(&mut self, window: FitWindow) {
        self.set_lab(LabOptions { window, ..self.lab });
    }

    /// The further records, in the order they came.
    pub fn extras(&self) -> &[Extra] {
        &self.extras
    }

    /// Sets further record i's role; the lab's results go when it changes.
    pub fn set_role(&mut self, i: usize, role: Role) {
        if let Some(e) = self.extras.get_mut(i)
            && e.role != role
        {
            e.role = role;
            self.forget_lab_results();
        }
    }

    /// Removes further record i; the lab's results go (they were of the records before).
    pub fn remove(&mut self, i: usize) {
        if i < self.extras.len() {
            self.extras.remove(i);
            self.forget_lab_results();
        }
    }

    /// Takes a record in: the first, or (adding) a further one, up to [`MAX_RECORDS`]
    /// (beyond, it is refused and the notice says so).
    pub(super) fn add(&mut self, loaded: Loaded) -> Result<(), LabError> {
        self.notice = None;
        if self.lab.adding && self.loaded.is_some() {
            if 1 + self.extras.len() >= MAX_RECORDS {
                let e = LabError::Full { name: loaded.name };
                self.notice = Some(e.clone());
                return Err(e);
            }
            self.extras.push(Extra {
                loaded,
                role: Role::Fitted,
            });
        } else {
            self.loaded = Some(loaded);
            self.extras.clear();
        }
        self.forget_fit();
        Ok(())
    }

    /// The joint fit and the design go, and a joint fit under way stops: they were of the
    /// records, commands or options before.
    pub(super) fn forget_lab_results(&mut self) {
        self.joint = None;
        self.joint_job = None;
        self.design = None;
    }

    /// Says why an action of the lab was refused, in the view's notice.
    pub fn say(&mut self, why: LabError) {
        self.notice = Some(why);
    }

    /// Why the last action of the lab was refused (a file the full lab did not take, a
    /// mystery's button), until the next file comes.
    pub fn notice(&self) -> Option<&LabError> {
        self.notice.as_ref()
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
    /// it: none, step:A, ramp:R, sine:A:F); a spec that cannot be read is refused and the
    /// command stays. The lab's results go (they were of the command before).
    pub fn set_command(&mut self, name: &str, spec: &str) -> Result<(), LabError> {
        let command = Command::parse(spec)?;
        if self.command_of(name) != command {
            self.commands.retain(|(k, _)| k != name);
            self.commands.push((name.to_owned(), command));
            self.forget_lab_results();
        }
        Ok(())
    }

    /// The command the record of this name was made under (none for a file, unless one
    /// was said).
    pub fn command_of(&self, name: &str) -> Command {
        (self.commands.iter())
            .find(|(n, _)| n == name)
            .map_or(Command::None, |(_, c)| *c)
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

    /// The kind of run the design curve compares.
    pub fn design_kind(&self) -> RunKind {
        self.design_kind
    }

    /// Chooses the kind of run the design curve compares; the curve of another kind
    /// goes.
    pub fn set_design_kind(&mut self, kind: RunKind) {
        if kind != self.design_kind {
            self.design_kind = kind;
            self.design = None;
        }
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
                let omega = crate::fit::start::closed_loop_pair(p.gain, p.time_constant, p.zeta)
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
                command: Command::None,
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
}
