//! The bench: the scenario set up and what is made of it: the settings, the run shown, its
//! readouts, the ghosts of a slider drag, the instant the views mark, the runs pinned for
//! comparison and the traces hidden in the phase views. It is the session's part that
//! owns the run; how the run goes (live or instant, "keep running", ghosts on) is the
//! view's preferences, which its verbs are given to read.

use std::collections::BTreeSet;

use super::choice::ViewMode;
use super::describe::Described;
use super::keyed::Keyed;
use super::motion::{self, Ghosts, ModePath};
use super::pinned::{FigureSet, Pinned, PinnedRuns};
use super::readouts::Readouts;
use super::run::{Run, sample_at};
use super::settings::{Settings, motion_time_scale};
use super::tracking::Tracking;
use hydroservo_sim::analysis::{self, ReturnMap};
use hydroservo_sim::{Event, Method, Mode, Plant, Sample, SimError};

/// What of the view's preferences drives the run: how it follows a change of settings
/// and the clock. The bench takes it from the front (`Prefs::driving`) at each verb that
/// moves the run, so the preferences stay the view's alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driving {
    /// Live (the run plays in time) or instant (computed at once).
    pub mode: ViewMode,
    /// Live: a change of settings carries the motion on instead of restarting it.
    pub keep_running: bool,
    /// A drag leaves the runs it replaced as ghosts.
    pub ghosts: bool,
    /// Live: simulated seconds per real second.
    pub speed: f64,
}

/// Calls of the run's bounded step ([`Run::advance_calls`]) that the instant view makes
/// in one frame: a very long run (10 s at a 10 ns RK4 step is 10⁹ steps) is computed over
/// many frames of about 8 ms each, so that the page keeps answering. Ordinary runs finish
/// in the first frame.
pub const INSTANT_CALLS_PER_FRAME: usize = 4;

/// Longest real time between two frames that the live loop takes as such (s): a frame
/// after the page was hidden does not jump the run forward by minutes.
pub const MAX_FRAME_DT: f64 = 0.1;

/// Legend name of the run being shown.
pub const THIS_RUN: &str = "this run";

/// The scenario on the bench and what is made of it.
pub struct Bench {
    settings: Settings,
    run: Run,
    readouts: Keyed<Settings, Result<Readouts, SimError>>,
    /// The readouts but the fate, per [`Readouts::plant_key`] of the settings.
    plant_readouts: Keyed<Settings, Result<Readouts, SimError>>,
    pinned: PinnedRuns,
    /// Names of the traces hidden in the phase views (toggled from the 3D legend).
    hidden: BTreeSet<String>,
    /// The instant the views mark (s of run time), if one is placed: scrubbed, clicked, or
    /// an event stepped to.
    cursor: Option<f64>,
    /// The instant hovered in a time plot this frame.
    hover: Option<f64>,
    /// The runs the current slider drag replaced.
    ghosts: Ghosts,
    /// The return map of the run's linear element (exact method).
    return_map: Keyed<Result<Plant, SimError>, Result<ReturnMap, SimError>>,
    /// The run's hysteresis path, thinned, per (run generation, samples).
    hysteresis: Keyed<(u64, usize), ModePath>,
    /// What the run did under its command, per (run generation, samples, finished).
    tracking: Keyed<(u64, usize, bool), Option<Tracking>>,
    /// The run in words, per (run generation, samples).
    described: Keyed<(u64, usize), Described>,
}

impl Bench {
    /// The bench with these settings, their run playing.
    pub fn new(settings: Settings) -> Self {
        let mut run = Run::new(settings);
        run.set_playing(true);
        Self {
            settings,
            run,
            readouts: Keyed::default(),
            plant_readouts: Keyed::default(),
            pinned: PinnedRuns::default(),
            hidden: BTreeSet::new(),
            cursor: None,
            hover: None,
            ghosts: Ghosts::default(),
            return_map: Keyed::default(),
            hysteresis: Keyed::default(),
            tracking: Keyed::default(),
            described: Keyed::default(),
        }
    }

    /// The settings being edited.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The run shown.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// Plays or pauses the run shown.
    pub fn set_playing(&mut self, playing: bool) {
        self.run.set_playing(playing);
    }

    /// The run shown, to drive it step by step (tests, benchmarks); the app plays,
    /// pauses and restarts it through the session's verbs.
    pub fn run_mut(&mut self) -> &mut Run {
        &mut self.run
    }

    /// Replaces the settings, as the controls do: the run follows them as `prefs` say (a
    /// restart, or with "keep running" the motion goes on under the new parameters), and
    /// during a drag the run replaced is kept as a ghost if they ask for ghosts.
    pub(super) fn set_settings(&mut self, settings: Settings, prefs: Driving) {
        if settings != self.settings {
            if prefs.ghosts {
                self.ghosts.replaced(&self.run);
            }
            self.settings = settings;
            self.follow_settings(prefs, false);
        }
    }

