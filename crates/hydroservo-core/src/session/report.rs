//! What the session shows, as plain serializable data: the part of the page's test hook
//! (`window.hydroservo.report()`) that the session alone knows. The UI's hook
//! (`ui::hook`) adds what only the UI knows (where widgets and plots are, frame times,
//! the wasm memory) and publishes both as one JSON object; the fields are documented in
//! `docs/test-hook.md`.
//!
//! Built from the session only, so it is tested without a window. Every value is in SI
//! units (m, s).

use std::collections::BTreeMap;

use serde::Serialize;

use super::choice::ViewMode;
use super::describe::Described;
use super::fit::FitView;
use super::listen::AudioReport;
use super::readouts::{NO_BACKLASH, Readouts};
use super::settings::Settings;
use super::state::Session;
use super::tracking::Tracked;
use super::view::Embed;
use hydroservo_sim::analysis::forced::SineSteady;
use hydroservo_sim::{Command, EventKind, SimError};

/// What the session shows, for the test hook.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The shareable link of the scenario and view (the page's URL fragment).
    pub link: String,
    /// The scenario.
    pub scenario: ScenarioReport,
    /// The readouts (`{"Ok": …}`), or why there are none (`{"Err": "…"}`, the core's
    /// words).
    #[serde(serialize_with = "ok_or_words")]
    pub readouts: Result<ReadoutValues, SimError>,
    /// The run shown.
    pub run: RunReport,
    /// The 3D view's camera: yaw and pitch (rad) and zoom.
    pub camera: [f64; 3],
    /// The tab shown (its link value).
    pub tab: String,
    /// The notice in the status bar, if any (a link that could not be read…).
    pub notice: Option<String>,
    /// The events of the run shown so far.
    pub events: Vec<EventReport>,
    /// The instant the views mark, if any.
    pub cursor: Option<CursorReport>,
    /// The app's lessons.
    pub lessons: Vec<LessonReport>,
    /// The sequence followed and its step, if any.
    pub lesson: Option<StepReport>,
    /// The projector look is on.
    pub projector: bool,
    /// The high-contrast look is on.
    pub high_contrast: bool,
    /// The scale of text and lines.
    pub scale: f32,
    /// The run is hidden until the step's question is answered.
    pub outcome_hidden: bool,
    /// `"live"` or `"instant"`.
    pub mode: &'static str,
    /// The Fit to data view: the record loaded, the fit's progress and result.
    pub fit: FitReport,
    /// The command the run follows, or `None` (a release from x0).
    pub command: Option<CommandReport>,
    /// A sine command's steady response so far, read off the run shown.
    pub response: Option<ResponseReport>,
    /// The lecturer's scenes: the lecture's title and each scene's.
    pub lecture: LectureReport,
    /// The run's plots in words, as a screen reader is told them; `None` while a
    /// question hides the outcome.
    pub described: Option<Described>,
    /// The compact layout of an embedded page (`embed=1`), if the link asked for it.
    pub embed: Option<Embed>,
    /// Listen: what is heard and the sound made (the UI adds whether its output started).
    pub audio: AudioReport,
}

/// The lecturer's scenes, by title.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LectureReport {
    /// The lecture's title.
    pub title: String,
    /// The scenes' titles, in order.
    pub scenes: Vec<String>,
}

/// The command, SI units; the values its kind has, the others `None`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CommandReport {
    /// "step", "ramp" or "sine".
    pub kind: &'static str,
    /// A (m), of a step or a sine.
    pub amplitude: Option<f64>,
    /// R (m/s), of a ramp.
    pub rate: Option<f64>,
    /// f (Hz), of a sine.
    pub frequency: Option<f64>,
}

impl CommandReport {
    /// The report of `command`; `None` for none.
    pub fn of(command: Command) -> Option<Self> {
        let (amplitude, rate, frequency) = match command {
            Command::None => return None,
            Command::Step { amplitude } => (Some(amplitude), None, None),
            Command::Ramp { rate } => (None, Some(rate), None),
            Command::Sine {
                amplitude,
                frequency,
            } => (Some(amplitude), None, Some(frequency)),
        };
        Some(Self {
            kind: command.kind(),
            amplitude,
            rate,
            frequency,
        })
    }
}

/// A sine's response: the fundamental of the periodic steady state, once there is one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseReport {
    /// x's fundamental over A (`None` until settled).
    pub gain: Option<f64>,
    /// Its phase against x_a (degrees, negative: x lags; `None` until settled).
    pub phase_deg: Option<f64>,
    /// Whether the run reached a periodic steady state (with the command's period or a
    /// multiple of it).
    pub settled: bool,
    /// "periodic", "subharmonic", "not settled" or "unstable".
    pub steady: &'static str,
}

