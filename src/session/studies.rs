//! The analysis views' computations, without any UI: the Paper tab's tables and figure
//! data, the v sweep behind the stability map, the K·T sweep of the second-order loop, and
//! the describing-function picture; each computed progressively ([`Progressive`]) so that
//! a frame never waits for a whole sweep, and exported as CSV ([`Table`]).
//!
//! Units: SI inside, the paper's display units (µm, ms, %) in the tables' columns, named
//! in each header.

use std::sync::Arc;

use crate::sim::{
    InitialBacklash, Method, Order, PhysicalParams, Plant, Sample, Scenario, SimError, SimOptions,
    describing, paper,
    paper::{PaperValues, Reproduction},
    simulate,
    sweep::{self, HRow, KtRow, VRow},
};

/// How much work one step of a [`Progressive`] may do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Most items per step.
    pub items: usize,
    /// Wall-clock time per step (s) after which no new item is started (`None`: no limit).
    pub seconds: Option<f64>,
}

impl Budget {
    /// At most `n` items per step, whatever the time.
    pub fn items(n: usize) -> Self {
        Self {
            items: n.max(1),
            seconds: None,
        }
    }

    /// About `seconds` of work per step (at least one item).
    pub fn time(seconds: f64) -> Self {
        Self {
            items: usize::MAX,
            seconds: Some(seconds),
        }
    }
}

/// A computation of `n` independent items, advanced a budget at a time (one step per
/// frame), cancellable, whose result is the items in order.
pub struct Progressive<T> {
    f: Arc<dyn Fn(usize) -> T + Send + Sync>,
    n: usize,
    done: Vec<T>,
    cancelled: bool,
}

impl<T> Progressive<T> {
    /// `n` items, item `i` computed by `f(i)`.
    pub fn new(n: usize, f: impl Fn(usize) -> T + Send + Sync + 'static) -> Self {
        Self {
            f: Arc::new(f),
            n,
            done: Vec::with_capacity(n),
            cancelled: false,
        }
    }

    /// Computes items until the budget is spent or all are done; returns how many it did.
    pub fn step(&mut self, budget: Budget) -> usize {
        let start = web_time::Instant::now();
        let mut count = 0;
        while !self.finished() && count < budget.items {
            if count > 0
                && budget
                    .seconds
                    .is_some_and(|s| start.elapsed().as_secs_f64() >= s)
            {
                break;
            }
            let i = self.done.len();
            self.done.push((self.f)(i));
            count += 1;
        }
        count
    }

    /// Runs to the end in one go.
    pub fn run_to_end(&mut self) {
        self.step(Budget::items(usize::MAX));
    }

    /// Stops the computation: no further item is computed.
    pub fn cancel(&mut self) {
        self.cancelled = true;
    }

    /// Cancelled before the end.
    pub fn cancelled(&self) -> bool {
        self.cancelled && self.done.len() < self.n
    }

    /// All items are done, or the computation was cancelled.
    pub fn finished(&self) -> bool {
        self.cancelled || self.done.len() >= self.n
    }

    /// Fraction done, in [0, 1].
    pub fn progress(&self) -> f32 {
        if self.n == 0 {
            1.0
        } else {
            self.done.len() as f32 / self.n as f32
        }
    }

    /// The items computed so far, in order.
    pub fn results(&self) -> &[T] {
        &self.done
    }

    /// How many items in all.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No items at all.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

/// `n` values from `lo` to `hi`, evenly spaced (`log`: geometrically).
pub fn spaced(lo: f64, hi: f64, n: usize, log: bool) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            if log {
                lo * (hi / lo).powf(s)
            } else {
                lo + s * (hi - lo)
            }
        })
        .collect()
}

