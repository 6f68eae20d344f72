//! The page's test hook: a report of what the app shows, for the browser tests.
//!
//! eframe does not expose the AccessKit tree to the DOM, so a browser test cannot find a
//! slider by its label as the native kittest tests do. Instead, after every frame the app
//! keeps a [`Report`]: the scenario it runs, the readouts (critical x0, limit-cycle
//! amplitude…), the state of the run, the 3D view's camera, and where a few widgets are
//! on the page. On the web, `window.hydroservo.report()` returns it as JSON (the wasm
//! module's bindings, which index.html names `hydroservo`).
//!
//! It is read-only: nothing in it changes the app, and keeping it costs a few
//! microseconds a frame. It also gives what the last 120 frames cost (eframe's CPU time of
//! a frame: the app's logic, layout and painting). It is documented in the README ("Test hook").

use std::collections::BTreeMap;

use serde::Serialize;

use crate::session::{Readouts, Session, Settings};

/// Where a widget is, in egui points (CSS pixels at the page's zoom 1):
/// `[left, top, right, bottom]`.
pub type Rect = [f32; 4];

/// What the app shows after one frame.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Frames drawn since the app started.
    pub frames: u64,
    /// When the first frame had been laid out, in ms since the page's navigation started
    /// (web; `performance.now()`).
    pub first_frame_ms: Option<f64>,
    /// When the second frame started, in ms since navigation: the first one has been
    /// painted by then (web).
    pub first_paint_ms: Option<f64>,
    /// The shareable link of the scenario and view (the page's URL fragment).
    pub link: String,
    /// The scenario.
    pub scenario: Scenario,
    /// The readouts (`{"Ok": …}`), or why there are none (`{"Err": "…"}`).
    pub readouts: Result<Values, String>,
    /// The live run.
    pub run: RunState,
    /// The 3D view's camera: yaw and pitch (rad) and zoom.
    pub camera: [f64; 3],
    /// The tab shown (its link value).
    pub tab: String,
    /// The notice in the status bar, if any (a link that could not be read…).
    pub notice: Option<String>,
    /// Where some widgets are, by name: the sliders by their label, and "Phase space view".
    pub widgets: BTreeMap<String, Rect>,
    /// Where some plots are and what they show, by name ("Stability map", "x(t)"…).
    pub plots: BTreeMap<String, PlotFrame>,
    /// The events of the run shown so far (the newest 10 000).
    pub events: Vec<EventReport>,
    /// The instant the views mark, if any.
    pub cursor: Option<CursorReport>,
    /// egui points per device pixel.
    pub pixels_per_point: f32,
    /// The app's lessons.
    pub lessons: Vec<LessonReport>,
    /// The sequence followed and its step, if any.
    pub lesson: Option<StepReport>,
    /// The projector look is on.
    pub projector: bool,
    /// The scale of text and lines.
    pub scale: f32,
    /// The run is hidden until the step's question is answered.
    pub outcome_hidden: bool,
    /// `"live"` or `"instant"`.
    pub mode: &'static str,
    /// eframe's CPU time of the last frames (its logic and paint), once there are any.
    pub frame_ms: Option<FrameTimes>,
    /// The app's own part of those frames (web, ms): its logic and layout, from the start
    /// of its `logic` to the end of its `ui`, before eframe tessellates and paints and
    /// before this report is built.
    pub app_ms: Option<FrameTimes>,
    /// What building this report cost, each frame (web, ms).
    pub hook_ms: Option<FrameTimes>,
    /// The Fit to data view: the record loaded, the fit's progress and result.
    pub fit: FitReport,
    /// The size of the WebAssembly memory (bytes): its high-water mark, since a wasm
    /// memory only grows. `None` natively.
    pub wasm_memory_bytes: Option<u64>,
}

