//! Scenes and sequences of scenes: the app put in a state for a reason, with words.
//!
//! A [`Scene`] is a scenario and a view (as a link, the app's own format: see
//! [`super::link`]), the 3D camera, which panels are shown, a caption with details on
//! demand, and maybe a question that the student answers before the run is shown. A
//! [`Sequence`] is scenes in order: a lesson of the app ([`super::lessons`]) or a
//! lecturer's own, which is the same kind of thing, read and written by the same codec:
//! - as a JSON file ([`Sequence::to_json`], [`Sequence::from_json`]), the format of
//!   `crates/hydroservo-core/lessons/*.json`;
//! - as one link (`#scenes=CODE`): the compact JSON, deflated and in URL-safe base64
//!   ([`Sequence::to_code`], [`Sequence::from_code`]).
//!
//! Whatever is read is checked before it is used: a malformed file or link gives a
//! [`SceneError`] that says where and what, and nothing of the current work is touched.

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use super::choice::Pace;
use super::link::{Link, LinkError};
use super::phase::Camera;
use super::pinned::FigureSet;

/// The `format` of a scene file: its name and version.
pub const FORMAT: &str = "hydroservo-scenes/1";

/// The most scenes a sequence holds.
pub const MAX_SCENES: usize = 64;

/// The longest text (characters) of a title, caption, details or question.
pub const MAX_TEXT: usize = 4000;

/// The most bytes a scene code inflates to (a sequence of [`MAX_SCENES`] long scenes
/// fits easily; more is a damaged or hostile link).
const MAX_INFLATED: usize = 1 << 20;

/// Which side panels a scene shows (a step hides what it does not need).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct Panels {
    /// The control panel (the settings).
    pub controls: bool,
    /// The readouts under the settings (critical values, limit cycle).
    pub readouts: bool,
}

impl Default for Panels {
    fn default() -> Self {
        Self {
            controls: true,
            readouts: true,
        }
    }
}

impl Panels {
    /// Whether these are the defaults (every panel shown).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// What a question asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ask {
    /// The run's fate: dies out, settles on a cycle, or grows.
    Fate,
    /// A number, in the unit of `quantity`.
    Number {
        /// The quantity asked for.
        quantity: Quantity,
    },
    /// The boundary between decay and growth: the student sets x0 where they think the
    /// critical x0 is.
    Boundary,
    /// What causes a finding: one of the finding's candidate causes.
    Cause {
        /// The finding asked about.
        finding: Finding,
    },
}

/// A finding of the reproduction whose cause a question asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finding {
    /// Table 4 agrees with the model to 0.03 µm up to its first minimum and departs by
    /// up to a few µm after it.
    Table4AfterMinimum,
}

/// A cause a student may name for a finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cause {
    /// The paper's K, ζ or T2 a little other than the values tried.
    Parameters,
    /// The integrator's error, growing with time.
    Integrator,
    /// The rows printed at other instants than their labels.
    OutputClock,
}

impl Finding {
    /// The causes offered, in the order offered.
    pub fn causes(self) -> &'static [Cause] {
        match self {
            Self::Table4AfterMinimum => &[Cause::Parameters, Cause::Integrator, Cause::OutputClock],
        }
    }
}

impl Cause {
    /// The words for it.
    pub fn label(self) -> &'static str {
        match self {
            Self::Parameters => "K, ζ or T2 are a little other than the values used",
            Self::Integrator => "the integrator's error grows with time",
            Self::OutputClock => "the rows were printed at other times than their labels",
        }
    }
}

/// Something drawn over the x(t) plot of a scene once its question is answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Overlay {
    /// Table 4's rows at their labels and where the paper's program printed them.
    Table4,
}

/// A number a question may ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The second-order limit cycle's amplitude A, in units of h.
    CycleAmplitude,
    /// The second-order limit cycle's period, in ms.
    CyclePeriod,
    /// The third-order critical amplitude A*, in units of h.
    CriticalAmplitude,
    /// The third-order critical x0, in units of h.
    CriticalX0,
    /// A ramp command's following error x_a − x once the loop follows, in µm.
    FollowingError,
}

impl Quantity {
    /// The unit the answer is given in, as shown.
    pub fn unit(self) -> &'static str {
        match self {
            Self::CyclePeriod => "ms",
            Self::FollowingError => "µm",
            Self::CycleAmplitude | Self::CriticalAmplitude | Self::CriticalX0 => "× h",
        }
    }

    /// Whether the answer may be negative or zero (an error with its sign); the others
    /// are sizes, positive.
    pub fn signed(self) -> bool {
        matches!(self, Self::FollowingError)
    }
}

