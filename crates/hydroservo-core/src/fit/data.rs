//! A measured response read from CSV: times (s) and displacements (m).
//!
//! The file has a header row naming a time column and a displacement column; the units
//! come from the names: `t`, `t_s`, `t (s)`, `time [ms]`, `x`, `x_m`, `x (um)`, `x (mm)`, …
//! (seconds and metres when no unit is given). The app's own run export (`t (ms)`,
//! `x (um)`, …) and the CLI's `simulate` output (`t_s`, `x_m`, …) read as they are. Other
//! columns are ignored; lines starting with `#` are comments; the separator is a comma, a
//! semicolon or a tab (the one the header uses).
//!
//! Every problem is an error naming the line of the file (counted from 1, the header
//! included) and what is wrong: never a panic.

/// Fewest samples a fit accepts.
pub const MIN_SAMPLES: usize = 20;

/// Most samples a fit accepts (a larger record is a mistake or should be decimated first).
pub const MAX_SAMPLES: usize = 1_000_000;

/// A measured response: strictly increasing times and finite displacements, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Times (s), strictly increasing, as in the file (converted to s).
    pub t: Vec<f64>,
    /// Displacements (m).
    pub x: Vec<f64>,
}

/// Why a measured response could not be read. Lines count from 1, the header included.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// The file has nothing in it (or only comments).
    #[error("the file is empty: expected a header row such as “t,x” and then the samples")]
    Empty,
    /// The first line holds numbers, not column names.
    #[error(
        "line {line}: no header row: the first line must name the columns, such as “t,x” \
         (seconds and metres) or “t (ms),x (um)”"
    )]
    NoHeader {
        /// The line.
        line: usize,
    },
    /// The header names no time or no displacement column.
    #[error("line {line}: no {what} column in the header {header:?}: expected {expected}")]
    MissingColumn {
        /// The header's line.
        line: usize,
        /// "time" or "displacement".
        what: &'static str,
        /// The header as read.
        header: String,
        /// The names accepted.
        expected: &'static str,
    },
    /// A column's unit is not one the reader knows.
    #[error(
        "line {line}: the unit {unit:?} of column {column:?} is not known: expected {expected}"
    )]
    Unit {
        /// The header's line.
        line: usize,
        /// The column's name.
        column: String,
        /// The unit written.
        unit: String,
        /// The units accepted.
        expected: &'static str,
    },
    /// The CSV itself is malformed (unbalanced quotes, invalid UTF-8, …).
    #[error("line {line}: not readable as CSV: {reason}")]
    Format {
        /// The line.
        line: usize,
        /// What the CSV reader said.
        reason: String,
    },
    /// A row is too short to have the columns.
    #[error("line {line}: {found} fields, but the {what} column is field {column}")]
    Short {
        /// The line.
        line: usize,
        /// Fields found.
        found: usize,
        /// The column needed, from 1.
        column: usize,
        /// "time" or "displacement".
        what: &'static str,
    },
    /// A cell that is not a number.
    #[error("line {line}: the {what} {text:?} is not a number")]
    Text {
        /// The line.
        line: usize,
        /// "time" or "displacement".
        what: &'static str,
        /// The cell.
        text: String,
    },
    /// A cell that reads as NaN or infinity.
    #[error("line {line}: the {what} is {text}, not a finite number")]
    NotFinite {
        /// The line.
        line: usize,
        /// "time" or "displacement".
        what: &'static str,
        /// The cell.
        text: String,
    },
    /// A time not after the one before.
    #[error(
        "line {line}: time {t} s is not after the previous sample's {previous} s: times must \
         increase strictly"
    )]
    TimeNotIncreasing {
        /// The line.
        line: usize,
        /// The time (s).
        t: f64,
        /// The previous time (s).
        previous: f64,
    },
    /// Too few or too many samples.
    #[error("{rows} samples: a fit needs {MIN_SAMPLES} to {MAX_SAMPLES}")]
    Count {
        /// Samples read.
        rows: usize,
    },
}

const TIME_NAMES: &[&str] = &["t", "time"];
const X_NAMES: &[&str] = &["x", "displacement", "position", "pos"];
const TIME_EXPECTED: &str = "t or time, with a unit as in t_s, t (s), t (ms), t [us]";
const X_EXPECTED: &str =
    "x, displacement or position, with a unit as in x_m, x (m), x (mm), x (um)";
