//! The page embedded in another (a course page, a slide deck): the compact layout a link
//! asks for with `embed=1`, and the messages a parent page sends it with `postMessage`
//! and the ones it sends back. No UI and no browser here: the page's listener
//! (`ui::embed`, web only) hands each message's JSON to [`ParentRequest::parse`] and posts
//! what [`Session::handle`](super::Session::handle) and [`Said`] give back.
//!
//! Every message is a JSON object with a `"hydroservo"` field naming it, so that a page
//! that also talks to other frames can tell them apart:
//!
//! | parent → page | does |
//! |---|---|
//! | `{"hydroservo":"set","settings":{"v":0.03,"h":2e-5}}` | sets these keys of the link (SI units; any of `order h v x0 start manual k t zeta method dt rk4 duration command tab view axes mode`), all or none |
//! | `{"hydroservo":"link","link":"lesson=critical-x0&step=2"}` | opens a whole link, as the address bar would |
//! | `{"hydroservo":"play"}`, `"pause"`, `"step"`, `"restart"` | the time controls |
//! | `{"hydroservo":"report"}` | asks for the page's report |
//!
//! Each may carry an `"id"` (any JSON value), given back in its reply:
//! `{"hydroservo":"reply","id":…,"ok":true,"report":{…}}`, or `"ok":false` with
//! `"error"` saying what was wrong. The page also sends, unasked,
//! `{"hydroservo":"event","event":"ready","report":{…}}` once it has drawn its first frame,
//! `{"event":"fate","fate":"converged","words":"…"}` when the run's fate changes and
//! `{"event":"answered","right":true,"words":"…"}` when a lesson's question is answered.

use serde_json::Value;

pub use super::view::Embed;
use super::{LinkError, Session};

/// Why a parent page's message was refused (its reply says it as `"error"`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmbedError {
    /// Longer than [`MAX_MESSAGE_BYTES`].
    #[error("a message of {bytes} bytes; at most {MAX_MESSAGE_BYTES}")]
    TooLong {
        /// The message's length.
        bytes: usize,
    },
    /// `"hydroservo"` is not a string.
    #[error("\"hydroservo\" must name the request, as a string")]
    Unnamed,
    /// A request this page does not know.
    #[error("unknown request “{0}”: set, link, play, pause, step, restart or report")]
    Unknown(String),
    /// `set` without its object of settings.
    #[error("\"set\" needs \"settings\": an object of link keys")]
    NoSettings,
    /// A setting's value neither a number, a string nor a boolean.
    #[error("setting “{0}” must be a number or a string")]
    NotAValue(String),
    /// `link` without the link's text.
    #[error("\"link\" needs \"link\": the link's text")]
    NoLink,
    /// The settings were refused (nothing was changed).
    #[error("{0}")]
    Set(#[from] LinkError),
    /// The link opened, but said what it could not use: the view's notice.
    #[error("{0}")]
    Link(String),
    /// Play or pause outside the live view.
    #[error("play and pause are for the live view (mode=live)")]
    NotLive,
}

/// A parent page's request.
#[derive(Debug, Clone, PartialEq)]
pub enum ParentRequest {
    /// Set these link keys (key, value as the link writes it).
    Set(Vec<(String, String)>),
    /// Open this link.
    Link(String),
    /// Play the live run.
    Play,
    /// Pause it.
    Pause,
    /// One step of the integrator.
    Step,
    /// Start again from x0.
    Restart,
    /// Send the report.
    Report,
}

/// A request with the `id` to give back in its reply.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// The parent's id of the request (`null` if it gave none).
    pub id: Value,
    /// What it asks.
    pub request: ParentRequest,
}

/// Most bytes of a message read (a link or a few settings are far shorter).
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024;

