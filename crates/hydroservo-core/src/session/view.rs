//! The view: how the user looks at the bench: the preferences (tab, mode, speed, plot and
//! 3D options, look), the side panels shown, the analysis views with their computations,
//! the sound Listen plays, and the notice about the last link. It is the session's part that owns them; the
//! changes that also move the run (a change of mode) are the session front's.

use super::analysis::Analysis;
use super::choice::{AnalysisView, Tab};
use super::listen::{AudioReport, Listening};
use super::prefs::Prefs;
use super::scene::Panels;
use super::settings::Settings;
use crate::sound::{Sound, SoundError};

/// How the bench is looked at.
#[derive(Default)]
pub struct View {
    prefs: Prefs,
    panels: Panels,
    analysis: Analysis,
    /// A link that could not be used in full, said in words.
    notice: Option<String>,
    /// The page is embedded in another, compact (`embed=1` in its link).
    embed: Option<Embed>,
    /// The sound Listen plays.
    listening: Listening,
}

impl View {
    /// A view with these preferences (put right if damaged), every panel shown.
    pub fn with_prefs(prefs: Prefs) -> Self {
        Self {
            prefs: prefs.sanitized(),
            ..Self::default()
        }
    }

    /// The view preferences.
    pub fn prefs(&self) -> &Prefs {
        &self.prefs
    }

    /// The preferences, to change those that do not move the run (the caller restarts it
    /// on a change of mode: [`super::Session::set_prefs`]).
    pub(super) fn prefs_mut(&mut self) -> &mut Prefs {
        &mut self.prefs
    }

    /// The sound Listen plays for `settings` at an output of `sample_rate` Hz, and its
    /// serial number (new for each new sound); `None` while Listen is off.
    pub fn sound(
        &mut self,
        settings: &Settings,
        sample_rate: u32,
    ) -> Option<(u64, &Result<Sound, SoundError>)> {
        let prefs = self.prefs;
        prefs.listen.on.then(|| {
            self.listening
                .sound(settings, &prefs.listen, prefs.mode, sample_rate)
        })
    }

    /// The sound Listen made last, if any (whatever it was made for).
    pub fn sound_kept(&self) -> Option<&Result<Sound, SoundError>> {
        self.listening.kept()
    }

    /// What the test hook reports of Listen; the frequency heard only once no slider is
    /// `settled` (not while a drag makes a sound per frame).
    pub fn audio_report(&self, settled: bool) -> AudioReport {
        self.listening.report(&self.prefs.listen, settled)
    }

    /// Shows a tab.
    pub fn set_tab(&mut self, tab: Tab) {
        self.prefs.tab = tab;
    }

    /// The side panels shown.
    pub fn panels(&self) -> Panels {
        self.panels
    }

    /// Shows these side panels (a scene's).
    pub(super) fn set_panels(&mut self, panels: Panels) {
        self.panels = panels;
    }

    /// The analysis views' state.
    pub fn analysis(&self) -> &Analysis {
        &self.analysis
    }

    /// The analysis views' state, to drive their jobs and choices.
    pub fn analysis_mut(&mut self) -> &mut Analysis {
        &mut self.analysis
    }

    /// The analysis view shown (when the tab is [`Tab::Analysis`]).
    pub fn analysis_view(&self) -> AnalysisView {
        self.analysis.view
    }

    /// Shows an analysis view (in the Analysis tab).
    pub fn show_analysis(&mut self, view: AnalysisView) {
        self.prefs.tab = Tab::Analysis;
        self.analysis.view = view;
    }

    /// The notice about the last link opened, if part of it could not be used.
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// Dismisses the notice.
    pub fn dismiss_notice(&mut self) {
        self.notice = None;
    }

    /// The compact layout of a page embedded in another, if its link asked for it.
    pub fn embed(&self) -> Option<Embed> {
        self.embed
    }

    /// Says (or, with `None`, forgets) the notice.
    pub(super) fn set_notice(&mut self, notice: Option<String>) {
        self.notice = notice;
    }

    /// Embeds the page (or, with `None`, shows the whole page).
    pub(super) fn set_embed(&mut self, embed: Option<Embed>) {
        self.embed = embed;
    }
}

/// What the link of an embedded page asks for: `embed=1`, and `controls=1` for the
/// control panel beside the plots ([`super::embed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Embed {
    /// Show the control panel (off by default: an embedded page shows the views).
    pub controls: bool,
}
