//! One session of the app without its UI: what the user set, how they look at it, the
//! run shown, the readouts, the pinned runs and the analysis views, with the verbs the UI
//! calls. Every computation the app makes is started from here; the egui layer draws the
//! result and forwards input.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::analysis::{Analysis, FRAME_BUDGET};
use super::keyed::Keyed;
use super::link::{Link, Tab};
use super::live::Run;
use super::motion::{self, Ghosts, ModePath};
use super::pinned::{FigureSet, Pinned, PinnedRuns};
use super::prefs::{Prefs, ViewMode};
use super::readouts::Readouts;
use super::scene::{Lecture, Panels};
use super::settings::{Settings, motion_time_scale};
use super::studies::Budget;
use super::teach::{TeachKeys, Teaching};
use crate::sim::analysis::{self, ReturnMap};
use crate::sim::{Event, Method, Mode, Plant, Sample, SimError};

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

/// What is saved between visits: the settings, the view preferences and the lecturer's
/// scenes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Stored {
    /// The settings.
    pub settings: Settings,
    /// The view preferences.
    pub prefs: Prefs,
    /// The lecturer's scenes.
    pub lecture: Lecture,
}

/// The state of one session.
pub struct Session {
    pub(super) settings: Settings,
    pub(super) prefs: Prefs,
    pub(super) run: Run,
    pub(super) readouts: Keyed<Settings, Result<Readouts, SimError>>,
    /// The readouts but the fate, per [`Readouts::plant_key`] of the settings.
    pub(super) plant_readouts: Keyed<Settings, Result<Readouts, SimError>>,
    pub(super) pinned: PinnedRuns,
    /// Names of the traces hidden in the phase views (toggled from the 3D legend).
    pub(super) hidden: BTreeSet<String>,
    pub(super) analysis: Analysis,
    /// A link that could not be used in full, said in words.
    pub(super) notice: Option<String>,
    /// The instant the views mark (s of run time), if one is set: scrubbed, clicked, or
    /// an event stepped to.
    pub(super) cursor: Option<f64>,
    /// The instant hovered in a time plot this frame.
    pub(super) hover: Option<f64>,
    /// The runs the current slider drag replaced.
    pub(super) ghosts: Ghosts,
    /// The return map of the run's linear element (exact method).
    pub(super) return_map: Keyed<Result<Plant, SimError>, Result<ReturnMap, SimError>>,
    /// The run's hysteresis path, thinned, per (run generation, samples).
    pub(super) hysteresis: Keyed<(u64, usize), ModePath>,
    /// The sequence of scenes being followed (a lesson or a lecture), if any.
    pub(super) teaching: Option<Teaching>,
    /// The side panels shown (a lesson step hides what it does not need).
    pub(super) panels: Panels,
    /// The lecturer's own scenes and the sequence's title.
    pub(super) lecture: Lecture,
    /// Counts the scenes applied (see [`Session::scene_generation`]).
    pub(super) scene_generation: u64,
}

impl Session {
    /// A session with these settings and the default view preferences, playing.
    pub fn new(settings: Settings) -> Self {
        let mut run = Run::new(settings);
        run.set_playing(true);
        Self {
            settings,
            prefs: Prefs::default(),
            run,
            readouts: Keyed::default(),
            plant_readouts: Keyed::default(),
            pinned: PinnedRuns::default(),
            hidden: BTreeSet::new(),
            analysis: Analysis::default(),
            notice: None,
            cursor: None,
            hover: None,
            ghosts: Ghosts::default(),
            return_map: Keyed::default(),
            hysteresis: Keyed::default(),
            teaching: None,
            panels: Panels::default(),
            lecture: Lecture::default(),
            scene_generation: 0,
        }
    }

    /// The session a visit starts with: the stored settings and preferences (any that are
    /// no longer valid replaced by the defaults), then the page's link if it has one.
    pub fn restore(stored: Stored, link: Option<&str>) -> Self {
        let mut s = Self::new(stored.settings.validated().unwrap_or_default());
        s.prefs = stored.prefs.sanitized();
        s.lecture = stored.lecture.sanitized();
        // Opening a link applies its settings; otherwise the stored ones are applied here.
        match link {
            Some(link) => s.open_link(link),
            None => s.apply_settings(true),
        }
        s
    }

    /// What to save for the next visit.
    pub fn stored(&self) -> Stored {
        Stored {
            settings: self.settings,
            prefs: self.prefs,
            lecture: self.lecture.clone(),
        }
    }

