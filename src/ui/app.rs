//! The eframe application: the [`Session`] it shows, the UI's own state, and the frame
//! (panels and tabs laid out over the session).

use super::analysis::{self, Request};
use super::bars::Toggles;
use super::embed;
use super::export::{self, Note};
use super::hook::{self, PageReport, Telemetry};
use super::keys::{self, KeyAction};
use super::scenes::{self, ScenesUi};
use super::{bars, controls, crash, data_table, files, phase, plots, teach, theme, web};
use crate::session::embed::{self as parent, Said, reply};
use crate::session::file::Received;
use crate::session::{Prefs, Session, Settings, Stored, Tab};
use crate::sim::analysis::Fate;

/// Where the settings and preferences are kept between visits (eframe's storage: the
/// browser's local storage, natively a file).
const STORAGE_KEY: &str = "hydroservo";

/// Windows narrower than this (points) open on the plots, the controls behind a toggle.
const NARROW: f32 = 700.0;

/// The least height of the central area's views (points): below it the area scrolls.
const MIN_VIEW_HEIGHT: f32 = 460.0;

/// The height of the views on a short screen, which scrolls (points): the time plots and
/// the 3D view stacked, each at a readable size.
const SHORT_VIEW_HEIGHT: f32 = 1000.0;

/// Screens shorter than this (points) scroll as one column, the bars with the views.
const SHORT_SCREEN: f32 = 450.0;

/// The hydroservo app: the session and what the UI keeps of its own.
pub struct App {
    session: Session,
    /// What the bars open and close (the control panel, the scenes dialog, the overlay).
    toggles: Toggles,
    /// The lecture scenes dialog's own state.
    scenes: ScenesUi,
    /// The look applied (the projector look and the scale).
    look: theme::Look,
    /// The scene whose panels were last applied ([`crate::session::Teaching::scene_generation`]).
    scene_seen: u64,
    /// Whether the window was narrow last frame (`None` before the first).
    was_narrow: Option<bool>,
    plot_cache: plots::PlotCache,
    /// The outcome of the last export, shown in the status bar.
    export_note: Note,
    telemetry: Telemetry,
    /// When the address bar follows the link (web).
    link_writer: web::LinkWriter,
    /// When the settings and scenes are saved as they change.
    autosave: crash::Autosave,
    /// What the page's live region says (a change of the run's fate).
    announcer: super::a11y::Announcer,
    /// The parent page was told that the page is ready.
    ready_said: bool,
    /// Listen's output.
    audio: Box<super::audio::Audio>,
}