const TIME_UNITS: &str = "s, ms, us (µs) or ns";
const X_UNITS: &str = "m, mm, um (µm) or nm";

/// A column name split into its base and its unit: `x (um)` → ("x", Some("um")),
/// `time [ms]` → ("time", Some("ms")), `time` → ("time", None). A unit in brackets is
/// always a unit; `t_s` and `t s` give ("t", Some("s")) only when `is_unit` knows the
/// suffix, so that `x_k` stays a name of its own.
fn split_name(name: &str, is_unit: impl Fn(&str) -> bool) -> (String, Option<String>) {
    let name = name.trim().trim_matches('"').trim().to_lowercase();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if name.ends_with(close)
            && let Some(i) = name.rfind(open)
        {
            let unit = name[i + open.len_utf8()..name.len() - close.len_utf8()].trim();
            return (name[..i].trim().to_owned(), Some(unit.to_owned()));
        }
    }
    for sep in ['_', ' '] {
        if let Some((base, unit)) = name.rsplit_once(sep)
            && !base.trim().is_empty()
            && is_unit(unit.trim())
        {
            return (base.trim().to_owned(), Some(unit.trim().to_owned()));
        }
    }
    (name, None)
}

fn time_factor(unit: &str) -> Option<f64> {
    match unit {
        "s" | "sec" => Some(1.0),
        "ms" => Some(1e-3),
        "us" | "µs" | "μs" => Some(1e-6),
        "ns" => Some(1e-9),
        _ => None,
    }
}

fn length_factor(unit: &str) -> Option<f64> {
    match unit {
        "m" => Some(1.0),
        "mm" => Some(1e-3),
        "um" | "µm" | "μm" => Some(1e-6),
        "nm" => Some(1e-9),
        _ => None,
    }
}

/// The column of one quantity: its index and the factor to SI.
struct Column {
    index: usize,
    factor: f64,
}

fn find_column(
    headers: &[String],
    names: &[&str],
    factor_of: fn(&str) -> Option<f64>,
    units: &'static str,
    line: usize,
) -> Result<Option<Column>, DataError> {
    for (index, h) in headers.iter().enumerate() {
        let (base, unit) = split_name(h, |u| factor_of(u).is_some());
        if !names.contains(&base.as_str()) {
            continue;
        }
        let factor = match unit.as_deref() {
            None | Some("") => 1.0,
            Some(u) => factor_of(u).ok_or_else(|| DataError::Unit {
                line,
                column: h.trim().to_owned(),
                unit: u.to_owned(),
                expected: units,
            })?,
        };
        return Ok(Some(Column { index, factor }));
    }
    Ok(None)
}

fn delimiter(header_line: &str) -> u8 {
    [b',', b';', b'\t']
        .into_iter()
        .max_by_key(|&d| header_line.bytes().filter(|&b| b == d).count())
        .filter(|&d| header_line.as_bytes().contains(&d))
        .unwrap_or(b',')
}

fn cell(
    record: &csv::StringRecord,
    column: &Column,
    what: &'static str,
    line: usize,
) -> Result<f64, DataError> {
    let text = record.get(column.index).ok_or(DataError::Short {
        line,
        found: record.len(),
        column: column.index + 1,
        what,
    })?;
    let text = text.trim();
    let value: f64 = text.parse().map_err(|_| DataError::Text {
        line,
        what,
        text: text.to_owned(),
    })?;
    if !value.is_finite() {
        return Err(DataError::NotFinite {
            line,
            what,
            text: text.to_owned(),
        });
    }
    let si = value * column.factor;
    if !si.is_finite() {
        return Err(DataError::NotFinite {
            line,
            what,
            text: text.to_owned(),
        });
    }
    Ok(si)
}