    /// Opens a link (URL query or fragment): its scenario over the defaults, and its view;
    /// or a lesson's step (`lesson=ID&step=N`) or a shared sequence's (`scenes=CODE`),
    /// with any scenario keys applied over the step; `projector=1` turns the projector look
    /// on. Keys that cannot be read are left out and named in the notice; the rest is used.
    pub fn open_link(&mut self, text: &str) {
        let (keys, rest) = TeachKeys::split(text);
        let mut notices = Vec::new();
        match keys.projector.as_deref() {
            None => {}
            Some("1" | "true" | "on") => self.prefs.projector = true,
            Some("0" | "false" | "off") => self.prefs.projector = false,
            Some(other) => notices.push(format!(
                "setting “projector” has the value “{other}”, expected 1 or 0"
            )),
        }
        let base = if self.open_sequence_keys(&keys, &mut notices) {
            self.current_link()
        } else {
            self.teaching = None;
            self.panels = Panels::default();
            Link {
                settings: Settings::default(),
                tab: self.prefs.tab,
                view: self.analysis.view,
                axes: self.prefs.phase.axes,
                mode: self.prefs.mode,
            }
        };
        let opened = Link::open(&rest, &base);
        notices.extend(opened.notice());
        self.notice = (!notices.is_empty()).then(|| notices.join(" "));
        if opened.link != base || self.teaching.is_none() {
            self.apply_link(&opened.link);
        }
    }

    /// The scenario and view as a [`Link`].
    pub(super) fn current_link(&self) -> Link {
        Link {
            settings: self.settings,
            tab: self.prefs.tab,
            view: self.analysis.view,
            axes: self.prefs.phase.axes,
            mode: self.prefs.mode,
        }
    }

    /// Shows a link's scenario and view (the run restarted, its play state kept).
    pub(super) fn apply_link(&mut self, link: &Link) {
        self.settings = link.settings;
        self.prefs.tab = link.tab;
        self.analysis.view = link.view;
        self.prefs.phase.axes = link.axes;
        self.prefs.mode = link.mode;
        self.apply_settings(true);
    }

    /// The shareable link of what is shown (a URL fragment without the `#`): the scenario
    /// and the view; in a lesson or a shared sequence, its step first (then the scenario
    /// only if it was changed from the step's); `projector=1` if the look is on.
    pub fn link(&self) -> String {
        let view = self.current_link();
        let mut out = match self.sequence_link_prefix() {
            Some((prefix, step_link)) if step_link == Some(view) => prefix,
            Some((prefix, _)) => format!("{prefix}&{}", view.to_fragment()),
            None => view.to_fragment(),
        };
        if self.prefs.projector {
            out.push_str("&projector=1");
        }
        out
    }

    /// The notice about the last link opened, if part of it could not be used.
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// Dismisses the notice.
    pub fn dismiss_notice(&mut self) {
        self.notice = None;
    }

    /// The settings being edited.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Replaces the settings, as the controls do: the run follows them (a restart, or with
    /// "keep running" the motion goes on under the new parameters).
    pub fn set_settings(&mut self, settings: Settings) {
        if settings != self.settings {
            if self.prefs.ghosts {
                self.ghosts.replaced(&self.run);
            }
            self.settings = settings;
            self.apply_settings(false);
        }
    }

    /// The instant the views mark (s), if any: the one hovered in a time plot, or else the
    /// one set (scrubbed, clicked in the event log, stepped to).
    pub fn cursor(&self) -> Option<f64> {
        self.hover.or(self.cursor)
    }

    /// The instant set (scrubbed, clicked, stepped to), not the one hovered.
    pub fn set_cursor_value(&self) -> Option<f64> {
        self.cursor
    }

    /// Sets the instant (s) every view marks, or none.
    pub fn set_cursor(&mut self, t: Option<f64>) {
        self.cursor = t.filter(|t| t.is_finite());
    }

    /// The instant (s) hovered in a time plot this frame, if any (the UI says each frame);
    /// it is marked over the one set while the pointer stays.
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

