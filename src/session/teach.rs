//! Teaching: a sequence of scenes followed step by step, and the predictions a student
//! commits to before the run is shown.
//!
//! The answers are never written in the lessons: [`truth`] computes each from the model
//! for the scenario the student is looking at (the readouts' fate, limit cycle and
//! critical values), so that a lesson stays right for any scenario it is given.

use super::link::Link;
use super::phase::Camera;
use super::prefs::{ViewMode, pace_speed};
use super::readouts::Readouts;
use super::scene::{Ask, Lecture, Pace, Panels, Quantity, Scene, SceneError, Sequence};
use super::settings::{Integrator, Settings};
use super::state::Session;
use super::{lessons, motion::Ghosts};
use crate::sim::analysis::{self, Fate};
use crate::sim::{Order, Rk4Backlash};

/// The three fates a run can have, as a student names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The motion dies out inside the play.
    DiesOut,
    /// The motion settles on a sustained oscillation (a limit cycle).
    Cycle,
    /// The motion grows without bound.
    Grows,
}

impl Outcome {
    /// All three, in the order offered.
    pub const ALL: [Self; 3] = [Self::DiesOut, Self::Cycle, Self::Grows];

    /// The words for it.
    pub fn label(self) -> &'static str {
        match self {
            Self::DiesOut => "dies out",
            Self::Cycle => "settles on a cycle",
            Self::Grows => "grows",
        }
    }
}

/// What a student committed to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prediction {
    /// The run's fate.
    Fate(Outcome),
    /// A number, in the question's unit.
    Number(f64),
    /// Where the boundary between decay and growth is: an x0 (m).
    Boundary(f64),
}

/// The model's answer to a question, with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// The answer.
    pub value: Prediction,
    /// One line on why.
    pub why: String,
}

/// A prediction held against the model's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// What was predicted.
    pub prediction: Prediction,
    /// The model's answer.
    pub truth: Truth,
    /// Right (a number or a boundary within [`NUMBER_TOLERANCE`] of the answer).
    pub right: bool,
    /// "You said …; the model: …".
    pub line: String,
}

/// How close (relative) a number or a boundary must be to count as right.
pub const NUMBER_TOLERANCE: f64 = 0.1;

/// A length in µm and in units of h, as the lessons write it.
fn length(x: f64, h: f64) -> String {
    format!("{:.1} µm ({:.2}·h)", x * 1e6, x / h)
}

/// The model's answer to `ask` for `settings` (whose readouts are `r`), or why there is
/// none (a scenario for which the question has no answer: no limit cycle to measure, no
/// critical x0). The fate is the run's with the settings' integrator; where that differs
/// from the exact solution's, the reason says so.
pub fn truth(ask: Ask, settings: &Settings, r: &Readouts) -> Result<Truth, String> {
    match ask {
        Ask::Fate => fate_truth(settings, r),
        Ask::Number { quantity } => number_truth(quantity, settings, r),
        Ask::Boundary => {
            let x0c = r
                .critical
                .as_ref()
                .and_then(|c| c.x0_critical)
                .ok_or_else(|| none("critical x0"))?;
            Ok(Truth {
                value: Prediction::Boundary(x0c),
                why: format!(
                    "the critical x0 is {}: the line x0 = {:.3}·h splits the (h, x0) plane",
                    length(x0c, settings.h),
                    x0c / settings.h
                ),
            })
        }
    }
}

/// "this scenario has no …".
fn none(what: &str) -> String {
    format!("this scenario has no {what}")
}

/// The run's fate, with the settings' integrator.
fn fate_truth(settings: &Settings, r: &Readouts) -> Result<Truth, String> {
    let exact = r
        .fate
        .clone()
        .ok_or_else(|| "with no play (h = 0) the loop is linear".to_owned())?
        .map_err(|e| e.to_string())?;
    let fate = match settings.integrator {
        Integrator::Exact => exact,
        Integrator::Rk4 => settings
            .scenario()
            .and_then(|s| analysis::classify(&s, settings.method()))
            .map_err(|e| e.to_string())?,
    };
    let why = if fate == exact {
        why_fate(settings, r)
    } else {
        format!(
            "RK4 with a {:.0} µs step ({}) makes it {}, where the exact solution {}: the \
             difference is the integrator's, not the loop's",
            settings.dt * 1e6,
            match settings.rk4_backlash {
                Rk4Backlash::Hold => "the feedback held over each step",
                Rk4Backlash::Clamp => "the feedback clamped at each stage",
            },
            outcome(fate).label(),
            outcome(exact).label()
        )
    };
    Ok(Truth {
        value: Prediction::Fate(outcome(fate)),
        why,
    })
}

