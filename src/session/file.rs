//! Files that arrive in the app: dropped on the window, chosen in a file dialog, or text
//! pasted in. The platform reads them (the UI's `files` module: at once natively, later
//! in the browser); the session takes each in ([`super::Session::receive`]) by its
//! [`FileKind`], and says what became of it, with a typed reason when it was refused.

use super::scene::SceneError;
use crate::sim::fit::DataError;

/// What a file is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A measured response, for the Fit to data view (CSV).
    Record,
    /// A lecturer's scene file (JSON, `hydroservo-scenes/1`).
    Scenes,
}

impl FileKind {
    /// The name endings of records (case-insensitive).
    pub const RECORD_EXTENSIONS: [&'static str; 3] = ["csv", "txt", "tsv"];

    /// The kind of a file dropped on the window, by its name: a record if it ends in
    /// `.csv`, `.txt` or `.tsv`, else a scene file.
    pub fn of_name(name: &str) -> Self {
        let record = std::path::Path::new(name).extension().is_some_and(|e| {
            Self::RECORD_EXTENSIONS
                .iter()
                .any(|x| e.eq_ignore_ascii_case(x))
        });
        if record { Self::Record } else { Self::Scenes }
    }
}

/// A file that arrived: its name, what it is for, and its bytes or why they could not be
/// read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Arrived {
    /// The file's name (or words for pasted text).
    pub name: String,
    /// What it is for.
    pub kind: FileKind,
    /// Its contents.
    pub contents: Result<Vec<u8>, ReadError>,
}

/// Why a file's contents could not be had.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// The system or the browser could not read it (their words).
    #[error("it could not be read ({0})")]
    Unreadable(String),
    /// Its bytes are not UTF-8 text.
    #[error("it is not UTF-8 text")]
    NotText,
}

/// Why a record was not loaded (what was loaded before stays).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The file could not be read.
    #[error("{0}")]
    Read(#[from] ReadError),
    /// The file was read, but is not a record (the line and the problem).
    #[error("{0}")]
    Data(#[from] DataError),
}

/// Why a scene file was not imported (the lecture is unchanged).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// The file could not be read.
    #[error("{0}")]
    Read(#[from] ReadError),
    /// The file was read, but is not a scene file that can be used.
    #[error("{0}")]
    Scene(#[from] SceneError),
}

/// What became of a file taken in.
#[derive(Debug, Clone, PartialEq)]
pub enum Received {
    /// A record: loaded into the Fit to data view (its samples), or refused there.
    Record(Result<usize, RecordError>),
    /// A scene file: imported as the lecture (its scenes), or refused.
    Scenes(Result<usize, ImportError>),
}

impl Arrived {
    /// The contents as text, for a scene file.
    pub fn text(self) -> Result<String, ReadError> {
        String::from_utf8(self.contents?).map_err(|_| ReadError::NotText)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: a file's kind is read off its name's ending, whatever its case.
    #[test]
    fn the_kind_is_the_name_ending() {
        for name in ["run.csv", "RUN.CSV", "a.b.txt", "x.Tsv"] {
            assert_eq!(FileKind::of_name(name), FileKind::Record, "{name}");
        }
        for name in ["lecture.json", "csv", "notes", "run.csv.json", ""] {
            assert_eq!(FileKind::of_name(name), FileKind::Scenes, "{name}");
        }
    }

    /// Contract: bytes that are not UTF-8 are refused as such, a read failure keeps the
    /// platform's words.
    #[test]
    fn text_or_why_not() {
        let file = |contents| Arrived {
            name: "f.json".into(),
            kind: FileKind::Scenes,
            contents,
        };
        assert_eq!(file(Ok(b"{}".to_vec())).text(), Ok("{}".to_owned()));
        assert_eq!(file(Ok(vec![0xff, 0xfe])).text(), Err(ReadError::NotText));
        let e = file(Err(ReadError::Unreadable("permission denied".into())))
            .text()
            .unwrap_err();
        assert_eq!(e.to_string(), "it could not be read (permission denied)");
    }
}