impl ParentRequest {
    /// Reads a message's JSON. `Ok(None)`: not a message for this page (no `"hydroservo"`
    /// field: another frame's message), ignored; `Err`: one for it that cannot be
    /// carried out, with the reason and the id to answer.
    pub fn parse(text: &str) -> Result<Option<Message>, (Value, EmbedError)> {
        if text.len() > MAX_MESSAGE_BYTES {
            return Err((Value::Null, EmbedError::TooLong { bytes: text.len() }));
        }
        let Ok(value) = serde_json::from_str::<Value>(text) else {
            return Ok(None);
        };
        let Some(kind) = value.get("hydroservo") else {
            return Ok(None);
        };
        let id = value.get("id").cloned().unwrap_or(Value::Null);
        let fail = |why: EmbedError| Err((id.clone(), why));
        let Some(kind) = kind.as_str() else {
            return fail(EmbedError::Unnamed);
        };
        let request = match kind {
            "set" => {
                let Some(map) = value.get("settings").and_then(Value::as_object) else {
                    return fail(EmbedError::NoSettings);
                };
                let mut pairs = Vec::new();
                for (k, v) in map {
                    let text = match v {
                        Value::String(s) => s.clone(),
                        Value::Number(n) => n.to_string(),
                        Value::Bool(b) => b.to_string(),
                        _ => return fail(EmbedError::NotAValue(k.clone())),
                    };
                    pairs.push((k.clone(), text));
                }
                ParentRequest::Set(pairs)
            }
            "link" => match value.get("link").and_then(Value::as_str) {
                Some(link) => ParentRequest::Link(link.to_owned()),
                None => return fail(EmbedError::NoLink),
            },
            "play" => ParentRequest::Play,
            "pause" => ParentRequest::Pause,
            "step" => ParentRequest::Step,
            "restart" => ParentRequest::Restart,
            "report" => ParentRequest::Report,
            // The page's own replies and events, echoed back by a parent that forwards
            // everything: not requests.
            "reply" | "event" => return Ok(None),
            other => return fail(EmbedError::Unknown(other.to_owned())),
        };
        Ok(Some(Message { id, request }))
    }
}

/// A string as JSON (quoted, escaped).
fn quoted(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| "\"\"".to_owned())
}

