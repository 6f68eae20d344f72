//! The analysis views: the paper's tables and figures computed live from the model, the
//! stability map, the sweeps with the describing-function prediction, and the Nyquist
//! picture. The computations are in [`crate::session::studies`]; here they are advanced
//! a few milliseconds per frame, drawn with egui_plot, and exported as CSV.

use egui::{Color32, RichText, Ui};
use egui_plot::{FilledArea, Legend, Line, LineStyle, Plot, PlotPoints, Points, VLine};

use crate::session::studies::{self, Budget, DfPicture, PaperPart, Progressive, Table, spaced};
use crate::session::{Settings, StartBacklash};
use crate::sim::paper::{self, PaperValues, Reproduction};
use crate::sim::sweep::{KtRow, VRow};
use crate::sim::{InitialBacklash, Order, PhysicalParams, analysis};

/// Time given to the analysis computations in one frame (s).
pub const FRAME_BUDGET: f64 = 0.008;

/// Number of v values of the stability map and v sweep.
pub const MAP_POINTS: usize = 50;

/// Largest v of the map and v sweep (fraction).
pub const MAP_V_MAX: f64 = 0.05;

/// Number of K·T values of the second-order sweep.
pub const KT_POINTS: usize = 60;

/// Which analysis view is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum View {
    /// The paper's tables and figures.
    #[default]
    Paper,
    /// The (h, x0) plane split by the critical line.
    Map,
    /// Limit cycle versus K·T, critical values versus v, with the DF prediction.
    Sweeps,
    /// The Nyquist curve and −1/N(A).
    Describing,
}

type VJob = Progressive<(f64, Result<VRow, String>)>;
type KtJob = Progressive<(f64, Result<KtRow, String>)>;
type PaperJob = Progressive<Result<PaperPart, String>>;
/// Physical data, v (bits) and initial backlash of a cached critical row.
type AtVKey = (PhysicalParams, u64, InitialBacklash);

/// The analysis views' state: the jobs (kept per parameter set) and the choices.
pub struct Analysis {
    /// The view shown.
    pub view: View,
    /// Third-order values at v = 2 % for the Paper tab.
    pub values: PaperValues,
    paper: Option<((PhysicalParams, PaperValues), PaperJob)>,
    v_sweep: Option<((PhysicalParams, InitialBacklash), VJob)>,
    kt_sweep: Option<KtJob>,
    /// The v sweep's row at the settings' own v (the map's bold line).
    at_v: Option<(AtVKey, Result<VRow, String>)>,
    /// The last export's outcome, shown under the view.
    pub export_note: Option<String>,
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            view: View::Paper,
            values: PaperValues::Runs,
            paper: None,
            v_sweep: None,
            kt_sweep: None,
            at_v: None,
            export_note: None,
        }
    }
}

/// What the views ask the app to do.
pub enum Action {
    /// Load these settings into the simulation view.
    Load(Settings),
    /// Save the analysis area as a PNG of this name.
    Png(String),
}

fn init_of(s: &Settings) -> InitialBacklash {
    match s.start {
        StartBacklash::FromAbove => InitialBacklash::FromAbove,
        _ => InitialBacklash::FromBelow,
    }
}

impl Analysis {
    /// The Paper tab's job for these data, started (or restarted for new data).
    pub fn paper_job(&mut self, phys: PhysicalParams) -> &mut PaperJob {
        let key = (phys, self.values);
        if self.paper.as_ref().is_none_or(|(k, _)| *k != key) {
            self.paper = Some((key, studies::paper_tab(phys, self.values)));
        }
        &mut self.paper.as_mut().expect("just set").1
    }

    /// The v sweep's job (stability map and v sweep) for these data.
    pub fn v_job(&mut self, phys: PhysicalParams, init: InitialBacklash) -> &mut VJob {
        let key = (phys, init);
        if self.v_sweep.as_ref().is_none_or(|(k, _)| *k != key) {
            let lo = phys
                .hurwitz_boundary()
                .ok()
                .flatten()
                .map_or(0.001, |v| v * 1.02);
            let vs = spaced(lo, MAP_V_MAX.max(lo * 1.5), MAP_POINTS, true);
            self.v_sweep = Some((key, studies::v_sweep(phys, vs, init)));
        }
        &mut self.v_sweep.as_mut().expect("just set").1
    }