/// The v sweep of the third-order loop (critical x0/h, A\*/h, DF prediction per v), the
/// data of the stability map and of the v sweep plot. A v where the computation fails
/// gives its error message.
pub fn v_sweep(
    phys: PhysicalParams,
    vs: Vec<f64>,
    init: InitialBacklash,
) -> Progressive<(f64, Result<VRow, String>)> {
    Progressive::new(vs.len(), move |i| {
        let v = vs[i];
        (v, sweep::v_row(&phys, v, init).map_err(|e| e.to_string()))
    })
}

/// The K·T sweep of the second-order loop (limit-cycle A/h and P/T with the DF
/// prediction per K·T).
pub fn kt_sweep(kts: Vec<f64>) -> Progressive<(f64, Result<KtRow, String>)> {
    Progressive::new(kts.len(), move |i| {
        let kt = kts[i];
        (kt, sweep::kt_row(kt).map_err(|e| e.to_string()))
    })
}

/// One part of the Paper tab.
#[derive(Debug, Clone)]
pub enum PaperPart {
    /// Reproduced tables (printed beside computed): Table 1, 3, 4, or 5 with 6.
    Tables(Vec<Reproduction>),
    /// Figs. 4–6: T2, 2ζ and K over v from the formulas (v as a fraction).
    Curves(Vec<(f64, Plant)>),
    /// Fig. 10: the second-order limit-cycle amplitude over h (the paper's runs' element).
    Fig10(Vec<HRow>),
    /// Figs. 12a/b: critical x0 and A\* over h at v = 2 %.
    Fig12(Vec<HRow>),
    /// Figs. 11/13: the stable, limit and unstable responses (h = 20 µm, x0 = 50, 110.2,
    /// 140 µm) at v = 2 %.
    Fig13(Vec<(f64, Vec<Sample>)>),
}

/// Initial displacements of Figs. 13a–c (m).
pub const FIG13_X0: [f64; 3] = [50e-6, 110.2e-6, 140e-6];

/// Duration of the Fig. 13 responses (s).
pub const FIG13_DURATION: f64 = 0.02;

/// Every part of the Paper tab, from the physical data and the choice of v = 2 % values:
/// Tables 1, 3, 4, 5 with 6, then Figs. 4–6, 10, 12 and 13 (one item each, so that a
/// frame's budget is never far exceeded).
pub fn paper_tab(
    phys: PhysicalParams,
    values: PaperValues,
) -> Progressive<Result<PaperPart, String>> {
    Progressive::new(8, move |i| {
        paper_part(&phys, values, i).map_err(|e| e.to_string())
    })
}

fn paper_part(phys: &PhysicalParams, values: PaperValues, i: usize) -> Result<PaperPart, SimError> {
    Ok(match i {
        0 => PaperPart::Tables(vec![paper::table1(phys)?]),
        1 => PaperPart::Tables(vec![paper::table3()?]),
        2 => PaperPart::Tables(vec![paper::table4(values)?]),
        3 => {
            let (t5, t6) = paper::tables5_6(values)?;
            PaperPart::Tables(vec![t5, t6])
        }
        4 => PaperPart::Curves(
            spaced(0.0, 0.03, 61, false)
                .into_iter()
                .map(|v| phys.third_order(v).map(|p| (v, p)))
                .collect::<Result<_, _>>()?,
        ),
        5 => {
            let plant = paper::second_order_runs()?;
            let hs = spaced(0.0, 100e-6, 11, false);
            PaperPart::Fig10(sweep::over_h(
                &plant,
                &hs,
                InitialBacklash::FromBelow,
                Method::Exact,
            )?)
        }
        6 => {
            let hs = spaced(0.0, 40e-6, 9, false);
            PaperPart::Fig12(sweep::over_h(
                &values.plant(),
                &hs,
                InitialBacklash::FromBelow,
                Method::Exact,
            )?)
        }
        _ => {
            let mut runs = Vec::new();
            for x0 in FIG13_X0 {
                let run = simulate(
                    &Scenario::new(values.plant(), 20e-6, x0),
                    &SimOptions {
                        duration: FIG13_DURATION,
                        sample_interval: 2e-5,
                        ..SimOptions::default()
                    },
                )?;
                runs.push((x0, run.samples));
            }
            PaperPart::Fig13(runs)
        }
    })
}

