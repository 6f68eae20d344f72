//! One session of the app without its UI: a thin front over three parts that own their
//! state: the [`Bench`] (the scenario, its run, readouts, ghosts, cursor, pinned runs),
//! the [`View`] (preferences, panels, analysis views, the notice) and the [`Teaching`]
//! (the sequence followed, the lecturer's scenes). Each part's own verbs are on the part;
//! the front has the verbs that move more than one (a link opened, a lesson's step shown,
//! a question answered, a change of mode) and the frame.

use serde::{Deserialize, Serialize};

use super::analysis::FRAME_BUDGET;
use super::bench::Bench;
use super::choice::{AnalysisView, Pace, Tab, ViewMode};
use super::file::{Arrived, FileKind, ImportError, ReadError, Received, RecordError};
use super::link::Link;
use super::phase::Camera;
use super::pinned::FigureSet;
use super::prefs::{Prefs, pace_speed};
use super::progressive::Budget;
use super::scene::{Panels, Scene};
use super::settings::Settings;
use super::teach::{Answer, Lecture, Source, TeachKeys, Teaching, judge, truth};
use super::view::{Embed, View};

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
    bench: Bench,
    view: View,
    teaching: Teaching,
}

impl Session {
    /// A session with these settings and the default view preferences, playing.
    pub fn new(settings: Settings) -> Self {
        Self {
            bench: Bench::new(settings),
            view: View::default(),
            teaching: Teaching::default(),
        }
    }

    /// The session a visit starts with: the stored settings and preferences (any that are
    /// no longer valid replaced by the defaults), then the page's link if it has one.
    pub fn restore(stored: Stored, link: Option<&str>) -> Self {
        let mut s = Self::new(stored.settings.validated().unwrap_or_default());
        s.view = View::with_prefs(stored.prefs);
        s.teaching = Teaching::with_lecture(stored.lecture.sanitized());
        // Opening a link applies its settings; otherwise the stored ones are applied here.
        match link {
            Some(link) => s.open_link(link),
            None => s.bench.follow_settings(s.view.prefs().driving(), true),
        }
        s
    }

    /// What to save for the next visit.
    pub fn stored(&self) -> Stored {
        Stored {
            settings: *self.bench.settings(),
            prefs: *self.view.prefs(),
            lecture: self.teaching.lecture().clone(),
        }
    }

    /// The bench: the scenario, its run and what is made of it.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// The bench, to drive it (the cursor, events, pinned runs, readouts).
    pub fn bench_mut(&mut self) -> &mut Bench {
        &mut self.bench
    }

    /// The view: preferences, panels, analysis views, the notice.
    pub fn view(&self) -> &View {
        &self.view
    }

    /// The view, to change what does not move the run (the tab, the analysis views).
    pub fn view_mut(&mut self) -> &mut View {
        &mut self.view
    }

    /// The teaching: the sequence followed and the lecturer's scenes.
    pub fn teaching(&self) -> &Teaching {
        &self.teaching
    }

    /// The teaching, to edit the lecturer's scenes.
    pub fn teaching_mut(&mut self) -> &mut Teaching {
        &mut self.teaching
    }