    /// The critical values at exactly this v (cached per data, v and start).
    pub fn row_at(
        &mut self,
        phys: PhysicalParams,
        v: f64,
        init: InitialBacklash,
    ) -> &Result<VRow, String> {
        let key = (phys, v.to_bits(), init);
        if self.at_v.as_ref().is_none_or(|(k, _)| *k != key) {
            let row = crate::sim::sweep::v_row(&phys, v, init).map_err(|e| e.to_string());
            self.at_v = Some((key, row));
        }
        &self.at_v.as_ref().expect("just set").1
    }

    /// The K·T sweep's job.
    pub fn kt_job(&mut self) -> &mut KtJob {
        self.kt_sweep.get_or_insert_with(|| {
            studies::kt_sweep(spaced(
                analysis::limit_cycle_threshold() * 1.001,
                1e4,
                KT_POINTS,
                true,
            ))
        })
    }

    /// Advances the job of the view shown by one frame's budget; true while work is left.
    pub fn advance(&mut self, s: &Settings) -> bool {
        let budget = Budget::time(FRAME_BUDGET);
        match self.view {
            View::Paper => {
                let j = self.paper_job(s.physical);
                j.step(budget);
                !j.finished()
            }
            View::Map => {
                let j = self.v_job(s.physical, init_of(s));
                j.step(budget);
                !j.finished()
            }
            View::Sweeps => {
                let v = self.v_job(s.physical, init_of(s));
                v.step(budget);
                let v_left = !v.finished();
                let k = self.kt_job();
                k.step(budget);
                v_left || !k.finished()
            }
            View::Describing => false,
        }
    }
}

/// Draws the analysis views; returns what the app should do.
pub fn show(ui: &mut Ui, a: &mut Analysis, s: &Settings) -> Option<Action> {
    let mut png = None;
    ui.horizontal_wrapped(|ui| {
        for (v, label, tip) in [
            (
                View::Paper,
                "Paper",
                "Tables 1, 3–6 and Figs. 4–6, 10, 12, 13 computed from the model beside the printed values",
            ),
            (
                View::Map,
                "Stability map",
                "The (h, x0) plane split by the critical line; click to run that scenario",
            ),
            (
                View::Sweeps,
                "Sweeps",
                "Limit cycle versus K·T, critical values versus v, with the describing-function prediction",
            ),
            (
                View::Describing,
                "Describing function",
                "Nyquist curve of the linear element with the −1/N(A) locus of the backlash",
            ),
        ] {
            ui.selectable_value(&mut a.view, v, label).on_hover_text(tip);
        }
        ui.separator();
        if ui
            .button("PNG")
            .on_hover_text("Save what this view shows as a PNG image")
            .clicked()
        {
            png = Some(Action::Png(format!("{}.png", file_stem(a.view))));
        }
    });
    ui.separator();
    if let Some(n) = &a.export_note {
        ui.label(RichText::new(n).small());
    }
    let mut action = None;
    egui::ScrollArea::both()
        .auto_shrink([false, false])
        .show(ui, |ui| match a.view {
            View::Paper => paper_view(ui, a, s),
            View::Map => action = map_view(ui, a, s),
            View::Sweeps => sweeps_view(ui, a, s),
            View::Describing => df_view(ui, s),
        });
    action.or(png)
}

fn file_stem(v: View) -> &'static str {
    match v {
        View::Paper => "paper",
        View::Map => "stability-map",
        View::Sweeps => "sweeps",
        View::Describing => "describing-function",
    }
}

