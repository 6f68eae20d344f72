//! The page's test hook: a report of what the app shows, for the browser tests.
//!
//! eframe does not expose the AccessKit tree to the DOM, so a browser test cannot find a
//! slider by its label as the native kittest tests do. Instead, after every frame the app
//! keeps a [`PageReport`]: the session's own report ([`crate::session::report::Report`]:
//! the scenario, the readouts, the run, the lesson, the fit…) and what only the UI knows:
//! where a few widgets and plots are on the page, what the last 120 frames cost (eframe's
//! CPU time of a frame, the app's part, the hook's), and the wasm memory. On the web,
//! `window.hydroservo.report()` returns it as one JSON object (the wasm module's bindings,
//! which index.html names `hydroservo`).
//!
//! It is read-only: nothing in it changes the app, and keeping it costs a few
//! microseconds a frame. Its fields are documented in `docs/test-hook.md`.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::session::Session;
use crate::session::report::Report;

/// Where a widget is, in egui points (CSS pixels at the page's zoom 1):
/// `[left, top, right, bottom]`.
pub type Rect = [f32; 4];

/// What the app shows after one frame: the session's report and what the UI knows.
#[derive(Debug, Clone, Serialize)]
pub struct PageReport {
    /// Frames drawn since the app started.
    pub frames: u64,
    /// When the first frame had been laid out, in ms since the page's navigation started
    /// (web; `performance.now()`).
    pub first_frame_ms: Option<f64>,
    /// When the second frame started, in ms since navigation: the first one has been
    /// painted by then (web).
    pub first_paint_ms: Option<f64>,
    /// What the session shows (its keys at the top level of the JSON).
    #[serde(flatten)]
    pub session: Report,
    /// Where some widgets are, by name: the sliders by their label, and "Phase space view".
    pub widgets: BTreeMap<String, Rect>,
    /// Where some plots are and what they show, by name ("Stability map", "x(t)"…).
    pub plots: BTreeMap<String, PlotFrame>,
    /// egui points per device pixel.
    pub pixels_per_point: f32,
    /// eframe's CPU time of the last frames (its logic and paint), once there are any.
    pub frame_ms: Option<FrameTimes>,
    /// The app's own part of those frames (web, ms): its logic and layout, from the start
    /// of its `logic` to the end of its `ui`, before eframe tessellates and paints and
    /// before this report is built.
    pub app_ms: Option<FrameTimes>,
    /// What building this report cost, each frame (web, ms).
    pub hook_ms: Option<FrameTimes>,
    /// The page's accessibility tree (web): how many nodes it mirrors, and what mirroring
    /// each of the last frames' trees cost (ms).
    pub a11y: Option<A11yFigures>,
    /// The size of the WebAssembly memory (bytes): its high-water mark, since a wasm
    /// memory only grows. `None` natively.
    pub wasm_memory_bytes: Option<u64>,
    /// What the scenes dialog last said (an import, a copy, an export): whether it is an
    /// error, and its words.
    pub scenes_message: Option<(bool, String)>,
}

/// Frame CPU times (ms) over the last 120 frames (`FRAME_WINDOW`).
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
        v.sort_unstable_by(f64::total_cmp);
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

fn rects_id() -> egui::Id {
    egui::Id::unique("hydroservo::hook::widgets")
}

/// Notes where the widget `name` is this frame (see [`PageReport::widgets`]).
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

/// Notes a plot shown (as [`note_plot`]) and names it for a screen reader by what it
/// shows (`described`).
pub fn note_shown_plot<R>(
    ctx: &egui::Context,
    name: &str,
    shown: &egui_plot::PlotResponse<R>,
    described: &str,
) {
    note_plot(ctx, name, &shown.transform);
    super::a11y::name_image(&shown.response, described);
}

/// Notes a plot shown, by name: where it is and what it shows.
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

/// The page's accessibility tree, as [`PageReport::a11y`] gives it.
#[derive(Debug, Clone, Serialize)]
pub struct A11yFigures {
    /// The AccessKit nodes mirrored into the DOM.
    pub nodes: usize,
    /// What mirroring the last frames' trees cost (ms).
    pub ms: Option<FrameTimes>,
}

/// The accessibility tree's figures (web; `None` natively, where the system has it).
fn a11y_figures() -> Option<A11yFigures> {
    #[cfg(target_arch = "wasm32")]
    {
        super::a11y::dom::figures().map(|(nodes, ms)| A11yFigures {
            nodes,
            ms: FrameTimes::of(ms),
        })
    }
    #[cfg(not(target_arch = "wasm32"))]
    None
}