    /// Opens a link (URL query or fragment): its scenario over the defaults, and its view;
    /// or a lesson's step (`lesson=ID&step=N`) or a shared sequence's (`scenes=CODE`),
    /// with any scenario keys applied over the step; `projector=1` turns the projector look
    /// on. Keys that cannot be read are left out and named in the notice; the rest is used.
    pub fn open_link(&mut self, text: &str) {
        let (keys, rest) = TeachKeys::split(text);
        let mut notices = Vec::new();
        let flag =
            |key: &str, value: &Option<String>, notices: &mut Vec<String>| match value.as_deref() {
                None => None,
                Some("1" | "true" | "on") => Some(true),
                Some("0" | "false" | "off") => Some(false),
                Some(other) => {
                    notices.push(format!(
                        "setting “{key}” has the value “{other}”, expected 1 or 0"
                    ));
                    None
                }
            };
        let controls = flag("controls", &keys.controls, &mut notices);
        match flag("embed", &keys.embed, &mut notices) {
            Some(true) => self.view.set_embed(Some(Embed {
                controls: controls.unwrap_or(false),
            })),
            Some(false) => self.view.set_embed(None),
            None => match (self.view.embed(), controls) {
                (Some(_), Some(controls)) => self.view.set_embed(Some(Embed { controls })),
                (None, Some(_)) => notices
                    .push("setting “controls” is for an embedded page (with embed=1)".to_owned()),
                _ => {}
            },
        }
        if let Some(on) = flag("projector", &keys.projector, &mut notices) {
            self.view.prefs_mut().projector = on;
        }
        self.open_mystery(&keys, &mut notices);
        let following = match keys.sequence(&mut notices) {
            Some((seq, source, step)) => {
                self.follow(seq, source, step);
                true
            }
            None => false,
        };
        let base = if following {
            self.current_link()
        } else {
            self.teaching.leave();
            self.view.set_panels(Panels::default());
            Link {
                settings: Settings::default(),
                ..self.current_link()
            }
        };
        let opened = Link::open(&rest, &base);
        notices.extend(opened.notice());
        self.view
            .set_notice((!notices.is_empty()).then(|| notices.join(" ")));
        if opened.link != base || !following {
            self.apply_link(&opened.link);
        }
    }

    /// Opens the link's mystery servo (`mystery=CODE`, with `teacher=KEY` the teacher's
    /// view of it) in the Fit view; a damaged code or a wrong key is said in `notices`.
    fn open_mystery(&mut self, keys: &TeachKeys, notices: &mut Vec<String>) {
        let Some(code) = keys.mystery.as_deref() else {
            if keys.teacher.is_some() {
                notices.push("setting “teacher” is for a mystery servo (with mystery=CODE)".into());
            }
            return;
        };
        match crate::session::mystery::Mystery::decode(code) {
            Ok(m) => {
                let teacher = keys.teacher.as_deref().is_some_and(|k| m.is_teacher(k));
                if keys.teacher.is_some() && !teacher {
                    notices.push("the teacher key does not open this mystery servo".into());
                }
                self.view.analysis_mut().fit.open_mystery(m, code, teacher);
            }
            Err(e) => notices.push(e.to_string()),
        }
    }

    /// The scenario and view as a [`Link`].
    fn current_link(&self) -> Link {
        let prefs = self.view.prefs();
        Link {
            settings: *self.bench.settings(),
            tab: prefs.tab,
            view: self.view.analysis_view(),
            axes: prefs.phase.axes,
            mode: prefs.mode,
            listen: prefs
                .listen
                .on
                .then_some((prefs.listen.quantity, prefs.listen.slowing)),
        }
    }

    /// Shows a link's scenario and view (the run restarted, its play state kept).
    fn apply_link(&mut self, link: &Link) {
        let prefs = self.view.prefs_mut();
        prefs.tab = link.tab;
        prefs.phase.axes = link.axes;
        prefs.mode = link.mode;
        prefs.listen.on = link.listen.is_some();
        if let Some((quantity, slowing)) = link.listen {
            prefs.listen.quantity = quantity;
            prefs.listen.slowing = slowing;
        }
        self.view.analysis_mut().view = link.view;
        self.bench.load(link.settings, self.view.prefs().driving());
    }

    /// The shareable link of what is shown (a URL fragment without the `#`): the scenario
    /// and the view; in a lesson or a shared sequence, its step first (then the scenario
    /// only if it was changed from the step's); `projector=1` if the look is on; last
    /// `embed=1` (and `controls=1`) on an embedded page.
    pub fn link(&self) -> String {
        let mut out = self.full_page_link();
        if let Some(e) = self.view.embed() {
            out.push_str(if e.controls {
                "&embed=1&controls=1"
            } else {
                "&embed=1"
            });
        }
        out
    }

    /// [`Self::link`] without the keys that embed the page: the same scenario and view
    /// on the whole page.
    pub fn full_page_link(&self) -> String {
        let view = self.current_link();
        let mut out = match self.teaching.link_prefix() {
            Some((prefix, step_link)) if step_link == Some(view) => prefix,
            Some((prefix, _)) => format!("{prefix}&{}", view.to_fragment()),
            None => view.to_fragment(),
        };
        if self.view.prefs().projector {
            out.push_str("&projector=1");
        }
        // A mystery servo stays in the link (never the teacher's key).
        if let Some(m) = self.view.analysis().fit.mystery() {
            out.push_str("&mystery=");
            out.push_str(&m.code);
        }
        out
    }

