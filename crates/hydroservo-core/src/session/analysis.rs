//! The analysis views' state: which view is shown, the Paper tab's choice of values, the
//! Fit to data view, and each view's running job, kept per parameter set and advanced a
//! frame's budget at a time. What a job computes is in [`studies`] (and how it is stepped
//! in [`super::progressive`]); the UI draws what is here and forwards a cancel.

use super::choice::AnalysisView;
use super::keyed::Keyed;
use super::progressive::{Budget, Progressive};
use super::settings::Settings;
use super::studies::{self, BodePart, BodePlan, DfPart, PaperPart, Sweep, spec};
use hydroservo_sim::paper::PaperValues;
use hydroservo_sim::sweep::{KtRow, VRow};
use hydroservo_sim::{InitialBacklash, PhysicalParams, Plant, SimError, sweep};

/// Time given to the analysis computations in one frame (s).
pub const FRAME_BUDGET: f64 = 0.008;

/// The v sweep behind the stability map and the v sweep plot: (v, row) per v.
pub type VJob = Sweep<VRow>;
/// The second-order K·T sweep: (K·T, row) per K·T.
pub type KtJob = Sweep<KtRow>;
/// The Paper tab, in its eight parts.
pub type PaperJob = Progressive<Result<PaperPart, SimError>>;
/// The describing-function view: the picture, then the exact amplitude.
pub type DfJob = Progressive<Result<DfPart, SimError>>;
/// The frequency-response view: each amplitude's curves, then the simulated points.
pub type BodeJob = Progressive<Result<BodePart, SimError>>;

/// What the frequency response depends on: the plant, h (bits) and the initial backlash
/// rule (the runs start from rest at x0 = 0).
type BodeKey = (Result<Plant, SimError>, u64, crate::session::StartBacklash);

/// Physical data, v (bits) and initial backlash of a critical row.
type AtVKey = (PhysicalParams, u64, InitialBacklash);

/// The analysis views: the view shown, the Paper tab's choice of values, and the jobs.
#[derive(Default)]
pub struct Analysis {
    /// The view shown.
    pub view: AnalysisView,
    /// Third-order values at v = 2 % for the Paper tab.
    pub values: PaperValues,
    /// The Fit to data view: the record and the fit.
    pub fit: super::fit::FitView,
    paper: Keyed<(PhysicalParams, PaperValues), PaperJob>,
    v_sweep: Keyed<(PhysicalParams, InitialBacklash), Result<VJob, SimError>>,
    kt_sweep: Keyed<(), KtJob>,
    at_v: Keyed<AtVKey, Result<VRow, SimError>>,
    df: Keyed<Result<Plant, SimError>, Result<DfJob, SimError>>,
    bode: Keyed<BodeKey, Result<(BodePlan, BodeJob), SimError>>,
}

impl Analysis {
    /// The Paper tab's job for these settings' physical data.
    pub fn paper_job(&mut self, s: &Settings) -> &mut PaperJob {
        let (phys, values) = (s.physical, self.values);
        self.paper
            .get_or_compute((phys, values), || studies::paper_tab(phys, values))
    }

    /// The v sweep (stability map and v sweep) for these settings' physical data and
    /// family of starts, over the range of [`spec::v_values`]; or why it has no range.
    pub fn v_job(&mut self, s: &Settings) -> Result<&mut VJob, &SimError> {
        let (phys, init) = (s.physical, s.initial_backlash());
        self.v_sweep
            .get_or_compute((phys, init), || {
                let vs = spec::v_values(&phys, None, None, spec::V_POINTS)?;
                Ok(studies::v_sweep(phys, vs, init))
            })
            .as_mut()
            .map_err(|e| &*e)
    }

    /// The critical values at exactly the settings' v (the map's bold line).
    pub fn row_at(&mut self, s: &Settings) -> &Result<VRow, SimError> {
        let (phys, v, init) = (s.physical, s.v, s.initial_backlash());
        self.at_v
            .get_or_compute((phys, v.to_bits(), init), || sweep::v_row(&phys, v, init))
    }

    /// The K·T sweep's job over [`spec::kt_values`].
    pub fn kt_job(&mut self) -> &mut KtJob {
        self.kt_sweep
            .get_or_compute((), || studies::kt_sweep(spec::kt_values()))
    }

    /// The describing-function view's job for the settings' linear element.
    pub fn df_job(&mut self, s: &Settings) -> Result<&mut DfJob, &SimError> {
        let plant = s.plant();
        self.df
            .get_or_compute(plant.clone(), || plant.map(studies::df_study))
            .as_mut()
            .map_err(|e| &*e)
    }

    /// The frequency-response view's plan and job for the settings' loop (from rest at
    /// x0 = 0 with the settings' initial backlash).
    pub fn bode_job(&mut self, s: &Settings) -> Result<(&BodePlan, &mut BodeJob), &SimError> {
        let key = (s.plant(), s.h.to_bits(), s.start);
        let settings = Settings {
            x0: 0.0,
            command: hydroservo_sim::Command::None,
            ..*s
        };
        self.bode
            .get_or_compute(key, || {
                let scenario = settings.validated().and_then(|s| s.scenario())?;
                let plan = BodePlan::for_plant(&scenario.plant, scenario.backlash)?;
                Ok((plan.clone(), studies::bode_study(scenario, plan)))
            })
            .as_mut()
            .map(|(plan, job)| (&*plan, job))
            .map_err(|e| &*e)
    }

    /// Advances the jobs of the view shown by one frame's `budget`; true while work is
    /// left (the caller asks for another frame).
    pub fn advance(&mut self, s: &Settings, budget: Budget) -> bool {
        fn step<T>(job: Result<&mut Progressive<T>, &SimError>, budget: Budget) -> bool {
            job.is_ok_and(|j| {
                j.step(budget);
                !j.finished()
            })
        }
        match self.view {
            AnalysisView::Paper => step(Ok(self.paper_job(s)), budget),
            AnalysisView::Map => step(self.v_job(s), budget),
            AnalysisView::Sweeps => {
                let v_left = step(self.v_job(s), budget);
                step(Ok(self.kt_job()), budget) || v_left
            }
            AnalysisView::Describing => step(self.df_job(s), budget),
            AnalysisView::Bode => {
                let df_left = step(self.df_job(s), budget);
                step(self.bode_job(s).map(|(_, job)| job), budget) || df_left
            }
            AnalysisView::Fit => self.fit.advance(budget),
        }
    }
}