/// The Fit to data view's state (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct FitReport {
    /// The record's file name and samples, once one is loaded.
    pub record: Option<(String, usize)>,
    /// Why the last file was refused.
    pub refused: Option<String>,
    /// A fit is running.
    pub running: bool,
    /// The fraction done.
    pub progress: f64,
    /// The fitted values by key (h, v, K, T, zeta, x0), once a fit has ended.
    pub estimates: BTreeMap<String, f64>,
    /// The residual RMS (m).
    pub rms: Option<f64>,
    /// Why the fit failed.
    pub error: Option<String>,
    /// The longest single step of the last fit (ms).
    pub longest_step_ms: f64,
    /// The time the last fit's preparation took (ms).
    pub preparing_ms: f64,
}

impl FitReport {
    fn of(f: &crate::session::fit::FitView) -> Self {
        let (estimates, rms, error) = match f.result() {
            Some(Ok(fit)) => (
                fit.estimates
                    .iter()
                    .map(|e| (e.key.name().to_owned(), e.value))
                    .collect(),
                Some(fit.rms),
                None,
            ),
            Some(Err(e)) => (BTreeMap::new(), None, Some(e.to_string())),
            None => (BTreeMap::new(), None, None),
        };
        Self {
            record: f.loaded().map(|l| (l.name.clone(), l.data.len())),
            refused: f.refused().map(str::to_owned),
            running: f.running(),
            progress: f.progress(),
            estimates,
            rms,
            error,
            longest_step_ms: 1e3 * f.step_times().0,
            preparing_ms: 1e3 * f.step_times().1,
        }
    }
}

/// Frame CPU times (ms) over the last [`FRAME_WINDOW`] frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameTimes {
    /// How many frames the figures are of.
    pub frames: usize,
    /// The median.
    pub median: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The longest.
    pub max: f64,
}

/// How many frames [`FrameTimes`] looks back on.
pub const FRAME_WINDOW: usize = 120;

impl FrameTimes {
    /// The figures of `ms` (frame times in ms), or `None` if it is empty.
    pub fn of(ms: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = ms.into_iter().filter(|t| t.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        // Nearest rank: the smallest value with at least q of the values at or below it.
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Some(Self {
            frames: v.len(),
            median: rank(0.5),
            p95: rank(0.95),
            max: v[v.len() - 1],
        })
    }
}

/// A lesson: its link id, title and number of steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LessonReport {
    /// `lesson=` of a link.
    pub id: String,
    /// The title.
    pub title: String,
    /// How many steps.
    pub steps: usize,
}

/// The step of the sequence followed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepReport {
    /// The lesson's id (the sequence's, for a lecture).
    pub id: String,
    /// The sequence's title.
    pub title: String,
    /// The step, from 1.
    pub step: usize,
    /// How many steps.
    pub steps: usize,
    /// The step's title.
    pub step_title: String,
    /// Whether the step's question was answered right (once answered).
    pub right: Option<bool>,
}

/// An event of the run, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventReport {
    /// When (s).
    pub t: f64,
    /// What happened: "reversal", "gap_reversal" or "closure".
    pub kind: &'static str,
    /// Position x (m).
    pub x: f64,
    /// Backlash output x_k after the event (m).
    pub xk: f64,
}

/// The cursor's instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CursorReport {
    /// Run time (s).
    pub t: f64,
}

/// A plot's data frame on the page and the ranges it shows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct PlotFrame {
    /// The frame (points): `[left, top, right, bottom]`.
    pub rect: Rect,
    /// The plotted ranges: `[x min, x max, y min, y max]` (log₁₀ on a log axis).
    pub bounds: [f64; 4],
}

impl PlotFrame {
    /// Where the plotted point (x, y) is on the page (points).
    pub fn screen(&self, x: f64, y: f64) -> [f32; 2] {
        let [l, t, r, b] = self.rect;
        let [x0, x1, y0, y1] = self.bounds;
        let fx = ((x - x0) / (x1 - x0)) as f32;
        let fy = ((y - y0) / (y1 - y0)) as f32;
        [l + fx * (r - l), b - fy * (b - t)]
    }
}

