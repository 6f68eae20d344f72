//! The eframe application: owns the session state and lays out the panels.

use serde::{Deserialize, Serialize};

use super::phase_view::{self, Trace};
use super::{controls, plots};
use crate::session::settings::motion_time_scale;
use crate::session::{Readouts, Run, Settings, Status};

/// How the run is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ViewMode {
    /// Simulated time advances with the frames, slowed down by the speed factor.
    #[default]
    Live,
    /// The whole run is computed at once whenever a setting changes.
    Instant,
}

/// View preferences, persisted with the settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Prefs {
    /// Simulated seconds per real second in the live view.
    pub speed: f64,
    /// Live or instant.
    pub mode: ViewMode,
    /// A parameter change continues the motion in progress instead of restarting it.
    pub keep_running: bool,
    /// Draw x_k(t) over x(t).
    pub show_xk: bool,
    /// While playing, the plots follow the last `window` seconds.
    pub rolling: bool,
    /// Rolling window length (s); `None` picks 60 time scales of the loop's motion.
    pub window: Option<f64>,
    /// What the central area shows.
    pub tab: Tab,
    /// The phase-space view's camera and options.
    pub phase: phase_view::Options,
}

impl Default for Prefs {
    fn default() -> Self {
        Self {
            speed: 0.01,
            mode: ViewMode::Live,
            keep_running: false,
            show_xk: true,
            rolling: true,
            window: None,
            tab: Tab::Both,
            phase: phase_view::Options::default(),
        }
    }
}

/// What the central area shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Tab {
    /// The time plots beside the 3D phase-space view.
    #[default]
    Both,
    /// The time plots x(t), ẋ(t), ẍ(t).
    Time,
    /// The 3D phase-space view.
    Phase,
    /// The 2D projections y(x) and z(y).
    Projections,
    /// The analysis views: the paper's tables and figures, stability map, sweeps.
    Analysis,
}

/// A finished run kept for comparison in the phase views.
#[derive(Debug, Clone)]
pub struct Pinned {
    /// Legend name.
    pub name: String,
    /// Its samples.
    pub samples: Vec<crate::sim::Sample>,
}

/// Colours of the traces: the live run, then the pinned ones.
pub const PALETTE: [egui::Color32; 6] = [
    egui::Color32::from_rgb(70, 150, 240),
    egui::Color32::from_rgb(235, 130, 40),
    egui::Color32::from_rgb(60, 175, 95),
    egui::Color32::from_rgb(210, 70, 110),
    egui::Color32::from_rgb(150, 110, 220),
    egui::Color32::from_rgb(40, 180, 190),
];

/// How long the Fig. 15 set runs (s): about seven periods, over which the unstable run
/// grows to a few times the others, as in the paper's figure (run on, it would reach
/// 1000·x0 at 0.17 s and dwarf them).
pub const FIG15_DURATION: f64 = 0.025;

/// Legend name of the run being shown.
pub const THIS_RUN: &str = "this run";

/// Slowest and fastest speed factors offered.
pub const SPEED_RANGE: (f64, f64) = (1e-4, 1.0);

/// Calls of the run's bounded step ([`crate::session::live::MAX_SAMPLES_PER_CALL`]
/// samples or [`crate::session::live::MAX_RK4_STEPS_PER_CALL`] RK4 steps each) that the
/// instant view makes in one frame.
pub const INSTANT_CALLS_PER_FRAME: usize = 4;

/// Calls of the run's bounded step that pinning a run may make (about 100 ms of work).
pub const PIN_CALLS: usize = 50;

/// What is saved between visits.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
#[serde(default)]
struct Persisted {
    settings: Settings,
    prefs: Prefs,
}

const STORAGE_KEY: &str = "hydroservo";