/// Why the exact run has its fate: the limit cycle's threshold (second order), the
/// Hurwitz margin and the critical x0 (third order).
fn why_fate(settings: &Settings, r: &Readouts) -> String {
    let h = settings.h;
    let kt = r.plant.kt();
    match r.plant.order {
        Order::Second => match r.cycle {
            Some(c) => format!(
                "K·T = {kt:.4} is above the threshold 3.0448: every motion tends to the limit \
                 cycle of amplitude {:.3}·h",
                c.amplitude / h
            ),
            None => format!(
                "K·T = {kt:.4} is below the threshold 3.0448: there is no limit cycle, and \
                 every oscillation decays into the play"
            ),
        },
        Order::Third => {
            let margin = r.hurwitz_margin.unwrap_or(0.0);
            match r.critical.as_ref().and_then(|c| c.x0_critical) {
                _ if margin > 0.0 => format!(
                    "2ζ − K·T = {margin:+.4} > 0: without the play the loop is stable, and the \
                     play cannot make it unstable: every x0 decays"
                ),
                Some(x0c) => format!(
                    "x0 = {} is {} the critical x0 = {}: runs from below it die out, from above \
                     it grow",
                    length(settings.x0.abs(), h),
                    if settings.x0.abs() < x0c {
                        "below"
                    } else {
                        "above"
                    },
                    length(x0c, h)
                ),
                None => {
                    format!("2ζ − K·T = {margin:+.4} < 0: without the play the loop is unstable")
                }
            }
        }
    }
}

/// A number the model gives, in the quantity's unit.
fn number_truth(quantity: Quantity, settings: &Settings, r: &Readouts) -> Result<Truth, String> {
    let h = settings.h;
    let kt = r.plant.kt();
    let cycle = r.cycle.ok_or_else(|| none("limit cycle"));
    let critical = r.critical.as_ref();
    let (v, why) = match quantity {
        Quantity::CycleAmplitude => {
            let v = cycle?.amplitude / h;
            (
                v,
                format!(
                    "the amplitude is proportional to h: A/h = {v:.3} at K·T = {kt:.4}, whatever h is"
                ),
            )
        }
        Quantity::CyclePeriod => (
            cycle?.period * 1e3,
            format!("the limit cycle's period at K·T = {kt:.4}"),
        ),
        Quantity::CriticalAmplitude => {
            let a = critical
                .and_then(|c| c.orbit)
                .ok_or_else(|| none("critical amplitude"))?
                .amplitude;
            let v = a / h;
            (
                v,
                format!("A*/h = {v:.3} depends only on the linear element (K, T, ζ), not on h"),
            )
        }
        Quantity::CriticalX0 => {
            let v = critical
                .and_then(|c| c.x0_critical)
                .ok_or_else(|| none("critical x0"))?
                / h;
            (
                v,
                format!("x0_c/h = {v:.3} depends only on the linear element (K, T, ζ), not on h"),
            )
        }
    };
    Ok(Truth {
        value: Prediction::Number(v),
        why,
    })
}

/// A fate as the student names it.
fn outcome(fate: Fate) -> Outcome {
    match fate {
        Fate::Converged => Outcome::DiesOut,
        Fate::Diverged => Outcome::Grows,
        Fate::Undecided => Outcome::Cycle,
    }
}

