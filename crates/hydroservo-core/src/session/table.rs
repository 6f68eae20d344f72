//! The form every export takes: a table of numbers with named columns, written as CSV
//! that reads back bit for bit. Constructors give the app's exports (the reproduced
//! tables, the sweeps, the stability map, a trajectory); the CLI prints the same ones.
//!
//! Units: SI inside, the paper's display units (µm, ms, %) in the columns, named in each
//! header.

use super::run::Run;
use hydroservo_sim::SimError;
use hydroservo_sim::analysis::forced::{BodeRow, SineSteady};
use hydroservo_sim::paper::Reproduction;
use hydroservo_sim::sweep::{KtRow, VRow};
use hydroservo_sim::{Command, Event, EventKind, Mode, Sample};

/// How many describing-function solutions a Bode table has columns for (three: the two
/// stable branches of a jump and the unstable one between them).
pub const BODE_DF_COLUMNS: usize = 3;

/// A table of numbers with named columns, the form every export takes (CSV).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names with their units.
    pub headers: Vec<String>,
    /// Rows; `None` is an empty cell (no value: no cycle, not computed).
    pub rows: Vec<Vec<Option<f64>>>,
}

/// What can go wrong reading a CSV table.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// Not readable as CSV.
    #[error("not a CSV table: {0}")]
    Format(#[from] csv::Error),
    /// A cell that is not a number.
    #[error("row {row}, column {column}: {text:?} is not a number")]
    Cell {
        /// Row, from 1 after the header.
        row: usize,
        /// Column, from 1.
        column: usize,
        /// The cell.
        text: String,
    },
}