    /// Sets the scenario and view keys of a link (`h=2e-5&tab=time`) over what is shown,
    /// all of them or, if one cannot be used, none ([`Link::parse`]'s error names it).
    pub fn set_link_keys(&mut self, text: &str) -> Result<(), crate::session::LinkError> {
        let link = Link::parse(text, &self.current_link())?;
        self.apply_link(&link);
        Ok(())
    }

    /// Replaces the settings, as the controls do: the run follows them (a restart, or with
    /// "keep running" the motion goes on under the new parameters).
    pub fn set_settings(&mut self, settings: Settings) {
        self.bench
            .set_settings(settings, self.view.prefs().driving());
    }

    /// Shows a preset's settings: a new scenario, so the last drag's ghosts are forgotten
    /// (a typed value or a slider keeps them: a variation of the scenario shown).
    pub fn load_preset(&mut self, settings: Settings) {
        self.bench.load(settings, self.view.prefs().driving());
    }

    /// Changes the view preferences; a change of mode restarts the run in that mode.
    pub fn set_prefs(&mut self, prefs: Prefs) {
        let mode_changed = prefs.mode != self.view.prefs().mode;
        *self.view.prefs_mut() = prefs.sanitized();
        if mode_changed {
            self.bench
                .follow_settings(self.view.prefs().driving(), true);
        }
    }

    /// Sets the live run's speed to a pace of the loop shown.
    pub fn set_pace(&mut self, pace: Pace) {
        if let Ok(plant) = self.bench.run().settings().plant() {
            self.view.prefs_mut().speed = pace_speed(pace, &plant);
        }
    }

    /// Restarts the run from x0, playing.
    pub fn restart(&mut self) {
        self.bench
            .follow_settings(self.view.prefs().driving(), true);
        self.bench.set_playing(true);
    }

    /// Play or pause (live view only).
    pub fn toggle_play(&mut self) {
        if self.view.prefs().mode == ViewMode::Live {
            let playing = self.bench.run().playing();
            self.bench.set_playing(!playing);
        }
    }

    /// The rolling window of the time plots (s): the preference, or 60 time scales of the
    /// loop's motion (at most the run's duration).
    pub fn window(&self) -> f64 {
        self.bench.window(self.view.prefs().window)
    }

    /// One frame's work, `dt` seconds of real time after the last: the live run advances
    /// by dt × speed, the instant view computes on, and on the Analysis tab its views'
    /// jobs advance by [`FRAME_BUDGET`]. True when another frame is wanted at once.
    pub fn frame(&mut self, dt: f64) -> bool {
        self.advance_run(dt);
        let run = self.bench.run();
        let instant = self.view.prefs().mode == ViewMode::Instant;
        let run_on = !run.finished() && (run.playing() || instant);
        let settings = *self.bench.settings();
        let analysis_on = self.view.prefs().tab == Tab::Analysis
            && self
                .view
                .analysis_mut()
                .advance(&settings, Budget::time(FRAME_BUDGET));
        run_on || analysis_on
    }

    /// The sound Listen plays for the settings set up, at an output of `sample_rate` Hz,
    /// with its serial number (new for each new sound); `None` while Listen is off.
    pub fn sound(
        &mut self,
        sample_rate: u32,
    ) -> Option<(u64, &Result<crate::sound::Sound, crate::sound::SoundError>)> {
        let settings = *self.bench.settings();
        self.view.sound(&settings, sample_rate)
    }

    /// The time plot `curve` of the run shown (as far as it has gone) as sound at
    /// `sample_rate` (Listen to a plot), with the options it was made with.
    pub fn plot_sound(
        &self,
        curve: crate::sound::plot::TimePlot,
        sample_rate: u32,
    ) -> (
        crate::sound::plot::PlotSoundOptions,
        Result<crate::sound::plot::PlotSound, crate::sound::SoundError>,
    ) {
        let options = crate::sound::plot::PlotSoundOptions {
            sample_rate,
            ..Default::default()
        };
        let samples = self.bench.run().samples();
        (
            options,
            crate::sound::plot::samples_plot(samples, curve, &options),
        )
    }