/// A progress bar and a cancel button while a job runs, or what a cancel left.
fn progress<T>(ui: &mut Ui, what: &str, job: &mut Progressive<T>) {
    if job.finished() {
        if job.cancelled() {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "{what}: cancelled after {} of {}",
                    job.results().len(),
                    job.len()
                ));
            });
        }
        return;
    }
    ui.horizontal(|ui| {
        ui.add(
            egui::ProgressBar::new(job.progress())
                .desired_width(220.0)
                .text(format!("{what}: {} of {}", job.results().len(), job.len())),
        );
        if ui
            .button("Cancel")
            .on_hover_text("Stop this computation")
            .clicked()
        {
            job.cancel();
        }
    });
}

fn export(
    ui: &mut Ui,
    note: &mut Option<String>,
    label: &str,
    file: &str,
    table: impl FnOnce() -> Table,
) {
    if ui
        .small_button(label)
        .on_hover_text(format!("Save as CSV ({file})"))
        .clicked()
    {
        *note = Some(match super::export::save_text(file, &table().to_csv()) {
            Ok(where_) => format!("Exported {file}: {where_}"),
            Err(e) => format!("Export of {file} failed: {e}"),
        });
    }
}

fn paper_view(ui: &mut Ui, a: &mut Analysis, s: &Settings) {
    ui.horizontal(|ui| {
        ui.label("Third order at v = 2 %:");
        ui.radio_value(
            &mut a.values,
            PaperValues::Runs,
            "values the paper's runs used",
        )
        .on_hover_text(PaperValues::Runs.describe());
        ui.radio_value(&mut a.values, PaperValues::Table1, "Table 1 values")
            .on_hover_text(PaperValues::Table1.describe());
    });
    ui.label(
        RichText::new(
            "Every computed number below comes from the model and the physical data of the \
             controls panel; the printed values are the paper's, misprints included.",
        )
        .small(),
    );
    let mut note = a.export_note.take();
    let job = a.paper_job(s.physical);
    progress(ui, "Paper tab", job);
    for part in job.results() {
        match part {
            Err(e) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            Ok(PaperPart::Tables(ts)) => {
                for t in ts {
                    reproduction(ui, t, &mut note);
                }
            }
            Ok(PaperPart::Curves(c)) => figs_4_6(ui, c, &mut note),
            Ok(PaperPart::Fig10(rows)) => {
                ui.heading("Fig. 10: limit-cycle amplitude versus h (second order)");
                let line: Vec<[f64; 2]> = rows
                    .iter()
                    .filter_map(|r| r.amplitude.map(|a| [r.h * 1e6, a * 1e6]))
                    .collect();
                let printed: Vec<[f64; 2]> =
                    paper::TABLE3.iter().map(|[h, a]| [*h, a * 10.0]).collect();
                small_plot(ui, "fig10", "h (µm)", "A (µm)", |pu| {
                    pu.add(
                        Line::new("computed", PlotPoints::from(line))
                            .width(2.0)
                            .color(LINES[0]),
                    );
                    pu.add(
                        Points::new("Table 3 (×10)", PlotPoints::from(printed))
                            .radius(3.5)
                            .color(LINES[2]),
                    );
                });
            }
            Ok(PaperPart::Fig12(rows)) => {
                ui.heading("Figs. 12a/b: critical x0 and critical amplitude A* versus h (v = 2 %)");
                let x0: Vec<[f64; 2]> = rows
                    .iter()
                    .filter_map(|r| r.x0_critical.map(|v| [r.h * 1e6, v * 1e6]))
                    .collect();
                let amp: Vec<[f64; 2]> = rows
                    .iter()
                    .filter_map(|r| r.amplitude.map(|v| [r.h * 1e6, v * 1e6]))
                    .collect();
                let t5: Vec<[f64; 2]> = paper::TABLE5.to_vec();
                let t6: Vec<[f64; 2]> = paper::TABLE6.to_vec();
                small_plot(ui, "fig12", "h (µm)", "x0_c, A* (µm)", |pu| {
                    pu.add(
                        Line::new("x0_c computed", PlotPoints::from(x0))
                            .width(2.0)
                            .color(LINES[0]),
                    );
                    pu.add(
                        Points::new("Table 5", PlotPoints::from(t5))
                            .radius(3.5)
                            .color(LINES[2]),
                    );
                    pu.add(
                        Line::new("A* computed", PlotPoints::from(amp))
                            .width(2.0)
                            .color(LINES[1]),
                    );
                    pu.add(
                        Points::new("Table 6", PlotPoints::from(t6))
                            .radius(3.5)
                            .color(LINES[3]),
                    );
                });
            }
            Ok(PaperPart::Fig13(runs)) => {
                ui.heading(
                    "Figs. 11/13: stable, limit and unstable responses (h = 20 µm, v = 2 %)",
                );
                let t4: Vec<[f64; 2]> = paper::TABLE4.iter().map(|r| [r[0], r[1]]).collect();
                small_plot(ui, "fig13", "t (ms)", "x (µm)", |pu| {
                    for (i, (x0, samples)) in runs.iter().enumerate() {
                        let pts: Vec<[f64; 2]> =
                            samples.iter().map(|s| [s.t * 1e3, s.x * 1e6]).collect();
                        let name = format!("x0 = {} µm", x0 * 1e6);
                        pu.add(
                            Line::new(name, PlotPoints::from(pts))
                                .width(1.5)
                                .color(LINES[[2, 1, 3][i % 3]]),
                        );
                    }
                    pu.add(
                        Points::new("Table 4 (x0 = 110.11 µm)", PlotPoints::from(t4))
                            .radius(2.5)
                            .color(LINES[4]),
                    );
                });
                if let Some((_, samples)) = runs.get(1) {
                    export(ui, &mut note, "CSV: Fig. 13b run", "fig13b.csv", || {
                        Table::of_samples(samples)
                    });
                }
            }
        }
    }
    a.export_note = note;
}