/// The scenario of the settings, in SI units.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Scenario {
    /// 2 or 3.
    pub order: u8,
    /// Backlash half-width h (m).
    pub h: f64,
    /// Air volume ratio v (fraction).
    pub v: f64,
    /// Initial displacement x0 (m).
    pub x0: f64,
    /// Simulated duration (s).
    pub duration: f64,
    /// The run's output interval (s), when the settings are valid.
    pub sample_interval: Option<f64>,
    /// Gain K (1/s), time constant T (s) and damping ratio ζ (0 for second order).
    pub plant: Option<[f64; 3]>,
}

/// The readouts' numbers (exact method), in SI units.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Values {
    /// How the run from x0 ends: "converged", "diverged", "undecided", or the reason.
    pub fate: String,
    /// Second order: the limit cycle's amplitude (m) and period (s).
    pub cycle: Option<[f64; 2]>,
    /// Third order: the critical initial displacement (m).
    pub x0_critical: Option<f64>,
    /// Third order: the critical oscillation's amplitude (m) and period (s).
    pub critical_orbit: Option<[f64; 2]>,
}

/// The live run's state.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RunState {
    /// The status line (playing, finished, stopped and why…).
    pub status: String,
    /// Simulated time reached (s).
    pub time: f64,
    /// The run reached its duration or stopped.
    pub finished: bool,
    /// Samples kept.
    pub samples: usize,
    /// The last sample: t (s), x (m), dx/dt (m/s), d²x/dt² (m/s²).
    pub last: Option<[f64; 4]>,
}

impl Scenario {
    /// The scenario of `s`.
    pub fn of(s: &Settings) -> Self {
        let plant = s.plant().ok();
        Self {
            order: s.order.number(),
            h: s.h,
            v: s.v,
            x0: s.x0,
            duration: s.duration,
            sample_interval: plant
                .as_ref()
                .and_then(|p| s.options_for(p).ok())
                .map(|o| o.sample_interval),
            plant: plant.map(|p| [p.gain, p.time_constant, p.zeta]),
        }
    }
}

impl Values {
    /// The numbers of the readouts.
    pub fn of(r: &Readouts) -> Self {
        Self {
            fate: match &r.fate {
                Some(Ok(f)) => format!("{f:?}").to_lowercase(),
                Some(Err(e)) => e.to_string(),
                None => crate::session::readouts::NO_BACKLASH.to_owned(),
            },
            cycle: r.cycle.map(|c| [c.amplitude, c.period]),
            x0_critical: r.critical.as_ref().and_then(|c| c.x0_critical),
            critical_orbit: r
                .critical
                .as_ref()
                .and_then(|c| c.orbit)
                .map(|o| [o.amplitude, o.period]),
        }
    }
}

fn rects_id() -> egui::Id {
    egui::Id::unique("hydroservo::hook::widgets")
}

/// Notes where the widget `name` is this frame (see [`Report::widgets`]).
pub fn note_rect(ctx: &egui::Context, name: &str, rect: egui::Rect) {
    ctx.data_mut(|d| {
        let map = d.get_temp_mut_or_default::<BTreeMap<String, Rect>>(rects_id());
        map.insert(
            name.to_owned(),
            [rect.min.x, rect.min.y, rect.max.x, rect.max.y],
        );
    });
}

fn plots_id() -> egui::Id {
    egui::Id::unique("hydroservo::hook::plots")
}

/// Notes where the plot `name` is this frame and what it shows (see [`Report::plots`]).
pub fn note_plot(ctx: &egui::Context, name: &str, transform: &egui_plot::PlotTransform) {
    let frame = transform.frame();
    let b = transform.bounds();
    let plot = PlotFrame {
        rect: [frame.min.x, frame.min.y, frame.max.x, frame.max.y],
        bounds: [b.min()[0], b.max()[0], b.min()[1], b.max()[1]],
    };
    ctx.data_mut(|d| {
        d.get_temp_mut_or_default::<BTreeMap<String, PlotFrame>>(plots_id())
            .insert(name.to_owned(), plot);
    });
}