    /// One frame of the run alone, `dt` seconds of real time after the last (see
    /// [`Self::frame`]; the analysis views' jobs wait).
    pub fn advance_run(&mut self, dt: f64) {
        self.bench.advance_frame(dt, self.view.prefs().driving());
    }

    /// Reads a measured response (a file's name and bytes) into the Fit to data view and
    /// shows that view; a file that cannot be read is refused there with the line and the
    /// reason, and the record loaded before stays.
    pub fn load_record(&mut self, name: &str, bytes: &[u8]) -> Result<usize, RecordError> {
        self.view.show_analysis(AnalysisView::Fit);
        self.view.analysis_mut().fit.load(name, bytes)
    }

    /// Says in the Fit to data view, and shows it, that the file `name` chosen or dropped
    /// as a record could not be read (the record loaded before stays).
    fn refuse_record(&mut self, name: &str, why: ReadError) {
        self.view.show_analysis(AnalysisView::Fit);
        self.view.analysis_mut().fit.refuse(name, why);
    }

    /// Takes in a file that arrived (dropped, chosen, pasted), by its kind: a record goes
    /// to the Fit to data view (which shows it, or says why it was refused), a scene file
    /// becomes the lecture. Says what became of it.
    pub fn receive(&mut self, file: Arrived) -> Received {
        let contents = file.contents.and_then(|bytes| {
            file.kind.check_size(bytes.len() as u64)?;
            Ok(bytes)
        });
        let file = Arrived { contents, ..file };
        match file.kind {
            FileKind::Record => Received::Record(match file.contents {
                Ok(bytes) => self.load_record(&file.name, &bytes),
                Err(why) => {
                    self.refuse_record(&file.name, why.clone());
                    Err(RecordError::Read(why))
                }
            }),
            FileKind::Scenes => Received::Scenes(
                file.text()
                    .map_err(ImportError::from)
                    .and_then(|text| Ok(self.teaching.lecture_mut().import(&text)?)),
            ),
        }
    }

    /// Loads a scenario chosen in an analysis view (a click on the stability map) and
    /// shows it in the simulation view.
    pub fn load_from_analysis(&mut self, settings: Settings) {
        self.set_settings(settings);
        self.view.set_tab(Tab::Both);
    }

    /// Replaces the pinned runs by a figure's three, and shows its middle one live.
    pub fn pin_figure(&mut self, set: FigureSet) {
        if let Some(middle) = self.bench.pin_figure(set) {
            self.set_settings(middle);
        }
    }

    /// Reset All: in a sequence, its step as it first opened; otherwise the default
    /// scenario and view (the look, projector and scale, kept), nothing pinned.
    pub fn reset_all(&mut self) {
        if let Some(step) = self.teaching.followed().map(|t| t.step) {
            self.go_to_step(step);
            return;
        }
        let (projector, scale) = (self.view.prefs().projector, self.view.prefs().scale);
        *self.view.prefs_mut() = Prefs {
            projector,
            scale,
            ..Default::default()
        };
        self.bench.forget_marks();
        self.view.analysis_mut().view = AnalysisView::default();
        self.view.set_notice(None);
        self.bench
            .load(Settings::default(), self.view.prefs().driving());
        self.bench.set_playing(true);
    }

    /// Opens step `step` (0-based, clamped) of the lesson `id`; false if there is none.
    pub fn open_lesson(&mut self, id: &str, step: usize) -> bool {
        match super::lessons::find(id) {
            Some(seq) => {
                self.follow(seq.clone(), Source::Lesson(id.to_owned()), step);
                true
            }
            None => false,
        }
    }

    /// Follows `sequence` from `step` (0-based, clamped to its scenes).
    pub fn follow(&mut self, sequence: super::scene::Sequence, source: Source, step: usize) {
        self.teaching.follow(sequence, source, step);
        self.apply_scene();
    }

    /// Shows step `step` (0-based, clamped) of the sequence followed, afresh.
    pub fn go_to_step(&mut self, step: usize) {
        if self.teaching.set_step(step) {
            self.apply_scene();
        }
    }