/// A printed value as the paper has it (to 6 significant decimals, trailing zeros off).
fn printed(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_owned()
}

/// The paper's ẋ and ẍ in the names the app uses (egui's bundled fonts lack the dotted
/// letters).
fn plain(text: &str) -> String {
    text.replace("ẋ", "y = dx/dt")
        .replace("ẍ", "z = d²x/dt²")
        .replace("≤", "<=")
}

fn reproduction(ui: &mut Ui, t: &Reproduction, note: &mut Option<String>) {
    egui::CollapsingHeader::new(RichText::new(plain(&t.title)).strong())
        .id_salt(t.id)
        .default_open(t.id != "table4")
        .show(ui, |ui| {
            egui::Grid::new(t.id).striped(true).show(ui, |ui| {
                ui.label(RichText::new(t.key_label).strong());
                for l in &t.value_labels {
                    ui.label(RichText::new(format!("{} paper", plain(l))).strong());
                    ui.label(RichText::new("computed").strong());
                    ui.label(RichText::new("rel. error").strong());
                }
                ui.label(RichText::new("note").strong());
                ui.end_row();
                for r in &t.rows {
                    ui.label(format!("{}", r.key));
                    for c in &r.values {
                        ui.label(printed(c.paper));
                        ui.label(c.computed.map_or("—".to_owned(), |v| format!("{v:.6}")));
                        let err = c.rel_error();
                        let text = err.map_or("—".to_owned(), |e| format!("{e:.2e}"));
                        let color = match err {
                            Some(e) if e > 1e-2 && r.note.is_none() => ui.visuals().warn_fg_color,
                            _ => ui.visuals().text_color(),
                        };
                        ui.label(RichText::new(text).color(color));
                    }
                    ui.label(RichText::new(plain(r.note.as_deref().unwrap_or(""))).small());
                    ui.end_row();
                }
            });
            for n in &t.notes {
                ui.label(RichText::new(plain(n)).small());
            }
            ui.label(format!(
                "Largest relative error over the rows without a note: {:.2e}",
                t.max_rel_error()
            ));
            export(ui, note, "CSV", &format!("{}.csv", t.id), || {
                Table::of_reproduction(t)
            });
        });
}