    /// The return map of the run's linear element (exact method), computed once for it.
    pub fn return_map(&mut self) -> &Result<ReturnMap, SimError> {
        let plant = self.run.settings().plant();
        self.return_map.get_or_compute(plant.clone(), || {
            plant.and_then(|p| analysis::return_map(&p, Method::Exact))
        })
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

    /// The view preferences.
    pub fn prefs(&self) -> &Prefs {
        &self.prefs
    }

    /// Changes the view preferences; a change of mode restarts the run in that mode.
    pub fn set_prefs(&mut self, prefs: Prefs) {
        let mode_changed = prefs.mode != self.prefs.mode;
        self.prefs = prefs.sanitized();
        if mode_changed {
            self.apply_settings(true);
        }
    }

    /// Shows a tab.
    pub fn set_tab(&mut self, tab: Tab) {
        self.prefs.tab = tab;
    }

    /// The run shown.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The run shown, to drive it (tests, benchmarks).
    pub fn run_mut(&mut self) -> &mut Run {
        &mut self.run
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

    /// The analysis views' state.
    pub fn analysis(&mut self) -> &mut Analysis {
        &mut self.analysis
    }

    /// The analysis view shown (when the tab is [`Tab::Analysis`]).
    pub fn analysis_view(&self) -> super::link::AnalysisView {
        self.analysis.view
    }

    /// Reads a measured response (a file's name and bytes) into the Fit to data view and
    /// shows that view; a file that cannot be read is refused there with the line and the
    /// reason, and the record loaded before stays.
    pub fn load_record(
        &mut self,
        name: &str,
        bytes: &[u8],
    ) -> Result<usize, crate::sim::fit::DataError> {
        self.prefs.tab = Tab::Analysis;
        self.analysis.view = super::link::AnalysisView::Fit;
        self.analysis.fit.load(name, bytes)
    }

    /// Loads a scenario chosen in an analysis view (a click on the stability map) and
    /// shows it in the simulation view.
    pub fn load_from_analysis(&mut self, settings: Settings) {
        self.set_settings(settings);
        self.prefs.tab = Tab::Both;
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

    /// Replaces the pinned runs by a figure's three, and shows its middle one live.
    pub fn pin_figure(&mut self, set: FigureSet) {
        if let Some(middle) = self.pinned.pin_figure(set) {
            self.set_settings(middle);
        }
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

    /// Restarts the run from x0, playing.
    pub fn restart(&mut self) {
        self.apply_settings(true);
        self.run.set_playing(true);
    }

    /// Play or pause (live view only).
    pub fn toggle_play(&mut self) {
        if self.prefs.mode == ViewMode::Live {
            let playing = self.run.playing();
            self.run.set_playing(!playing);
        }
    }

    /// Advances by one output interval and pauses.
    pub fn step(&mut self) {
        self.run.set_playing(false);
        self.run.step();
    }

    /// The rolling window of the time plots (s): the preference, or 60 time scales of the
    /// loop's motion (at most the run's duration).
    pub fn window(&self) -> f64 {
        let s = self.run.settings();
        self.prefs.window.unwrap_or_else(|| match s.plant() {
            Ok(p) => (60.0 * motion_time_scale(&p)).min(s.duration),
            Err(_) => s.duration,
        })
    }

    /// One frame's work, `dt` seconds of real time after the last: the live run advances
    /// by dt × speed, the instant view computes on, and on the Analysis tab its views'
    /// jobs advance by [`FRAME_BUDGET`]. True when another frame is wanted at once.
    pub fn frame(&mut self, dt: f64) -> bool {
        self.advance_frame(dt);
        let instant = self.prefs.mode == ViewMode::Instant;
        let run_on = !self.run.finished() && (self.run.playing() || instant);
        let analysis_on = self.prefs.tab == Tab::Analysis
            && self
                .analysis
                .advance(&self.settings, Budget::time(FRAME_BUDGET));
        run_on || analysis_on
    }

    /// One frame of the run, `dt` seconds of real time after the last (see [`Self::frame`]).
    pub fn advance_frame(&mut self, dt: f64) {
        match self.prefs.mode {
            ViewMode::Live => {
                self.run.tick(dt.clamp(0.0, MAX_FRAME_DT), self.prefs.speed);
            }
            ViewMode::Instant => {
                self.run.advance_calls(INSTANT_CALLS_PER_FRAME);
            }
        }
    }

    /// Makes the run follow the settings: a restart (or, with "keep running", the motion
    /// goes on under the new parameters); in the instant view the run is computed at once
    /// (its first frame's part).
    pub(super) fn apply_settings(&mut self, force_restart: bool) {
        let playing = self.run.playing();
        match self.prefs.mode {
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
                if self.prefs.keep_running && !force_restart && !self.run.finished() {
                    self.run.retarget(self.settings);
                } else {
                    self.run.restart(self.settings);
                }
                self.run.set_playing(playing);
            }
        }
    }
}

/// The state of `samples` (in time order) at `t` (s): linear between the samples around
/// it, the mode of the earlier one; `None` outside their span.
pub fn sample_at(samples: &[Sample], t: f64) -> Option<Sample> {
    let i = samples.partition_point(|s| s.t <= t);
    let (a, b) = match (
        i.checked_sub(1).and_then(|j| samples.get(j)),
        samples.get(i),
    ) {
        (Some(a), Some(b)) => (a, b),
        (Some(a), None) if (t - a.t).abs() <= 1e-12 * t.abs().max(1e-12) => return Some(*a),
        _ => return None,
    };
    let f = if b.t > a.t {
        (t - a.t) / (b.t - a.t)
    } else {
        0.0
    };
    let lerp = |p: f64, q: f64| p + f * (q - p);
    Some(Sample {
        t,
        x: lerp(a.x, b.x),
        v: lerp(a.v, b.v),
        a: lerp(a.a, b.a),
        xk: lerp(a.xk, b.xk),
        mode: a.mode,
    })
}
