//! A sequence of scenes followed step by step: where it comes from, the step shown, the
//! verdict of its question; and the keys of a link that name one (`lesson=ID`,
//! `scenes=CODE`, `step=N`, `projector=1`).

use super::truth::{Unanswerable, Verdict};
use crate::session::lessons;
use crate::session::link::Link;
use crate::session::scene::{Scene, SceneError, Sequence};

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
pub struct Followed {
    /// The sequence.
    pub sequence: Sequence,
    /// Where it comes from.
    pub source: Source,
    /// The step shown (0-based).
    pub step: usize,
    /// The verdict of the step's question, once the student has committed.
    pub verdict: Option<Verdict>,
    /// Why the step's question cannot be answered for this scenario, if it cannot.
    pub unanswerable: Option<Unanswerable>,
}

impl Followed {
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

    /// The link of the step (`lesson=ID&step=N` or `scenes=CODE&step=N`), and the step's
    /// own scenario and view.
    pub fn link_prefix(&self) -> (String, Option<Link>) {
        let head = match &self.source {
            Source::Lesson(id) => format!("lesson={id}"),
            Source::Lecture | Source::Shared => format!("scenes={}", self.sequence.to_code()),
        };
        let step_link = Link::parse(&self.scene().link, &Link::default()).ok();
        (format!("{head}&step={}", self.step + 1), step_link)
    }
}

/// The keys of a link that name a sequence, the projector look and an embedded page's
/// layout, split from the rest
/// (the scenario and view, for [`Link::open`]).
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
    /// `embed=1|0`: the compact page for an iframe ([`crate::session::embed`]).
    pub embed: Option<String>,
    /// `controls=1|0`: an embedded page's control panel.
    pub controls: Option<String>,
    /// `mystery=CODE`: a mystery servo to identify ([`crate::session::mystery`]).
    pub mystery: Option<String>,
    /// `teacher=KEY`: the key that shows a mystery's values.
    pub teacher: Option<String>,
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
                "embed" => &mut keys.embed,
                "controls" => &mut keys.controls,
                "mystery" => &mut keys.mystery,
                "teacher" => &mut keys.teacher,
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

    /// The sequence these keys name, with its source and step (0-based), saying in
    /// `notices` what could not be used: an unknown lesson, damaged scenes, a bad step, a
    /// step past the last (the last is shown). `None` when they name none that opens.
    pub fn sequence(&self, notices: &mut Vec<String>) -> Option<(Sequence, Source, usize)> {
        if self.lesson.is_none() && self.scenes.is_none() {
            if self.step.is_some() {
                notices.push("setting “step” needs a lesson or scenes in the link".to_owned());
            }
            return None;
        }
        let step = match self.step.as_deref().map(str::parse::<usize>) {
            None => 0,
            Some(Ok(n)) if n >= 1 => n - 1,
            Some(_) => {
                notices.push(format!(
                    "setting “step” has the value “{}”, expected a step number from 1",
                    self.step.as_deref().unwrap_or_default()
                ));
                0
            }
        };
        let opened = if let Some(id) = &self.lesson {
            lessons::find(id)
                .map(|seq| (seq.clone(), Source::Lesson(id.clone())))
                .ok_or_else(|| Unopened::NoLesson(id.clone()))
        } else {
            Sequence::from_code(self.scenes.as_deref().unwrap_or_default())
                .map(|seq| (seq, Source::Shared))
                .map_err(Unopened::Scenes)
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
                Some((seq, source, step))
            }
            Err(e) => {
                notices.push(format!("{e}; the rest of the link is loaded."));
                None
            }
        }
    }
}

/// Why the teaching keys of a link open no sequence.
#[derive(Debug, thiserror::Error)]
enum Unopened {
    /// `lesson=` names none of the lessons.
    #[error("there is no lesson “{0}” (the lessons are {known})", known = lesson_ids())]
    NoLesson(String),
    /// `scenes=` is damaged.
    #[error("{0}")]
    Scenes(SceneError),
}

/// The lessons' ids, listed.
fn lesson_ids() -> String {
    let known: Vec<&str> = lessons::all().iter().map(|l| l.id.as_str()).collect();
    known.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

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

    /// Contract: the keys open a lesson at its step, and what they cannot open is said.
    #[test]
    fn keys_name_a_sequence_or_say_why_not() {
        let id = lessons::all()[0].id.clone();
        let mut notices = Vec::new();
        let (keys, _) = TeachKeys::split(&format!("lesson={id}&step=2"));
        let (seq, source, step) = keys.sequence(&mut notices).unwrap();
        assert_eq!((seq.id.as_str(), step), (id.as_str(), 1));
        assert_eq!(source, Source::Lesson(id));
        assert!(notices.is_empty(), "{notices:?}");
        let (keys, _) = TeachKeys::split("lesson=nowhere&step=x");
        assert!(keys.sequence(&mut notices).is_none());
        assert_eq!(notices.len(), 2, "{notices:?}");
        assert!(
            notices[0].contains("“step” has the value “x”"),
            "{notices:?}"
        );
        assert!(notices[1].contains("no lesson “nowhere”"), "{notices:?}");
        notices.clear();
        let (keys, _) = TeachKeys::split("step=3");
        assert!(keys.sequence(&mut notices).is_none());
        assert!(notices[0].contains("needs a lesson"), "{notices:?}");
    }
}