/// The reply to a request, as JSON text: `ok` with the report (`report`, the page's own,
/// already JSON), or the error. Written as text rather than through a JSON value, so
/// that the report's types are serialised once, the way the page already does.
pub fn reply(id: &Value, outcome: Result<(), EmbedError>, report: &str) -> String {
    match outcome {
        Ok(()) => format!(r#"{{"hydroservo":"reply","id":{id},"ok":true,"report":{report}}}"#),
        Err(error) => format!(
            r#"{{"hydroservo":"reply","id":{id},"ok":false,"error":{}}}"#,
            quoted(&error.to_string())
        ),
    }
}

/// What the page says unasked to its parent.
#[derive(Debug, Clone, PartialEq)]
pub enum Said {
    /// The first frame is drawn.
    Ready,
    /// The run's fate changed: `converged`, `diverged` or `undecided`, and in words.
    Fate(&'static str, String),
    /// A lesson's question was answered: right or not, and the verdict in words.
    Answered(bool, String),
}

impl Said {
    /// The event's message as JSON text (`report`, already JSON, goes with `ready`).
    pub fn message(&self, report: &str) -> String {
        match self {
            Self::Ready => {
                format!(r#"{{"hydroservo":"event","event":"ready","report":{report}}}"#)
            }
            Self::Fate(fate, words) => format!(
                r#"{{"hydroservo":"event","event":"fate","fate":{},"words":{}}}"#,
                quoted(fate),
                quoted(words)
            ),
            Self::Answered(right, words) => format!(
                r#"{{"hydroservo":"event","event":"answered","right":{right},"words":{}}}"#,
                quoted(words)
            ),
        }
    }
}

impl Session {
    /// Carries out a parent page's request; `Err` says why it could not be (nothing is
    /// changed then). A report is the caller's to add to the reply.
    pub fn handle(&mut self, request: &ParentRequest) -> Result<(), EmbedError> {
        match request {
            ParentRequest::Set(pairs) => {
                let text = form_urlencoded::Serializer::new(String::new())
                    .extend_pairs(pairs)
                    .finish();
                Ok(self.set_link_keys(&text)?)
            }
            ParentRequest::Link(link) => {
                self.open_link(link);
                match self.view().notice() {
                    Some(notice) => Err(EmbedError::Link(notice.to_owned())),
                    None => Ok(()),
                }
            }
            ParentRequest::Play | ParentRequest::Pause => {
                let want = *request == ParentRequest::Play;
                if self.view().prefs().mode != super::ViewMode::Live {
                    return Err(EmbedError::NotLive);
                }
                if self.bench().run().playing() != want {
                    self.toggle_play();
                }
                Ok(())
            }
            ParentRequest::Step => {
                self.bench_mut().step();
                Ok(())
            }
            ParentRequest::Restart => {
                self.restart();
                Ok(())
            }
            ParentRequest::Report => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::Settings;
    use serde_json::json;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn message(text: &str) -> Message {
        ParentRequest::parse(text)
            .expect("a request")
            .expect("for this page")
    }

    #[test]
    fn messages_are_read_with_their_id() {
        let m = message(r#"{"hydroservo":"set","id":7,"settings":{"v":0.03,"h":"2e-5"}}"#);
        assert_eq!(m.id, json!(7));
        assert_eq!(
            m.request,
            ParentRequest::Set(vec![
                ("h".to_owned(), "2e-5".to_owned()),
                ("v".to_owned(), "0.03".to_owned())
            ])
        );
        assert_eq!(
            message(r#"{"hydroservo":"pause"}"#).request,
            ParentRequest::Pause
        );
        assert_eq!(message(r#"{"hydroservo":"pause"}"#).id, Value::Null);
        assert_eq!(
            message(r#"{"hydroservo":"link","link":"tab=time"}"#).request,
            ParentRequest::Link("tab=time".to_owned())
        );
    }

    /// Another frame's message, or the page's own echoed back, is no request; a message
    /// for the page that cannot be carried out says why, with its id.
    #[test]
    fn foreign_messages_are_ignored_and_bad_ones_refused() {
        for text in [
            "not json",
            r#"{"type":"resize"}"#,
            r"[1,2]",
            r#"{"hydroservo":"reply","ok":true}"#,
        ] {
            assert_eq!(ParentRequest::parse(text), Ok(None), "{text}");
        }
        for (text, says) in [
            (
                r#"{"hydroservo":"jump","id":"a"}"#,
                "unknown request “jump”",
            ),
            (r#"{"hydroservo":"set","id":"a"}"#, "needs \"settings\""),
            (
                r#"{"hydroservo":"set","id":"a","settings":{"h":[1]}}"#,
                "“h” must be",
            ),
            (r#"{"hydroservo":"link","id":"a"}"#, "needs \"link\""),
            (r#"{"hydroservo":3,"id":"a"}"#, "as a string"),
        ] {
            let (id, why) = ParentRequest::parse(text).expect_err(text);
            assert_eq!(id, json!("a"));
            assert!(why.to_string().contains(says), "{text}: {why}");
        }
        let huge = format!(r#"{{"hydroservo":"link","link":"{}"}}"#, "a".repeat(70_000));
        assert!(ParentRequest::parse(&huge).is_err());
    }

    /// Contract: `set` changes the named keys and nothing else, or, when one is bad,
    /// nothing at all, saying which key was wrong.
    #[test]
    fn set_changes_all_the_keys_or_none() {
        let mut s = Session::new(Settings::default());
        let before = *s.bench().settings();
        s.handle(&ParentRequest::Set(vec![
            ("v".to_owned(), "0.03".to_owned()),
            ("x0".to_owned(), "6e-5".to_owned()),
        ]))
        .expect("valid keys");
        let after = *s.bench().settings();
        assert_eq!((after.v, after.x0), (0.03, 6e-5));
        assert_eq!(after.h, before.h);
        let err = s
            .handle(&ParentRequest::Set(vec![
                ("h".to_owned(), "3e-5".to_owned()),
                ("v".to_owned(), "abc".to_owned()),
            ]))
            .expect_err("a bad value");
        assert!(matches!(err, EmbedError::Set(_)), "{err:?}");
        let err = err.to_string();
        assert!(err.contains('v') && err.contains("abc"), "{err}");
        assert_eq!(*s.bench().settings(), after, "nothing changed");
        let err = s
            .handle(&ParentRequest::Set(vec![(
                "colour".to_owned(),
                "red".to_owned(),
            )]))
            .expect_err("an unknown key");
        assert!(err.to_string().contains("colour"), "{err}");
    }

    #[test]
    fn play_pause_step_and_restart_drive_the_run() {
        let mut s = Session::new(Settings::default());
        s.handle(&ParentRequest::Pause).unwrap();
        assert!(!s.bench().run().playing());
        let t = s.bench().run().time();
        s.handle(&ParentRequest::Step).unwrap();
        assert!(s.bench().run().time() > t);
        s.handle(&ParentRequest::Play).unwrap();
        assert!(s.bench().run().playing());
        s.handle(&ParentRequest::Restart).unwrap();
        assert_eq!(s.bench().run().time(), 0.0);
        // A link with an unknown key opens the rest and says what it left out.
        let err = s
            .handle(&ParentRequest::Link("v=0.025&colour=red".to_owned()))
            .expect_err("a refused key");
        assert!(
            matches!(&err, EmbedError::Link(words) if words.contains("colour")),
            "{err}"
        );
        assert_eq!(s.bench().settings().v, 0.025);
    }

    #[test]
    fn replies_and_events_name_themselves() {
        let read = |text: String| -> Value { serde_json::from_str(&text).expect("JSON") };
        let r = read(reply(&json!(3), Ok(()), r#"{"tab":"time"}"#));
        assert_eq!(r["hydroservo"], "reply");
        assert_eq!((r["id"].clone(), r["ok"].clone()), (json!(3), json!(true)));
        assert_eq!(r["report"]["tab"], "time");
        let r = read(reply(&Value::Null, Err(EmbedError::NoLink), "null"));
        assert_eq!(
            (r["ok"].clone(), r["error"].clone()),
            (
                json!(false),
                json!("\"link\" needs \"link\": the link's text")
            )
        );
        let e = read(Said::Fate("diverged", "Fate: grows".to_owned()).message("null"));
        assert_eq!(
            (e["event"].clone(), e["fate"].clone()),
            (json!("fate"), json!("diverged"))
        );
        let e = read(Said::Answered(true, "Right.".to_owned()).message("null"));
        assert_eq!(e["right"], json!(true));
        let e = read(Said::Ready.message(r#"{"frames":2}"#));
        assert_eq!(e["report"]["frames"], json!(2));
    }

    /// Contract: `embed=1` in a link embeds the page (the control panel only with
    /// `controls=1`), the page's own link keeps it, and `embed=0` shows the whole page.
    #[test]
    fn embed_is_a_key_of_the_link() {
        let mut s = Session::new(Settings::default());
        assert_eq!(s.view().embed(), None);
        s.open_link("v=0.03&embed=1&tab=time");
        assert_eq!(s.view().embed(), Some(Embed { controls: false }));
        assert_eq!(s.view().notice(), None);
        assert!(s.link().contains("embed=1"), "{}", s.link());
        assert!(!s.link().contains("controls"), "{}", s.link());
        s.open_link("v=0.02&controls=1");
        assert_eq!(
            s.view().embed(),
            Some(Embed { controls: true }),
            "kept, panel shown"
        );
        assert!(s.link().ends_with("&embed=1&controls=1"), "{}", s.link());
        s.open_link(&s.link());
        assert_eq!(
            s.view().embed(),
            Some(Embed { controls: true }),
            "its own link"
        );
        s.open_link("embed=0");
        assert_eq!(s.view().embed(), None);
        s.open_link("embed=maybe");
        assert!(s.view().notice().is_some_and(|n| n.contains("embed")));
    }
}