/// The hydroservo app: the controls, the live run and its plots.
pub struct App {
    settings: Settings,
    prefs: Prefs,
    run: Run,
    readouts: Option<(Settings, Result<Readouts, String>)>,
    notice: Option<String>,
    show_controls: bool,
    /// The first frame has not been laid out yet (it decides whether the window is narrow).
    first_frame: bool,
    plot_cache: plots::Cache,
    pinned: Vec<Pinned>,
    /// The analysis views' jobs and choices.
    analysis: super::analysis_view::Analysis,
    /// The outcome of the last export of a run or a PNG (a PNG's is filled when the frame
    /// has been read back).
    export_note: super::export::Note,
    /// Names of the traces hidden in the phase views (toggled from the 3D legend).
    hidden: std::collections::BTreeSet<String>,
    /// Frames drawn so far, and when the first was laid out and painted (ms after the
    /// page's navigation; web): for the test hook ([`super::hook`]).
    frames: u64,
    first_frame_ms: Option<f64>,
    first_paint_ms: Option<f64>,
    /// The link last written to the address bar (web).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    last_link: String,
}

impl App {
    /// Starts the app: settings from the page's link (web) if it has one, else from the
    /// last visit, else the defaults. A link that cannot be read falls back to the
    /// defaults with a notice.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        cc.egui_ctx.set_fonts(fonts());
        let persisted: Persisted = cc
            .storage
            .and_then(|s| s.get_string(STORAGE_KEY))
            .and_then(|text| serde_json::from_str(&text).ok())
            .unwrap_or_default();
        let mut app = Self::with_settings(persisted.settings.validated().unwrap_or_default());
        app.prefs = sanitize_prefs(persisted.prefs);
        // Opening a link applies its settings; otherwise the stored ones are applied here.
        match page_link() {
            Some(link) => app.open_link(&link),
            None => app.apply_settings(true),
        }
        app
    }

    /// An app with these settings and the default view preferences, not tied to any
    /// window (for tests and benchmarks).
    pub fn with_settings(settings: Settings) -> Self {
        let mut run = Run::new(settings);
        run.set_playing(true);
        Self {
            settings,
            prefs: Prefs::default(),
            run,
            readouts: None,
            notice: None,
            show_controls: true,
            first_frame: true,
            plot_cache: plots::Cache::default(),
            pinned: Vec::new(),
            analysis: super::analysis_view::Analysis::default(),
            export_note: super::export::Note::default(),
            hidden: std::collections::BTreeSet::new(),
            frames: 0,
            first_frame_ms: None,
            first_paint_ms: None,
            last_link: String::new(),
        }
    }

    /// Loads the settings a link (URL query or fragment) describes. A malformed link
    /// leaves the defaults and sets a notice saying what was wrong.
    pub fn open_link(&mut self, link: &str) {
        // The view keys (`tab`, `view`) are the app's; the rest are the settings'.
        let query = link.trim_start_matches(['?', '#']);
        let mut rest = form_urlencoded::Serializer::new(String::new());
        let mut view_error = None;
        for (key, value) in form_urlencoded::parse(query.as_bytes()) {
            match key.as_ref() {
                "tab" => match from_key(&TAB_KEYS, "tab", &value) {
                    Ok(t) => self.prefs.tab = t,
                    Err(e) => view_error = Some(e),
                },
                "view" => match from_key(&VIEW_KEYS, "view", &value) {
                    Ok(v) => self.analysis.view = v,
                    Err(e) => view_error = Some(e),
                },
                _ => {
                    rest.append_pair(&key, &value);
                }
            }
        }
        let result = Settings::from_query(&rest.finish(), &Settings::default())
            .map_err(|e| e.to_string())
            .and_then(|s| view_error.map_or(Ok(s), Err));
        match result {
            Ok(s) => {
                self.settings = s;
                self.notice = None;
            }
            Err(e) => {
                self.settings = Settings::default();
                self.notice = Some(format!(
                    "The link could not be used ({e}); the defaults are loaded."
                ));
            }
        }
        self.apply_settings(true);
    }

    /// The analysis view chosen (shown when the tab is [`Tab::Analysis`]).
    pub fn analysis_view(&self) -> super::analysis_view::View {
        self.analysis.view
    }

    /// The settings being edited.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Replaces the settings, as the controls do.
    pub fn set_settings(&mut self, settings: Settings) {
        if settings != self.settings {
            self.settings = settings;
            self.apply_settings(false);
        }
    }

    /// The view preferences.
    pub fn prefs(&self) -> &Prefs {
        &self.prefs
    }

    /// Changes the view preferences.
    pub fn set_prefs(&mut self, prefs: Prefs) {
        let mode_changed = prefs.mode != self.prefs.mode;
        self.prefs = sanitize_prefs(prefs);
        if mode_changed {
            self.apply_settings(true);
        }
    }

    /// The run shown.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The run shown, to drive it (tests, benchmarks).
    pub fn run_mut(&mut self) -> &mut Run {
        &mut self.run
    }

    /// The notice shown above the plots (a link that could not be read), if any.
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// The readouts for the current settings, computed on first use after a change.
    pub fn readouts(&mut self) -> &Result<Readouts, String> {
        let settings = self.settings;
        let entry = self
            .readouts
            .get_or_insert_with(|| (settings, Readouts::compute(&settings)));
        if entry.0 != settings {
            *entry = (settings, Readouts::compute(&settings));
        }
        &entry.1
    }

    /// The runs pinned for comparison.
    pub fn pinned(&self) -> &[Pinned] {
        &self.pinned
    }

    /// Pins the run of `settings` (computed at once) under `name`. Invalid settings pin
    /// nothing. A run longer than [`PIN_CALLS`] calls of the run's bounded step (10 s at a
    /// 10 ns RK4 step would take seconds) is pinned as far as it got, and its name says so.
    pub fn pin(&mut self, name: impl Into<String>, settings: Settings) {
        let mut run = Run::new(settings);
        for _ in 0..PIN_CALLS {
            if run.finished() || run.advance_by(settings.duration) <= 0.0 {
                break;
            }
        }
        let mut name = name.into();
        if !run.finished() {
            name.push_str(&format!(" (first {:.4} s)", run.time()));
        }
        if !run.samples().is_empty() && !matches!(run.status(), Status::Invalid(_)) {
            self.pinned.push(Pinned {
                name,
                samples: run.samples().to_vec(),
            });
            let excess = self.pinned.len().saturating_sub(PALETTE.len() - 1);
            self.pinned.drain(..excess);
        }
    }

    /// Replaces the pinned runs by the three cases of a figure (presets whose names
    /// start with `prefixes`), each run for `duration` seconds if given, and loads the
    /// middle one as the live run.
    pub fn pin_figure(&mut self, prefixes: [&str; 3], labels: [&str; 3], duration: Option<f64>) {
        let all = crate::session::presets::all();
        self.pinned.clear();
        let mut middle = None;
        for (i, (prefix, label)) in prefixes.iter().zip(labels).enumerate() {
            if let Some(p) = all.iter().find(|p| p.name.starts_with(prefix)) {
                let settings = Settings {
                    duration: duration.unwrap_or(p.settings.duration),
                    ..p.settings
                };
                self.pin(label, settings);
                if i == 1 {
                    middle = Some(p.settings);
                }
            }
        }
        if let Some(s) = middle {
            self.set_settings(s);
        }
    }

    /// What the app shows now, for the test hook ([`super::hook`]).
    pub fn report(&mut self, ctx: &egui::Context) -> super::hook::Report {
        use super::hook::{Report, RunState, Scenario, Values};
        let readouts = self
            .readouts()
            .as_ref()
            .map(Values::of)
            .map_err(Clone::clone);
        let cam = self.prefs.phase.camera;
        Report {
            frames: self.frames,
            first_frame_ms: self.first_frame_ms,
            first_paint_ms: self.first_paint_ms,
            link: self.link(),
            scenario: Scenario::of(&self.settings),
            readouts,
            run: RunState {
                status: self.run.status().describe(),
                time: self.run.time(),
                finished: self.run.finished(),
                samples: self.run.samples().len(),
                last: self.run.current().map(|s| [s.t, s.x, s.v, s.a]),
            },
            camera: [cam.yaw, cam.pitch, cam.zoom],
            tab: key_of(&TAB_KEYS, self.prefs.tab).to_owned(),
            notice: self.notice.clone(),
            widgets: super::hook::widgets(ctx),
            pixels_per_point: ctx.pixels_per_point(),
        }
    }

    /// The shareable link of the current settings (a URL fragment without the `#`).
    pub fn link(&self) -> String {
        let mut link = self.settings.to_query();
        if self.prefs.tab != Tab::Both {
            link.push_str(&format!("&tab={}", key_of(&TAB_KEYS, self.prefs.tab)));
            if self.prefs.tab == Tab::Analysis {
                link.push_str(&format!("&view={}", key_of(&VIEW_KEYS, self.analysis.view)));
            }
        }
        link
    }

    /// Makes the run follow the settings: a restart (or, with "keep running", the motion
    /// goes on under the new parameters); in the instant view the whole run is computed.
    fn apply_settings(&mut self, force_restart: bool) {
        let playing = self.run.playing();
        match self.prefs.mode {
            ViewMode::Instant => {
                self.run.restart(self.settings);
                self.advance_instant();
            }
            ViewMode::Live => {
                if self.prefs.keep_running && !force_restart && !self.run.finished() {
                    self.run.retarget(self.settings);
                } else {
                    self.run.restart(self.settings);
                }
                self.run.set_playing(playing);
            }
        }
    }

    /// Restarts the run from x0.
    pub fn restart(&mut self) {
        self.apply_settings(true);
        self.run.set_playing(true);
    }

    /// The rolling window length (s).
    pub fn window(&self) -> f64 {
        self.prefs
            .window
            .unwrap_or_else(|| match self.run.settings().plant() {
                Ok(p) => (60.0 * motion_time_scale(&p)).min(self.run.settings().duration),
                Err(_) => self.run.settings().duration,
            })
    }

    /// One frame of the live loop, `dt` seconds of real time after the last.
    pub fn advance_frame(&mut self, dt: f64) {
        match self.prefs.mode {
            ViewMode::Live => {
                self.run.tick(dt.clamp(0.0, 0.1), self.prefs.speed);
            }
            ViewMode::Instant => self.advance_instant(),
        }
    }

    /// The instant view's work for one frame: the rest of the run, but at most
    /// [`INSTANT_CALLS_PER_FRAME`] calls of the run's bounded step, so that a very long
    /// run (10 s at a 10 ns RK4 step is 10⁹ steps) is computed over several frames and
    /// the page stays responsive. Ordinary runs finish in the first frame.
    fn advance_instant(&mut self) {
        for _ in 0..INSTANT_CALLS_PER_FRAME {
            if self.run.finished() || self.run.advance_by(self.settings.duration) <= 0.0 {
                break;
            }
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("hydroservo");
            if ui.available_width() < 900.0 || !self.show_controls {
                ui.toggle_value(&mut self.show_controls, "Controls")
                    .on_hover_text("Show or hide the control panel");
            }
            ui.separator();
            let live = self.prefs.mode == ViewMode::Live;
            let mut mode = self.prefs.mode;
            ui.selectable_value(&mut mode, ViewMode::Live, "Live")
                .on_hover_text(
                    "Simulated time advances as the page runs, slowed down by the speed factor",
                );
            ui.selectable_value(&mut mode, ViewMode::Instant, "Instant")
                .on_hover_text("The whole run is computed at once whenever a setting changes");
            if mode != self.prefs.mode {
                self.set_prefs(Prefs { mode, ..self.prefs });
            }
            ui.separator();
            let playing = self.run.playing();
            let label = if playing { "Pause" } else { "Play" };
            if ui
                .add_enabled(live, egui::Button::new(label))
                .on_hover_text("Start or stop the live simulation (space)")
                .clicked()
            {
                self.run.set_playing(!playing);
            }
            if ui
                .add_enabled(live, egui::Button::new("Step"))
                .on_hover_text("Advance by one output interval and pause")
                .clicked()
            {
                self.run.set_playing(false);
                self.run.step();
            }
            if ui
                .button("Restart")
                .on_hover_text("Start again from x0 at rest")
                .clicked()
            {
                self.restart();
            }
            let mut speed = self.prefs.speed;
            let r = ui
                .add_enabled(
                    live,
                    egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                        .logarithmic(true)
                        .text("Speed (sim s per s)"),
                )
                .on_hover_text(
                    "Slow-motion factor: simulated seconds per real second. The motion is \
                     millisecond-scale; 0.01 shows 10 ms of simulated time per second.",
                );
            if r.changed() {
                self.prefs.speed = speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
            }
            ui.add_enabled(
                live,
                egui::Checkbox::new(&mut self.prefs.keep_running, "Keep running"),
            )
            .on_hover_text(
                "A parameter change continues the motion from its current state instead of \
                 restarting from x0",
            );
            ui.separator();
            theme_menu(ui);
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        let status = self.run.status();
        let color = match status {
            Status::Diverged(_) | Status::Invalid(_) => ui.visuals().error_fg_color,
            Status::Completed => ui.visuals().text_color(),
            Status::Running | Status::Paused => ui.visuals().weak_text_color(),
        };
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("t = {:.3} ms", self.run.time() * 1e3));
            ui.separator();
            ui.colored_label(color, status.describe());
            if self.run.lagging() {
                ui.separator();
                ui.colored_label(
                    ui.visuals().warn_fg_color,
                    "slower than the speed asks: the per-frame work limit is reached",
                );
            }
        });
        let png = self.export_note.lock().clone();
        if let Some(png) = png {
            ui.horizontal_wrapped(|ui| {
                ui.label(png);
                if ui.small_button("Dismiss").clicked() {
                    *self.export_note.lock() = None;
                }
            });
        }
        if let Some(notice) = self.notice.clone() {
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(ui.visuals().warn_fg_color, notice);
                if ui.small_button("Dismiss").clicked() {
                    self.notice = None;
                }
            });
        }
    }

    fn time_plots(&mut self, ui: &mut egui::Ui) {
        ui.vertical(|ui| {
            let area = ui.available_rect_before_wrap();
            ui.horizontal(|ui| {
                if ui
                    .small_button("CSV of this run")
                    .on_hover_text("Save t, x, y, z, x_k of the run shown (run.csv)")
                    .clicked()
                {
                    let csv = crate::session::studies::Table::of_samples(self.run.samples());
                    *self.export_note.lock() =
                        Some(match super::export::save_text("run.csv", &csv.to_csv()) {
                            Ok(w) => format!("Saved run.csv: {w}"),
                            Err(e) => format!("run.csv failed: {e}"),
                        });
                }
                if ui
                    .small_button("PNG of the plots")
                    .on_hover_text("Save the time plots as a PNG image (time-plots.png)")
                    .clicked()
                {
                    super::export::request_png(
                        ui.ctx(),
                        area,
                        "time-plots.png".to_owned(),
                        self.export_note.clone(),
                    );
                }
            });
            let follow =
                self.prefs.mode == ViewMode::Live && self.run.playing() && self.prefs.rolling;
            let window = self.window();
            let mut show_xk = self.prefs.show_xk;
            let mut rolling = self.prefs.rolling;
            plots::show(
                ui,
                &self.run,
                &mut self.plot_cache,
                plots::View {
                    show_xk: &mut show_xk,
                    rolling: &mut rolling,
                    follow,
                    window,
                },
            );
            self.prefs.show_xk = show_xk;
            self.prefs.rolling = rolling;
        });
    }

    /// The traces of the phase views: the run shown, then the pinned runs.
    fn traces(&self) -> Vec<Trace<'_>> {
        let mut out = vec![Trace {
            name: THIS_RUN,
            color: PALETTE[0],
            samples: self.run.samples(),
            visible: !self.hidden.contains(THIS_RUN),
        }];
        for (i, p) in self.pinned.iter().enumerate() {
            out.push(Trace {
                name: &p.name,
                color: PALETTE[(i + 1) % PALETTE.len()],
                samples: &p.samples,
                visible: !self.hidden.contains(&p.name),
            });
        }
        out
    }

    fn pin_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Pin this run")
                .on_hover_text("Keep the whole run of the current settings for comparison")
                .clicked()
            {
                let n = self.pinned.len() + 1;
                self.pin(format!("pinned {n}"), self.settings);
            }
            if ui
                .button("Fig. 9 set")
                .on_hover_text(
                    "Second order: from inside, on and outside the limit cycle (Figs. 7a–c, 9)",
                )
                .clicked()
            {
                self.pin_figure(
                    ["Fig. 7a", "Fig. 7b", "Fig. 7c"],
                    ["a: inside", "b: on the cycle", "c: outside"],
                    None,
                );
            }
            if ui
                .button("Fig. 15 set")
                .on_hover_text(
                    "Third order at v = 2 %: stable, stability limit, unstable (Figs. 13a–c, 15)",
                )
                .clicked()
            {
                self.pin_figure(
                    ["Fig. 13a", "Fig. 13b", "Fig. 13c"],
                    ["a: stable", "b: limit", "c: unstable"],
                    Some(FIG15_DURATION),
                );
            }
            if ui
                .add_enabled(!self.pinned.is_empty(), egui::Button::new("Clear pinned"))
                .on_hover_text("Remove the pinned runs")
                .clicked()
            {
                self.pinned.clear();
            }
        });
    }

    fn phase_space(&mut self, ui: &mut egui::Ui) {
        ui.vertical(|ui| {
            let mut opts = self.prefs.phase;
            let png = phase_view::toolbar(ui, &mut opts);
            self.pin_bar(ui);
            let current = self.run.current();
            let traces = self.traces();
            let r = phase_view::view_3d(ui, &mut opts, &traces, current);
            if png {
                super::export::request_png(
                    ui.ctx(),
                    r.response.rect,
                    "phase-space.png".to_owned(),
                    self.export_note.clone(),
                );
            }
            let toggled = r.legend_clicked.map(|i| traces[i].name.to_owned());
            self.prefs.phase = opts;
            if let Some(name) = toggled {
                self.toggle_trace(&name);
            }
        });
    }

    /// Hides or shows a trace in the phase views, by its legend name.
    pub fn toggle_trace(&mut self, name: &str) {
        if !self.hidden.remove(name) {
            self.hidden.insert(name.to_owned());
        }
    }

    /// Whether a trace is shown in the phase views.
    pub fn trace_visible(&self, name: &str) -> bool {
        !self.hidden.contains(name)
    }

    fn sync_link(&mut self) {
        #[cfg(target_arch = "wasm32")]
        {
            let link = self.link();
            if link != self.last_link {
                set_page_link(&link);
                self.last_link = link;
            }
        }
    }
}