/// A question of a scene: the words, and what it asks for.
///
/// In a file it is one flat object: `{"prompt": …, "kind": "fate" | "number" |
/// "boundary"}`, with `"quantity": …` for a number.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "QuestionFile", into = "QuestionFile")]
pub struct Question {
    /// The question as the student reads it.
    pub prompt: String,
    /// What is asked for.
    pub ask: Ask,
}

/// The kinds of [`Ask`], as a file names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum AskKind {
    Fate,
    Number,
    Boundary,
    Cause,
}

/// A [`Question`] as written in a file. (A flattened, internally tagged [`Ask`] would say
/// the same, but serde reads that through a buffer of every field, which cost the page
/// 20 KB of wasm.)
#[derive(Serialize, Deserialize)]
struct QuestionFile {
    prompt: String,
    kind: AskKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    quantity: Option<Quantity>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    finding: Option<Finding>,
}

/// Why a question written in a file is not one (serde reports it with its place).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum QuestionError {
    /// A number question that does not say which number.
    #[error("a question of kind “number” needs a “quantity”")]
    NeedsQuantity,
    /// A quantity given to a question that asks for no number.
    #[error("only a question of kind “number” has a “quantity”")]
    QuantityWithoutNumber,
    /// A cause question that does not say of which finding.
    #[error("a question of kind “cause” needs a “finding”")]
    NeedsFinding,
    /// A finding given to a question that asks for no cause.
    #[error("only a question of kind “cause” has a “finding”")]
    FindingWithoutCause,
}

impl TryFrom<QuestionFile> for Question {
    type Error = QuestionError;

    fn try_from(f: QuestionFile) -> Result<Self, QuestionError> {
        let ask = match (f.kind, f.quantity, f.finding) {
            (AskKind::Fate, None, None) => Ask::Fate,
            (AskKind::Boundary, None, None) => Ask::Boundary,
            (AskKind::Number, Some(quantity), None) => Ask::Number { quantity },
            (AskKind::Cause, None, Some(finding)) => Ask::Cause { finding },
            (AskKind::Number, None, _) => return Err(QuestionError::NeedsQuantity),
            (AskKind::Cause, _, None) => return Err(QuestionError::NeedsFinding),
            (_, Some(_), _) => return Err(QuestionError::QuantityWithoutNumber),
            (_, _, Some(_)) => return Err(QuestionError::FindingWithoutCause),
        };
        Ok(Self {
            prompt: f.prompt,
            ask,
        })
    }
}

impl From<Question> for QuestionFile {
    fn from(q: Question) -> Self {
        let (kind, quantity, finding) = match q.ask {
            Ask::Fate => (AskKind::Fate, None, None),
            Ask::Boundary => (AskKind::Boundary, None, None),
            Ask::Number { quantity } => (AskKind::Number, Some(quantity), None),
            Ask::Cause { finding } => (AskKind::Cause, None, Some(finding)),
        };
        Self {
            prompt: q.prompt,
            kind,
            quantity,
            finding,
        }
    }
}

/// One scene: a scenario and view, with words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// A short title.
    pub title: String,
    /// Two to four sentences shown with the scene.
    pub caption: String,
    /// More, shown on demand.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub details: String,
    /// The scenario and view as a link fragment (the app's keys, see [`super::link`]).
    pub link: String,
    /// The 3D view's camera, if the scene sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<Camera>,
    /// The panels shown.
    #[serde(default, skip_serializing_if = "Panels::is_default")]
    pub panels: Panels,
    /// A figure of the paper pinned beside the run, if the scene shows one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pin: Option<FigureSet>,
    /// The live run's pace, if the scene sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pace: Option<Pace>,
    /// A question answered before the run is shown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub question: Option<Question>,
    /// What the x(t) plot draws over the run once the question is answered.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlay: Option<Overlay>,
}

/// Scenes in order: a lesson, or a lecturer's sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sequence {
    /// Always [`FORMAT`].
    pub format: String,
    /// A short name, letters, digits and `-` (the `lesson=` key of a link).
    pub id: String,
    /// The title.
    pub title: String,
    /// What the sequence is about, in one or two sentences.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub summary: String,
    /// The scenes (at least one, at most [`MAX_SCENES`]).
    pub scenes: Vec<Scene>,
}