fn figs_4_6(ui: &mut Ui, c: &[(f64, crate::sim::Plant)], note: &mut Option<String>) {
    ui.heading("Figs. 4–6: T2, 2ζ and K versus the air volume ratio v");
    let w = (ui.available_width() / 3.0 - 8.0).max(160.0);
    ui.horizontal_wrapped(|ui| {
        for (k, name, unit) in [
            (0usize, "T2", "T2 (ms)"),
            (1, "2ζ", "2ζ"),
            (2, "K", "K (1/s)"),
        ] {
            let value = |p: &crate::sim::Plant| match k {
                0 => p.time_constant * 1e3,
                1 => p.two_zeta(),
                _ => p.gain,
            };
            let line: Vec<[f64; 2]> = c.iter().map(|(v, p)| [v * 100.0, value(p)]).collect();
            let printed: Vec<[f64; 2]> = paper::TABLE1
                .iter()
                .map(|r| [r[0], if k == 0 { r[1] * 0.1 } else { r[k + 1] }])
                .collect();
            ui.vertical(|ui| {
                Plot::new(("fig4-6", k))
                    .width(w)
                    .height(200.0)
                    .x_axis_label("v (%)")
                    .y_axis_label(unit)
                    .legend(Legend::default())
                    .show(ui, |pu| {
                        pu.add(
                            Line::new(format!("{name} (formulas)"), PlotPoints::from(line))
                                .width(2.0)
                                .color(LINES[0]),
                        );
                        pu.add(
                            Points::new("Table 1", PlotPoints::from(printed))
                                .radius(3.0)
                                .color(LINES[2]),
                        );
                    });
            });
        }
    });
    export(ui, note, "CSV: Figs. 4–6", "figs4-6.csv", || Table {
        headers: vec![
            "v (%)".into(),
            "T2 (s)".into(),
            "2zeta".into(),
            "K (1/s)".into(),
        ],
        rows: c
            .iter()
            .map(|(v, p)| {
                vec![
                    Some(v * 100.0),
                    Some(p.time_constant),
                    Some(p.two_zeta()),
                    Some(p.gain),
                ]
            })
            .collect(),
    });
}

fn small_plot(
    ui: &mut Ui,
    id: &str,
    x: &str,
    y: &str,
    add: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    Plot::new(id)
        .height(260.0)
        .x_axis_label(x)
        .y_axis_label(y)
        .legend(Legend::default())
        .show(ui, add);
}

/// Colours of the plotted series, cycled (egui_plot leaves unset colours grey).
const LINES: [Color32; 5] = [
    Color32::from_rgb(0x4e, 0x9a, 0xf0),
    Color32::from_rgb(0x3c, 0xb3, 0x71),
    Color32::from_rgb(0xe6, 0x8a, 0x2e),
    Color32::from_rgb(0xd9, 0x4f, 0x8a),
    Color32::from_rgb(0x9b, 0x6b, 0xd6),
];

