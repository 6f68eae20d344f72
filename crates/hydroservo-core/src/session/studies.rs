//! What the analysis views compute, without any UI: the Paper tab's tables and figure
//! data, the v sweep behind the stability map, the K·T sweep of the second-order loop, and
//! the describing-function picture; each as a [`Progressive`] computation so that a frame
//! never waits for a whole sweep, and exported as CSV ([`Table`](super::table::Table)).
//! The views keep the jobs made of them in [`super::analysis`].
//!
//! The ranges of the sweeps and the map are defined once ([`spec`]), for the app's views
//! and the CLI's `sweep` and `map` alike, so that their tables agree by construction.

use super::progressive::Progressive;
use hydroservo_sim::{
    InitialBacklash, Method, Order, PhysicalParams, Plant, Sample, Scenario, SimError, SimOptions,
    analysis, describing, paper,
    paper::{PaperValues, Reproduction},
    simulate,
    sweep::{self, HRow, KtRow, VRow},
};

/// A sweep: one row per swept value, each the value and its row (or why it failed).
pub type Sweep<R> = Progressive<(f64, Result<R, SimError>)>;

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

/// The ranges of the studies, for the app's analysis views and the CLI's `sweep` and
/// `map` (their defaults), so that the tables the two give agree by construction.
pub mod spec {
    use super::spaced;
    use hydroservo_sim::{PhysicalParams, SimError, analysis};

    /// Number of K·T values of the second-order sweep.
    pub const KT_POINTS: usize = 60;
    /// Largest K·T of the second-order sweep.
    pub const KT_MAX: f64 = 1e4;
    /// Number of v values of the stability map and the v sweep.
    pub const V_POINTS: usize = 50;
    /// Largest v of the stability map and the v sweep (fraction), unless v* is so large
    /// that the range would be short (then 1.5 × its lower end).
    pub const V_MAX: f64 = 0.05;
    /// The h (m) of the stability map's table: one column of critical x0 each.
    pub const MAP_H: [f64; 4] = [10e-6, 20e-6, 30e-6, 40e-6];

    /// The range of the second-order sweep: from just above the existence threshold
    /// 3.0448 to [`KT_MAX`].
    pub fn kt_range() -> (f64, f64) {
        (analysis::limit_cycle_threshold() * 1.001, KT_MAX)
    }

    /// The K·T values of the second-order sweep: [`KT_POINTS`] over [`kt_range`],
    /// geometrically spaced.
    pub fn kt_values() -> Vec<f64> {
        let (lo, hi) = kt_range();
        spaced(lo, hi, KT_POINTS, true)
    }

    /// `n` values of v, geometrically spaced, from `from` (default: 1.02·v*, the Hurwitz
    /// boundary of `phys`, or 0.1 % when there is none) to `to` (default [`V_MAX`], or
    /// 1.5 × the lower end when that is larger).
    pub fn v_values(
        phys: &PhysicalParams,
        from: Option<f64>,
        to: Option<f64>,
        n: usize,
    ) -> Result<Vec<f64>, SimError> {
        let lo = match from {
            Some(v) => v,
            None => phys.hurwitz_boundary()?.map_or(0.001, |v| v * 1.02),
        };
        let hi = to.unwrap_or_else(|| V_MAX.max(lo * 1.5));
        if !(lo > 0.0 && hi > lo && hi < 1.0) {
            return Err(SimError::Invalid(format!(
                "v from {lo} to {hi}: expected 0 < from < to < 1"
            )));
        }
        Ok(spaced(lo, hi, n, true))
    }
}

/// The v sweep of the third-order loop (critical x0/h, A\*/h, DF prediction per v), the
/// data of the stability map and of the v sweep plot. A v where the computation fails
/// gives its error message.
pub fn v_sweep(phys: PhysicalParams, vs: Vec<f64>, init: InitialBacklash) -> Sweep<VRow> {
    Progressive::new(vs.len(), move |i| {
        let v = vs[i];
        (v, sweep::v_row(&phys, v, init))
    })
}

/// The K·T sweep of the second-order loop (limit-cycle A/h and P/T with the DF
/// prediction per K·T).
pub fn kt_sweep(kts: Vec<f64>) -> Sweep<KtRow> {
    Progressive::new(kts.len(), move |i| {
        let kt = kts[i];
        (kt, sweep::kt_row(kt))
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
) -> Progressive<Result<PaperPart, SimError>> {
    Progressive::new(8, move |i| paper_part(&phys, values, i))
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
    /// (Re, Im) of each prediction's meeting point of the two curves, in its order.
    pub meetings: Vec<[f64; 2]>,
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
            let m = describing::minus_inverse_df(a);
            [a, m.re, m.im]
        })
        .collect();
    let predictions = describing::predict(&plant)?;
    let meetings = predictions
        .iter()
        .map(|p| {
            let m = p.meeting_point();
            [m.re, m.im]
        })
        .collect();
    Ok(DfPicture {
        nyquist,
        locus,
        predictions,
        meetings,
    })
}

/// The exact amplitude the describing-function view compares its predictions with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactAmplitude {
    /// What it is ("exact limit cycle A/h", "exact unstable orbit A*/h").
    pub name: &'static str,
    /// Its amplitude in units of h.
    pub ratio: f64,
}

/// One part of the describing-function view.
#[derive(Debug, Clone)]
pub enum DfPart {
    /// The Nyquist curve, the −1/N(A) locus and the intersections.
    Picture(DfPicture),
    /// The exact cycle (second order) or unstable orbit (third order), if there is one.
    Exact(Option<ExactAmplitude>),
}