/// Holds `prediction` against the model's `truth` (`h` in m, for the words).
pub fn judge(prediction: Prediction, truth: Truth, h: f64) -> Verdict {
    let close = |p: f64, t: f64| (p - t).abs() <= NUMBER_TOLERANCE * t.abs();
    let off = |p: f64, t: f64| {
        if t == 0.0 {
            String::new()
        } else {
            format!(" ({:+.0} %)", 100.0 * (p - t) / t)
        }
    };
    let (right, line) = match (prediction, &truth.value) {
        (Prediction::Fate(p), Prediction::Fate(t)) => (
            p == *t,
            format!("You said it {}; it {}.", p.label(), t.label()),
        ),
        (Prediction::Number(p), Prediction::Number(t)) => (
            close(p, *t),
            format!("You said {p:.3}; the model gives {t:.3}{}.", off(p, *t)),
        ),
        (Prediction::Boundary(p), Prediction::Boundary(t)) => (
            close(p, *t),
            format!(
                "You put the boundary at {}; it is at {}{}.",
                length(p, h),
                length(*t, h),
                off(p, *t)
            ),
        ),
        _ => (
            false,
            "The answer is of another kind than the question.".into(),
        ),
    };
    Verdict {
        prediction,
        truth,
        right,
        line,
    }
}

/// Where a sequence being followed comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// One of the app's lessons (its id).
    Lesson(String),
    /// The lecturer's own sequence.
    Lecture,
    /// A sequence opened from a link (`scenes=`), carried in the link.
    Shared,
}

/// A sequence followed step by step.
#[derive(Debug, Clone, PartialEq)]
pub struct Teaching {
    /// The sequence.
    pub sequence: Sequence,
    /// Where it comes from.
    pub source: Source,
    /// The step shown (0-based).
    pub step: usize,
    /// The verdict of the step's question, once the student has committed.
    pub verdict: Option<Verdict>,
    /// Why the step's question cannot be answered for this scenario, if it cannot.
    pub unanswerable: Option<String>,
}

impl Teaching {
    /// Follows `sequence` from `step` (clamped to its scenes).
    pub fn new(sequence: Sequence, source: Source, step: usize) -> Self {
        let step = step.min(sequence.scenes.len().saturating_sub(1));
        Self {
            sequence,
            source,
            step,
            verdict: None,
            unanswerable: None,
        }
    }

    /// The scene of the step shown.
    pub fn scene(&self) -> &Scene {
        &self.sequence.scenes[self.step]
    }

    /// How many steps.
    pub fn steps(&self) -> usize {
        self.sequence.scenes.len()
    }

    /// Whether the run is hidden: the step asks a question that has not been answered.
    pub fn hides_outcome(&self) -> bool {
        self.scene().question.is_some() && self.verdict.is_none() && self.unanswerable.is_none()
    }
}

/// The keys of a link that name a sequence and the projector look, split from the rest
/// (the scenario and view, for [`super::link::Link::open`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TeachKeys {
    /// `lesson=ID`.
    pub lesson: Option<String>,
    /// `scenes=CODE`.
    pub scenes: Option<String>,
    /// `step=N` (1-based, as written).
    pub step: Option<String>,
    /// `projector=1|0`.
    pub projector: Option<String>,
}

impl TeachKeys {
    /// Splits `text` (a link fragment or query) into these keys and the rest, re-encoded.
    pub fn split(text: &str) -> (Self, String) {
        let text = text.trim_start_matches(['#', '?']);
        let mut keys = Self::default();
        let mut rest = form_urlencoded::Serializer::new(String::new());
        for (k, v) in form_urlencoded::parse(text.as_bytes()) {
            let slot = match k.as_ref() {
                "lesson" => &mut keys.lesson,
                "scenes" => &mut keys.scenes,
                "step" => &mut keys.step,
                "projector" => &mut keys.projector,
                _ => {
                    rest.append_pair(&k, &v);
                    continue;
                }
            };
            if slot.is_none() {
                *slot = Some(v.trim().to_owned());
            }
        }
        (keys, rest.finish())
    }
}

/// A mark the x(t) plot draws at ±value (m) after a question is answered: the prediction
/// and the model's answer, when they are lengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// The legend's words.
    pub name: &'static str,
    /// The level (m), drawn at ±value.
    pub value: f64,
    /// The model's answer (else the prediction).
    pub truth: bool,
}