/// A text file's bytes as text: UTF-8, with or without a byte-order mark, or UTF-16 with
/// one (little- or big-endian, as spreadsheets save "Unicode text"); `Err` with the byte
/// offset where it stops being text (in UTF-16, of the character that is not one,
/// counted as if each took two bytes: what the error's line number needs).
pub fn decode_text(bytes: &[u8]) -> Result<std::borrow::Cow<'_, str>, usize> {
    let utf16 = |rest: &[u8], unit: fn([u8; 2]) -> u16| {
        if !rest.len().is_multiple_of(2) {
            return Err(bytes.len() - 1);
        }
        let units = rest.chunks_exact(2).map(|c| unit([c[0], c[1]]));
        char::decode_utf16(units)
            .enumerate()
            .map(|(i, c)| c.map_err(|_| 2 + 2 * i))
            .collect::<Result<String, usize>>()
            .map(std::borrow::Cow::Owned)
    };
    match bytes {
        [0xef, 0xbb, 0xbf, rest @ ..] => std::str::from_utf8(rest)
            .map(std::borrow::Cow::Borrowed)
            .map_err(|e| 3 + e.valid_up_to()),
        [0xff, 0xfe, rest @ ..] => utf16(rest, u16::from_le_bytes),
        [0xfe, 0xff, rest @ ..] => utf16(rest, u16::from_be_bytes),
        _ => std::str::from_utf8(bytes)
            .map(std::borrow::Cow::Borrowed)
            .map_err(|e| e.valid_up_to()),
    }
}