/// The link values of the tabs (`tab=`).
const TAB_KEYS: [(&str, Tab); 5] = [
    ("both", Tab::Both),
    ("time", Tab::Time),
    ("phase", Tab::Phase),
    ("projections", Tab::Projections),
    ("analysis", Tab::Analysis),
];

/// The link values of the analysis views (`view=`).
const VIEW_KEYS: [(&str, super::analysis_view::View); 4] = [
    ("paper", super::analysis_view::View::Paper),
    ("map", super::analysis_view::View::Map),
    ("sweeps", super::analysis_view::View::Sweeps),
    ("describing", super::analysis_view::View::Describing),
];

/// The value of `value` in a link table, or an error naming `name` and the choices.
fn from_key<T: Copy>(table: &[(&str, T)], name: &str, value: &str) -> Result<T, String> {
    match table.iter().find(|(k, _)| *k == value) {
        Some((_, t)) => Ok(*t),
        None => {
            let keys = table.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", ");
            Err(format!("{name} = {value:?}: expected one of {keys}"))
        }
    }
}

/// The link value of `t` in a link table (every variant has one).
fn key_of<T: PartialEq>(table: &[(&'static str, T)], t: T) -> &'static str {
    table.iter().find(|(_, v)| *v == t).map_or("", |(k, _)| *k)
}

/// Light, dark or follow the system, as words (the symbol font is not bundled).
fn theme_menu(ui: &mut egui::Ui) {
    let mut pref = ui.ctx().options(|o| o.theme_preference);
    let before = pref;
    egui::ComboBox::from_label("Theme")
        .selected_text(match pref {
            egui::ThemePreference::Light => "Light",
            egui::ThemePreference::Dark => "Dark",
            egui::ThemePreference::System => "System",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut pref, egui::ThemePreference::Light, "Light");
            ui.selectable_value(&mut pref, egui::ThemePreference::Dark, "Dark");
            ui.selectable_value(&mut pref, egui::ThemePreference::System, "System");
        })
        .response
        .on_hover_text("Light or dark colours, or those of the system");
    if pref != before {
        ui.ctx().set_theme(pref);
    }
}

/// The app's fonts: egui's Ubuntu Light for all text, monospace included, and egui's
/// icons. egui's monospace font (Hack, 309 KB) is left out to keep the page's wasm under
/// its 4 MB budget; the app shows no code, and Ubuntu Light has every glyph the UI uses
/// (the UI tests fail on a missing glyph).
pub fn fonts() -> egui::FontDefinitions {
    use egui::epaint::text::{FontData, FontTweak};
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "Ubuntu-Light".into(),
        std::sync::Arc::new(FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT)),
    );
    fonts.font_data.insert(
        "egui-icons".into(),
        std::sync::Arc::new(
            FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .insert(family, vec!["Ubuntu-Light".into(), "egui-icons".into()]);
    }
    fonts
}

fn sanitize_prefs(p: Prefs) -> Prefs {
    let d = Prefs::default();
    Prefs {
        speed: if p.speed.is_finite() {
            p.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1)
        } else {
            d.speed
        },
        window: p.window.filter(|w| w.is_finite() && *w > 0.0),
        ..p
    }
}