impl Table {
    /// The table as CSV: a header line, then one line per row, numbers written so that
    /// they read back bit for bit, empty cells for missing values.
    pub fn to_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        // Writing to a Vec cannot fail; a failure would leave the output short, which the
        // round-trip test would catch.
        let _ = w.write_record(&self.headers);
        for r in &self.rows {
            let _ = w.write_record(
                r.iter()
                    .map(|v| v.map_or(String::new(), |v| format!("{v:?}"))),
            );
        }
        let bytes = w.into_inner().unwrap_or_default();
        String::from_utf8(bytes).unwrap_or_default()
    }

    /// Reads a table written by [`Table::to_csv`] (or any CSV of numbers with a header).
    pub fn from_csv(text: &str) -> Result<Self, CsvError> {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let headers = r.headers()?.iter().map(str::to_owned).collect();
        let mut rows = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec?;
            let row = rec
                .iter()
                .enumerate()
                .map(|(j, cell)| {
                    let cell = cell.trim();
                    if cell.is_empty() {
                        Ok(None)
                    } else {
                        cell.parse::<f64>().map(Some).map_err(|_| CsvError::Cell {
                            row: i + 1,
                            column: j + 1,
                            text: cell.to_owned(),
                        })
                    }
                })
                .collect::<Result<_, _>>()?;
            rows.push(row);
        }
        Ok(Self { headers, rows })
    }

    /// A reproduced paper table: key, then each printed value, computed value and
    /// relative error.
    pub fn of_reproduction(r: &Reproduction) -> Self {
        let mut headers = vec![r.key_label.to_owned()];
        // Table 4: when the paper's program printed each row.
        let printed = r.rows.iter().any(|row| row.printed_at.is_some());
        if printed {
            headers.push("printed at (ms)".to_owned());
        }
        for l in &r.value_labels {
            headers.push(format!("{l} paper"));
            headers.push(format!("{l} computed"));
            headers.push(format!("{l} rel. error"));
        }
        let rows = r
            .rows
            .iter()
            .map(|row| {
                let mut out = vec![Some(row.key)];
                if printed {
                    out.push(row.printed_at);
                }
                for c in &row.values {
                    out.extend([Some(c.paper), c.computed, c.rel_error()]);
                }
                out
            })
            .collect();
        Self { headers, rows }
    }

    /// A v sweep (rows that failed are left out).
    pub fn of_v_sweep(rows: &[(f64, Result<VRow, SimError>)]) -> Self {
        Self {
            headers: [
                "v (%)",
                "T2 (s)",
                "2zeta",
                "K (1/s)",
                "Hurwitz margin",
                "x0_c/h",
                "A*/h",
                "P/T2",
                "DF A*/h",
                "DF P/T2",
            ]
            .map(str::to_owned)
            .to_vec(),
            rows: rows
                .iter()
                .filter_map(|(_, r)| r.as_ref().ok())
                .map(|r| {
                    vec![
                        Some(r.v * 100.0),
                        Some(r.t2),
                        Some(r.two_zeta),
                        Some(r.gain),
                        Some(r.hurwitz_margin),
                        r.x0_critical_ratio,
                        r.amplitude_ratio,
                        r.period_ratio,
                        r.df_amplitude_ratio,
                        r.df_period_ratio,
                    ]
                })
                .collect(),
        }
    }

    /// A K·T sweep (rows that failed are left out).
    pub fn of_kt_sweep(rows: &[(f64, Result<KtRow, SimError>)]) -> Self {
        Self {
            headers: ["K*T", "A/h", "P/T", "multiplier", "DF A/h", "DF P/T"]
                .map(str::to_owned)
                .to_vec(),
            rows: rows
                .iter()
                .filter_map(|(_, r)| r.as_ref().ok())
                .map(|r| {
                    vec![
                        Some(r.kt),
                        r.amplitude_ratio,
                        r.period_ratio,
                        r.multiplier,
                        r.df_amplitude_ratio,
                        r.df_period_ratio,
                    ]
                })
                .collect(),
        }
    }

    /// A frequency response, the columns named as `hydroservo-cli bode` names them (f in
    /// Hz, amplitude in m, phases in degrees, negative for a lag): per frequency the
    /// simulated fundamental (empty where the run did not settle), whether it settled (1
    /// or 0) and over how many of the command's periods it repeats, the periods
    /// simulated, the linear loop's, and the describing function's solutions (up to
    /// [`BODE_DF_COLUMNS`]; `df_count` counts them all).
    pub fn of_bode(rows: &[BodeRow]) -> Self {
        let mut headers: Vec<String> = [
            "f",
            "amplitude",
            "gain",
            "phase_deg",
            "settled",
            "period_multiple",
            "periods",
            "linear_gain",
            "linear_phase_deg",
            "df_count",
        ]
        .map(str::to_owned)
        .to_vec();
        for i in 1..=BODE_DF_COLUMNS {
            headers.push(format!("df{i}_gain"));
            headers.push(format!("df{i}_phase_deg"));
            headers.push(format!("df{i}_stable"));
        }
        let rows = rows
            .iter()
            .map(|r| {
                let fund = r.fundamental();
                let multiple = match r.simulated.steady {
                    SineSteady::Periodic(_) => Some(1.0),
                    SineSteady::Subharmonic { multiple, .. } => Some(multiple as f64),
                    SineSteady::NotSettled { .. } | SineSteady::Unstable => None,
                };
                let mut out = vec![
                    Some(r.frequency),
                    Some(r.amplitude),
                    fund.map(|f| f.gain),
                    fund.map(|f| f.phase.to_degrees()),
                    Some(if fund.is_some() { 1.0 } else { 0.0 }),
                    multiple,
                    Some(r.simulated.periods as f64),
                    Some(r.linear.gain),
                    Some(r.linear.phase.to_degrees()),
                    Some(r.df.len() as f64),
                ];
                for i in 0..BODE_DF_COLUMNS {
                    let s = r.df.get(i);
                    out.extend([
                        s.map(|s| s.gain),
                        s.map(|s| s.phase.to_degrees()),
                        s.map(|s| if s.stable { 1.0 } else { 0.0 }),
                    ]);
                }
                out
            })
            .collect();
        Self { headers, rows }
    }

    /// The stability map at these h: for each v, the critical x0 (µm) at each h (µm);
    /// an empty cell where every run decays (no critical x0).
    pub fn of_map(rows: &[(f64, Result<VRow, SimError>)], hs: &[f64]) -> Self {
        let mut headers = vec!["v (%)".to_owned(), "x0_c/h".to_owned()];
        headers.extend(
            hs.iter()
                .map(|h| format!("x0_c (um) at h = {} um", h * 1e6)),
        );
        Self {
            headers,
            rows: rows
                .iter()
                .filter_map(|(_, r)| r.as_ref().ok())
                .map(|r| {
                    let mut out = vec![Some(r.v * 100.0), r.x0_critical_ratio];
                    out.extend(hs.iter().map(|h| r.x0_critical_ratio.map(|k| k * h * 1e6)));
                    out
                })
                .collect(),
        }
    }

    /// The events of a run: t (ms), the kind as a code (1 reversal at a maximum, −1 at a
    /// minimum, 0 a turn inside the play, 2 the play closing upward, −2 downward), x (µm),
    /// ẋ (mm/s), ẍ (m/s²), x_k (µm) after the event.
    pub fn of_events(events: &[Event]) -> Self {
        let code = |k: EventKind| -> f64 {
            match k {
                EventKind::Reversal { from: Mode::Up } => 1.0,
                EventKind::Reversal { from: Mode::Down } => -1.0,
                EventKind::Reversal { from: Mode::Gap } | EventKind::GapReversal => 0.0,
                EventKind::Closure { to: Mode::Up } => 2.0,
                EventKind::Closure { to: Mode::Down } => -2.0,
                EventKind::Closure { to: Mode::Gap } => 3.0,
            }
        };
        Self {
            headers: [
                "t (ms)",
                "kind (1 max, -1 min, 0 in play, 2 closes up, -2 closes down)",
                "x (um)",
                "y = dx/dt (mm/s)",
                "z = d2x/dt2 (m/s2)",
                "x_k (um)",
            ]
            .map(str::to_owned)
            .to_vec(),
            rows: events
                .iter()
                .map(|e| {
                    vec![
                        Some(e.t * 1e3),
                        Some(code(e.kind)),
                        Some(e.x * 1e6),
                        Some(e.v * 1e3),
                        Some(e.a),
                        Some(e.xk * 1e6),
                    ]
                })
                .collect(),
        }
    }

    /// A trajectory: t (ms), x (µm), y = ẋ (mm/s), z = ẍ (m/s²), x_k (µm).
    pub fn of_samples(samples: &[Sample]) -> Self {
        Self {
            headers: [
                "t (ms)",
                "x (um)",
                "y = dx/dt (mm/s)",
                "z = d2x/dt2 (m/s2)",
                "x_k (um)",
            ]
            .map(str::to_owned)
            .to_vec(),
            rows: samples
                .iter()
                .map(|s| {
                    vec![
                        Some(s.t * 1e3),
                        Some(s.x * 1e6),
                        Some(s.v * 1e3),
                        Some(s.a),
                        Some(s.xk * 1e6),
                    ]
                })
                .collect(),
        }
    }

    /// The samples of `run` ([`Self::of_samples`]), or `samples` taken from it: with the
    /// command x_a as a sixth column when the run follows one
    /// ([`Self::of_commanded_samples`]).
    pub fn of_run(run: &Run, samples: &[Sample]) -> Self {
        if run.settings().command == Command::None {
            Self::of_samples(samples)
        } else {
            Self::of_commanded_samples(samples)
        }
    }

    /// [`Self::of_samples`] with the command x_a (µm) as a sixth column, for a run that
    /// follows one.
    pub fn of_commanded_samples(samples: &[Sample]) -> Self {
        let mut t = Self::of_samples(samples);
        t.headers.push("x_a (um)".to_owned());
        for (row, s) in t.rows.iter_mut().zip(samples) {
            row.push(Some(s.xa * 1e6));
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: CSV written reads back bit for bit, empty cells included; a bad cell is
    /// an error naming it.
    #[test]
    fn csv_round_trips() {
        let t = Table {
            headers: vec!["a (m)".into(), "b, with comma".into()],
            rows: vec![
                vec![Some(0.1 + 0.2), None],
                vec![Some(-1.234_567_890_123_456_7e-300), Some(f64::MAX)],
            ],
        };
        let back = Table::from_csv(&t.to_csv()).expect("reads back");
        assert_eq!(back, t);
        let err = Table::from_csv("a,b\n1,x\n").expect_err("x is not a number");
        assert!(err.to_string().contains("column 2"), "{err}");
    }
}