impl ResponseReport {
    /// The report of a steady state.
    pub fn of(steady: &SineSteady) -> Self {
        let (fund, word) = match *steady {
            SineSteady::Periodic(f) => (Some(f), "periodic"),
            SineSteady::Subharmonic { fundamental, .. } => (Some(fundamental), "subharmonic"),
            SineSteady::NotSettled { .. } => (None, "not settled"),
            SineSteady::Unstable => (None, "unstable"),
        };
        Self {
            gain: fund.map(|f| f.gain),
            phase_deg: fund.map(|f| f.phase.to_degrees()),
            settled: fund.is_some(),
            steady: word,
        }
    }
}

/// The scenario of the settings, in SI units.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ScenarioReport {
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
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ReadoutValues {
    /// How the run from x0 ends: "converged", "diverged", "undecided", or the reason.
    pub fate: String,
    /// Second order: the limit cycle's amplitude (m) and period (s).
    pub cycle: Option<[f64; 2]>,
    /// Third order: the critical initial displacement (m).
    pub x0_critical: Option<f64>,
    /// Third order: the critical oscillation's amplitude (m) and period (s).
    pub critical_orbit: Option<[f64; 2]>,
}

/// The run's state.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunReport {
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

/// A result as serde writes one (`{"Ok": …}` or `{"Err": …}`), the error in its words.
fn ok_or_words<S: serde::Serializer>(
    r: &Result<ReadoutValues, SimError>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match r {
        Ok(v) => s.serialize_newtype_variant("Result", 0, "Ok", v),
        Err(e) => s.serialize_newtype_variant("Result", 1, "Err", &e.to_string()),
    }
}

impl Report {
    /// What `session` shows now (its readouts computed if they were not).
    pub fn of(session: &mut Session) -> Self {
        let readouts = session
            .bench_mut()
            .readouts()
            .as_ref()
            .map(ReadoutValues::of)
            .map_err(Clone::clone);
        let response = match session.bench_mut().tracking().map(|t| &t.measured) {
            Some(Tracked::Sine(steady)) => Some(ResponseReport::of(steady)),
            _ => None,
        };
        let described =
            (!session.teaching().outcome_hidden()).then(|| session.bench_mut().described().clone());
        let bench = session.bench();
        let view = session.view();
        let teaching = session.teaching();
        let run = bench.run();
        let prefs = view.prefs();
        let cam = prefs.phase.camera;
        Self {
            link: session.link(),
            scenario: ScenarioReport::of(bench.settings()),
            readouts,
            run: RunReport {
                status: run.status().describe(),
                time: run.time(),
                finished: run.finished(),
                samples: run.samples().len(),
                last: run.current().map(|s| [s.t, s.x, s.v, s.a]),
            },
            camera: [cam.yaw, cam.pitch, cam.zoom],
            tab: prefs.tab.key().to_owned(),
            notice: view.notice().map(str::to_owned),
            events: run
                .events()
                .iter()
                .map(|e| EventReport {
                    t: e.t,
                    kind: match e.kind {
                        EventKind::Reversal { .. } => "reversal",
                        EventKind::GapReversal => "gap_reversal",
                        EventKind::Closure { .. } => "closure",
                    },
                    x: e.x,
                    xk: e.xk,
                })
                .collect(),
            cursor: bench.cursor().map(|t| CursorReport { t }),
            lessons: teaching
                .lessons()
                .iter()
                .map(|l| LessonReport {
                    id: l.id.clone(),
                    title: l.title.clone(),
                    steps: l.scenes.len(),
                })
                .collect(),
            lesson: teaching.followed().map(|t| StepReport {
                id: t.sequence.id.clone(),
                title: t.sequence.title.clone(),
                step: t.step + 1,
                steps: t.steps(),
                step_title: t.scene().title.clone(),
                right: t.verdict.as_ref().map(|v| v.right),
            }),
            projector: prefs.projector,
            high_contrast: prefs.high_contrast,
            scale: prefs.scale,
            outcome_hidden: teaching.outcome_hidden(),
            mode: match prefs.mode {
                ViewMode::Live => "live",
                ViewMode::Instant => "instant",
            },
            fit: FitReport::of(&view.analysis().fit),
            command: CommandReport::of(bench.settings().command),
            response,
            lecture: LectureReport {
                title: teaching.lecture().title.clone(),
                scenes: teaching
                    .lecture()
                    .scenes
                    .iter()
                    .map(|sc| sc.title.clone())
                    .collect(),
            },
            described,
            embed: view.embed(),
            audio: view.audio_report(!bench.ghosts().dragging()),
        }
    }
}

