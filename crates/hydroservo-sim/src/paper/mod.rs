//! The paper's printed tables, as data, and their reproduction by the model.
//!
//! Source: Tran Van Dac, "Digital simulation of hydraulic positional servomechanism
//! considering the hysteresis backlash and the hydraulic fluid compressibility",
//! Periodica Polytechnica (Tables 1–6). The values below are copied as printed, misprints
//! included; each reproduction says where and why the model disagrees.
//!
//! What the reproduction found, with the evidence:
//! - **Table 1** follows from the formulas of [`crate::params`] with m = 20 kg and
//!   β0 = 5e-10 m²/N (the paper prints 2 kg and 5e-8: with those no row matches). Three
//!   entries are misprints: 2ζ at 2 % is printed 0.485438 where the formula gives
//!   0.483438 (one digit; the same formula reproduces every other row to 2e-4); K at
//!   1.2 % is printed 993.35 where the formula gives 993.56 (the column otherwise rises
//!   by 0.98–1.0 per row); the "1.48 %" row is the formula at v = 1.4796 %.
//! - **Hurwitz boundary**: 2ζ = K·T2 at v\* = 1.533 %, not the 1.48 % the paper states;
//!   at 1.48 % the margin is still +0.0075. An RK4 that holds the feedback over a
//!   0.03 ms step moves the boundary to about 1.48 % ([`crate::rk4`]).
//! - **Tables 5, 6 and 4** (v = 2 %) are matched by K = 1000 1/s and 2ζ = 0.483438 (the
//!   formula's 2ζ), T2 = 5.467e-4 s: "the values the paper's runs used". With the printed
//!   Table 1 row the critical values are 2.7 % and 1.9 % higher.
//! - **Table 4 after its first minimum** ([`table4`](mod@table4)) was printed by the paper's output
//!   clock: a line every 0.25 ms restarted at each reversal detected at the end of a
//!   0.005 ms step, labels the time truncated to 0.01 ms. With K = 999.309, 2ζ = 0.482503,
//!   T2 = 5.46618e-4 s fitted to the rows every row is within 0.029 µm in x, and that
//!   element puts x0 = 110.11 µm at the critical x0 (x0_c/h = 5.5047, Table 5: 5.505). The
//!   typos: x(5.12)'s sign, x(13.13)'s decimal point, the label "4.50" (the 4.625 ms line);
//!   the labels 3.00, 3.50, 4.00 are not their lines' times (3.030, 3.530, 4.030 ms).
//! - **Second order**: with the paper's K = 957, T = 2.39e-4 s (K·T = 0.229) the loop has
//!   no limit cycle at all. Its Table 2 is a limit cycle of angular frequency
//!   √957/2.39e-4 = 1.29437e5 rad/s, so its program used T² as the ẍ coefficient; its
//!   Fig. 8 and Table 3 amplitude ratio A/h = 48.1339 needs K·T ≈ 1.49e3. Table 3's
//!   amplitudes are printed a factor 10 too small (Fig. 8: h = 0.01 cm, x0 = 0.481339 cm;
//!   Table 3: h = 100 µm, A = 481.39 µm).

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

mod printed;
pub mod table4;

pub use printed::{
    FIG8_RATIO, INCOMPRESSIBLE, PAPER_V_CRITICAL, TABLE1, TABLE3, TABLE3_MISPRINT, TABLE4, TABLE5,
    TABLE6,
};

use super::analysis;
use super::{
    InitialBacklash, Method, PhysicalParams, Plant, Sample, Scenario, SimError, SimOptions,
    simulate,
};

/// Which third-order parameters at v = 2 % a reproduction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PaperValues {
    /// The printed Table 1 row: K = 997.55, 2ζ = 0.485438, T2 = 5.467e-4 s.
    Table1,
    /// The values the paper's runs used: K = 1000, 2ζ = 0.483438, T2 = 5.467e-4 s.
    #[default]
    Runs,
}

impl PaperValues {
    /// The third-order plant at v = 2 %.
    pub fn plant(self) -> Plant {
        let (k, two_zeta) = match self {
            Self::Table1 => (997.55, 0.485438),
            Self::Runs => (1000.0, 0.483438),
        };
        Plant {
            order: super::Order::Third,
            gain: k,
            time_constant: 5.467e-4,
            zeta: 0.5 * two_zeta,
        }
    }