/// Teaching verbs of the session: following a sequence, predicting, Reset All, and the
/// lecturer's own scenes.
impl Session {
    /// The app's lessons.
    pub fn lessons(&self) -> &'static [Sequence] {
        lessons::all()
    }

    /// The sequence being followed, if any.
    pub fn teaching(&self) -> Option<&Teaching> {
        self.teaching.as_ref()
    }

    /// The side panels shown.
    pub fn panels(&self) -> Panels {
        self.panels
    }

    /// Counts the scenes applied (a lesson step opened or reset): the UI sets its panels
    /// when it changes.
    pub fn scene_generation(&self) -> u64 {
        self.scene_generation
    }

    /// Sets the live run's speed to a pace of the loop shown.
    pub fn set_pace(&mut self, pace: Pace) {
        if let Ok(plant) = self.run.settings().plant() {
            self.prefs.speed = pace_speed(pace, &plant);
        }
    }

    /// Whether the run is hidden until the step's question is answered.
    pub fn outcome_hidden(&self) -> bool {
        self.teaching.as_ref().is_some_and(Teaching::hides_outcome)
    }

    /// Opens step `step` (0-based, clamped) of the lesson `id`; false if there is none.
    pub fn open_lesson(&mut self, id: &str, step: usize) -> bool {
        match lessons::find(id) {
            Some(seq) => {
                self.follow(seq.clone(), Source::Lesson(id.to_owned()), step);
                true
            }
            None => false,
        }
    }

    /// Follows `sequence` from `step` (0-based, clamped to its scenes).
    pub fn follow(&mut self, sequence: Sequence, source: Source, step: usize) {
        self.teaching = Some(Teaching::new(sequence, source, step));
        self.apply_scene();
    }

    /// Shows step `step` (0-based, clamped) of the sequence followed, afresh.
    pub fn go_to_step(&mut self, step: usize) {
        if let Some(t) = &mut self.teaching {
            t.step = step.min(t.steps() - 1);
            self.apply_scene();
        }
    }

    /// The next step, if there is one.
    pub fn next_step(&mut self) {
        if let Some(t) = &self.teaching
            && t.step + 1 < t.steps()
        {
            self.go_to_step(t.step + 1);
        }
    }

    /// The step before, if there is one.
    pub fn previous_step(&mut self) {
        if let Some(t) = &self.teaching
            && t.step > 0
        {
            self.go_to_step(t.step - 1);
        }
    }

    /// Stops following the sequence: every panel shown again, the scenario kept.
    pub fn leave_sequence(&mut self) {
        self.teaching = None;
        self.panels = Panels::default();
    }

    /// Commits to a prediction for the step's question: it is judged against the model's
    /// answer for the scenario now set (for a boundary question, the x0 the student set is
    /// the prediction), and the run plays from its start.
    pub fn predict(&mut self, prediction: Prediction) {
        let Some(ask) = self
            .teaching
            .as_ref()
            .and_then(|t| t.scene().question.as_ref())
            .map(|q| q.ask)
        else {
            return;
        };
        let settings = self.settings;
        let prediction = match ask {
            Ask::Boundary => Prediction::Boundary(settings.x0.abs()),
            _ => prediction,
        };
        let judged = match self.readouts() {
            Ok(r) => truth(ask, &settings, r).map(|t| judge(prediction, t, settings.h)),
            Err(e) => Err(e.to_string()),
        };
        if let Some(t) = &mut self.teaching {
            match judged {
                Ok(v) => t.verdict = Some(v),
                Err(e) => t.unanswerable = Some(e),
            }
        }
        self.ghosts = Ghosts::default();
        self.run.restart(settings);
        self.run.set_playing(true);
    }

    /// What the x(t) plot marks after the step's question was answered (lengths only).
    pub fn prediction_marks(&self) -> Vec<Level> {
        let Some(v) = self.teaching.as_ref().and_then(|t| t.verdict.as_ref()) else {
            return Vec::new();
        };
        let h = self.settings.h;
        let lengths = |p: f64, t: f64, names: [&'static str; 2]| {
            vec![
                Level {
                    name: names[0],
                    value: p,
                    truth: false,
                },
                Level {
                    name: names[1],
                    value: t,
                    truth: true,
                },
            ]
        };
        let quantity = self
            .teaching
            .as_ref()
            .and_then(|t| t.scene().question.as_ref())
            .and_then(|q| match q.ask {
                Ask::Number { quantity } => Some(quantity),
                _ => None,
            });
        match (v.prediction, &v.truth.value, quantity) {
            (Prediction::Boundary(p), Prediction::Boundary(t), _) => {
                lengths(p, *t, ["your boundary", "critical x0"])
            }
            (Prediction::Number(p), Prediction::Number(t), Some(q)) => match q {
                Quantity::CycleAmplitude => {
                    lengths(p * h, t * h, ["your amplitude", "limit cycle"])
                }
                Quantity::CriticalAmplitude => {
                    lengths(p * h, t * h, ["your amplitude", "critical amplitude A*"])
                }
                Quantity::CriticalX0 => lengths(p * h, t * h, ["your x0_c", "critical x0"]),
                Quantity::CyclePeriod => Vec::new(),
            },
            _ => Vec::new(),
        }
    }

    /// Reset All: in a sequence, its step as it first opened; otherwise the default
    /// scenario and view (the look, projector and scale, kept), nothing pinned.
    pub fn reset_all(&mut self) {
        if let Some(step) = self.teaching.as_ref().map(|t| t.step) {
            self.go_to_step(step);
            return;
        }
        let (projector, scale) = (self.prefs.projector, self.prefs.scale);
        self.prefs = super::prefs::Prefs {
            projector,
            scale,
            ..Default::default()
        };
        self.clear_view_state();
        self.analysis.view = super::link::AnalysisView::default();
        self.notice = None;
        self.settings = Settings::default();
        self.apply_settings(true);
        self.run.set_playing(true);
    }

    /// Forgets what belongs to the run shown: pinned runs, hidden traces, ghosts, cursor.
    fn clear_view_state(&mut self) {
        self.pinned.clear();
        self.hidden.clear();
        self.ghosts = Ghosts::default();
        self.cursor = None;
        self.hover = None;
    }

    /// Puts the app in the step's scene: its scenario and view, camera, panels, pinned
    /// figure and pace; live, playing unless it asks a question first.
    fn apply_scene(&mut self) {
        let Some(t) = &mut self.teaching else {
            return;
        };
        t.verdict = None;
        t.unanswerable = None;
        let scene = t.scene().clone();
        self.scene_generation += 1;
        let opened = Link::open(&scene.link, &Link::default());
        self.notice = opened.notice();
        self.clear_view_state();
        if let Some(set) = scene.pin {
            self.pinned.pin_figure(set);
        }
        self.panels = scene.panels;
        self.prefs.phase.camera = scene.camera.unwrap_or_else(Camera::isometric);
        self.prefs.mode = ViewMode::Live;
        if let (Some(pace), Ok(plant)) = (scene.pace, opened.link.settings.plant()) {
            self.prefs.speed = pace_speed(pace, &plant);
        }
        self.apply_link(&opened.link);
        let asks = scene.question.map(|q| q.ask);
        self.run.set_playing(asks.is_none());
        // A question this scenario cannot answer (changed by the link's extra keys) is
        // said at once, and the run shown.
        if let Some(ask) = asks {
            let settings = self.settings;
            let answerable = match self.readouts() {
                Ok(r) => truth(ask, &settings, r).map(|_| ()),
                Err(e) => Err(e.to_string()),
            };
            if let (Err(e), Some(t)) = (answerable, &mut self.teaching) {
                t.unanswerable = Some(e);
            }
        }
    }

    /// The link of the sequence's step (`lesson=ID&step=N` or `scenes=CODE&step=N`) and the
    /// step's own scenario and view, if a sequence is followed.
    pub(super) fn sequence_link_prefix(&self) -> Option<(String, Option<Link>)> {
        let t = self.teaching.as_ref()?;
        let head = match &t.source {
            Source::Lesson(id) => format!("lesson={id}"),
            Source::Lecture | Source::Shared => format!("scenes={}", t.sequence.to_code()),
        };
        let step_link = Link::parse(&t.scene().link, &Link::default()).ok();
        Some((format!("{head}&step={}", t.step + 1), step_link))
    }

    /// Opens the sequence a link names (`lesson`, or `scenes`, at `step`), saying in
    /// `notices` what could not be used. True if a sequence is now followed.
    pub(super) fn open_sequence_keys(
        &mut self,
        keys: &TeachKeys,
        notices: &mut Vec<String>,
    ) -> bool {
        if keys.lesson.is_none() && keys.scenes.is_none() {
            if keys.step.is_some() {
                notices.push("setting “step” needs a lesson or scenes in the link".to_owned());
            }
            return false;
        }
        let step = match keys.step.as_deref().map(str::parse::<usize>) {
            None => 0,
            Some(Ok(n)) if n >= 1 => n - 1,
            Some(_) => {
                notices.push(format!(
                    "setting “step” has the value “{}”, expected a step number from 1",
                    keys.step.as_deref().unwrap_or_default()
                ));
                0
            }
        };
        let opened = if let Some(id) = &keys.lesson {
            let known: Vec<&str> = lessons::all().iter().map(|l| l.id.as_str()).collect();
            lessons::find(id)
                .map(|seq| (seq.clone(), Source::Lesson(id.clone())))
                .ok_or_else(|| {
                    format!(
                        "there is no lesson “{id}” (the lessons are {})",
                        known.join(", ")
                    )
                })
        } else {
            Sequence::from_code(keys.scenes.as_deref().unwrap_or_default())
                .map(|seq| (seq, Source::Shared))
                .map_err(|e: SceneError| e.to_string())
        };
        match opened {
            Ok((seq, source)) => {
                if step >= seq.scenes.len() {
                    notices.push(format!(
                        "step {} is past the last step, {}",
                        step + 1,
                        seq.scenes.len()
                    ));
                }
                self.follow(seq, source, step);
                true
            }
            Err(e) => {
                notices.push(format!("{e}; the rest of the link is loaded."));
                false
            }
        }
    }

    /// The lecturer's scenes.
    pub fn lecture(&self) -> &Lecture {
        &self.lecture
    }

    /// Renames the lecture.
    pub fn set_lecture_title(&mut self, title: &str) {
        self.lecture.title = title.chars().take(super::scene::MAX_TEXT).collect();
    }

    /// The scene of what is shown now, with these words (for the lecture).
    pub fn scene_now(&self, title: &str, caption: &str) -> Scene {
        let clip = |t: &str| t.chars().take(super::scene::MAX_TEXT).collect::<String>();
        Scene {
            title: clip(title),
            caption: clip(caption),
            details: String::new(),
            link: self.current_link().to_fragment(),
            camera: Some(self.prefs.phase.camera),
            panels: self.panels,
            pin: None,
            pace: None,
            question: None,
        }
    }

    /// Adds what is shown now to the lecture as its last scene (false if it is full).
    pub fn add_scene(&mut self, title: &str, caption: &str) -> bool {
        if self.lecture.scenes.len() >= super::scene::MAX_SCENES {
            return false;
        }
        let scene = self.scene_now(title, caption);
        self.lecture.scenes.push(scene);
        true
    }

    /// Moves scene `i` of the lecture one place earlier (`up`) or later.
    pub fn move_scene(&mut self, i: usize, up: bool) {
        let n = self.lecture.scenes.len();
        let j = if up {
            i.checked_sub(1)
        } else {
            (i + 1 < n).then_some(i + 1)
        };
        if let Some(j) = j.filter(|_| i < n) {
            self.lecture.scenes.swap(i, j);
        }
    }

    /// Removes scene `i` of the lecture.
    pub fn remove_scene(&mut self, i: usize) {
        if i < self.lecture.scenes.len() {
            self.lecture.scenes.remove(i);
        }
    }

    /// The lecture as a scene file (JSON), if it has scenes.
    pub fn export_lecture(&self) -> Option<String> {
        self.lecture.sequence().map(|s| s.to_json())
    }

    /// The lecture as a link (`scenes=CODE`), if it has scenes.
    pub fn lecture_link(&self) -> Option<String> {
        self.lecture
            .sequence()
            .map(|s| format!("scenes={}&step=1", s.to_code()))
    }

    /// Replaces the lecture by a scene file's sequence; on error nothing changes.
    /// Returns how many scenes were read.
    pub fn import_lecture(&mut self, text: &str) -> Result<usize, SceneError> {
        let seq = Sequence::from_json(text)?;
        let n = seq.scenes.len();
        self.lecture = Lecture {
            title: seq.title,
            scenes: seq.scenes,
        };
        Ok(n)
    }

    /// Presents the lecture from its first scene (false if it has none).
    pub fn present_lecture(&mut self) -> bool {
        match self.lecture.sequence() {
            Some(seq) => {
                self.follow(seq, Source::Lecture, 0);
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn second(kt: f64) -> Settings {
        Settings {
            order: Order::Second,
            manual_plant: true,
            gain: 1000.0,
            time_constant: kt / 1000.0,
            h: 1e-4,
            x0: 5e-4,
            ..Settings::default()
        }
    }

    /// Contract: the fate answer follows the model: no cycle below K·T = 3.0448, a cycle
    /// above; the third-order fate turns at the critical x0.
    #[test]
    fn fates_follow_the_model() {
        let fate = |s: &Settings| {
            truth(Ask::Fate, s, &Readouts::compute(s).unwrap())
                .unwrap()
                .value
        };
        assert_eq!(fate(&second(2.5)), Prediction::Fate(Outcome::DiesOut));
        assert_eq!(fate(&second(10.0)), Prediction::Fate(Outcome::Cycle));
        let third = Settings::default();
        let r = Readouts::compute(&third).unwrap();
        let Prediction::Boundary(x0c) = truth(Ask::Boundary, &third, &r).unwrap().value else {
            panic!("no boundary");
        };
        let at = |x0: f64| fate(&Settings { x0, ..third });
        assert_eq!(at(0.9 * x0c), Prediction::Fate(Outcome::DiesOut));
        assert_eq!(at(1.1 * x0c), Prediction::Fate(Outcome::Grows));
    }

    /// Contract: A/h does not depend on h (the answer of the doubling question), and a
    /// question the scenario cannot answer says why.
    #[test]
    fn numbers_follow_the_model() {
        let q = Ask::Number {
            quantity: Quantity::CycleAmplitude,
        };
        let at = |s: Settings| truth(q, &s, &Readouts::compute(&s).unwrap());
        let a = |h: f64| match at(Settings { h, ..second(10.0) }).unwrap().value {
            Prediction::Number(v) => v,
            other => panic!("{other:?}"),
        };
        assert!(
            (a(1e-4) - a(2e-4)).abs() < 1e-6 * a(1e-4),
            "{} {}",
            a(1e-4),
            a(2e-4)
        );
        let e = at(second(2.0)).unwrap_err();
        assert!(e.contains("no limit cycle"), "{e}");
    }

    /// Contract: within 10 % is right, beyond is wrong, and the line says both values.
    #[test]
    fn verdicts_compare_with_the_tolerance() {
        let t = Truth {
            value: Prediction::Number(3.0),
            why: String::new(),
        };
        assert!(judge(Prediction::Number(3.25), t.clone(), 1e-4).right);
        let v = judge(Prediction::Number(3.5), t, 1e-4);
        assert!(!v.right);
        assert!(
            v.line.contains("3.500") && v.line.contains("3.000"),
            "{}",
            v.line
        );
        let b = Truth {
            value: Prediction::Boundary(1e-4),
            why: String::new(),
        };
        assert!(!judge(Prediction::Boundary(1.2e-4), b, 2e-5).right);
    }

    /// Contract: the teaching keys are taken out of a link and the rest kept as written.
    #[test]
    fn teaching_keys_split_from_the_rest() {
        let (k, rest) = TeachKeys::split("#lesson=backlash&step=2&h=2e-5&projector=1&tab=time");
        assert_eq!(k.lesson.as_deref(), Some("backlash"));
        assert_eq!(k.step.as_deref(), Some("2"));
        assert_eq!(k.projector.as_deref(), Some("1"));
        assert_eq!(k.scenes, None);
        assert_eq!(rest, "h=2e-5&tab=time");
    }
}
