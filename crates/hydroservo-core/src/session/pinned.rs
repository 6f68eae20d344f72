//! Runs kept for comparison in the phase views: any run the user pins, and the paper's
//! figure sets (Fig. 9: inside, on and outside the second-order limit cycle; Fig. 15:
//! stable, limit and unstable third-order runs).

use std::fmt::Write as _;

use super::presets;
use super::run::{Run, Status};
use super::settings::Settings;
use hydroservo_sim::Sample;

/// Most runs kept; pinning one more drops the oldest.
pub const MAX_PINNED: usize = 5;

/// Calls of the run's bounded step ([`Run::advance_calls`]) that pinning a run may make
/// (about 100 ms of work): 10 s at a 10 ns RK4 step would take seconds.
pub const PIN_CALLS: usize = 50;

/// How long the Fig. 15 set runs (s): about seven periods, over which the unstable run
/// grows to a few times the others, as in the paper's figure (run on, it would reach
/// 1000·x0 at 0.17 s and dwarf them).
pub const FIG15_DURATION: f64 = 0.025;

/// A finished run kept for comparison in the phase views.
#[derive(Debug, Clone)]
pub struct Pinned {
    /// Legend name.
    pub name: String,
    /// The settings it was run with.
    pub settings: Settings,
    /// Its samples.
    pub samples: Vec<Sample>,
}

/// A figure of the paper drawn as three pinned runs (`"fig9"`, `"fig15"` in a scene file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FigureSet {
    /// Second order: from inside, on and outside the limit cycle (Figs. 7a–c, 9).
    Fig9,
    /// Third order at v = 2 %: stable, stability limit, unstable (Figs. 13a–c, 15).
    Fig15,
}

impl FigureSet {
    /// The presets of the three runs (name prefixes) and their legend names.
    fn cases(self) -> [(&'static str, &'static str); 3] {
        match self {
            Self::Fig9 => [
                ("Fig. 7a", "a: inside"),
                ("Fig. 7b", "b: on the cycle"),
                ("Fig. 7c", "c: outside"),
            ],
            Self::Fig15 => [
                ("Fig. 13a", "a: stable"),
                ("Fig. 13b", "b: limit"),
                ("Fig. 13c", "c: unstable"),
            ],
        }
    }

    /// How long each run lasts (s), if not its preset's duration.
    fn duration(self) -> Option<f64> {
        match self {
            Self::Fig9 => None,
            Self::Fig15 => Some(FIG15_DURATION),
        }
    }
}

/// The pinned runs, oldest first.
#[derive(Debug, Clone, Default)]
pub struct PinnedRuns {
    runs: Vec<Pinned>,
}

impl PinnedRuns {
    /// The runs, oldest first.
    pub fn runs(&self) -> &[Pinned] {
        &self.runs
    }

    /// Removes every run.
    pub fn clear(&mut self) {
        self.runs.clear();
    }

    /// Pins the run of `settings` (computed at once) under `name`. Invalid settings pin
    /// nothing. A run longer than [`PIN_CALLS`] calls of the run's bounded step is pinned
    /// as far as it got, and its name says so.
    pub fn pin(&mut self, name: impl Into<String>, settings: Settings) {
        let mut run = Run::new(settings);
        run.advance_calls(PIN_CALLS);
        let mut name = name.into();
        if !run.finished() {
            write!(name, " (first {:.4} s)", run.time()).ok();
        }
        if !run.samples().is_empty() && !matches!(run.status(), Status::Invalid(_)) {
            self.runs.push(Pinned {
                name,
                settings,
                samples: run.samples().to_vec(),
            });
            let excess = self.runs.len().saturating_sub(MAX_PINNED);
            self.runs.drain(..excess);
        }
    }

    /// Replaces the runs by the three of a figure; returns the settings of the middle one
    /// (on the cycle, at the limit), which the caller shows as the live run.
    pub fn pin_figure(&mut self, set: FigureSet) -> Option<Settings> {
        let all = presets::all();
        self.runs.clear();
        let mut middle = None;
        for (i, (prefix, label)) in set.cases().into_iter().enumerate() {
            if let Some(p) = all.iter().find(|p| p.name.starts_with(prefix)) {
                let settings = Settings {
                    duration: set.duration().unwrap_or(p.settings.duration),
                    ..p.settings
                };
                self.pin(label, settings);
                if i == 1 {
                    middle = Some(p.settings);
                }
            }
        }
        middle
    }
}
