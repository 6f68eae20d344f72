//! The mystery servo in the lab (a student records runs of a hidden servo, fits them and
//! submits the estimates, which are judged) and the teacher's maker of its links. The
//! hidden servo itself, its code and its judging are [`crate::session::mystery`].

use super::lab::LabError;
use super::{FitSet, FitView, Loaded};
use crate::session::mystery::{HiddenPlant, Judged, Mystery};
use crate::session::settings::Settings;
use hydroservo_sim::{Command, Order, PhysicalParams};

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

/// What a teacher's mystery servo will have: the sensor, the budget and the key (the
/// maker's form; the servo is the one the controls set when the links are made).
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
}

impl Default for Maker {
    fn default() -> Self {
        Self {
            noise: 0.2e-6,
            resolution: 0.05e-6,
            budget: 5,
            key: String::new(),
        }
    }
}

/// The links of a mystery servo, as fragments: the students' and the teacher's (with the
/// key, which shows the values).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MysteryLinks {
    /// The students' link.
    pub student: String,
    /// The teacher's link.
    pub teacher: String,
}

impl Maker {
    /// The links of a mystery of the servo `settings` sets (h and v, or K, T, ζ by hand),
    /// with this sensor and budget; `nonce` varies the code.
    fn links(&self, settings: &Settings, nonce: u64) -> Result<MysteryLinks, LabError> {
        if self.key.trim().is_empty() {
            return Err(LabError::NoKey);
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
            && settings.physical != PhysicalParams::default()
        {
            return Err(LabError::PhysicalData);
        }
        let m = Mystery::new(
            plant,
            settings.h,
            self.noise,
            self.resolution,
            self.budget,
            self.key.trim(),
        )?;
        let student = format!("tab=analysis&view=fit&mystery={}", m.encode(nonce));
        let key: String = form_urlencoded::byte_serialize(self.key.trim().as_bytes()).collect();
        let teacher = format!("{student}&teacher={key}");
        Ok(MysteryLinks { student, teacher })
    }
}

impl FitView {
    /// The teacher's maker: the sensor, budget and key the next mystery will have.
    pub fn maker(&self) -> &Maker {
        &self.maker
    }

    /// Sets the maker's sensor, budget and key; the links made before stay until the
    /// next are made.
    pub fn set_maker(&mut self, maker: Maker) {
        self.maker = maker;
    }

    /// Makes the links of a mystery of the servo `settings` sets (h and v, or K, T, ζ by
    /// hand), with the maker's sensor and budget; `nonce` varies the code.
    pub fn make_mystery(&mut self, settings: &Settings, nonce: u64) {
        self.made = Some(self.maker.links(settings, nonce));
    }

    /// The links made last, or why none could be.
    pub fn made(&self) -> Option<&Result<MysteryLinks, LabError>> {
        self.made.as_ref()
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
    /// duration, as its sensor gives it, into the lab; refused past the budget, after a
    /// submission, in a full lab, or for a run the servo cannot make. Returns the
    /// record's name.
    pub fn record_mystery(&mut self, settings: &Settings) -> Result<String, LabError> {
        let Some(m) = &self.mystery else {
            return Err(LabError::NoMystery);
        };
        if m.left() == 0 {
            return Err(LabError::BudgetSpent {
                budget: m.mystery.budget,
            });
        }
        if m.verdict.is_some() {
            return Err(LabError::Submitted);
        }
        let n = m.recorded + 1;
        let seed = u64::from(n)
            ^ m.code
                .bytes()
                .fold(0u64, |h, b| h.rotate_left(5) ^ u64::from(b));
        let data = m
            .mystery
            .record(settings.x0, settings.command, settings.duration, seed)
            .map_err(LabError::Unrecordable)?;
        let command = if settings.command == Command::None {
            String::new()
        } else {
            format!(", {}", settings.command.spec())
        };
        let name = format!("run {n} (x0 = {:.1} µm{command})", settings.x0 * 1e6);
        self.add(Loaded {
            name: name.clone(),
            data,
        })?;
        if let Some(m) = &mut self.mystery {
            m.recorded = n;
        }
        // The record carries its command for the fit.
        self.commands.retain(|(k, _)| *k != name);
        self.commands.push((name.clone(), settings.command));
        Ok(name)
    }

    /// Submits the lab's joint fit for judging against the hidden values (which are then
    /// shown); refused without a joint fit or a mystery.
    pub fn submit(&mut self) -> Result<(), LabError> {
        let Some(Ok(f)) = &self.joint else {
            return Err(LabError::NoJointFit);
        };
        let verdict = match &self.mystery {
            Some(m) => m.mystery.judge(f),
            None => return Err(LabError::NoMystery),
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
}
