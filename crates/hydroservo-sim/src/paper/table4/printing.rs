//! The paper's printing program emulated: the lines its output clock prints (every
//! 0.25 ms, restarted at each detected reversal) with their labels, the line each row of
//! Table 4 is, and the table's typos.

use super::{PAPER_STEP, PRINT_INTERVAL};
use crate::paper::TABLE4;
use crate::{Method, Mode, Plant, Sample, Scenario, SimError, SimOptions, simulate};

/// A line the paper's program printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedLine {
    /// When it was printed (s): a step end.
    pub t: f64,
    /// That step end's index (t / [`PAPER_STEP`]).
    pub step: usize,
    /// The clock's segment: 0 from t = 0, j after the j-th detected reversal.
    pub segment: usize,
    /// Intervals since the segment began.
    pub count: usize,
    /// Its label: the time in ms truncated to 0.01 ms.
    pub label: f64,
    /// The state printed.
    pub sample: Sample,
}

/// A line's label: `t` (s) in ms truncated to 0.01 ms (with a margin of 1e-6 of the last
/// digit, for the binary representation of the step ends).
///
/// ```
/// # use hydroservo_sim::paper::table4::label_of;
/// assert_eq!(label_of(5.125e-3), 5.12);
/// assert_eq!(label_of(3.03e-3), 3.03);
/// assert_eq!(label_of(12.135e-3), 12.13);
/// ```
pub fn label_of(t: f64) -> f64 {
    (t * 1e5 + 1e-6).floor() / 100.0
}

/// Emulates the paper's program for the third-order element `plant` from x0 (m) with a
/// backlash of half-width h (m), x_k(0) = x0 − h, over `duration` (s): the lines it prints
/// (see the [module docs](super)).
pub fn emulate(
    plant: &Plant,
    h: f64,
    x0: f64,
    duration: f64,
) -> Result<Vec<PrintedLine>, SimError> {
    emulate_with_step(plant, h, x0, duration, PAPER_STEP)
}

/// [`emulate`] with another step (s; [`PRINT_INTERVAL`] a whole number of them): what
/// the clock would print had the program used it.
pub fn emulate_with_step(
    plant: &Plant,
    h: f64,
    x0: f64,
    duration: f64,
    step: f64,
) -> Result<Vec<PrintedLine>, SimError> {
    let per_line = (PRINT_INTERVAL / step).round().max(1.0) as usize;
    let run = simulate(
        &Scenario::new(plant.validated()?, h, x0),
        &SimOptions {
            duration,
            sample_interval: step,
            method: Method::Exact,
            ..SimOptions::default()
        },
    )?;
    Ok(print_lines(&run.samples, per_line))
}

/// The lines the paper's output clock prints of `samples` (one a step, from t = 0; see the
/// [module docs](super)): every `per_line` steps from t = 0, the count restarted at the end
/// of each step in which ẋ changes sign while the play is closed.
pub fn print_lines(s: &[Sample], per_line: usize) -> Vec<PrintedLine> {
    let mut lines = Vec::new();
    let (mut next, mut segment, mut count) = (0, 0, 0);
    for i in 0..s.len() {
        // A reversal detected at the end of step i (ẋ changed sign while the play was
        // closed): the clock restarts.
        let reversed = i > 0 && s[i - 1].mode != Mode::Gap && s[i - 1].v * s[i].v < 0.0;
        if reversed {
            next = i + per_line;
            segment += 1;
            count = 1;
        }
        if i == next {
            lines.push(PrintedLine {
                t: s[i].t,
                step: i,
                segment,
                count,
                label: label_of(s[i].t),
                sample: s[i],
            });
            next += per_line;
            count += 1;
        }
    }
    lines
}

/// A printed row of Table 4 and the line it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowLine {
    /// The row's index in [`TABLE4`].
    pub row: usize,
    /// The line (its instant, label and state).
    pub line: PrintedLine,
    /// The line's label is the row's.
    pub label_agrees: bool,
}

/// The line each row of [`TABLE4`] is: the line of the same label; where no line has the
/// row's label, the line within 0.2 ms of it closest to the row's three printed values
/// (each column scaled by its largest printed magnitude), and the label does not agree.
/// A row with no line near it is left out.
pub fn match_rows(lines: &[PrintedLine]) -> Vec<RowLine> {
    let scale = [0, 1, 2].map(|k| TABLE4.iter().map(|r| r[k + 1].abs()).fold(0.0, f64::max));
    let values = |l: &PrintedLine| [l.sample.x * 1e6, l.sample.v * 1e2, l.sample.a];
    TABLE4
        .iter()
        .enumerate()
        .filter_map(|(row, r)| {
            if let Some(line) = lines.iter().find(|l| (l.label - r[0]).abs() < 1e-9) {
                return Some(RowLine {
                    row,
                    line: *line,
                    label_agrees: true,
                });
            }
            let distance = |l: &PrintedLine| {
                let v = values(l);
                (0..3)
                    .map(|k| ((v[k] - r[k + 1]) / scale[k]).powi(2))
                    .sum::<f64>()
            };
            lines
                .iter()
                .filter(|l| (l.t * 1e3 - r[0]).abs() <= 0.2)
                .min_by(|a, b| distance(a).total_cmp(&distance(b)))
                .map(|line| RowLine {
                    row,
                    line: *line,
                    label_agrees: false,
                })
        })
        .collect()
}

/// A printed value the paper got wrong, with the reason.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Typo {
    /// The row's label (ms).
    pub label: f64,
    /// What is wrong.
    pub what: &'static str,
}

/// Table 4's typos: two values of x and one label. The clock's reading names them; the
/// tests check each against the emulation (`tests/sim_paper.rs`).
pub const TABLE4_TYPOS: [Typo; 3] = [
    Typo {
        label: 4.50,
        what: "the label: the line is the 4.625 ms one, “4.62”",
    },
    Typo {
        label: 5.12,
        what: "x's sign: the line gives +20.63 µm (ẋ and ẍ are printed right)",
    },
    Typo {
        label: 13.13,
        what: "x's decimal point: the line gives −32.17 µm, printed −3.21",
    },
];

/// Whether row `row` of [`TABLE4`] has a typo in x (its x is left out of the fit).
pub fn x_is_typo(row: usize) -> bool {
    let label = TABLE4[row][0];
    TABLE4_TYPOS
        .iter()
        .any(|t| t.label == label && t.what.starts_with('x'))
}
