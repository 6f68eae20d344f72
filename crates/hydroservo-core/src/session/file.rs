//! Files that arrive in the app: dropped on the window, chosen in a file dialog, or text
//! pasted in. The platform reads them (the UI's `files` module: at once natively, later
//! in the browser); the session takes each in ([`super::Session::receive`]) by its
//! [`FileKind`], and says what became of it, with a typed reason when it was refused.

use super::scene::SceneError;
use crate::fit::DataError;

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

    /// The most bytes a file of this kind may have: a record of
    /// [`crate::fit::MAX_SAMPLES`] rows of two long numbers fits in 64 MiB, a scene
    /// file of [`super::scene::MAX_SCENES`] scenes of the longest texts in 8 MiB. A larger
    /// file is refused before it is read, so that a mistaken drop (a video, a disk image)
    /// cannot exhaust the page's memory.
    pub fn max_bytes(self) -> u64 {
        match self {
            Self::Record => 64 << 20,
            Self::Scenes => 8 << 20,
        }
    }

    /// `Ok` if a file of `bytes` may be read as this kind, else why not.
    pub fn check_size(self, bytes: u64) -> Result<(), ReadError> {
        let limit = self.max_bytes();
        if bytes > limit {
            Err(ReadError::TooLarge { bytes, limit })
        } else {
            Ok(())
        }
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
    /// Its bytes are not text (UTF-8, or UTF-16 with a byte-order mark).
    #[error("it is not UTF-8 or UTF-16 text")]
    NotText,
    /// It is larger than a file of its kind may be ([`FileKind::max_bytes`]).
    #[error("it is {} MB, more than the {} MB a file of this kind may be", mb(*bytes), mb(*limit))]
    TooLarge {
        /// Its size.
        bytes: u64,
        /// The most its kind may have.
        limit: u64,
    },
}

/// Bytes in MB (10^6), to one decimal.
fn mb(bytes: u64) -> String {
    format!("{:.1}", bytes as f64 / 1e6)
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
    /// The contents as text, for a scene file: UTF-8, or UTF-16 with a byte-order mark
    /// ([`crate::fit::decode_text`]). (Its size is checked where every file is taken
    /// in, [`crate::session::Session::receive`].)
    pub fn text(self) -> Result<String, ReadError> {
        let bytes = self.contents?;
        crate::fit::decode_text(&bytes)
            .map(std::borrow::Cow::into_owned)
            .map_err(|_| ReadError::NotText)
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
        assert_eq!(file(Ok(vec![0xc3, 0x28])).text(), Err(ReadError::NotText));
        assert_eq!(
            file(Ok(vec![0xff, 0xfe, 0x7b])).text(),
            Err(ReadError::NotText)
        );
        let utf16: Vec<u8> = [0xfeff_u16, u16::from(b'{'), 0xb5, u16::from(b'}')]
            .iter()
            .flat_map(|u| u.to_le_bytes())
            .collect();
        assert_eq!(file(Ok(utf16)).text(), Ok("{\u{b5}}".to_owned()));
        assert_eq!(
            file(Ok(b"\xef\xbb\xbf{}".to_vec())).text(),
            Ok("{}".to_owned())
        );
        let limit = FileKind::Scenes.max_bytes();
        assert_eq!(FileKind::Scenes.check_size(limit), Ok(()));
        assert_eq!(
            FileKind::Scenes
                .check_size(3 * limit)
                .unwrap_err()
                .to_string(),
            "it is 25.2 MB, more than the 8.4 MB a file of this kind may be"
        );
        let e = file(Err(ReadError::Unreadable("permission denied".into())))
            .text()
            .unwrap_err();
        assert_eq!(e.to_string(), "it could not be read (permission denied)");
    }
}