/// How many frames the app has drawn, when the first was laid out and painted (ms after
/// the page's navigation; web only), and what the last frames cost.
///
/// A frame is egui's (`Context::cumulative_frame_nr`), not a call of the app: egui runs the
/// app twice in one frame when a widget asks for a second layout pass (a new `Grid` does on
/// its first frame), and the first frame is painted only after its last pass.
#[derive(Debug, Clone, Default)]
pub struct Telemetry {
    /// Frames drawn so far.
    pub frames: u64,
    /// When the first frame had been laid out (the end of its last pass).
    pub first_frame_ms: Option<f64>,
    /// When the second frame started (the first has been painted by then).
    pub first_paint_ms: Option<f64>,
    /// The CPU times (ms) of the last [`FRAME_WINDOW`] frames, oldest first.
    pub frame_ms: std::collections::VecDeque<f64>,
    /// The app's own times (ms) of the last frames: logic and layout, every pass of a
    /// frame.
    pub app_ms: std::collections::VecDeque<f64>,
    /// What building the report cost (ms), over the last frames.
    pub hook_ms: std::collections::VecDeque<f64>,
    /// The frame being drawn (egui's number) and when its first pass started (ms after
    /// navigation; web).
    started: Option<(u64, Option<f64>)>,
    /// The last frame laid out (egui's number), and whether its time is in `app_ms`.
    laid_out: Option<(u64, bool)>,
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
    /// Notes the start of a pass of frame `frame` (egui's number): the frame's CPU time
    /// before it (eframe's `frame.info().cpu_usage`, s) and the clock, at its first pass.
    pub fn pass_started(&mut self, frame: u64, cpu_s: Option<f32>) {
        if self.started.is_none_or(|(f, _)| f != frame) {
            self.frame_cost(cpu_s);
        }
        let painted = self.first_paint_ms.is_some();
        self.pass_started_at(frame, super::web::now_ms());
        if !painted && self.first_paint_ms.is_some() {
            // The first frame covers the page's skeleton now: it can go.
            super::web::remove_skeleton();
        }
    }

    /// Notes the CPU time of the frame before (eframe's `frame.info().cpu_usage`, s).
    pub fn frame_cost(&mut self, cpu_s: Option<f32>) {
        if let Some(s) = cpu_s.filter(|s| s.is_finite() && *s >= 0.0) {
            keep_last(&mut self.frame_ms, f64::from(s) * 1e3);
        }
    }

    /// Notes the start of a pass of frame `frame` at `now` (ms after navigation, if
    /// known). A frame starts at its first pass; the first frame has been painted when
    /// a later one starts.
    pub fn pass_started_at(&mut self, frame: u64, now: Option<f64>) {
        if self.started.is_some_and(|(f, _)| f == frame) {
            return;
        }
        self.started = Some((frame, now));
        if frame >= 1 && self.frames >= 1 && self.first_paint_ms.is_none() {
            self.first_paint_ms = now;
            if let Some(ms) = self.first_paint_ms {
                log::info!("hydroservo: first frame painted {ms:.0} ms after navigation");
            }
        }
    }

    /// Notes the end of a pass's layout.
    pub fn pass_laid_out(&mut self, frame: u64) {
        self.pass_laid_out_at(frame, super::web::now_ms());
    }

    /// Notes the end of a pass's layout of frame `frame` at `now` (ms after navigation,
    /// if known). A second pass of the same frame replaces what the first noted.
    pub fn pass_laid_out_at(&mut self, frame: u64, now: Option<f64>) {
        let noted = match self.laid_out {
            Some((f, noted)) if f == frame => noted,
            _ => {
                self.frames += 1;
                false
            }
        };
        if self.frames == 1 {
            self.first_frame_ms = now;
        }
        let start = self
            .started
            .filter(|(f, _)| *f == frame)
            .and_then(|(_, t)| t);
        let ms = span(start, now);
        if let Some(ms) = ms {
            if noted {
                self.app_ms.pop_back();
            }
            keep_last(&mut self.app_ms, ms);
        }
        self.laid_out = Some((frame, noted || ms.is_some()));
    }

    /// Notes what building the report cost, from `start` to `end` (ms, if known).
    pub fn report_built(&mut self, start: Option<f64>, end: Option<f64>) {
        if let Some(ms) = span(start, end) {
            keep_last(&mut self.hook_ms, ms);
        }
    }
}

