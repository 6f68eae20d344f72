//! The frequency-response view: the closed loop's gain and phase against the command's
//! frequency at several amplitudes (in units of h), each point simulated to a periodic
//! steady state, beside the linear loop (h = 0) and the describing function's every
//! solution, the jumps marked; then the Nyquist picture of the free oscillations.

use egui::{Color32, RichText, Ui};

use super::{Chart, Marker, Series, csv_button, error_label, progress};
use crate::session::analysis::Analysis;
use crate::session::studies::{BodeCurves, BodePart, BodePlan};
use crate::session::table::Table;
use crate::session::{AnalysisView, Settings};
use crate::sim::analysis::forced::{
    BodeRow, MAX_PERIODS, SAMPLES_PER_PERIOD, STEADY_TOL, SineSteady,
};
use crate::sim::describing::ForcedSolution;
use crate::ui::axis::{Axes, AxisSpec};
use crate::ui::export::Note;
use crate::ui::theme::SERIES;

/// The colour of the linear loop's curve.
const LINEAR: Color32 = crate::ui::theme::GAP_LINE;

/// The amplitude's name: "A = 2·h", or in µm without play.
fn amplitude_name(amplitude: f64, h: f64) -> String {
    if h > 0.0 {
        format!("A = {}·h", amplitude / h)
    } else {
        format!("A = {} µm", amplitude * 1e6)
    }
}

/// What the view draws of one quantity (gain or phase in degrees) of a solution or a
/// simulated fundamental.
type Pick = fn(f64, f64) -> f64;

/// The frequency-response view.
pub fn ui(ui: &mut Ui, a: &mut Analysis, s: &Settings, note: &Note) {
    let (plan, job) = match a.bode_job(s) {
        Ok(j) => j,
        Err(e) => return error_label(ui, e),
    };
    let plan = plan.clone();
    progress(ui, "Frequency response", job);
    let mut curves: Vec<&BodeCurves> = Vec::new();
    let mut rows: Vec<&BodeRow> = Vec::new();
    for part in job.results() {
        match part {
            Ok(BodePart::Curves(c)) => curves.push(c),
            Ok(BodePart::Row(r)) => rows.push(r),
            Err(e) => error_label(ui, e),
        }
    }
    ui.label(
        "A sine command x_a = A·sin 2πft at each amplitude A. Each point is a run from rest at \
         x0 = 0, simulated with the exact method until its last period repeats the one before \
         to 1e-6 of the motion, counting what a geometrically dying transient has still to go \
         (estimated from the same difference four periods earlier), at most 600 periods; its \
         fundamental is the Fourier coefficient over the last period, the mean's creep taken \
         out (below the play x drifts while x_k stands still, and settles in its mean only \
         ever more slowly). A response that repeats \
         only every second or third period (a sub-harmonic) is drawn too; one that never \
         repeats is listed below. Dashed: the describing function's harmonic balance \
         X·|1 + G·N(X/h)| = |G|·A, every solution; where it has \
         three the loop has two responses and jumps between them at the frequencies marked \
         by vertical dashes. Solid grey: the loop without play. One colour an amplitude; a \
         click on its name in the legend hides or shows it.",
    );
    let h = s.h;
    let link = egui::Id::unique("bode frequency axis");
    let chart = |id: &str, y: AxisSpec, pick: Pick| {
        bode_chart(id, y, pick, (&plan, &curves, &rows), h).linked(link)
    };
    chart("bode gain", AxisSpec::log("gain |X/A|"), |g, _| g).show(ui);
    chart("bode phase", AxisSpec::linear("phase (deg)"), |_, p| {
        p.to_degrees()
    })
    .without_legend()
    .show(ui);
    summary(ui, &plan, &curves, &rows, h);
    csv_button(
        ui,
        note,
        "CSV: frequency response",
        "frequency-response.csv",
        || Table::of_bode(&rows.iter().map(|r| (*r).clone()).collect::<Vec<_>>()),
    );
    ui.separator();
    ui.heading("Free oscillations: the Nyquist curve and −1/N(A)");
    ui.label(
        "Without a command, harmonic balance predicts an oscillation where G(jω) meets \
         −1/N(A): the limit cycle (second order) or the critical orbit (third order).",
    );
    if ui
        .button("Open the Describing function view")
        .on_hover_text("The same picture with each prediction against the exact cycle")
        .clicked()
    {
        a.view = AnalysisView::Describing;
        return;
    }
    super::describing::nyquist_of(ui, a, s);
}