impl App {
    /// Starts the app: settings from the page's link (web) if it has one, else from the
    /// last visit, else the defaults. A link that cannot be read in full opens what it
    /// can, with a notice.
    #[cfg(any(not(target_arch = "wasm32"), test))]
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        Self::with_fonts(cc, theme::fonts())
    }

    /// Starts the app as `new` does, with these fonts (the page's: its text face is
    /// fetched beside it, [`crate::ui::TEXT_FONT_FILE`]).
    pub fn with_fonts(cc: &eframe::CreationContext<'_>, fonts: egui::FontDefinitions) -> Self {
        cc.egui_ctx.set_fonts(fonts);
        // The page's accessibility tree (natively eframe gives AccessKit to the system).
        #[cfg(target_arch = "wasm32")]
        cc.egui_ctx.add_plugin(super::a11y::dom::Layer);
        // The messages of a parent page (an embedded page's API).
        #[cfg(target_arch = "wasm32")]
        super::embed::listen(&cc.egui_ctx);
        // JSON (serde_json is here anyway), not eframe's RON, which the page leaves out.
        let stored: Stored = cc
            .storage
            .and_then(|s| s.get_string(STORAGE_KEY))
            .and_then(|text| serde_json::from_str(&text).ok())
            .unwrap_or_default();
        let mut app = Self::with_session(Session::restore(stored, web::page_link().as_deref()));
        app.honour_system(&cc.egui_ctx);
        if let Ok(text) = serde_json::to_string(&app.session.stored()) {
            app.autosave.saved(text);
        }
        app
    }

    /// An app with these settings and the default view preferences, not tied to any
    /// window (for tests and benchmarks).
    pub fn with_settings(settings: Settings) -> Self {
        Self::with_session(Session::new(settings))
    }

    fn with_session(session: Session) -> Self {
        Self {
            session,
            toggles: Toggles::default(),
            scenes: ScenesUi::default(),
            look: theme::Look::default(),
            scene_seen: 0,
            was_narrow: None,
            plot_cache: plots::PlotCache::default(),
            export_note: Note::default(),
            telemetry: Telemetry::default(),
            announcer: super::a11y::Announcer::default(),
            ready_said: false,
            audio: Box::default(),
            link_writer: web::LinkWriter::default(),
            autosave: crash::Autosave::default(),
        }
    }

    /// What the system asks of the page (web): more contrast (or forced colours) turns
    /// the high-contrast look on; reduced motion turns egui's animations off and opens
    /// the live run paused, so that nothing moves until Play is pressed.
    fn honour_system(&mut self, ctx: &egui::Context) {
        if web::prefers("(prefers-contrast: more)") || web::prefers("(forced-colors: active)") {
            let prefs = *self.session.view().prefs();
            self.session.set_prefs(Prefs {
                high_contrast: true,
                ..prefs
            });
        }
        if web::prefers("(prefers-reduced-motion: reduce)") {
            ctx.all_styles_mut(|s| s.animation_time = 0.0);
            self.session.bench_mut().set_playing(false);
        }
    }

    /// The session shown.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The session shown, to drive it (tests, benchmarks).
    pub fn session_mut(&mut self) -> &mut Session {
        &mut self.session
    }

    /// What the app shows now, for the test hook.
    pub fn report(&mut self, ctx: &egui::Context) -> PageReport {
        let mut report = PageReport {
            scenes_message: self.scenes.message().cloned(),
            ..PageReport::of(&mut self.session, &self.telemetry, ctx)
        };
        report.session.audio.context = self.audio.state();
        report.session.audio.heard = self.audio.heard();
        report.session.audio.plot = self.audio.plot_heard();
        report
    }

    /// The central area: the tab bar, then the tab (or, while a lesson's question is
    /// unanswered, the question in its place). Shorter than [`MIN_VIEW_HEIGHT`], it
    /// scrolls over views of that height rather than squeezing the plots out of sight. On
    /// a `short` screen (a page zoomed to 200 %, the app's largest scale on a laptop) the
    /// top bar and the status bar scroll with the views, [`SHORT_VIEW_HEIGHT`] high, in
    /// one column, as a zoomed web page reflows.
    fn central(&mut self, ui: &mut egui::Ui, short: bool) {
        if !short && ui.available_height() >= MIN_VIEW_HEIGHT {
            self.central_body(ui);
            return;
        }
        let width = ui.available_width();
        let height = if short {
            SHORT_VIEW_HEIGHT
        } else {
            MIN_VIEW_HEIGHT
        };
        egui::ScrollArea::vertical()
            .id_salt("central scroll")
            .show(ui, |ui| {
                if short {
                    self.top_bar(ui);
                    ui.separator();
                }
                ui.allocate_ui(egui::vec2(width, height), |ui| {
                    ui.set_min_height(height);
                    self.central_body(ui);
                });
                if short {
                    ui.separator();
                    bars::status_bar(ui, &mut self.session, &self.export_note);
                }
            });
    }

    /// The top bar, or an embedded page's own.
    fn top_bar(&mut self, ui: &mut egui::Ui) {
        if self.session.view().embed().is_some() {
            bars::embed_bar(ui, &mut self.session);
        } else {
            bars::top_bar(
                ui,
                &mut self.session,
                &mut self.toggles,
                &self.audio,
                &self.export_note,
            );
        }
    }

    fn central_body(&mut self, ui: &mut egui::Ui) {
        // An embedded page shows the tab its link names, without the others.
        if self.session.view().embed().is_none() {
            bars::tab_bar(ui, &mut self.session);
            ui.separator();
        }
        if self.session.teaching().outcome_hidden() {
            teach::question_card(ui, &mut self.session);
            return;
        }
        let note = &self.export_note;
        match self.session.view().prefs().tab {
            Tab::Time => plots::time_view(ui, &mut self.session, &mut self.plot_cache, note),
            Tab::Phase => phase::phase_space_ui(ui, &mut self.session, note),
            Tab::Projections => phase::projections_ui(ui, &mut self.session),
            Tab::Analysis => {
                let area = ui.available_rect_before_wrap();
                match analysis::ui(ui, &mut self.session, note) {
                    Some(Request::Load(next)) => self.session.load_from_analysis(next),
                    Some(Request::Png(file)) => {
                        export::request_png(ui.ctx(), area, file, note.clone());
                    }
                    None => {}
                }
            }
            Tab::Both => self.both(ui),
            Tab::Motion => super::motion::motion_ui(ui, &mut self.session, note),
        }
    }

    /// The time plots beside (or, narrow, above) the 3D view.
    fn both(&mut self, ui: &mut egui::Ui) {
        let (w, h) = (ui.available_width(), ui.available_height());
        let note = &self.export_note;
        let (session, cache) = (&mut self.session, &mut self.plot_cache);
        if w < 800.0 {
            ui.allocate_ui(egui::vec2(w, h * 0.5), |ui| {
                plots::time_view(ui, session, cache, note);
            });
            ui.allocate_ui(egui::vec2(w, h * 0.5), |ui| {
                phase::phase_space_ui(ui, session, note);
            });
        } else {
            ui.horizontal_top(|ui| {
                ui.allocate_ui(egui::vec2(w * 0.5, h), |ui| {
                    plots::time_view(ui, session, cache, note);
                });
                ui.allocate_ui(egui::vec2(w * 0.5 - 8.0, h), |ui| {
                    phase::phase_space_ui(ui, session, note);
                });
            });
        }
    }

    /// The control panel: the settings, then the readouts.
    fn controls_panel(&mut self, ui: &mut egui::Ui, narrow: bool) {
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
                    let mut settings = *self.session.bench().settings();
                    if controls::show(ui, &mut settings) {
                        self.session.load_preset(settings);
                    } else {
                        self.session.set_settings(settings);
                    }
                    // The readouts would give a lesson's answer away before it is asked.
                    if self.session.view().panels().readouts
                        && !self.session.teaching().outcome_hidden()
                    {
                        ui.separator();
                        let bench = self.session.bench_mut();
                        let tracking = bench.tracking().cloned();
                        controls::readouts(ui, bench.readouts(), tracking.as_ref());
                    }
                });
            });
    }

    /// Carries out a keyboard shortcut.
    fn shortcut(&mut self, ctx: &egui::Context, action: KeyAction) {
        let s = &mut self.session;
        match action {
            KeyAction::TogglePlay => s.toggle_play(),
            KeyAction::Step => s.bench_mut().step(),
            KeyAction::NextSwitching => {
                s.bench_mut().step_to_next_event();
            }
            KeyAction::PreviousSwitching => {
                s.bench_mut().step_to_previous_event();
            }
            KeyAction::Restart => s.restart(),
            KeyAction::ResetAll => s.reset_all(),
            KeyAction::NextStep => s.next_step(),
            KeyAction::PreviousStep => s.previous_step(),
            KeyAction::Projector => s.set_prefs(Prefs {
                projector: !s.view().prefs().projector,
                ..*s.view().prefs()
            }),
            KeyAction::Fullscreen => web::toggle_fullscreen(ctx),
            KeyAction::Pace(p) => s.set_pace(p),
            KeyAction::Help => self.toggles.help = !self.toggles.help,
            KeyAction::Close => {
                self.toggles.help = false;
                self.scenes.open = false;
            }
        }
    }

    /// Takes in the files that arrived (dropped, chosen): a record goes to the Fit to data
    /// view, which says what became of it; a scene file's outcome is said in the scenes
    /// dialog.
    fn take_files(&mut self, ctx: &egui::Context) {
        files::take_dropped(ctx);
        for file in files::arrived(ctx) {
            let name = file.name.clone();
            match self.session.receive(file) {
                Received::Scenes(outcome) => scenes::imported(&mut self.scenes, &name, outcome),
                // Loaded or refused, the view shows it.
                Received::Record(_) => {}
            }
        }
    }

    /// Keeps the page's address bar on the current link (web), at a bounded rate
    /// ([`web::LinkWriter`]).
    fn sync_link(&mut self, ctx: &egui::Context) {
        let link = self.session.link();
        crash::remember_link(&link);
        let Some(now) = web::now_ms() else {
            return;
        };
        let dragging = ctx.dragged_id().is_some();
        match self.link_writer.next(link, now, dragging) {
            web::LinkWrite::Nothing => {}
            web::LinkWrite::Now(link) => web::set_page_link(&link),
            web::LinkWrite::After(ms) => {
                ctx.request_repaint_after(std::time::Duration::from_secs_f64(ms / 1e3));
            }
        }
    }

    /// Saves the settings and scenes when they have changed (see [`crash::Autosave`]), so
    /// that a crash or a closed tab loses nothing.
    fn autosave(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        // An embedded page (a course page may hold several) leaves the visitor's own
        // saved settings and scenes alone.
        if self.session.view().embed().is_some() {
            return;
        }
        let Some(storage) = frame.storage_mut() else {
            return;
        };
        let (now, dragging) = (ctx.input(|i| i.time), ctx.dragged_id().is_some());
        let session = &self.session;
        let due = self.autosave.due(now, dragging, || {
            serde_json::to_string(&session.stored()).ok()
        });
        if let Some(text) = due {
            storage.set_string(STORAGE_KEY, text);
            storage.flush();
        }
    }
}