    /// A short description.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Table1 => "Table 1 row at v = 2 %: K = 997.55 1/s, 2ζ = 0.485438, T2 = 0.5467 ms",
            Self::Runs => {
                "values the paper's runs used: K = 1000 1/s, 2ζ = 0.483438, T2 = 0.5467 ms"
            }
        }
    }
}

/// A printed value beside the computed one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Compared {
    /// As printed.
    pub paper: f64,
    /// From the model, in the paper's units.
    pub computed: Option<f64>,
}

impl Compared {
    /// |computed − paper| / |paper|, or the absolute difference where the paper prints 0.
    pub fn rel_error(&self) -> Option<f64> {
        let c = self.computed?;
        Some(if self.paper == 0.0 {
            c.abs()
        } else {
            ((c - self.paper) / self.paper).abs()
        })
    }
}

/// One row of a reproduced table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The row's input, in the paper's units (v %, h µm, t ms).
    pub key: f64,
    /// When the paper's program printed the row (ms), where that is not its key (Table 4,
    /// [`table4`](mod@table4)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub printed_at: Option<f64>,
    /// The printed columns beside the computed ones.
    pub values: Vec<Compared>,
    /// Why this row disagrees, if it is known to.
    pub note: Option<String>,
}

/// A reproduced table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// "table1", "table3", …
    pub id: &'static str,
    /// What the table is and which parameters reproduce it.
    pub title: String,
    /// Name and unit of the key column.
    pub key_label: &'static str,
    /// Names and units of the value columns.
    pub value_labels: Vec<&'static str>,
    /// The rows.
    pub rows: Vec<Row>,
    /// What to know about the comparison as a whole.
    pub notes: Vec<String>,
}

impl Reproduction {
    /// The largest relative error over the rows without a note.
    pub fn max_rel_error(&self) -> f64 {
        self.rows
            .iter()
            .filter(|r| r.note.is_none())
            .flat_map(|r| r.values.iter().filter_map(Compared::rel_error))
            .fold(0.0, f64::max)
    }
}

/// Table 1 from the physical data.
pub fn table1(phys: &PhysicalParams) -> Result<Reproduction, SimError> {
    let mut rows = Vec::new();
    for [v, t2, two_zeta, k] in TABLE1 {
        let p = phys.third_order(v / 100.0)?;
        let note = if v == 2.0 {
            Some("misprint: 2ζ is 0.483438 by the formula (one digit differs)".to_owned())
        } else if v == 1.2 {
            Some("misprint: K is 993.56 by the formula (the column rises ~0.99 a row)".to_owned())
        } else if v == 1.48 {
            Some("this row was computed at v = 1.4796 %".to_owned())
        } else {
            None
        };
        rows.push(Row {
            key: v,
            printed_at: None,
            values: vec![
                Compared {
                    paper: t2,
                    computed: Some(p.time_constant * 1e4),
                },
                Compared {
                    paper: two_zeta,
                    computed: Some(p.two_zeta()),
                },
                Compared {
                    paper: k,
                    computed: Some(p.gain),
                },
            ],
            note,
        });
    }
    let v_star = phys.hurwitz_boundary()?;
    Ok(Reproduction {
        id: "table1",
        title: "Table 1: T2, 2ζ and K versus the air volume ratio v (formulas of Table 1, \
                m = 20 kg, β0 = 5e-10 m²/N)"
            .into(),
        key_label: "v (%)",
        value_labels: vec!["T2 (1e-4 s)", "2ζ", "K (1/s)"],
        rows,
        notes: vec![
            "The paper prints m = 2 kg and β0 = 5e-8 m²/N; with them no row matches. \
             m = 20 kg and β0 = 5e-10 m²/N reproduce every other entry to its printed precision."
                .into(),
            format!(
                "Hurwitz boundary 2ζ = K·T2: v* = {} (the paper states 1.48 %, where the \
                 margin is still {:+.4}).",
                v_star.map_or("none".to_owned(), |v| format!("{:.4} %", v * 100.0)),
                phys.third_order(PAPER_V_CRITICAL)?.hurwitz_margin()
            ),
        ],
    })
}