impl PageReport {
    /// What the app shows now: the session's report, the frames drawn, and the widgets
    /// noted in `ctx` this frame.
    pub fn of(session: &mut Session, telemetry: &Telemetry, ctx: &egui::Context) -> Self {
        Self {
            frames: telemetry.frames,
            first_frame_ms: telemetry.first_frame_ms,
            first_paint_ms: telemetry.first_paint_ms,
            session: Report::of(session),
            widgets: widgets(ctx),
            plots: plots(ctx),
            pixels_per_point: ctx.pixels_per_point(),
            frame_ms: FrameTimes::of(telemetry.frame_ms.iter().copied()),
            app_ms: FrameTimes::of(telemetry.app_ms.iter().copied()),
            hook_ms: FrameTimes::of(telemetry.hook_ms.iter().copied()),
            a11y: a11y_figures(),
            wasm_memory_bytes: wasm_memory_bytes(),
            scenes_message: None,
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
    static LAST: std::cell::RefCell<Option<PageReport>> = const { std::cell::RefCell::new(None) };
}

/// Keeps `report` as the last frame's (web; natively it is dropped).
pub fn publish(report: PageReport) {
    #[cfg(target_arch = "wasm32")]
    LAST.with(|last| *last.borrow_mut() = Some(report));
    #[cfg(not(target_arch = "wasm32"))]
    drop(report);
}

/// `window.hydroservo.report()`: the last frame's [`PageReport`] as JSON, or `{"frames":0}`
/// until the app has drawn its second frame (the app publishes from then on).
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(js_name = report)]
pub fn report_json() -> String {
    LAST.with(|last| match &*last.borrow() {
        Some(report) => serde_json::to_string(report)
            .unwrap_or_else(|e| format!("{{\"frames\":0,\"error\":{:?}}}", e.to_string())),
        None => "{\"frames\":0}".to_owned(),
    })
}

/// `hydroservo.panicForTest()`: makes the next frame panic, to test the crash notice;
/// true if it will. Only a page served from the loopback address (the browser tests')
/// honours it: elsewhere it does nothing and returns false.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(js_name = panicForTest)]
pub fn panic_for_test() -> bool {
    let local = super::crash::served_locally();
    if local {
        super::crash::request_panic();
    }
    local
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

    /// Contract: the app's part of a frame runs from the start of its first pass to the
    /// end of its last pass's layout, the hook's from the report's start to its end; an
    /// unknown clock or a clock that went back notes nothing.
    #[test]
    fn the_parts_of_a_frame_are_spans_of_its_clock() {
        let mut tel = Telemetry::default();
        tel.pass_started_at(0, Some(100.0));
        tel.pass_laid_out_at(0, Some(103.5));
        tel.report_built(Some(103.5), Some(103.75));
        assert_eq!(tel.frames, 1);
        assert_eq!(tel.first_frame_ms, Some(103.5));
        assert_eq!(Vec::from(tel.app_ms.clone()), [3.5]);
        assert_eq!(Vec::from(tel.hook_ms.clone()), [0.25]);
        tel.pass_started_at(1, Some(200.0));
        assert_eq!(tel.first_paint_ms, Some(200.0));
        tel.pass_laid_out_at(1, Some(199.0));
        tel.report_built(None, Some(1.0));
        tel.pass_started_at(2, None);
        tel.pass_laid_out_at(2, Some(300.0));
        assert_eq!((tel.frames, tel.app_ms.len(), tel.hook_ms.len()), (3, 1, 1));
        for i in 0..FRAME_WINDOW + 5 {
            tel.pass_started_at(3 + i as u64, Some(0.0));
            tel.pass_laid_out_at(3 + i as u64, Some(i as f64));
        }
        assert_eq!(tel.app_ms.len(), FRAME_WINDOW);
        assert_eq!(tel.app_ms[0], 5.0);
    }

    /// Contract: a frame that egui runs twice (a second layout pass) is one frame: it is
    /// painted only after its last pass, so the first paint is the start of the next
    /// frame, not of the second pass; its time runs over both passes.
    #[test]
    fn a_second_pass_is_the_same_frame() {
        let mut tel = Telemetry::default();
        tel.pass_started_at(0, Some(400.0));
        tel.pass_laid_out_at(0, Some(700.0));
        tel.pass_started_at(0, Some(710.0));
        assert_eq!(tel.first_paint_ms, None, "the second pass is not a paint");
        tel.pass_laid_out_at(0, Some(720.0));
        assert_eq!((tel.frames, tel.first_frame_ms), (1, Some(720.0)));
        assert_eq!(Vec::from(tel.app_ms.clone()), [320.0]);
        tel.pass_started_at(1, Some(900.0));
        assert_eq!(tel.first_paint_ms, Some(900.0));
        tel.pass_laid_out_at(1, Some(905.0));
        assert_eq!(tel.frames, 2);
        assert_eq!(Vec::from(tel.app_ms.clone()), [320.0, 5.0]);
    }
}