fn map_view(ui: &mut Ui, a: &mut Analysis, s: &Settings) -> Option<Action> {
    let init = init_of(s);
    let mut note = a.export_note.take();
    // The line of the settings' v is drawn bold with its unstable region.
    let here = a.row_at(s.physical, s.v, init).clone();
    let job = a.v_job(s.physical, init);
    progress(ui, "v sweep", job);
    let rows = job.results();
    let v_star = s.physical.hurwitz_boundary().ok().flatten();
    ui.label(
        "Third order: below its line a run from x0 dies inside the play (stable); above it the \
         oscillation grows (unstable). The critical x0 is proportional to h (Fig. 13, Table 5). \
         Below v* every run decays. Click a point to run that scenario.",
    );
    let chosen = match &here {
        Ok(r) => Some((s.v, r.x0_critical_ratio)),
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e);
            None
        }
    };
    if let Some((v, None)) = chosen {
        ui.label(format!(
            "At v = {:.3} % (below v*) every run decays: the whole plane is stable.",
            v * 100.0
        ));
    }
    let h_max = 50.0;
    let shown: Vec<&(f64, Result<VRow, String>)> = rows.iter().step_by(7).collect();
    let resp = Plot::new("stability map")
        .height(420.0)
        .x_axis_label("h (µm)")
        .y_axis_label("x0 (µm)")
        .legend(Legend::default())
        .include_x(0.0)
        .include_x(h_max)
        .include_y(0.0)
        .show(ui, |pu| {
            if let Some((v, Some(k))) = chosen {
                let xs = [0.0, h_max];
                let steepest = shown
                    .iter()
                    .filter_map(|(_, r)| r.as_ref().ok()?.x0_critical_ratio)
                    .fold(k, f64::max);
                let top = (steepest * h_max).max(1.0);
                pu.add(
                    FilledArea::new(
                        format!("unstable at v = {:.2} %", v * 100.0),
                        &xs,
                        &[0.0, k * h_max],
                        &[top, top],
                    )
                    .fill_color(Color32::from_rgba_unmultiplied(0xd9, 0x4f, 0x4f, 40)),
                );
                pu.add(
                    Line::new(
                        format!("critical x0 at v = {:.2} %", v * 100.0),
                        PlotPoints::from(vec![[0.0, 0.0], [h_max, k * h_max]]),
                    )
                    .width(3.0)
                    .color(Color32::from_rgb(0xd9, 0x4f, 0x4f)),
                );
            }
            for (i, (v, r)) in shown.iter().enumerate() {
                if let Ok(r) = r
                    && let Some(k) = r.x0_critical_ratio
                {
                    pu.add(
                        Line::new(
                            format!("v = {:.2} %", v * 100.0),
                            PlotPoints::from(vec![[0.0, 0.0], [h_max, k * h_max]]),
                        )
                        .color(LINES[i % LINES.len()])
                        .style(LineStyle::Dashed { length: 6.0 }),
                    );
                }
            }
            pu.pointer_coordinate()
        });
    let mut action = None;
    if resp.response.clicked()
        && let (Some(p), Some((v, _))) = (resp.inner, chosen)
        && p.x > 0.0
        && p.y >= 0.0
    {
        let next = Settings {
            order: Order::Third,
            v,
            h: p.x * 1e-6,
            x0: p.y * 1e-6,
            manual_plant: false,
            ..*s
        };
        if let Ok(next) = next.validated() {
            action = Some(Action::Load(next));
        }
    }
    ui.heading("Critical x0/h versus v, with the Hurwitz boundary v*");
    let ratio: Vec<[f64; 2]> = rows
        .iter()
        .filter_map(|(v, r)| r.as_ref().ok()?.x0_critical_ratio.map(|k| [v * 100.0, k]))
        .collect();
    Plot::new("map v axis")
        .height(220.0)
        .x_axis_label("v (%)")
        .y_axis_label("x0_c/h")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new("x0_c/h", PlotPoints::from(ratio))
                    .width(2.0)
                    .color(LINES[0]),
            );
            if let Some(v) = v_star {
                pu.add(
                    VLine::new(format!("v* = {:.4} %", v * 100.0), v * 100.0).color(Color32::RED),
                );
            }
            pu.add(
                VLine::new("v of the settings", s.v * 100.0)
                    .color(LINES[1])
                    .style(LineStyle::Dashed { length: 4.0 }),
            );
        });
    let hs = [10e-6, 20e-6, 30e-6, 40e-6];
    export(
        ui,
        &mut note,
        "CSV: stability map",
        "stability-map.csv",
        || Table::of_map(rows, &hs),
    );
    a.export_note = note;
    action
}