impl Measured {
    /// Reads a measured response from the bytes of a CSV file: as [`Self::from_csv`],
    /// after reading the bytes as text ([`decode_text`]: UTF-8, or UTF-16 with a
    /// byte-order mark).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DataError> {
        let text = decode_text(bytes).map_err(|at| DataError::Format {
            line: bytes[..at.min(bytes.len())].split(|&b| b == b'\n').count(),
            reason: "not UTF-8 or UTF-16 text (is it a CSV file?)".into(),
        })?;
        Self::from_csv(&text)
    }

    /// Reads a measured response from CSV text (see the module's documentation).
    ///
    /// ```
    /// # use hydroservo_core::fit::Measured;
    /// let m = Measured::from_csv("t (ms),x (um)\n0,100\n0.5,99.5\n").unwrap_err();
    /// assert!(m.to_string().contains("2 samples"));
    /// ```
    pub fn from_csv(text: &str) -> Result<Self, DataError> {
        // The header is the first line that is neither blank nor a comment.
        let Some((header_index, header_line)) = text
            .lines()
            .enumerate()
            .find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        else {
            return Err(DataError::Empty);
        };
        let header_line_no = header_index + 1;
        let mut reader = csv::ReaderBuilder::new()
            .delimiter(delimiter(header_line))
            .comment(Some(b'#'))
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let format = |e: &csv::Error| DataError::Format {
            line: e
                .position()
                .map_or(header_line_no, |p| usize::try_from(p.line()).unwrap_or(0)),
            reason: e.to_string(),
        };
        let headers: Vec<String> = reader
            .headers()
            .map_err(|e| format(&e))?
            .iter()
            .map(str::to_owned)
            .collect();
        if headers.iter().any(|h| h.trim().parse::<f64>().is_ok()) {
            return Err(DataError::NoHeader {
                line: header_line_no,
            });
        }
        let header = headers.join(",");
        let missing = |what, expected| DataError::MissingColumn {
            line: header_line_no,
            what,
            header: header.clone(),
            expected,
        };
        let tc = find_column(
            &headers,
            TIME_NAMES,
            time_factor,
            TIME_UNITS,
            header_line_no,
        )?
        .ok_or_else(|| missing("time", TIME_EXPECTED))?;
        let xc = find_column(&headers, X_NAMES, length_factor, X_UNITS, header_line_no)?
            .ok_or_else(|| missing("displacement", X_EXPECTED))?;
        let mut t = Vec::new();
        let mut x = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| format(&e))?;
            let line = record
                .position()
                .map_or(0, |p| usize::try_from(p.line()).unwrap_or(0));
            if record.iter().all(str::is_empty) {
                continue;
            }
            let ti = cell(&record, &tc, "time", line)?;
            let xi = cell(&record, &xc, "displacement", line)?;
            if let Some(&previous) = t.last()
                && ti <= previous
            {
                return Err(DataError::TimeNotIncreasing {
                    line,
                    t: ti,
                    previous,
                });
            }
            if t.len() == MAX_SAMPLES {
                return Err(DataError::Count { rows: t.len() + 1 });
            }
            t.push(ti);
            x.push(xi);
        }
        Self::new(t, x)
    }

    /// A response from its samples, checked: as many times as displacements, between
    /// [`MIN_SAMPLES`] and [`MAX_SAMPLES`] of them, finite, times strictly increasing
    /// (lines in errors are then sample numbers + 1, as if under a header).
    pub fn new(t: Vec<f64>, x: Vec<f64>) -> Result<Self, DataError> {
        if t.len() != x.len() || !(MIN_SAMPLES..=MAX_SAMPLES).contains(&t.len()) {
            return Err(DataError::Count {
                rows: t.len().min(x.len()),
            });
        }
        for (i, (&ti, &xi)) in t.iter().zip(&x).enumerate() {
            for (what, v) in [("time", ti), ("displacement", xi)] {
                if !v.is_finite() {
                    return Err(DataError::NotFinite {
                        line: i + 2,
                        what,
                        text: v.to_string(),
                    });
                }
            }
            if i > 0 && ti <= t[i - 1] {
                return Err(DataError::TimeNotIncreasing {
                    line: i + 2,
                    t: ti,
                    previous: t[i - 1],
                });
            }
        }
        Ok(Self { t, x })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Never true: a response has at least [`MIN_SAMPLES`] samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The record's length, last time minus first (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// The response as CSV with the header `t_s,x_m`, numbers written to read back bit
    /// for bit.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::from("t_s,x_m\n");
        for (t, x) in self.t.iter().zip(&self.x) {
            // Writing to a String cannot fail.
            let _ = writeln!(out, "{t:?},{x:?}");
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn rows(n: usize, f: impl Fn(usize) -> String) -> String {
        (0..n).map(|i| f(i) + "\n").collect()
    }

    /// Contract: the units named in the header are applied; other columns are ignored.
    #[test]
    fn units_come_from_the_header() {
        let text = format!(
            "# a comment\nt (ms),x_k (um),x (um)\n{}",
            rows(25, |i| format!("{i},7,{}", 2 * i))
        );
        let m = Measured::from_csv(&text).expect("reads");
        assert_eq!(m.len(), 25);
        assert!((m.t[3] - 3e-3).abs() < 1e-15);
        assert!((m.x[3] - 6e-6).abs() < 1e-18, "x, not x_k: {}", m.x[3]);
        let si = format!("t_s;x_m\n{}", rows(20, |i| format!("{i};{i}")));
        assert_eq!(Measured::from_csv(&si).expect("reads").x[4], 4.0);
        let back = Measured::from_csv(&m.to_csv()).expect("reads back");
        assert_eq!(back, m);
    }

    /// Contract: every kind of bad file is refused with its line named.
    #[test]
    fn bad_files_name_the_line() {
        let good = |n| rows(n, |i| format!("{i},{i}"));
        let cases = [
            (String::new(), "empty"),
            ("# only a comment\n".to_owned(), "empty"),
            (format!("0,1\n{}", good(30)), "line 1: no header"),
            (format!("t,y_bad\n{}", good(30)), "no displacement column"),
            (format!("a,x\n{}", good(30)), "no time column"),
            (format!("t (h),x\n{}", good(30)), "unit \"h\""),
            (
                format!("t,x\n{}5,abc\n", good(5)),
                "line 7: the displacement \"abc\"",
            ),
            (
                format!("t,x\n{}5,NaN\n", good(5)),
                "line 7: the displacement is NaN",
            ),
            (
                format!("t,x\n{}4,1\n", good(5)),
                "line 7: time 4 s is not after",
            ),
            (format!("t,x\n{}7\n", good(5)), "line 7: 1 fields"),
            (format!("t,x\n{}", good(5)), "5 samples"),
        ];
        // Byte 20 is the first of "4,4", the sixth line (the header is the first).
        let mut bytes = format!("t,x\n{}", good(30)).into_bytes();
        bytes[20] = 0xFF;
        let err = Measured::from_bytes(&bytes).expect_err("not UTF-8");
        assert!(
            err.to_string()
                .starts_with("line 6: not readable as CSV: not UTF-8"),
            "{err}"
        );
        for (text, expected) in cases {
            let err = Measured::from_csv(&text).expect_err(&text);
            assert!(
                err.to_string().contains(expected),
                "{text:?}: {err} (expected {expected:?})"
            );
        }
    }
}