/// The plots noted so far.
pub fn plots(ctx: &egui::Context) -> BTreeMap<String, PlotFrame> {
    ctx.data(|d| d.get_temp(plots_id()).unwrap_or_default())
}

/// The widgets noted so far.
pub fn widgets(ctx: &egui::Context) -> BTreeMap<String, Rect> {
    ctx.data(|d| d.get_temp(rects_id()).unwrap_or_default())
}

/// How many frames the app has drawn, when the first was laid out and painted (ms after
/// the page's navigation; web only), and what the last frames cost.
#[derive(Debug, Clone, Default)]
pub struct Telemetry {
    /// Frames drawn so far.
    pub frames: u64,
    /// When the first frame had been laid out.
    pub first_frame_ms: Option<f64>,
    /// When the second frame started (the first has been painted by then).
    pub first_paint_ms: Option<f64>,
    /// The CPU times (ms) of the last [`FRAME_WINDOW`] frames, oldest first.
    pub frame_ms: std::collections::VecDeque<f64>,
    /// The app's own times (ms) of the last frames: logic and layout.
    pub app_ms: std::collections::VecDeque<f64>,
    /// What building the report cost (ms), over the last frames.
    pub hook_ms: std::collections::VecDeque<f64>,
    /// When this frame's logic started (ms after navigation; web).
    started: Option<f64>,
}

/// Appends `ms` to `window`, keeping the last [`FRAME_WINDOW`].
fn keep_last(window: &mut std::collections::VecDeque<f64>, ms: f64) {
    if window.len() == FRAME_WINDOW {
        window.pop_front();
    }
    window.push_back(ms);
}

/// The ms from `start` to `end`, when both are known and in order.
fn span(start: Option<f64>, end: Option<f64>) -> Option<f64> {
    start
        .zip(end)
        .map(|(a, b)| b - a)
        .filter(|d| d.is_finite() && *d >= 0.0)
}

impl Telemetry {
    /// Notes the CPU time of the frame before (eframe's `frame.info().cpu_usage`, s).
    pub fn frame_cost(&mut self, cpu_s: Option<f32>) {
        if let Some(s) = cpu_s.filter(|s| s.is_finite() && *s >= 0.0) {
            keep_last(&mut self.frame_ms, f64::from(s) * 1e3);
        }
    }

    /// Notes the start of a frame (the first frame is painted once the second starts).
    pub fn frame_started(&mut self) {
        self.frame_started_at(super::web::now_ms());
    }

    /// Notes the start of a frame at `now` (ms after navigation, if known).
    pub fn frame_started_at(&mut self, now: Option<f64>) {
        self.started = now;
        if self.frames == 1 && self.first_paint_ms.is_none() {
            self.first_paint_ms = now;
            if let Some(ms) = self.first_paint_ms {
                log::info!("hydroservo: first frame painted {ms:.0} ms after navigation");
            }
        }
    }

    /// Notes the end of a frame's layout.
    pub fn frame_laid_out(&mut self) {
        self.frame_laid_out_at(super::web::now_ms());
    }

    /// Notes the end of a frame's layout at `now` (ms after navigation, if known).
    pub fn frame_laid_out_at(&mut self, now: Option<f64>) {
        self.frames += 1;
        if self.frames == 1 {
            self.first_frame_ms = now;
        }
        if let Some(ms) = span(self.started, now) {
            keep_last(&mut self.app_ms, ms);
        }
    }

    /// Notes what building the report cost, from `start` to `end` (ms, if known).
    pub fn report_built(&mut self, start: Option<f64>, end: Option<f64>) {
        if let Some(ms) = span(start, end) {
            keep_last(&mut self.hook_ms, ms);
        }
    }
}