/// The describing-function picture of a plant: its Nyquist curve G(jω) (nondimensional
/// ω), the −1/N(A) locus of the backlash, and the harmonic-balance intersections.
#[derive(Debug, Clone)]
pub struct DfPicture {
    /// (ω, Re G, Im G) for ω from 0.05 to 50 rad per τ.
    pub nyquist: Vec<[f64; 3]>,
    /// (A/h, Re, Im) of −1/N(A) for A/h from 1.001 to 1e4.
    pub locus: Vec<[f64; 3]>,
    /// The predicted oscillations.
    pub predictions: Vec<describing::Prediction>,
}

/// The describing-function picture of `plant`.
pub fn df_picture(plant: &Plant) -> Result<DfPicture, SimError> {
    let plant = plant.validated()?;
    let nyquist = spaced(0.05, 50.0, 400, true)
        .into_iter()
        .map(|w| {
            let g = describing::plant_response(&plant, w);
            [w, g.re, g.im]
        })
        .collect();
    let locus = spaced(1.001, 1e4, 400, true)
        .into_iter()
        .map(|a| {
            let m = -1.0 / describing::backlash_df(a);
            [a, m.re, m.im]
        })
        .collect();
    Ok(DfPicture {
        nyquist,
        locus,
        predictions: describing::predict(&plant)?,
    })
}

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
                for c in &row.values {
                    out.extend([Some(c.paper), c.computed, c.rel_error()]);
                }
                out
            })
            .collect();
        Self { headers, rows }
    }

    /// A v sweep (rows that failed are left out).
    pub fn of_v_sweep(rows: &[(f64, Result<VRow, String>)]) -> Self {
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
    pub fn of_kt_sweep(rows: &[(f64, Result<KtRow, String>)]) -> Self {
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

    /// The stability map at these h: for each v, the critical x0 (µm) at each h (µm);
    /// an empty cell where every run decays (no critical x0).
    pub fn of_map(rows: &[(f64, Result<VRow, String>)], hs: &[f64]) -> Self {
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
}

/// Whether the third-order loop at this plant has a critical x0 at all: beyond the
/// Hurwitz boundary (margin < 0) small motions die in the play and large ones grow; below
/// it every motion decays.
pub fn has_critical(plant: &Plant) -> bool {
    plant.order == Order::Third && plant.hurwitz_margin() < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: stepping with a budget of k items does at most k per step, finishes in
    /// ⌈n/k⌉ steps, and gives the one-shot result; cancel stops it.
    #[test]
    fn progressive_respects_its_budget() {
        let mut p = Progressive::new(10, |i| i * i);
        let mut steps = 0;
        while !p.finished() {
            let did = p.step(Budget::items(3));
            assert!(did <= 3 && did > 0);
            steps += 1;
        }
        assert_eq!(steps, 4);
        let mut q = Progressive::new(10, |i| i * i);
        q.run_to_end();
        assert_eq!(p.results(), q.results());
        let mut c = Progressive::new(10, |i| i);
        c.step(Budget::items(2));
        c.cancel();
        assert_eq!(c.step(Budget::items(5)), 0);
        assert!(c.cancelled() && c.finished());
        assert_eq!(c.results().len(), 2);
    }

    /// Contract: a time budget stops starting items once spent (but always does one).
    #[test]
    fn time_budget_stops() {
        // A busy wait: the browser has no `thread::sleep`.
        let mut p = Progressive::new(1000, |_| {
            let start = web_time::Instant::now();
            while start.elapsed() < std::time::Duration::from_millis(2) {}
        });
        let did = p.step(Budget::time(0.01));
        assert!((1..50).contains(&did), "{did} items in a 10 ms budget");
    }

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