fn sweeps_view(ui: &mut Ui, a: &mut Analysis, s: &Settings) {
    let mut note = a.export_note.take();
    let init = init_of(s);
    let kt_job = a.kt_job();
    progress(ui, "K·T sweep", kt_job);
    let kt_rows = kt_job.results();
    ui.heading("Second order: limit cycle versus K·T (exact and describing function)");
    let threshold = analysis::limit_cycle_threshold();
    let pick = |f: fn(&KtRow) -> Option<f64>| -> Vec<[f64; 2]> {
        kt_rows
            .iter()
            .filter_map(|(kt, r)| r.as_ref().ok().and_then(f).map(|y| [kt.log10(), y]))
            .collect()
    };
    let err: Vec<[f64; 2]> = kt_rows
        .iter()
        .filter_map(|(kt, r)| {
            let r = r.as_ref().ok()?;
            let (e, d) = (r.amplitude_ratio?, r.df_amplitude_ratio?);
            Some([kt.log10(), 100.0 * (d - e) / e])
        })
        .collect();
    Plot::new("kt sweep")
        .height(240.0)
        .x_axis_label("log10(K·T)")
        .y_axis_label("A/h, P/T")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new("A/h exact", PlotPoints::from(pick(|r| r.amplitude_ratio)))
                    .width(2.0)
                    .color(LINES[0]),
            );
            pu.add(
                Line::new(
                    "A/h describing function",
                    PlotPoints::from(pick(|r| r.df_amplitude_ratio)),
                )
                .color(LINES[2])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            pu.add(
                Line::new("P/T exact", PlotPoints::from(pick(|r| r.period_ratio)))
                    .width(2.0)
                    .color(LINES[1]),
            );
            pu.add(
                Line::new(
                    "P/T describing function",
                    PlotPoints::from(pick(|r| r.df_period_ratio)),
                )
                .color(LINES[3])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            pu.add(
                VLine::new(
                    format!("existence threshold K·T = {threshold:.4}"),
                    threshold.log10(),
                )
                .color(Color32::RED),
            );
        });
    Plot::new("kt sweep error")
        .height(140.0)
        .x_axis_label("log10(K·T)")
        .y_axis_label("DF error of A/h (%)")
        .show(ui, |pu| {
            pu.add(Line::new("DF error (%)", PlotPoints::from(err)).color(LINES[2]))
        });
    export(ui, &mut note, "CSV: K·T sweep", "kt-sweep.csv", || {
        Table::of_kt_sweep(kt_rows)
    });

    ui.separator();
    ui.heading("Third order: critical x0/h and A*/h versus v (diverging as v approaches v*)");
    let v_job = a.v_job(s.physical, init);
    progress(ui, "v sweep", v_job);
    let v_rows = v_job.results();
    let vpick = |f: fn(&VRow) -> Option<f64>| -> Vec<[f64; 2]> {
        v_rows
            .iter()
            .filter_map(|(v, r)| r.as_ref().ok().and_then(f).map(|y| [v * 100.0, y]))
            .collect()
    };
    let verr: Vec<[f64; 2]> = v_rows
        .iter()
        .filter_map(|(v, r)| {
            let r = r.as_ref().ok()?;
            let (e, d) = (r.amplitude_ratio?, r.df_amplitude_ratio?);
            Some([v * 100.0, 100.0 * (d - e) / e])
        })
        .collect();
    let v_star = s.physical.hurwitz_boundary().ok().flatten();
    Plot::new("v sweep")
        .height(240.0)
        .x_axis_label("v (%)")
        .y_axis_label("x0_c/h, A*/h")
        .legend(Legend::default())
        .show(ui, |pu| {
            pu.add(
                Line::new(
                    "x0_c/h exact",
                    PlotPoints::from(vpick(|r| r.x0_critical_ratio)),
                )
                .width(2.0)
                .color(LINES[0]),
            );
            pu.add(
                Line::new("A*/h exact", PlotPoints::from(vpick(|r| r.amplitude_ratio)))
                    .width(2.0)
                    .color(LINES[1]),
            );
            pu.add(
                Line::new(
                    "A*/h describing function",
                    PlotPoints::from(vpick(|r| r.df_amplitude_ratio)),
                )
                .color(LINES[3])
                .style(LineStyle::Dashed { length: 6.0 }),
            );
            if let Some(v) = v_star {
                pu.add(
                    VLine::new(format!("v* = {:.4} %", v * 100.0), v * 100.0).color(Color32::RED),
                );
            }
        });
    Plot::new("v sweep error")
        .height(140.0)
        .x_axis_label("v (%)")
        .y_axis_label("DF error of A*/h (%)")
        .show(ui, |pu| {
            pu.add(Line::new("DF error (%)", PlotPoints::from(verr)).color(LINES[2]))
        });
    export(ui, &mut note, "CSV: v sweep", "v-sweep.csv", || {
        Table::of_v_sweep(v_rows)
    });
    a.export_note = note;
}