impl Report {
    /// What the app shows now: the session's state, the frames drawn, and the widgets
    /// noted in `ctx` this frame.
    pub fn of(session: &mut Session, telemetry: &Telemetry, ctx: &egui::Context) -> Self {
        let readouts = session
            .readouts()
            .as_ref()
            .map(Values::of)
            .map_err(ToString::to_string);
        let run = session.run();
        let cam = session.prefs().phase.camera;
        Report {
            frames: telemetry.frames,
            first_frame_ms: telemetry.first_frame_ms,
            first_paint_ms: telemetry.first_paint_ms,
            link: session.link(),
            scenario: Scenario::of(session.settings()),
            readouts,
            run: RunState {
                status: run.status().describe(),
                time: run.time(),
                finished: run.finished(),
                samples: run.samples().len(),
                last: run.current().map(|s| [s.t, s.x, s.v, s.a]),
            },
            camera: [cam.yaw, cam.pitch, cam.zoom],
            tab: session.prefs().tab.key().to_owned(),
            notice: session.notice().map(str::to_owned),
            widgets: widgets(ctx),
            plots: plots(ctx),
            events: session
                .run()
                .events()
                .iter()
                .map(|e| EventReport {
                    t: e.t,
                    kind: match e.kind {
                        crate::sim::EventKind::Reversal { .. } => "reversal",
                        crate::sim::EventKind::GapReversal => "gap_reversal",
                        crate::sim::EventKind::Closure { .. } => "closure",
                    },
                    x: e.x,
                    xk: e.xk,
                })
                .collect(),
            cursor: session.cursor().map(|t| CursorReport { t }),
            pixels_per_point: ctx.pixels_per_point(),
            lessons: session
                .lessons()
                .iter()
                .map(|l| LessonReport {
                    id: l.id.clone(),
                    title: l.title.clone(),
                    steps: l.scenes.len(),
                })
                .collect(),
            lesson: session.teaching().map(|t| StepReport {
                id: t.sequence.id.clone(),
                title: t.sequence.title.clone(),
                step: t.step + 1,
                steps: t.steps(),
                step_title: t.scene().title.clone(),
                right: t.verdict.as_ref().map(|v| v.right),
            }),
            projector: session.prefs().projector,
            scale: session.prefs().scale,
            outcome_hidden: session.outcome_hidden(),
            mode: match session.prefs().mode {
                crate::session::ViewMode::Live => "live",
                crate::session::ViewMode::Instant => "instant",
            },
            frame_ms: FrameTimes::of(telemetry.frame_ms.iter().copied()),
            app_ms: FrameTimes::of(telemetry.app_ms.iter().copied()),
            hook_ms: FrameTimes::of(telemetry.hook_ms.iter().copied()),
            fit: FitReport::of(&session.analysis().fit),
            wasm_memory_bytes: wasm_memory_bytes(),
        }
    }
}

/// The WebAssembly memory's size (bytes), on the web.
#[cfg(target_arch = "wasm32")]
#[expect(
    clippy::unnecessary_wraps,
    reason = "None natively, where there is no wasm memory"
)]
fn wasm_memory_bytes() -> Option<u64> {
    Some(core::arch::wasm32::memory_size(0) as u64 * 65_536)
}

/// The WebAssembly memory's size (bytes): there is none natively.
#[cfg(not(target_arch = "wasm32"))]
fn wasm_memory_bytes() -> Option<u64> {
    None
}

#[cfg(target_arch = "wasm32")]
thread_local! {
    static LAST: std::cell::RefCell<Option<Report>> = const { std::cell::RefCell::new(None) };
}

/// Keeps `report` as the last frame's (web; natively it is dropped).
pub fn publish(report: Report) {
    #[cfg(target_arch = "wasm32")]
    LAST.with(|last| *last.borrow_mut() = Some(report));
    #[cfg(not(target_arch = "wasm32"))]
    drop(report);
}