    /// The next step, if there is one.
    pub fn next_step(&mut self) {
        if let Some(t) = self.teaching.followed()
            && t.step + 1 < t.steps()
        {
            self.go_to_step(t.step + 1);
        }
    }

    /// The step before, if there is one.
    pub fn previous_step(&mut self) {
        if let Some(t) = self.teaching.followed()
            && t.step > 0
        {
            self.go_to_step(t.step - 1);
        }
    }

    /// Stops following the sequence: every panel shown again, the scenario kept.
    pub fn leave_sequence(&mut self) {
        self.teaching.leave();
        self.view.set_panels(Panels::default());
    }

    /// Presents the lecture from its first scene (false if it has none).
    pub fn present_lecture(&mut self) -> bool {
        match self.teaching.lecture().sequence() {
            Some(seq) => {
                self.follow(seq, Source::Lecture, 0);
                true
            }
            None => false,
        }
    }

    /// Commits to an answer for the step's question: it is judged against the model's
    /// answer for the scenario now set (for a boundary question, the x0 the student set is
    /// the answer), and the run plays from its start.
    pub fn predict(&mut self, answer: Answer) {
        let Some(ask) = self.teaching.question() else {
            return;
        };
        let settings = *self.bench.settings();
        let answer = match ask {
            super::scene::Ask::Boundary => Answer::Boundary(settings.x0.abs()),
            _ => answer,
        };
        let judged = match self.bench.readouts() {
            Ok(r) => truth(ask, &settings, r).map(|t| judge(answer, t, settings.h)),
            Err(e) => Err(e.clone().into()),
        };
        self.teaching.set_verdict(judged);
        self.bench.replay();
    }

    /// The scene of what is shown now, with these words (for the lecture).
    pub fn scene_now(&self, title: &str, caption: &str) -> Scene {
        let clip = |t: &str| t.chars().take(super::scene::MAX_TEXT).collect::<String>();
        Scene {
            title: clip(title),
            caption: clip(caption),
            details: String::new(),
            link: self.current_link().to_fragment(),
            camera: Some(self.view.prefs().phase.camera),
            panels: self.view.panels(),
            pin: None,
            pace: None,
            question: None,
            overlay: None,
        }
    }

    /// Adds what is shown now to the lecture as its last scene (false if it is full).
    pub fn add_scene(&mut self, title: &str, caption: &str) -> bool {
        let scene = self.scene_now(title, caption);
        self.teaching.lecture_mut().add(scene)
    }

    /// Puts the app in the step's scene: its scenario and view, camera, panels, pinned
    /// figure and pace; live, playing unless it asks a question first.
    fn apply_scene(&mut self) {
        let Some(scene) = self.teaching.begin_step() else {
            return;
        };
        let mut opened = Link::open(&scene.link, &Link::default());
        // A step that does not ask for Listen leaves it as the listener has it.
        if opened.link.listen.is_none() {
            opened.link.listen = self.current_link().listen;
        }
        self.view.set_notice(opened.notice());
        self.bench.forget_marks();
        if let Some(set) = scene.pin {
            self.bench.pin_figure(set);
        }
        self.view.set_panels(scene.panels);
        let prefs = self.view.prefs_mut();
        prefs.phase.camera = scene.camera.unwrap_or_else(Camera::isometric);
        prefs.mode = ViewMode::Live;
        if let (Some(pace), Ok(plant)) = (scene.pace, opened.link.settings.plant()) {
            prefs.speed = pace_speed(pace, &plant);
        }
        self.apply_link(&opened.link);
        let asks = scene.question.map(|q| q.ask);
        self.bench.set_playing(asks.is_none());
        // A question this scenario cannot answer (changed by the link's extra keys) is
        // said at once, and the run shown.
        if let Some(ask) = asks {
            let settings = *self.bench.settings();
            let answerable = match self.bench.readouts() {
                Ok(r) => truth(ask, &settings, r).map(|_| ()),
                Err(e) => Err(e.clone().into()),
            };
            if let Err(e) = answerable {
                self.teaching.set_verdict(Err(e));
            }
        }
    }
}