impl ScenarioReport {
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

impl ReadoutValues {
    /// The numbers of the readouts.
    pub fn of(r: &Readouts) -> Self {
        Self {
            fate: match &r.fate {
                Some(Ok(f)) => format!("{f:?}").to_lowercase(),
                Some(Err(e)) => e.to_string(),
                None => NO_BACKLASH.to_owned(),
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

impl FitReport {
    /// The state of the Fit to data view `f`.
    pub fn of(f: &FitView) -> Self {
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
            refused: f.refused(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::Tab;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: the report says what the session holds: the link's scenario, the
    /// readouts the session computes, the run's state and events, the view.
    #[test]
    fn the_report_is_the_session() {
        let mut s = Session::new(Settings::default());
        s.open_link("order=3&h=2e-5&v=0.02&x0=1.4e-4&tab=motion&mode=instant");
        s.frame(0.016);
        let r = Report::of(&mut s);
        assert_eq!(
            (r.scenario.order, r.scenario.h, r.scenario.x0),
            (3, 2e-5, 1.4e-4)
        );
        assert_eq!(r.tab, "motion");
        assert_eq!(r.mode, "instant");
        assert_eq!(r.link, s.link());
        let readouts = s.bench_mut().readouts().clone().unwrap();
        assert_eq!(r.readouts, Ok(ReadoutValues::of(&readouts)));
        assert!(r.readouts.unwrap().x0_critical.is_some());
        let run = s.bench().run();
        assert_eq!(r.run.samples, run.samples().len());
        assert_eq!(r.run.last.map(|l| l[1]), run.current().map(|c| c.x));
        assert_eq!(r.events.len(), run.events().len());
        assert!(r.events.iter().any(|e| e.kind == "reversal"));
        assert_eq!(r.lessons.len(), s.teaching().lessons().len());
        assert!(r.lesson.is_none() && !r.outcome_hidden);
        assert_eq!(r.fit, FitReport::default());
    }

    /// Contract: the command is reported with its kind's values (none for a release), and
    /// a sine's response once the run settles: the simulated fundamental, the one the
    /// core's frequency response finds for the same run.
    #[test]
    fn the_command_and_the_response_are_reported() {
        let mut s = Session::new(Settings::default());
        s.frame(0.016);
        let r = Report::of(&mut s);
        assert!(r.command.is_none() && r.response.is_none());
        s.open_link("order=3&h=2e-5&v=0.01&x0=0&command=sine:4e-5:100&duration=0.2&mode=instant");
        for _ in 0..50 {
            s.frame(0.016);
        }
        let r = Report::of(&mut s);
        assert_eq!(
            r.command,
            Some(CommandReport {
                kind: "sine",
                amplitude: Some(4e-5),
                rate: None,
                frequency: Some(100.0)
            })
        );
        let response = r.response.expect("a sine's response");
        assert!(response.settled, "{response:?}");
        let scenario = s.bench().settings().scenario().unwrap();
        let point = hydroservo_sim::analysis::forced::frequency_response(
            &scenario,
            4e-5,
            100.0,
            hydroservo_sim::Method::Exact,
        )
        .unwrap();
        let SineSteady::Periodic(f) = point.steady else {
            panic!("{point:?}");
        };
        let gain = response.gain.unwrap();
        assert!(
            (gain - f.gain).abs() < 1e-5 * f.gain,
            "{gain} against {}",
            f.gain
        );
        s.open_link("order=2&h=2e-5&command=ramp:0.003");
        let r = Report::of(&mut s);
        assert_eq!(
            r.command.map(|c| (c.kind, c.rate)),
            Some(("ramp", Some(0.003)))
        );
        assert!(r.response.is_none());
    }

    /// Contract: a lesson's step, a question's hidden run and a refused record are
    /// reported; the JSON has the keys the browser tests read.
    #[test]
    fn steps_questions_and_refusals_are_reported() {
        let mut s = Session::new(Settings::default());
        let (id, step) = s
            .teaching()
            .lessons()
            .iter()
            .find_map(|l| {
                let i = l.scenes.iter().position(|sc| sc.question.is_some())?;
                Some((l.id.clone(), i))
            })
            .expect("a lesson asks a question");
        assert!(s.open_lesson(&id, step));
        let r = Report::of(&mut s);
        let lesson = r.lesson.as_ref().unwrap();
        assert_eq!((lesson.id.as_str(), lesson.step), (id.as_str(), step + 1));
        assert!(r.outcome_hidden && lesson.right.is_none());
        assert!(s.load_record("bad.csv", b"t,x\n0,a\n").is_err());
        let r = Report::of(&mut s);
        assert_eq!(r.tab, Tab::Analysis.key());
        assert!(
            r.fit
                .refused
                .as_deref()
                .is_some_and(|w| w.starts_with("bad.csv was not loaded")),
            "{:?}",
            r.fit.refused
        );
        let json = serde_json::to_value(&r).unwrap();
        for key in [
            "link",
            "scenario",
            "readouts",
            "run",
            "camera",
            "tab",
            "notice",
            "events",
            "cursor",
            "command",
            "response",
            "lessons",
            "lesson",
            "projector",
            "scale",
            "outcome_hidden",
            "mode",
            "fit",
        ] {
            assert!(json.get(key).is_some(), "no {key} in {json}");
        }
    }
}