/// `window.hydroservo.report()`: the last frame's [`Report`] as JSON, or `{"frames":0}`
/// until the app has drawn its first frame.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(js_name = report)]
pub fn report_json() -> String {
    LAST.with(|last| match &*last.borrow() {
        Some(report) => serde_json::to_string(report)
            .unwrap_or_else(|e| format!("{{\"frames\":0,\"error\":{:?}}}", e.to_string())),
        None => "{\"frames\":0}".to_owned(),
    })
}

/// `window.hydroservo.speed(budget)`: the core's speed cases ([`crate::sim::speed`]) timed
/// by the page's clock, `budget` seconds each (at most 60), as JSON: a list of figures,
/// or `{"error": ...}`. It blocks the page while it runs.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(js_name = speed)]
pub fn speed_json(budget: f64) -> String {
    let now = || super::web::now_ms().unwrap_or(0.0) / 1e3;
    let budget = if budget.is_finite() {
        budget.clamp(0.0, 60.0)
    } else {
        0.0
    };
    match crate::sim::speed::measure(&now, budget) {
        Ok(figures) => serde_json::to_string(&figures)
            .unwrap_or_else(|e| format!("{{\"error\":{:?}}}", e.to_string())),
        Err(e) => format!("{{\"error\":{:?}}}", e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the figures are nearest-rank percentiles of the finite times, and the
    /// telemetry keeps only the last [`FRAME_WINDOW`] frames.
    #[test]
    fn frame_times_are_ranks_of_the_last_frames() {
        assert_eq!(FrameTimes::of([]), None);
        assert_eq!(FrameTimes::of([f64::NAN]), None);
        let t = FrameTimes::of((1..=100).rev().map(f64::from).chain([f64::INFINITY])).unwrap();
        assert_eq!((t.frames, t.median, t.p95, t.max), (100, 50.0, 95.0, 100.0));
        let one = FrameTimes::of([2.5]).unwrap();
        assert_eq!((one.median, one.p95, one.max), (2.5, 2.5, 2.5));
        let mut tel = Telemetry::default();
        tel.frame_cost(None);
        tel.frame_cost(Some(f32::NAN));
        assert!(tel.frame_ms.is_empty());
        for i in 0..FRAME_WINDOW + 30 {
            tel.frame_cost(Some(i as f32 * 1e-3));
        }
        assert_eq!(tel.frame_ms.len(), FRAME_WINDOW);
        assert!((tel.frame_ms[0] - 30.0).abs() < 1e-3, "{}", tel.frame_ms[0]);
    }

    /// Contract: the app's part of a frame runs from its start to its layout's end, the
    /// hook's from the report's start to its end; an unknown clock or a clock that went
    /// back notes nothing.
    #[test]
    fn the_parts_of_a_frame_are_spans_of_its_clock() {
        let mut tel = Telemetry::default();
        tel.frame_started_at(Some(100.0));
        tel.frame_laid_out_at(Some(103.5));
        tel.report_built(Some(103.5), Some(103.75));
        assert_eq!(tel.frames, 1);
        assert_eq!(tel.first_frame_ms, Some(103.5));
        assert_eq!(Vec::from(tel.app_ms.clone()), [3.5]);
        assert_eq!(Vec::from(tel.hook_ms.clone()), [0.25]);
        tel.frame_started_at(Some(200.0));
        assert_eq!(tel.first_paint_ms, Some(200.0));
        tel.frame_laid_out_at(Some(199.0));
        tel.report_built(None, Some(1.0));
        tel.frame_started_at(None);
        tel.frame_laid_out_at(Some(300.0));
        assert_eq!((tel.frames, tel.app_ms.len(), tel.hook_ms.len()), (3, 1, 1));
        for i in 0..FRAME_WINDOW + 5 {
            tel.frame_started_at(Some(0.0));
            tel.frame_laid_out_at(Some(i as f64));
        }
        assert_eq!(tel.app_ms.len(), FRAME_WINDOW);
        assert_eq!(tel.app_ms[0], 5.0);
    }
}