/// K·T of the second-order loop whose limit cycle has A/h = `ratio`: a root of the exact
/// limit-cycle amplitude, which increases with K·T, bracketed and then found by the
/// Illinois variant of regula falsi in ln K·T. For Fig. 8's ratio that is 14 limit cycles
/// (6 of them to bracket) where a bisection to the same 1e-12 took 46; the app's presets
/// need it in their first frame.
pub fn kt_for_ratio(ratio: f64) -> Result<f64, SimError> {
    SimError::check(
        "amplitude ratio",
        ratio,
        |r| r > 1.3 && r < 1e4,
        "1.3 < A/h < 1e4",
    )?;
    // A/h − ratio at K·T = e^u; below the threshold there is no cycle (A = 0).
    let f = |u: f64| -> f64 {
        Plant::second(u.exp(), 1.0)
            .and_then(|p| analysis::limit_cycle(&p, 1.0, Method::Exact))
            .ok()
            .and_then(|r| r.cycle)
            .map_or(0.0, |c| c.amplitude)
            - ratio
    };
    let (mut a, mut b) = (analysis::limit_cycle_threshold().ln(), 10f64.ln());
    let (mut fa, mut fb) = (f(a), f(b));
    while fb < 0.0 {
        (a, fa) = (b, fb);
        b += 4f64.ln();
        if b > 1e9f64.ln() {
            return Err(SimError::Invalid(format!("no K·T gives A/h = {ratio}")));
        }
        fb = f(b);
    }
    // Illinois: the secant of the bracket's ends, halving the value kept at an end that
    // stays twice in a row, so that both ends close in.
    let mut kept = 0i8;
    for _ in 0..200 {
        if b - a < 1e-12 {
            break;
        }
        let c = if fb > fa {
            (a * fb - b * fa) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        let c = c.clamp(a, b);
        let fc = f(c);
        if fc == 0.0 {
            return Ok(c.exp());
        }
        if fc < 0.0 {
            (a, fa) = (c, fc);
            if kept == -1 {
                fb *= 0.5;
            }
            kept = -1;
        } else {
            (b, fb) = (c, fc);
            if kept == 1 {
                fa *= 0.5;
            }
            kept = 1;
        }
    }
    Ok((0.5 * (a + b)).exp())
}

/// The second-order element the paper's runs behaved as: K·T fitted to Fig. 8's ratio
/// A/h = 48.1339, and the angular frequency √K/T = √957/2.39e-4 of its Table 2.
pub fn second_order_runs() -> Result<Plant, SimError> {
    static KT: OnceLock<Result<f64, SimError>> = OnceLock::new();
    let kt = KT.get_or_init(|| kt_for_ratio(FIG8_RATIO)).clone()?;
    let omega_n = INCOMPRESSIBLE.0.sqrt() / INCOMPRESSIBLE.1;
    // Dimensional: T·ẍ + ẋ + K·x_k = 0 with √(K/T) = ω_n and K·T = kt.
    let t = kt.sqrt() / omega_n;
    Plant::second(kt / t, t)
}

/// Table 3 as meant: h (µm) and the limit-cycle amplitude (µm), the printed amplitudes
/// times [`TABLE3_MISPRINT`].
pub fn table3_as_meant() -> [[f64; 2]; 9] {
    TABLE3.map(|[h, a]| [h, a * TABLE3_MISPRINT])
}

/// Table 3 with the second-order element of [`second_order_runs`].
pub fn table3() -> Result<Reproduction, SimError> {
    let plant = second_order_runs()?;
    let paper_plant = Plant::second(INCOMPRESSIBLE.0, INCOMPRESSIBLE.1)?;
    let literal = analysis::limit_cycle(&paper_plant, 1e-5, Method::Exact)?;
    let mut rows = Vec::new();
    for [h, a] in table3_as_meant() {
        let r = analysis::limit_cycle(&plant, h * 1e-6, Method::Exact)?;
        rows.push(Row {
            key: h,
            printed_at: None,
            values: vec![Compared {
                paper: a,
                computed: r.cycle.map(|c| c.amplitude * 1e6),
            }],
            note: None,
        });
    }
    Ok(Reproduction {
        id: "table3",
        title: format!(
            "Table 3: second-order limit-cycle amplitude versus h (K·T = {:.2} fitted to Fig. 8; \
             printed amplitudes ×10)",
            plant.kt()
        ),
        key_label: "h (µm)",
        value_labels: vec!["A (µm)"],
        rows,
        notes: vec![
            "Table 3's amplitudes are printed a factor 10 too small: Fig. 8 has h = 0.01 cm \
             with the cycle at x0 = 0.481339 cm, Table 3 has h = 100 µm with A = 481.39 µm."
                .into(),
            format!(
                "With the paper's own K = 957, T = 2.39e-4 s (K·T = 0.229): {}",
                literal.reason
            ),
            "The model is exactly homogeneous, so the computed column is exactly proportional \
             to h; the paper's 0.1–0.2 % scatter is numerical noise of its method."
                .into(),
        ],
    })
}

/// Tables 5 and 6 (critical x0 and critical amplitude versus h at v = 2 %).
pub fn tables5_6(values: PaperValues) -> Result<(Reproduction, Reproduction), SimError> {
    let plant = values.plant();
    let unit = analysis::critical(
        &plant,
        1.0,
        InitialBacklash::FromBelow,
        Method::Exact,
        1e-10,
    )?;
    let mut r5 = Vec::new();
    let mut r6 = Vec::new();
    for ([h, x0], [_, a]) in TABLE5.into_iter().zip(TABLE6) {
        let (x0c, amp) = if h == 0.0 {
            (Some(0.0), Some(0.0))
        } else {
            let r = analysis::critical(
                &plant,
                h * 1e-6,
                InitialBacklash::FromBelow,
                Method::Exact,
                1e-10,
            )?;
            (
                r.x0_critical.map(|v| v * 1e6),
                r.orbit.map(|o| o.amplitude * 1e6),
            )
        };
        r5.push(Row {
            key: h,
            printed_at: None,
            values: vec![Compared {
                paper: x0,
                computed: x0c,
            }],
            note: None,
        });
        r6.push(Row {
            key: h,
            printed_at: None,
            values: vec![Compared {
                paper: a,
                computed: amp,
            }],
            note: None,
        });
    }
    let ratio = |x: Option<f64>| x.map_or("none".to_owned(), |v| format!("{v:.5}"));
    Ok((
        Reproduction {
            id: "table5",
            title: format!(
                "Table 5: critical initial displacement x0 versus h, {}",
                values.describe()
            ),
            key_label: "h (µm)",
            value_labels: vec!["x0_c (µm)"],
            rows: r5,
            notes: vec![format!(
                "x0_c/h = {} (x_k(0) = x0 − h); the paper's 110.1/20 = 5.505.",
                ratio(unit.x0_critical)
            )],
        },
        Reproduction {
            id: "table6",
            title: format!(
                "Table 6: critical oscillation amplitude versus h, {}",
                values.describe()
            ),
            key_label: "h (µm)",
            value_labels: vec!["A* (µm)"],
            rows: r6,
            notes: vec![format!(
                "A*/h = {} (the unstable symmetric periodic orbit); the paper's 65.15/20 = 3.2575.",
                ratio(unit.orbit.map(|o| o.amplitude))
            )],
        },
    ))
}

/// Table 4's time series (h = 20 µm, x0 = 110.11 µm, x_k(0) = x0 − h): each row beside
/// the model at its label (exact method, with `values`) and beside the model at the
/// instant the paper's program printed it ([`table4::clock`]: its output clock, with
/// K, 2ζ and T2 fitted to the rows), with the typos named.
pub fn table4(values: PaperValues) -> Result<Reproduction, SimError> {
    let (h, x0) = table4::TABLE4_RUN;
    let scenario = Scenario::new(values.plant(), h, x0);
    let dt = 1e-5;
    let run = simulate(
        &scenario,
        &SimOptions {
            duration: table4::TABLE4_DURATION,
            sample_interval: dt,
            ..SimOptions::default()
        },
    )?;
    let clock = table4::clock()?;
    let rows = TABLE4
        .iter()
        .enumerate()
        .map(|(i, &[t, x, y, z])| {
            let s = run.samples.get((t * 1e-3 / dt).round() as usize);
            let line = clock.rows.iter().find(|m| m.row == i);
            let printed_at = line.map(|m| m.line.t * 1e3);
            let typo = table4::TABLE4_TYPOS.iter().find(|ty| ty.label == t);
            let note = match (typo, line) {
                (Some(ty), _) => Some(format!("typo: {}", ty.what)),
                (None, Some(m)) if !m.label_agrees => Some(format!(
                    "printed at {:.3} ms (by the clock's rule its label would be {:.2})",
                    m.line.t * 1e3,
                    m.line.label
                )),
                (None, Some(m)) if t > 2.5 => Some(format!(
                    "printed at {:.3} ms, {} × 0.25 ms after a reversal detected at {:.3} ms",
                    m.line.t * 1e3,
                    m.line.count,
                    m.line.t * 1e3 - 0.25 * m.line.count as f64
                )),
                _ => None,
            };
            let at = |f: fn(&Sample) -> f64| line.map(|m| f(&m.line.sample));
            Row {
                key: t,
                printed_at,
                values: vec![
                    Compared {
                        paper: x,
                        computed: s.map(|s| s.x * 1e6),
                    },
                    Compared {
                        paper: y,
                        computed: s.map(|s| s.v * 1e2),
                    },
                    Compared {
                        paper: z,
                        computed: s.map(|s| s.a),
                    },
                    Compared {
                        paper: x,
                        computed: at(|s| s.x * 1e6),
                    },
                    Compared {
                        paper: y,
                        computed: at(|s| s.v * 1e2),
                    },
                    Compared {
                        paper: z,
                        computed: at(|s| s.a),
                    },
                ],
                note,
            }
        })
        .collect();
    Ok(Reproduction {
        id: "table4",
        title: format!(
            "Table 4: x(t), ẋ(t), ẍ(t) at h = 20 µm, x0 = 110.11 µm, {}",
            values.describe()
        ),
        key_label: "t (ms)",
        value_labels: vec![
            "x (µm)",
            "ẋ (1e-2 m/s)",
            "ẍ (m/s²)",
            "x at print (µm)",
            "ẋ at print (1e-2 m/s)",
            "ẍ at print (m/s²)",
        ],
        rows,
        notes: table4_notes(clock),
    })
}

/// What Table 4's reproduction says of the table as a whole: the clock and the fitted
/// element, the labels and typos, what is not explained.
fn table4_notes(clock: &table4::ClockFit) -> Vec<String> {
    let runs = PaperValues::Runs.plant();
    let moved = |a: f64, b: f64| 100.0 * (a / b - 1.0);
    let p = clock.plant;
    vec![
        format!(
            "The first three columns are the model at the rows' labels; up to the first \
                 minimum (t ≤ 2.5 ms) they agree to 0.03 µm in x, and from 3 ms on they depart \
                 by up to a few µm, because the rows were printed at other times than their \
                 labels: the paper's program printed a line every 0.25 ms with its clock \
                 restarted at each reversal it detected (at the end of an RK4 step of \
                 0.005 ms), and the table kept about every second line. The columns \
                 “at print” are the model at those instants with K = {:.3} ({:+.3} %), \
                 2ζ = {:.6} ({:+.3} %), T2 = {:.5e} s ({:+.3} %) fitted to the rows (against \
                 K = 1000, 2ζ = 0.483438, T2 = 5.467e-4 s): every row within {:.3} µm in x \
                 (the two typos of x out), {:.4}·10⁻² m/s in ẋ and {:.2} m/s² in ẍ.",
            p.gain,
            moved(p.gain, runs.gain),
            p.two_zeta(),
            moved(p.two_zeta(), runs.two_zeta()),
            p.time_constant,
            moved(p.time_constant, runs.time_constant),
            clock.max_dx,
            clock.max_dv,
            clock.max_da,
        ),
        format!(
            "From the second reversal on every label is its line's time truncated to \
                 0.01 ms ({} of the {} rows printed at their labels); the rows labelled \
                 3.00, 3.50 and 4.00 were printed at 3.030, 3.530 and 4.030 ms (their labels \
                 are not those times), and “4.50” is the 4.625 ms line. The typos are x(5.12) \
                 (the sign), x(13.13) (the decimal point) and the label “4.50”.",
            clock.labels_agree(),
            clock.rows.len()
        ),
        "Not explained: ẋ and ẍ are off by up to 4e-4 relative already at the labels \
             of rows 0.5–2.0 ms; Table 6's A*/h = 3.2575 against 3.2459 with the fitted \
             element; the 1.48 % stability boundary."
            .into(),
    ]
}

/// Every reproduced table, in the paper's order.
pub fn reproduce_all(
    phys: &PhysicalParams,
    values: PaperValues,
) -> Result<Vec<Reproduction>, SimError> {
    let (t5, t6) = tables5_6(values)?;
    Ok(vec![table1(phys)?, table3()?, table4(values)?, t5, t6])
}

#[cfg(test)]
mod tests;