/// Why a scene file or link cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// Not JSON, or not the shape of a scene file.
    #[error("the scene file is not valid: {message} (line {line}, column {column})")]
    Json {
        /// What serde found.
        message: String,
        /// Where (1-based).
        line: usize,
        /// Where (1-based).
        column: usize,
    },
    /// JSON of something else.
    #[error("the file is not a hydroservo scene file: its format is “{0}”, expected “{FORMAT}”")]
    Format(String),
    /// No scenes, or too many.
    #[error("a sequence has 1 to {MAX_SCENES} scenes; this one has {0}")]
    Count(usize),
    /// The id is empty or has other characters than letters, digits and `-`.
    #[error("the sequence's id “{0}” must be 1 to 40 letters, digits or “-”")]
    Id(String),
    /// A text too long.
    #[error("scene {scene}: its {field} is longer than {MAX_TEXT} characters")]
    TooLong {
        /// The scene (1-based; 0 for the sequence's own title and summary).
        scene: usize,
        /// Which text.
        field: &'static str,
    },
    /// A scene's link does not open as it is.
    #[error("scene {scene}: {error}")]
    Link {
        /// The scene (1-based).
        scene: usize,
        /// What is wrong with its link.
        error: LinkError,
    },
    /// A camera with a value that is not finite, or a zoom ≤ 0.
    #[error("scene {0}: its camera has a value that is not a finite number")]
    Camera(usize),
    /// A scene link's code that is not base64 of deflated JSON.
    #[error("the scenes in the link are damaged ({0})")]
    Code(&'static str),
}

impl Sequence {
    /// A sequence of `scenes` (the format set).
    pub fn new(id: &str, title: &str, scenes: Vec<Scene>) -> Self {
        Self {
            format: FORMAT.to_owned(),
            id: id.to_owned(),
            title: title.to_owned(),
            summary: String::new(),
            scenes,
        }
    }

    /// Checks what a reader of this sequence relies on: the format, 1 to [`MAX_SCENES`]
    /// scenes, an id of letters, digits and `-`, texts of at most [`MAX_TEXT`]
    /// characters, every scene's link opening strictly ([`Link::parse`]), finite cameras.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.format != FORMAT {
            return Err(SceneError::Format(self.format.clone()));
        }
        if self.scenes.is_empty() || self.scenes.len() > MAX_SCENES {
            return Err(SceneError::Count(self.scenes.len()));
        }
        let id_ok = !self.id.is_empty()
            && self.id.len() <= 40
            && self
                .id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-');
        if !id_ok {
            return Err(SceneError::Id(self.id.clone()));
        }
        let long = |t: &str| t.chars().count() > MAX_TEXT;
        for (field, text) in [("title", &self.title), ("summary", &self.summary)] {
            if long(text) {
                return Err(SceneError::TooLong { scene: 0, field });
            }
        }
        for (i, s) in self.scenes.iter().enumerate() {
            let n = i + 1;
            let prompt = s.question.as_ref().map_or("", |q| q.prompt.as_str());
            for (field, text) in [
                ("title", s.title.as_str()),
                ("caption", s.caption.as_str()),
                ("details", s.details.as_str()),
                ("link", s.link.as_str()),
                ("question", prompt),
            ] {
                if long(text) {
                    return Err(SceneError::TooLong { scene: n, field });
                }
            }
            Link::parse(&s.link, &Link::default())
                .map_err(|error| SceneError::Link { scene: n, error })?;
            if let Some(c) = s.camera {
                let finite = [c.yaw, c.pitch, c.zoom].iter().all(|v| v.is_finite());
                if !finite || c.zoom <= 0.0 {
                    return Err(SceneError::Camera(n));
                }
            }
        }
        Ok(())
    }

    /// The sequence as a JSON file (pretty, the format of `crates/hydroservo-core/lessons/*.json`).
    pub fn to_json(&self) -> String {
        // A sequence is plain strings, numbers and enums: it always serializes.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Reads a sequence from a JSON file and checks it ([`Self::validate`]).
    pub fn from_json(text: &str) -> Result<Self, SceneError> {
        let seq: Self = serde_json::from_str(text).map_err(|e| SceneError::Json {
            message: e.to_string(),
            line: e.line(),
            column: e.column(),
        })?;
        seq.validate()?;
        Ok(seq)
    }

    /// The sequence as one link value (`scenes=` of a link): its compact JSON, deflated,
    /// in URL-safe base64 without padding.
    pub fn to_code(&self) -> String {
        let json = serde_json::to_vec(self).unwrap_or_default();
        let packed = miniz_oxide::deflate::compress_to_vec(&json, 9);
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(packed)
    }

    /// Reads a sequence from a link value made by [`Self::to_code`], and checks it.
    pub fn from_code(code: &str) -> Result<Self, SceneError> {
        let packed = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(code.trim().trim_end_matches('='))
            .map_err(|_| SceneError::Code("not URL-safe base64"))?;
        let json = miniz_oxide::inflate::decompress_to_vec_with_limit(&packed, MAX_INFLATED)
            .map_err(|_| SceneError::Code("not deflated data, or too large"))?;
        let text = std::str::from_utf8(&json).map_err(|_| SceneError::Code("not UTF-8"))?;
        Self::from_json(text)
    }
}

#[cfg(test)]
mod tests;