    /// Shows `settings` afresh, a new scenario (a link, a preset, a point of a map): the
    /// run restarted in the mode `prefs` say, its play state kept; the last drag's ghosts
    /// are forgotten (they were variations of another scenario, and drawn at the new
    /// one's scale they would only mislead), and no new ghost is left.
    pub(super) fn load(&mut self, settings: Settings, prefs: Driving) {
        self.ghosts.clear();
        self.settings = settings;
        self.follow_settings(prefs, true);
    }

    /// Makes the run follow the settings: a restart (or, with "keep running" and unless
    /// `force_restart`, the motion goes on under the new parameters); in the instant view
    /// the run is computed at once (its first frame's part).
    pub(super) fn follow_settings(&mut self, prefs: Driving, force_restart: bool) {
        let playing = self.run.playing();
        match prefs.mode {
            ViewMode::Instant => {
                // While a slider is dragged, each frame's new run is drawn from at most
                // COARSE_SAMPLES points; the whole run follows when the drag ends.
                if self.ghosts.dragging() {
                    self.run.restart_coarse(self.settings);
                } else {
                    self.run.restart(self.settings);
                }
                self.run.advance_calls(INSTANT_CALLS_PER_FRAME);
            }
            ViewMode::Live => {
                if prefs.keep_running && !force_restart && !self.run.finished() {
                    self.run.retarget(self.settings);
                } else {
                    self.run.restart(self.settings);
                }
                self.run.set_playing(playing);
            }
        }
    }

    /// Restarts the run from x0 with the settings as they are, playing, forgetting the
    /// ghosts (a question answered: the run shown from its start).
    pub(super) fn replay(&mut self) {
        self.ghosts = Ghosts::default();
        self.run.restart(self.settings);
        self.run.set_playing(true);
    }

    /// Forgets what belongs to the run shown: pinned runs, hidden traces, ghosts, cursor.
    pub(super) fn forget_marks(&mut self) {
        self.pinned.clear();
        self.hidden.clear();
        self.ghosts = Ghosts::default();
        self.cursor = None;
        self.hover = None;
    }

    /// One frame of the run, `dt` seconds of real time after the last: live, it advances
    /// by dt × the speed; instant, by [`INSTANT_CALLS_PER_FRAME`] calls.
    pub(super) fn advance_frame(&mut self, dt: f64, prefs: Driving) {
        match prefs.mode {
            ViewMode::Live => {
                self.run.tick(dt.clamp(0.0, MAX_FRAME_DT), prefs.speed);
            }
            ViewMode::Instant => {
                self.run.advance_calls(INSTANT_CALLS_PER_FRAME);
            }
        }
    }

    /// The instant the views mark (s), if any: the one hovered in a time plot, or else the
    /// one placed (scrubbed, clicked in the event log, stepped to).
    pub fn cursor(&self) -> Option<f64> {
        self.hover.or(self.cursor)
    }

    /// The instant placed (scrubbed, clicked, stepped to), without the one hovered.
    pub fn placed_cursor(&self) -> Option<f64> {
        self.cursor
    }

    /// Places the instant (s) every view marks, or none.
    pub fn set_cursor(&mut self, t: Option<f64>) {
        self.cursor = t.filter(|t| t.is_finite());
    }

    /// The instant (s) hovered in a time plot this frame, if any (the UI says each frame);
    /// it is marked over the one placed while the pointer stays.
    pub fn set_hover(&mut self, t: Option<f64>) {
        self.hover = t.filter(|t| t.is_finite());
    }

    /// The run's state at the cursor's instant (interpolated between samples), if any.
    pub fn cursor_sample(&self) -> Option<Sample> {
        let t = self.cursor()?;
        sample_at(self.run.samples(), t)
    }

    /// The ghosts of the runs the current slider drag replaced.
    pub fn ghosts(&self) -> &Ghosts {
        &self.ghosts
    }

    /// Whether a slider is being dragged (the UI says, each frame): a new drag starts a new
    /// family of ghosts, and in the instant view the runs of a drag are coarse
    /// ([`Run::restart_coarse`]) until it ends, when the last is computed in full.
    pub fn set_dragging(&mut self, dragging: bool) {
        self.ghosts.set_dragging(dragging);
        // The drag is over: the coarse run of its last frame is computed in full.
        if !dragging && self.run.coarse() {
            self.run.restart(self.settings);
            self.run.advance_calls(INSTANT_CALLS_PER_FRAME);
        }
    }

    /// Advances by one output interval and pauses.
    pub fn step(&mut self) {
        self.run.set_playing(false);
        self.run.step();
    }

    /// Pauses and advances the run to its next event (exactly, with the exact method),
    /// which the cursor then marks. Returns the event, if one came.
    pub fn step_to_next_event(&mut self) -> Option<Event> {
        self.run.set_playing(false);
        let e = self.run.step_to_next_event()?;
        self.cursor = Some(e.t);
        Some(e)
    }

