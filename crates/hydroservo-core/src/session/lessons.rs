//! The app's lessons: scene sequences (`crates/hydroservo-core/lessons/*.json`, the format of
//! [`super::scene`]) built into the app, in the order of the model's progression: the
//! backlash alone, the second-order loop, the third-order loop, the paper's figures, the
//! loop following a command.
//!
//! They are data, the same kind of file a lecturer exports; `tests/lessons.rs` checks that
//! each reads, that every step opens its scenario and view, and that every question has an
//! answer from the model.

use std::sync::OnceLock;

use super::scene::{SceneError, Sequence};

/// The lesson files, in order (file name, text).
const FILES: [(&str, &str); 5] = [
    (
        "1-backlash.json",
        include_str!("../../lessons/1-backlash.json"),
    ),
    (
        "2-second-order.json",
        include_str!("../../lessons/2-second-order.json"),
    ),
    (
        "3-third-order.json",
        include_str!("../../lessons/3-third-order.json"),
    ),
    ("4-paper.json", include_str!("../../lessons/4-paper.json")),
    (
        "5-command.json",
        include_str!("../../lessons/5-command.json"),
    ),
];

/// Each lesson file read: its name and the sequence, or why it cannot be used.
pub fn read_all() -> Vec<(&'static str, Result<Sequence, SceneError>)> {
    FILES
        .iter()
        .map(|(name, text)| (*name, Sequence::from_json(text)))
        .collect()
}

/// The lessons, in order (a file that does not read is left out; the tests make sure
/// there is none).
pub fn all() -> &'static [Sequence] {
    static LESSONS: OnceLock<Vec<Sequence>> = OnceLock::new();
    LESSONS.get_or_init(|| {
        read_all()
            .into_iter()
            .filter_map(|(name, r)| {
                r.map_err(|e| log::error!("lesson {name} is left out: {e}"))
                    .ok()
            })
            .collect()
    })
}

/// The lesson with this id.
pub fn find(id: &str) -> Option<&'static Sequence> {
    all().iter().find(|s| s.id == id)
}