impl App {
    /// Says in the page's live region a question's verdict when it appears, and a change
    /// of the run's fate once a drag has ended.
    fn announce(&mut self, ctx: &egui::Context) {
        if ctx.current_pass_index() != 0 {
            return;
        }
        let verdict = self
            .session
            .teaching()
            .followed()
            .and_then(|t| t.verdict.as_ref());
        if self.announcer.should_say_verdict(verdict.is_some())
            && let Some(v) = verdict
        {
            let mark = if v.right { "Right." } else { "Not quite." };
            let words = format!("{mark} {}", v.line);
            say(&words);
            embed::post(&Said::Answered(v.right, words).message("null"));
            return;
        }
        let settings = *self.session.bench().run().settings();
        let Ok(readouts) = self.session.bench_mut().readouts() else {
            return;
        };
        let fate = readouts
            .fate
            .as_ref()
            .and_then(|f| f.as_ref().ok())
            .copied();
        if !self.announcer.should_say(fate, ctx.dragged_id().is_some()) {
            return;
        }
        if let Some(text) = crate::session::motion::fate_in_words(readouts, &settings) {
            say(&text);
            let kind = match fate {
                Some(Fate::Converged) => "converged",
                Some(Fate::Diverged) => "diverged",
                _ => "undecided",
            };
            embed::post(&Said::Fate(kind, text).message("null"));
        }
    }