    /// Pauses and goes back to the event before the current time: the run is computed
    /// again from x0 up to it (runs are deterministic), or, if it was continued under
    /// changed parameters ("keep running"), only the cursor goes back. Returns the event.
    pub fn step_to_previous_event(&mut self) -> Option<Event> {
        self.run.set_playing(false);
        let now = self
            .cursor
            .unwrap_or_else(|| self.run.time())
            .min(self.run.time());
        let target = *self
            .run
            .events()
            .iter()
            .rev()
            .find(|e| e.t < now * (1.0 - 1e-12))?;
        if self.run.continued() {
            self.cursor = Some(target.t);
            return Some(target);
        }
        self.run.restart(self.settings);
        self.run.set_playing(false);
        while let Some(e) = self.run.step_to_next_event() {
            if e.t >= target.t {
                self.cursor = Some(e.t);
                return Some(e);
            }
        }
        None
    }

    /// The readouts for the current settings, computed on first use after a change.
    pub fn readouts(&mut self) -> &Result<Readouts, SimError> {
        let settings = self.settings;
        let plant = &mut self.plant_readouts;
        self.readouts.get_or_compute(settings, || {
            let key = Readouts::plant_key(&settings);
            plant
                .get_or_compute(key, || Readouts::of_plant(&key))
                .clone()
                .or_else(|_| Readouts::of_plant(&settings))
                .and_then(|r| r.with_fate(&settings))
        })
    }

    /// What the run shown did under its command so far (settling, following error, the
    /// sine's steady state), or `None` without one; recomputed as the run grows.
    pub fn tracking(&mut self) -> Option<&Tracking> {
        let expected = match self.readouts() {
            Ok(r) => r.expected.clone()?,
            Err(_) => return None,
        };
        // The run follows the settings but for a drag's coarse frame or "keep running".
        if self.run.settings().command != self.settings.command {
            return None;
        }
        let run = &self.run;
        let key = (run.generation(), run.samples().len(), run.finished());
        self.tracking
            .get_or_compute(key, || Tracking::of(run, &expected))
            .as_ref()
    }

    /// The return map of the run's linear element (exact method), computed once for it.
    pub fn return_map(&mut self) -> &Result<ReturnMap, SimError> {
        let plant = self.run.settings().plant();
        self.return_map.get_or_compute(plant.clone(), || {
            plant.and_then(|p| analysis::return_map(&p, Method::Exact))
        })
    }

    /// The run shown in words: its plots' and its phase view's descriptions for a screen
    /// reader ([`describe`](super::describe::describe)), kept while the run does not change.
    pub fn described(&mut self) -> &Described {
        let run = &self.run;
        let key = (run.generation(), run.samples().len());
        self.described
            .get_or_compute(key, || super::describe::describe(run))
    }

    /// The backlash's hysteresis path of the run (x, x_k in m, by mode), thinned for
    /// drawing to a thousandth of its span ([`motion::thin_path`]), kept while the run
    /// does not change.
    pub fn hysteresis(&mut self) -> &[(Mode, Vec<[f64; 2]>)] {
        let run = &self.run;
        let key = (run.generation(), run.samples().len());
        self.hysteresis
            .get_or_compute(key, || {
                let path = motion::hysteresis_path(run.samples());
                let (lo, hi) = run
                    .samples()
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                        (lo.min(s.x.min(s.xk)), hi.max(s.x.max(s.xk)))
                    });
                let span = (hi - lo).max(2.0 * run.settings().h).max(1e-12);
                motion::thin_path(&path, [span / 1000.0; 2])
            })
            .as_slice()
    }

    /// The caption of the run in words (mode, amplitude and its growth, period, fate).
    pub fn caption(&mut self) -> Vec<String> {
        let readouts = self.readouts().as_ref().ok().cloned();
        motion::caption(&self.run, readouts.as_ref())
    }

    /// The rolling window of the time plots (s): `preference` (the view's), or 60 time
    /// scales of the loop's motion (at most the run's duration).
    pub fn window(&self, preference: Option<f64>) -> f64 {
        let s = self.run.settings();
        preference.unwrap_or_else(|| match s.plant() {
            Ok(p) => (60.0 * motion_time_scale(&p)).min(s.duration),
            Err(_) => s.duration,
        })
    }

    /// The runs pinned for comparison.
    pub fn pinned(&self) -> &[Pinned] {
        self.pinned.runs()
    }

    /// Pins the run of `settings` under `name` (see [`PinnedRuns::pin`]).
    pub fn pin(&mut self, name: impl Into<String>, settings: Settings) {
        self.pinned.pin(name, settings);
    }

    /// Pins the current settings' run as "pinned N".
    pub fn pin_current(&mut self) {
        let n = self.pinned.runs().len() + 1;
        self.pinned.pin(format!("pinned {n}"), self.settings);
    }

    /// Replaces the pinned runs by a figure's three; returns the settings of the middle
    /// one, for the caller to show.
    pub(super) fn pin_figure(&mut self, set: FigureSet) -> Option<Settings> {
        self.pinned.pin_figure(set)
    }

    /// Removes the pinned runs.
    pub fn clear_pinned(&mut self) {
        self.pinned.clear();
    }

    /// Hides or shows a trace in the phase views, by its legend name.
    pub fn toggle_trace(&mut self, name: &str) {
        if !self.hidden.remove(name) {
            self.hidden.insert(name.to_owned());
        }
    }

    /// Whether a trace is shown in the phase views.
    pub fn trace_visible(&self, name: &str) -> bool {
        !self.hidden.contains(name)
    }
}