fn df_view(ui: &mut Ui, s: &Settings) {
    let plant = match s.plant() {
        Ok(p) => p,
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
            return;
        }
    };
    let pic: Result<DfPicture, _> = studies::df_picture(&plant);
    let pic = match pic {
        Ok(p) => p,
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
            return;
        }
    };
    ui.label(format!(
        "The linear element of the settings (K·T = {:.4}{}), nondimensional: G(jω) with ω in \
         rad per T. Harmonic balance G(jω)·N(A) = −1: where the curve meets −1/N(A).",
        plant.kt(),
        if plant.order == Order::Third {
            format!(", 2ζ = {:.4}", plant.two_zeta())
        } else {
            String::new()
        }
    ));
    let exact = match plant.order {
        Order::Second => analysis::limit_cycle(&plant, 1.0, crate::sim::Method::Exact)
            .ok()
            .and_then(|r| r.cycle)
            .map(|c| ("exact limit cycle A/h", c.amplitude)),
        Order::Third => analysis::critical(
            &plant,
            1.0,
            InitialBacklash::FromBelow,
            crate::sim::Method::Exact,
            1e-9,
        )
        .ok()
        .and_then(|r| r.orbit)
        .map(|o| ("exact unstable orbit A*/h", o.amplitude)),
    };
    egui::Grid::new("df predictions")
        .striped(true)
        .show(ui, |ui| {
            ui.label(RichText::new("prediction").strong());
            ui.label(RichText::new("A/h").strong());
            ui.label(RichText::new("ωT").strong());
            ui.label(RichText::new("period (ms)").strong());
            ui.label(RichText::new("Loeb").strong());
            ui.label(RichText::new("vs exact").strong());
            ui.end_row();
            for (i, p) in pic.predictions.iter().enumerate() {
                ui.label(format!("{}", i + 1));
                ui.label(format!("{:.5}", p.amplitude_ratio));
                ui.label(format!("{:.5}", p.omega_tau));
                ui.label(format!("{:.5}", p.period * 1e3));
                ui.label(if p.stable { "stable" } else { "unstable" });
                ui.label(exact.map_or("—".to_owned(), |(name, e)| {
                    format!(
                        "{name} = {e:.5}: {:+.2} %",
                        100.0 * (p.amplitude_ratio - e) / e
                    )
                }));
                ui.end_row();
            }
        });
    if pic.predictions.is_empty() {
        ui.label("No intersection: the describing function predicts no oscillation.");
    }
    // Only the part near the critical point (the integrator sends G to infinity at ω → 0).
    let near = |p: &&[f64; 3]| p[1].hypot(p[2]) < 20.0;
    let ny: Vec<[f64; 2]> = pic
        .nyquist
        .iter()
        .filter(near)
        .map(|p| [p[1], p[2]])
        .collect();
    let lo: Vec<[f64; 2]> = pic
        .locus
        .iter()
        .filter(near)
        .map(|p| [p[1], p[2]])
        .collect();
    let hits: Vec<[f64; 2]> = pic
        .predictions
        .iter()
        .map(|p| {
            let m = -1.0 / crate::sim::describing::backlash_df(p.amplitude_ratio);
            [m.re, m.im]
        })
        .collect();
    Plot::new("nyquist")
        .height(420.0)
        .data_aspect(1.0)
        .x_axis_label("Re")
        .y_axis_label("Im")
        .legend(Legend::default())
        .default_x_bounds(-4.0, 1.0)
        .default_y_bounds(-3.0, 1.0)
        .show(ui, |pu| {
            pu.add(
                Line::new("G(jω)", PlotPoints::from(ny))
                    .width(2.0)
                    .color(LINES[0]),
            );
            pu.add(
                Line::new("−1/N(A)", PlotPoints::from(lo))
                    .width(2.0)
                    .color(LINES[2])
                    .style(LineStyle::Dashed { length: 6.0 }),
            );
            pu.add(
                Points::new("intersections", PlotPoints::from(hits))
                    .radius(5.0)
                    .color(LINES[3]),
            );
        });
}
