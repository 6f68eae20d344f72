//! Teaching: the sequence of scenes followed (a lesson, the lecturer's own, or one shared
//! by a link), the questions a student answers before the run is shown, and the
//! lecturer's scenes. [`Teaching`] is the session's part that owns this state; it knows
//! nothing of the run: the session front ([`super::Session`]) puts a step's scene on the
//! bench and in the view, and hands the readouts to [`truth()`] for a verdict.
//!
//! - [`truth`](mod@truth): the answer key, computed from the model ([`truth()`], [`judge`]).
//! - [`follow`]: the sequence followed and the link keys that name one.
//! - [`lecture`]: the lecturer's scenes and their editing.

pub mod follow;
pub mod lecture;
pub mod truth;

pub use follow::{Followed, Source, TeachKeys};
pub use lecture::Lecture;
pub use truth::{
    Answer, Level, MarkPoints, NUMBER_TOLERANCE, Outcome, Truth, Unanswerable, Verdict, judge,
    truth,
};

use super::lessons;
use super::link::Link;
use super::scene::{Ask, Scene, Sequence};

/// The session's teaching: the sequence followed, the lecturer's scenes, and a count of
/// the scenes applied.
#[derive(Debug, Clone, Default)]
pub struct Teaching {
    followed: Option<Followed>,
    lecture: Lecture,
    scene_generation: u64,
}

impl Teaching {
    /// Teaching with the lecturer's scenes `lecture` (from the last visit), following
    /// nothing.
    pub fn with_lecture(lecture: Lecture) -> Self {
        Self {
            lecture,
            ..Self::default()
        }
    }

    /// The app's lessons.
    pub fn lessons(&self) -> &'static [Sequence] {
        lessons::all()
    }

    /// The sequence being followed, if any.
    pub fn followed(&self) -> Option<&Followed> {
        self.followed.as_ref()
    }

    /// The lecturer's scenes.
    pub fn lecture(&self) -> &Lecture {
        &self.lecture
    }

    /// The lecturer's scenes, to edit (title, order, removal, import).
    pub fn lecture_mut(&mut self) -> &mut Lecture {
        &mut self.lecture
    }

    /// Counts the scenes applied (a step opened or reset): the UI sets its panels when it
    /// changes.
    pub fn scene_generation(&self) -> u64 {
        self.scene_generation
    }

    /// Whether the run is hidden until the step's question is answered.
    pub fn outcome_hidden(&self) -> bool {
        self.followed.as_ref().is_some_and(Followed::hides_outcome)
    }

    /// What the step's question asks, if it has one.
    pub fn question(&self) -> Option<Ask> {
        self.followed
            .as_ref()
            .and_then(|t| t.scene().question.as_ref())
            .map(|q| q.ask)
    }

    /// What the x(t) plot marks after the step's question was answered (lengths only; `h`
    /// in m, for answers in units of h).
    pub fn prediction_marks(&self, h: f64) -> Vec<Level> {
        match (
            self.followed.as_ref().and_then(|t| t.verdict.as_ref()),
            self.question(),
        ) {
            (Some(v), Some(ask)) => truth::marks(v, ask, h),
            _ => Vec::new(),
        }
    }

    /// What the x(t) plot draws over the run of the step shown, once its question is
    /// answered (or at once if it asks none): the step's overlay.
    pub fn overlay_points(&self) -> Vec<MarkPoints> {
        match self.followed.as_ref() {
            Some(t) if !t.hides_outcome() => t
                .scene()
                .overlay
                .map(truth::overlay_points)
                .unwrap_or_default(),
            _ => Vec::new(),
        }
    }

    /// The link of the step followed (`lesson=ID&step=N` or `scenes=CODE&step=N`) and the
    /// step's own scenario and view, if a sequence is followed.
    pub fn link_prefix(&self) -> Option<(String, Option<Link>)> {
        self.followed.as_ref().map(Followed::link_prefix)
    }

    /// Follows `sequence` from `step` (0-based, clamped); the caller applies its scene
    /// ([`Self::begin_step`]).
    pub(super) fn follow(&mut self, sequence: Sequence, source: Source, step: usize) {
        self.followed = Some(Followed::new(sequence, source, step));
    }

    /// Moves to step `step` (0-based, clamped) of the sequence followed; false if none is.
    pub(super) fn set_step(&mut self, step: usize) -> bool {
        match &mut self.followed {
            Some(t) => {
                t.step = step.min(t.steps() - 1);
                true
            }
            None => false,
        }
    }

    /// Stops following the sequence.
    pub(super) fn leave(&mut self) {
        self.followed = None;
    }

    /// Starts the step shown afresh: its verdict forgotten, the scene counted. Returns its
    /// scene, for the caller to apply, if a sequence is followed.
    pub(super) fn begin_step(&mut self) -> Option<Scene> {
        let t = self.followed.as_mut()?;
        t.verdict = None;
        t.unanswerable = None;
        self.scene_generation += 1;
        Some(t.scene().clone())
    }

    /// Keeps the verdict of the step's question, or why it has none.
    pub(super) fn set_verdict(&mut self, judged: Result<Verdict, Unanswerable>) {
        if let Some(t) = &mut self.followed {
            match judged {
                Ok(v) => t.verdict = Some(v),
                Err(e) => t.unanswerable = Some(e),
            }
        }
    }
}