impl eframe::App for App {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if self.frames == 1 && self.first_paint_ms.is_none() {
            self.first_paint_ms = super::hook::now_ms();
            if let Some(ms) = self.first_paint_ms {
                log::info!("hydroservo: first frame painted {ms:.0} ms after navigation");
            }
        }
        let (dt, space) = ctx.input(|i| (f64::from(i.stable_dt), i.key_pressed(egui::Key::Space)));
        let space = space && !ctx.egui_wants_keyboard_input();
        if space && self.prefs.mode == ViewMode::Live {
            let playing = self.run.playing();
            self.run.set_playing(!playing);
        }
        self.advance_frame(dt);
        let instant = self.prefs.mode == ViewMode::Instant;
        if !self.run.finished() && (self.run.playing() || instant) {
            ctx.request_repaint();
        }
        if self.prefs.tab == Tab::Analysis && self.analysis.advance(&self.settings) {
            // The analysis computations go on in the next frame.
            ctx.request_repaint();
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::Panel::top("top_bar").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("status_bar").show(ui, |ui| self.status_bar(ui));
        let narrow = ui.available_width() < 700.0;
        if std::mem::take(&mut self.first_frame) && narrow {
            // A phone or a narrow window opens on the plots; the controls are one tap away.
            self.show_controls = false;
        }
        if self.show_controls {
            let width = if narrow {
                ui.available_width() * 0.85
            } else {
                330.0
            };
            egui::Panel::left("controls")
                .resizable(true)
                .default_size(width)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let mut settings = self.settings;
                        controls::show(ui, &mut settings);
                        self.set_settings(settings);
                        ui.separator();
                        let readouts = self.readouts().clone();
                        controls::readouts(ui, &readouts);
                    });
                });
        }
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                let mut tab = self.prefs.tab;
                for (t, label, tip) in [
                    (
                        Tab::Both,
                        "Time + phase",
                        "The time plots beside the 3D phase-space view",
                    ),
                    (Tab::Time, "Time plots", "x(t), y(t) = dx/dt and z(t) = d²x/dt², stacked"),
                    (
                        Tab::Phase,
                        "Phase space",
                        "The trajectory in (x, y, z) = (x, dx/dt, d²x/dt²), isometric, dashed where z < 0",
                    ),
                    (
                        Tab::Projections,
                        "Projections",
                        "The diagrams y(x) and z(y), dashed where z = d²x/dt² < 0 (Figs. 8, 14)",
                    ),
                    (
                        Tab::Analysis,
                        "Analysis",
                        "The paper's tables and figures from the model, the stability map, sweeps and the describing function",
                    ),
                ] {
                    ui.selectable_value(&mut tab, t, label).on_hover_text(tip);
                }
                self.prefs.tab = tab;
            });
            ui.separator();
            match self.prefs.tab {
                Tab::Time => self.time_plots(ui),
                Tab::Phase => self.phase_space(ui),
                Tab::Projections => {
                    self.pin_bar(ui);
                    let traces = self.traces();
                    phase_view::projections(ui, &traces);
                }
                Tab::Analysis => {
                    let settings = self.settings;
                    let area = ui.available_rect_before_wrap();
                    match super::analysis_view::show(ui, &mut self.analysis, &settings) {
                        Some(super::analysis_view::Action::Load(next)) => {
                            self.set_settings(next);
                            self.prefs.tab = Tab::Both;
                        }
                        Some(super::analysis_view::Action::Png(file)) => {
                            super::export::request_png(ui.ctx(), area, file, self.export_note.clone());
                        }
                        None => {}
                    }
                }
                Tab::Both => {
                    let w = ui.available_width();
                    let h = ui.available_height();
                    if w < 800.0 {
                        // Narrow: one above the other.
                        ui.allocate_ui(egui::vec2(w, h * 0.5), |ui| self.time_plots(ui));
                        ui.allocate_ui(egui::vec2(w, h * 0.5), |ui| self.phase_space(ui));
                    } else {
                        ui.horizontal_top(|ui| {
                            ui.allocate_ui(egui::vec2(w * 0.5, h), |ui| self.time_plots(ui));
                            ui.allocate_ui(egui::vec2(w * 0.5 - 8.0, h), |ui| self.phase_space(ui));
                        });
                    }
                }
            }
        });
        self.sync_link();
        self.frames += 1;
        if self.frames == 1 {
            self.first_frame_ms = super::hook::now_ms();
        }
        if cfg!(target_arch = "wasm32") {
            let report = self.report(ui.ctx());
            super::hook::publish(report);
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        let persisted = Persisted {
            settings: self.settings,
            prefs: self.prefs,
        };
        // JSON (serde_json is here anyway), not eframe's RON, which the page leaves out.
        match serde_json::to_string(&persisted) {
            Ok(text) => storage.set_string(STORAGE_KEY, text),
            Err(e) => log::warn!("could not save the settings: {e}"),
        }
    }
}

/// The page's link: the URL fragment, or else the query (web); `None` natively or when
/// the page has neither.
fn page_link() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        let location = web_sys::window()?.location();
        let hash = location.hash().ok().unwrap_or_default();
        let hash = hash.trim_start_matches('#');
        if !hash.is_empty() {
            return Some(hash.to_owned());
        }
        let search = location.search().ok().unwrap_or_default();
        let search = search.trim_start_matches('?');
        if !search.is_empty() {
            return Some(search.to_owned());
        }
        None
    }
    #[cfg(not(target_arch = "wasm32"))]
    None
}

/// Writes the link into the address bar without adding a history entry (web).
#[cfg(target_arch = "wasm32")]
fn set_page_link(link: &str) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let Ok(history) = window.history() else {
        return;
    };
    let path = window.location().pathname().unwrap_or_default();
    let url = format!("{path}#{link}");
    if history
        .replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&url))
        .is_err()
    {
        log::warn!("could not update the address bar with the scenario link");
    }
}
