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

/// Notes where the plot `name` is this frame and what it shows (see [`PageReport::plots`]).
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