/// The describing-function view of `plant`: its picture, then the exact amplitude (two
/// items, so that no frame waits for both).
pub fn df_study(plant: Plant) -> Progressive<Result<DfPart, SimError>> {
    Progressive::new(2, move |i| {
        if i == 0 {
            return df_picture(&plant).map(DfPart::Picture);
        }
        let exact = match plant.order {
            Order::Second => analysis::limit_cycle(&plant, 1.0, Method::Exact)?
                .cycle
                .map(|c| ExactAmplitude {
                    name: "exact limit cycle A/h",
                    ratio: c.amplitude,
                }),
            Order::Third => {
                analysis::critical_orbit(&plant, 1.0, Method::Exact)?.map(|o| ExactAmplitude {
                    name: "exact unstable orbit A*/h",
                    ratio: o.amplitude,
                })
            }
        };
        Ok(DfPart::Exact(exact))
    })
}

/// The frequency-response view's plan: the frequencies simulated and those the describing
/// function is drawn at (Hz), the command amplitudes (m), and the loop without play at the
/// curves' frequencies (a closed form, whatever the amplitude).
#[derive(Debug, Clone, PartialEq)]
pub struct BodePlan {
    /// The frequencies of the simulated points, log-spaced.
    pub frequencies: Vec<f64>,
    /// The frequencies of the describing-function and linear curves, log-spaced, denser.
    pub curve_frequencies: Vec<f64>,
    /// The command amplitudes (m): [`BODE_RATIOS`] × h, or 100 µm without play.
    pub amplitudes: Vec<f64>,
    /// The linear loop (h = 0) at each of `curve_frequencies`: (f, its gain and phase).
    pub linear: Vec<(f64, describing::ForcedSolution)>,
}

/// The command amplitudes of the frequency-response view, in units of h: about the play
/// (where the jump is), twice it, and well above it.
pub const BODE_RATIOS: [f64; 4] = [1.0, 2.0, 5.0, 20.0];

/// Simulated frequencies per amplitude in the frequency-response view.
pub const BODE_POINTS: usize = 30;

/// Frequencies of the describing-function curves per amplitude.
pub const BODE_CURVE_POINTS: usize = 160;

impl BodePlan {
    /// The plan for `plant` with play `h` (m): from a twentieth of the lower of K and 1/T
    /// (rad/s, as Hz) to four times the higher, where the loop's gain has fallen far below
    /// one.
    pub fn for_plant(plant: &Plant, h: f64) -> Result<Self, SimError> {
        let plant = plant.validated()?;
        let (a, b) = (plant.gain, 1.0 / plant.time_constant);
        let tau = std::f64::consts::TAU;
        let (from, to) = (a.min(b) / tau / 20.0, a.max(b) / tau * 4.0);
        let amplitudes = if h > 0.0 {
            BODE_RATIOS.iter().map(|r| r * h).collect()
        } else {
            vec![100e-6]
        };
        let curve_frequencies = analysis::forced::log_frequencies(from, to, BODE_CURVE_POINTS)?;
        let mut linear = Vec::with_capacity(curve_frequencies.len());
        for &f in &curve_frequencies {
            if let Some(&s) = describing::forced(&plant, 0.0, 1.0, f)?.first() {
                linear.push((f, s));
            }
        }
        Ok(Self {
            frequencies: analysis::forced::log_frequencies(from, to, BODE_POINTS)?,
            curve_frequencies,
            amplitudes,
            linear,
        })
    }
}

/// The describing function's curves at one amplitude.
#[derive(Debug, Clone)]
pub struct BodeCurves {
    /// The command amplitude (m).
    pub amplitude: f64,
    /// Per frequency (Hz): every harmonic-balance solution, smallest response first.
    pub df: Vec<(f64, Vec<describing::ForcedSolution>)>,
    /// The frequencies (Hz) where the number of solutions changes: the jumps.
    pub jumps: Vec<f64>,
}

/// One part of the frequency-response view.
#[derive(Debug, Clone)]
pub enum BodePart {
    /// An amplitude's describing-function curves and jumps.
    Curves(BodeCurves),
    /// A simulated frequency of an amplitude.
    Row(analysis::forced::BodeRow),
}

/// The frequency-response view of `scenario`'s loop (from rest at x0 = 0, the scenario's
/// initial backlash): first each amplitude's describing-function curves (one item
/// each), then the simulated points, frequency by frequency across the amplitudes.
pub fn bode_study(scenario: Scenario, plan: BodePlan) -> Progressive<Result<BodePart, SimError>> {
    let amps = plan.amplitudes.len();
    let n = amps * (1 + plan.frequencies.len());
    let scenario = Scenario {
        x0: 0.0,
        command: hydroservo_sim::Command::None,
        ..scenario
    };
    Progressive::new(n, move |i| {
        if i < amps {
            let amplitude = plan.amplitudes[i];
            let h = scenario.backlash;
            let df = plan
                .curve_frequencies
                .iter()
                .map(|&f| Ok((f, describing::forced(&scenario.plant, h, amplitude, f)?)))
                .collect::<Result<Vec<_>, SimError>>()?;
            let scan: Vec<(f64, usize)> = df.iter().map(|(f, s)| (*f, s.len())).collect();
            let jumps = describing::jumps_along(&scenario.plant, h, amplitude, &scan)?;
            return Ok(BodePart::Curves(BodeCurves {
                amplitude,
                df,
                jumps,
            }));
        }
        let k = i - amps;
        let (fi, ai) = (k / amps, k % amps);
        analysis::forced::bode_row(
            &scenario,
            plan.amplitudes[ai],
            plan.frequencies[fi],
            Method::Exact,
        )
        .map(BodePart::Row)
    })
}
