//! The lecturer's own scenes: a title and scenes in order, kept between visits, edited
//! (added, reordered, removed, renamed), exported as a scene file or one link, and
//! imported from a file. Presenting them is following their sequence
//! ([`super::follow`]).

use serde::{Deserialize, Serialize};

use crate::session::scene::{MAX_SCENES, MAX_TEXT, Scene, SceneError, Sequence};

/// The lecturer's own scenes, kept between visits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Lecture {
    /// The sequence's title.
    pub title: String,
    /// The scenes, in order.
    pub scenes: Vec<Scene>,
}

impl Default for Lecture {
    fn default() -> Self {
        Self {
            title: "My lecture".to_owned(),
            scenes: Vec::new(),
        }
    }
}

impl Lecture {
    /// The id of a lecture's sequence.
    pub const ID: &'static str = "lecture";

    /// The scenes as a sequence, if there are any.
    pub fn sequence(&self) -> Option<Sequence> {
        (!self.scenes.is_empty()).then(|| Sequence::new(Self::ID, &self.title, self.scenes.clone()))
    }

    /// The lecture with what a damaged store could hold put right: scenes whose link does
    /// not open, or with texts too long, left out; at most [`MAX_SCENES`].
    #[must_use]
    pub fn sanitized(self) -> Self {
        let title: String = self.title.chars().take(MAX_TEXT).collect();
        let scenes = self
            .scenes
            .into_iter()
            .filter(|s| {
                Sequence::new(Self::ID, "t", vec![s.clone()])
                    .validate()
                    .is_ok()
            })
            .take(MAX_SCENES)
            .collect();
        Self { title, scenes }
    }

    /// Renames the lecture (cut to [`MAX_TEXT`] characters).
    pub fn set_title(&mut self, title: &str) {
        self.title = title.chars().take(MAX_TEXT).collect();
    }

    /// Adds `scene` as the last scene (false if the lecture is full).
    pub fn add(&mut self, scene: Scene) -> bool {
        if self.scenes.len() >= MAX_SCENES {
            return false;
        }
        self.scenes.push(scene);
        true
    }

    /// Moves scene `i` one place earlier (`up`) or later.
    pub fn move_scene(&mut self, i: usize, up: bool) {
        let n = self.scenes.len();
        let j = if up {
            i.checked_sub(1)
        } else {
            (i + 1 < n).then_some(i + 1)
        };
        if let Some(j) = j.filter(|_| i < n) {
            self.scenes.swap(i, j);
        }
    }

    /// Removes scene `i`.
    pub fn remove_scene(&mut self, i: usize) {
        if i < self.scenes.len() {
            self.scenes.remove(i);
        }
    }

    /// The lecture as a scene file (JSON), if it has scenes.
    pub fn export(&self) -> Option<String> {
        self.sequence().map(|s| s.to_json())
    }

    /// The lecture as a link (`scenes=CODE&step=1`), if it has scenes.
    pub fn link(&self) -> Option<String> {
        self.sequence()
            .map(|s| format!("scenes={}&step=1", s.to_code()))
    }

    /// Replaces the scenes by a scene file's sequence; on error nothing changes. Returns
    /// how many scenes were read.
    pub fn import(&mut self, text: &str) -> Result<usize, SceneError> {
        let seq = Sequence::from_json(text)?;
        let n = seq.scenes.len();
        *self = Self {
            title: seq.title,
            scenes: seq.scenes,
        };
        Ok(n)
    }
}