    /// Carries out the parent page's requests (an embedded page's message API) and
    /// answers each; tells the parent once that the page is ready.
    fn serve_parent(&mut self, ctx: &egui::Context) {
        for text in embed::take() {
            let (id, outcome) = match parent::ParentRequest::parse(&text) {
                Ok(None) => continue,
                Ok(Some(m)) => {
                    let outcome = self.session.handle(&m.request);
                    (m.id, outcome)
                }
                Err((id, why)) => (id, Err(why)),
            };
            let report = serde_json::to_string(&self.report(ctx)).unwrap_or_default();
            embed::post(&reply(&id, outcome, &report));
            ctx.request_repaint();
        }
        if !self.ready_said && ctx.cumulative_frame_nr() > 0 {
            self.ready_said = true;
            let report = serde_json::to_string(&self.report(ctx)).unwrap_or_default();
            embed::post(&Said::Ready.message(&report));
        }
    }
}

/// Says `text` in the page's live region (natively the system's screen reader follows
/// egui's tree itself).
fn say(text: &str) {
    #[cfg(target_arch = "wasm32")]
    super::a11y::dom::announce(text);
    #[cfg(not(target_arch = "wasm32"))]
    let _ = text;
}

impl eframe::App for App {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        crash::panic_if_requested();
        self.telemetry
            .pass_started(ctx.cumulative_frame_nr(), frame.info().cpu_usage);
        for action in keys::pressed(ctx) {
            self.shortcut(ctx, action);
        }
        if ctx.current_pass_index() == 0 {
            self.serve_parent(ctx);
        }
        // egui runs a frame twice when a widget asks for a second layout pass (the second
        // pass gets no input events); the run advances once a frame.
        if ctx.current_pass_index() == 0 {
            let dt = ctx.input(|i| f64::from(i.stable_dt));
            if self.session.frame(dt) {
                ctx.request_repaint();
            }
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let prefs = *self.session.view().prefs();
        let kind = theme::Kind::of(prefs.projector, prefs.high_contrast);
        theme::apply_look(ui.ctx(), &mut self.look, kind, prefs.scale);
        let embed = self.session.view().embed();
        let short = ui.available_height() < SHORT_SCREEN;
        if !short {
            egui::Panel::top("top_bar").show(ui, |ui| self.top_bar(ui));
            egui::Panel::bottom("status_bar").show(ui, |ui| {
                bars::status_bar(ui, &mut self.session, &self.export_note);
            });
        }
        // A drag of a slider makes a family of ghosts (any drag does, but only a setting
        // changed under it leaves one).
        self.session
            .bench_mut()
            .set_dragging(ui.ctx().dragged_id().is_some());
        let narrow = ui.available_width() < NARROW;
        if self.was_narrow.replace(narrow) != Some(narrow) && narrow {
            // A phone or a narrow window opens on the plots, and a window made narrow (a
            // larger scale, the page zoomed) goes back to them; the controls are one tap
            // away.
            self.toggles.controls = false;
        }
        if self.session.teaching().scene_generation() != self.scene_seen {
            // A lesson step shows the panels it needs (on a phone the controls stay folded).
            self.scene_seen = self.session.teaching().scene_generation();
            self.toggles.controls = self.session.view().panels().controls && !narrow;
        }
        if let Some(e) = embed {
            // An embedded page shows the control panel only if its link asks for it.
            self.toggles.controls = e.controls;
        }
        teach::lesson_panel(ui, &mut self.session);
        if self.toggles.controls {
            self.controls_panel(ui, narrow);
        }
        egui::CentralPanel::default().show(ui, |ui| self.central(ui, short));
        let ctx = ui.ctx().clone();
        self.take_files(&ctx);
        self.scenes.open |= std::mem::take(&mut self.toggles.scenes);
        scenes::window(&ctx, &mut self.session, &mut self.scenes, &self.export_note);
        keys::help_window(&ctx, &mut self.toggles.help);
        data_table::dialog(&ctx, &mut self.session);
        keys::focus_ring(&ctx);
        // A press in the page lets it make its audio context (the autoplay rule).
        let pressed = ctx.input(|i| {
            i.pointer.any_pressed()
                || i.pointer.any_released()
                || i.events.iter().any(|e| {
                    matches!(
                        e,
                        egui::Event::Key { pressed: true, .. }
                            | egui::Event::AccessKitActionRequest(_)
                    )
                })
        });
        let before = self.audio.state();
        self.audio.frame(&mut self.session, pressed);
        self.audio.play_requested_plot(ui.ctx(), &self.session);
        if self.audio.state() != before {
            // The bar says what the output became (started, or why not).
            ctx.request_repaint();
        }
        if self.audio.heard() || self.audio.plot_heard().is_some_and(|p| p.playing) {
            // A sound played once ends by itself: the control follows it.
            ctx.request_repaint_after(std::time::Duration::from_millis(250));
        }
        self.sync_link(ui.ctx());
        self.announce(ui.ctx());
        self.autosave(ui.ctx(), frame);
        self.telemetry.pass_laid_out(ui.ctx().cumulative_frame_nr());
        // From the second frame on: the first is painted sooner without it (the report's
        // code is compiled at its first call, ~28 ms in the page), and no test reads a
        // report before the first frame has been painted.
        if cfg!(target_arch = "wasm32") && self.telemetry.first_paint_ms.is_some() {
            let start = web::now_ms();
            let report = self.report(ui.ctx());
            hook::publish(report);
            self.telemetry.report_built(start, web::now_ms());
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.session.view().embed().is_some() {
            return;
        }
        match serde_json::to_string(&self.session.stored()) {
            Ok(text) => storage.set_string(STORAGE_KEY, text),
            Err(e) => log::warn!("could not save the settings: {e}"),
        }
    }
}
