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
use super::pinned::{FigureSet, Pinned, PinnedRuns};
use super::prefs::{Prefs, ViewMode};
use super::readouts::Readouts;
use super::settings::{Settings, motion_time_scale};
use super::studies::Budget;
use crate::sim::SimError;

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

/// What is saved between visits: the settings and the view preferences.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Stored {
    /// The settings.
    pub settings: Settings,
    /// The view preferences.
    pub prefs: Prefs,
}

/// The state of one session.
pub struct Session {
    settings: Settings,
    prefs: Prefs,
    run: Run,
    readouts: Keyed<Settings, Result<Readouts, SimError>>,
    pinned: PinnedRuns,
    /// Names of the traces hidden in the phase views (toggled from the 3D legend).
    hidden: BTreeSet<String>,
    analysis: Analysis,
    /// A link that could not be used in full, said in words.
    notice: Option<String>,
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
            pinned: PinnedRuns::default(),
            hidden: BTreeSet::new(),
            analysis: Analysis::default(),
            notice: None,
        }
    }

    /// The session a visit starts with: the stored settings and preferences (any that are
    /// no longer valid replaced by the defaults), then the page's link if it has one.
    pub fn restore(stored: Stored, link: Option<&str>) -> Self {
        let mut s = Self::new(stored.settings.validated().unwrap_or_default());
        s.prefs = stored.prefs.sanitized();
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
        }
    }

    /// Opens a link (URL query or fragment): its scenario over the defaults, and its view.
    /// Keys that cannot be read are left out and named in the notice; the rest is used.
    pub fn open_link(&mut self, text: &str) {
        let base = Link {
            settings: Settings::default(),
            tab: self.prefs.tab,
            view: self.analysis.view,
        };
        let opened = Link::open(text, &base);
        self.notice = opened.notice();
        self.settings = opened.link.settings;
        self.prefs.tab = opened.link.tab;
        self.analysis.view = opened.link.view;
        self.apply_settings(true);
    }

    /// The shareable link of the scenario and the view (a URL fragment without the `#`).
    pub fn link(&self) -> String {
        Link {
            settings: self.settings,
            tab: self.prefs.tab,
            view: self.analysis.view,
        }
        .to_fragment()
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
            self.settings = settings;
            self.apply_settings(false);
        }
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
        self.readouts
            .get_or_compute(settings, || Readouts::compute(&settings))
    }

    /// The analysis views' state.
    pub fn analysis(&mut self) -> &mut Analysis {
        &mut self.analysis
    }

    /// The analysis view shown (when the tab is [`Tab::Analysis`]).
    pub fn analysis_view(&self) -> super::link::AnalysisView {
        self.analysis.view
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
    fn apply_settings(&mut self, force_restart: bool) {
        let playing = self.run.playing();
        match self.prefs.mode {
            ViewMode::Instant => {
                self.run.restart(self.settings);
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