/// The gain or the phase chart: the linear loop, each amplitude's describing-function
/// branches and simulated points, the jumps.
fn bode_chart(
    id: &str,
    y: AxisSpec,
    pick: Pick,
    (plan, curves, rows): (&BodePlan, &[&BodeCurves], &[&BodeRow]),
    h: f64,
) -> Chart {
    let mut chart = Chart::new(id, Axes::new(AxisSpec::log("f (Hz)"), y), 260.0);
    let linear: Vec<[f64; 2]> = plan
        .linear
        .iter()
        .map(|(f, s)| [*f, pick(s.gain, s.phase)])
        .collect();
    if !linear.is_empty() {
        chart = chart.with(Series::line("linear loop (h = 0)", linear, LINEAR));
    }
    for (i, &amplitude) in plan.amplitudes.iter().enumerate() {
        let color = SERIES[i % SERIES.len()];
        let name = amplitude_name(amplitude, h);
        if h > 0.0
            && let Some(c) = curves.iter().find(|c| c.amplitude == amplitude)
        {
            let branch = |which: fn(&[ForcedSolution]) -> Option<&ForcedSolution>| {
                c.df.iter()
                    .filter_map(|(f, sols)| which(sols).map(|s| [*f, pick(s.gain, s.phase)]))
                    .collect::<Vec<_>>()
            };
            // One name for the amplitude's points, branches and jumps: one legend entry
            // that shows or hides them together.
            chart = chart.with(Series::dashed(
                name.clone(),
                branch(<[ForcedSolution]>::last),
                color,
            ));
            let lower = branch(|s| if s.len() > 1 { s.first() } else { None });
            if !lower.is_empty() {
                chart = chart.with(Series::dashed(name.clone(), lower, color));
            }
            for &f in &c.jumps {
                chart = chart.marker(Marker {
                    name: name.clone(),
                    x: f,
                    color,
                    dashed: true,
                });
            }
        }
        let simulated: Vec<[f64; 2]> = rows
            .iter()
            .filter(|r| r.amplitude == amplitude)
            .filter_map(|r| {
                let f = r.fundamental()?;
                Some([r.frequency, pick(f.gain, f.phase)])
            })
            .collect();
        chart = chart.with(Series::dots(name, simulated, color));
    }
    chart
}

/// Per amplitude: the jumps, the points settled, sub-harmonic or not, and the largest
/// difference between the describing function and the simulation.
fn summary(ui: &mut Ui, plan: &BodePlan, curves: &[&BodeCurves], rows: &[&BodeRow], h: f64) {
    egui::ScrollArea::horizontal()
        .id_salt("bode summary scroll")
        .show(ui, |ui| {
            egui::Grid::new("bode summary")
                .striped(true)
                .show(ui, |ui| {
                    for head in [
                        "amplitude",
                        "jumps (Hz)",
                        "periodic",
                        "sub-harmonic",
                        "not settled",
                        "unstable",
                        "DF vs simulated gain",
                    ] {
                        ui.label(RichText::new(head).strong());
                    }
                    ui.end_row();
                    for &amplitude in &plan.amplitudes {
                        let mine: Vec<&&BodeRow> =
                            rows.iter().filter(|r| r.amplitude == amplitude).collect();
                        let count = |f: fn(&SineSteady) -> bool| {
                            mine.iter().filter(|r| f(&r.simulated.steady)).count()
                        };
                        ui.label(amplitude_name(amplitude, h));
                        let jumps = curves.iter().find(|c| c.amplitude == amplitude).map_or(
                            "…".to_owned(),
                            |c| {
                                if c.jumps.is_empty() {
                                    "none".to_owned()
                                } else {
                                    c.jumps
                                        .iter()
                                        .map(|f| format!("{f:.1}"))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                }
                            },
                        );
                        ui.label(jumps);
                        ui.label(count(|s| matches!(s, SineSteady::Periodic(_))).to_string());
                        ui.label(
                            count(|s| matches!(s, SineSteady::Subharmonic { .. })).to_string(),
                        );
                        ui.label(count(|s| matches!(s, SineSteady::NotSettled { .. })).to_string());
                        ui.label(count(|s| matches!(s, SineSteady::Unstable)).to_string());
                        // Where the DF has one solution and the run is periodic.
                        let worst = mine
                            .iter()
                            .filter_map(|r| {
                                let SineSteady::Periodic(f) = r.simulated.steady else {
                                    return None;
                                };
                                let [one] = r.df.as_slice() else {
                                    return None;
                                };
                                Some((one.gain - f.gain).abs() / f.gain)
                            })
                            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
                        ui.label(worst.map_or("—".to_owned(), |w| format!("≤ {:.2} %", 100.0 * w)));
                        ui.end_row();
                    }
                });
        });
    ui.label(
        RichText::new(format!(
            "{SAMPLES_PER_PERIOD} samples a period; periodic when what is left of the \
             transient is below {STEADY_TOL:e} of the motion; at most {MAX_PERIODS} periods."
        ))
        .small()
        .weak(),
    );
}
