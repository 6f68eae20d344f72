//! What explains a run, without UI: its engaged reversals (the section of the return map),
//! the backlash's hysteresis path (x_k against x, by mode), a caption in words computed
//! from the run, and the ghosts of the runs a slider drag has just replaced.

use std::collections::VecDeque;
use std::fmt::Write as _;

use super::readouts::Readouts;
use super::run::Run;
use super::settings::Settings;
use hydroservo_sim::analysis::Fate;
use hydroservo_sim::{Command, Event, EventKind, Mode, Order, Sample};

/// An engaged reversal of a run: where |x| peaked with the feedback engaged, the points
/// of the return map's section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reversal {
    /// When (s).
    pub t: f64,
    /// |x| there (m).
    pub amplitude: f64,
    /// A maximum (engaged from below, the play opening downwards), not a minimum.
    pub at_maximum: bool,
}

/// The engaged reversals among `events`, in time order (a reversal inside the play, where
/// x turns without touching an edge, is not one).
pub fn reversals(events: &[Event]) -> Vec<Reversal> {
    events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Reversal { from } => Some(Reversal {
                t: e.t,
                amplitude: e.x.abs(),
                at_maximum: from == Mode::Up,
            }),
            _ => None,
        })
        .collect()
}

/// A point of the run's return map: a half cycle, from one engaged reversal to the next,
/// on the other side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPoint {
    /// When the half cycle ended (s).
    pub t: f64,
    /// (A_n/h, A_n+1/h).
    pub p: [f64; 2],
    /// It starts where the previous point ended (the cobweb goes on unbroken).
    pub follows: bool,
}

/// The run's points of the return map: (A_n/h, A_n+1/h) for successive engaged reversals
/// on opposite sides, the map's half cycle. Two reversals on the same side (x turned
/// inside the play and came back to the edge it had left) are no half cycle and give no
/// point, as they give none of the map's curve; the point after them does not follow on.
pub fn map_points(reversals: &[Reversal], h: f64) -> Vec<MapPoint> {
    if h <= 0.0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut follows = false;
    for w in reversals.windows(2) {
        if w[0].at_maximum == w[1].at_maximum {
            follows = false;
            continue;
        }
        out.push(MapPoint {
            t: w[1].t,
            p: [w[0].amplitude / h, w[1].amplitude / h],
            follows,
        });
        follows = true;
    }
    out
}

/// The growth of the oscillation over its last full cycle: the ratio of the amplitudes of
/// the last engaged reversal and of the latest one before it on the same side with a
/// reversal on the other side between them (a cycle: two reversals when they alternate),
/// with that cycle's period (s). None before a full cycle.
pub fn growth_per_cycle(reversals: &[Reversal]) -> Option<(f64, f64)> {
    let (b, earlier) = reversals.split_last()?;
    let opposite = earlier.iter().rposition(|r| r.at_maximum != b.at_maximum)?;
    let a = earlier[..opposite]
        .iter()
        .rfind(|r| r.at_maximum == b.at_maximum)?;
    (a.amplitude > 0.0).then(|| (b.amplitude / a.amplitude, b.t - a.t))
}

/// Whether an oscillation grows, decays or holds from cycle to cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Growth {
    /// It grows.
    Grows,
    /// It decays.
    Decays,
    /// It holds its amplitude.
    Holds,
}

impl Growth {
    /// What a growth per cycle `g` ([`growth_per_cycle`]) says: growing or decaying
    /// when `g` is more than `tolerance` from 1.
    pub fn of(g: f64, tolerance: f64) -> Self {
        if g > 1.0 + tolerance {
            Self::Grows
        } else if g < 1.0 - tolerance {
            Self::Decays
        } else {
            Self::Holds
        }
    }
}

/// A path drawn in pieces of one mode each: (the mode, its points).
pub type ModePath = Vec<(Mode, Vec<[f64; 2]>)>;

/// The backlash's path: (x, x_k) of each sample (m), split where the mode changes, each
/// piece with its mode. A piece shares its first point with the previous one, so that the
/// path is unbroken.
pub fn hysteresis_path(samples: &[Sample]) -> ModePath {
    let mut out: ModePath = Vec::new();
    for s in samples {
        let p = [s.x, s.xk];
        match out.last_mut() {
            Some((mode, pts)) if *mode == s.mode => pts.push(p),
            Some((_, pts)) => {
                let joint = *pts.last().unwrap_or(&p);
                out.push((s.mode, vec![joint, p]));
            }
            None => out.push((s.mode, vec![p])),
        }
    }
    out
}

/// The hysteresis path thinned for drawing, on a grid of `cell` (m per axis): a point in
/// the cell of the last one kept is dropped, and so is a step between neighbouring cells
/// that were both covered before (the path retraces the play's edges every cycle), which
/// breaks the polyline there. Every input point lies in a cell the output covers.
pub fn thin_path(path: &[(Mode, Vec<[f64; 2]>)], cell: [f64; 2]) -> ModePath {
    let mut covered: rustc_hash::FxHashSet<(i64, i64)> = rustc_hash::FxHashSet::default();
    let cell_of = |p: [f64; 2]| {
        (
            (p[0] / cell[0]).floor() as i64,
            (p[1] / cell[1]).floor() as i64,
        )
    };
    let mut out: ModePath = Vec::new();
    for (mode, pts) in path {
        let mut run: Vec<[f64; 2]> = Vec::new();
        let mut last: Option<((i64, i64), bool)> = None;
        for &p in pts {
            let c = cell_of(p);
            let fresh = covered.insert(c);
            match last {
                Some((lc, _)) if lc == c => continue,
                Some((lc, last_fresh)) => {
                    let near = (lc.0 - c.0).abs() <= 1 && (lc.1 - c.1).abs() <= 1;
                    if near && !fresh && !last_fresh {
                        if run.len() >= 2 {
                            out.push((*mode, std::mem::take(&mut run)));
                        }
                        run.clear();
                        run.push(p);
                    } else {
                        run.push(p);
                    }
                }
                None => run.push(p),
            }
            last = Some((c, fresh));
        }
        if run.len() >= 2 {
            out.push((*mode, run));
        }
    }
    out
}

/// What the backlash is doing in `mode`, moving with velocity `v`, in words.
pub fn mode_in_words(mode: Mode, v: f64) -> &'static str {
    match (mode, v >= 0.0) {
        (Mode::Up, true) => "engaged from below: x pushes the feedback up (x_k = x − h)",
        (Mode::Up, false) => "engaged from below, turning: the play is about to open",
        (Mode::Down, false) => "engaged from above: x pushes the feedback down (x_k = x + h)",
        (Mode::Down, true) => "engaged from above, turning: the play is about to open",
        (Mode::Gap, _) => "in the play: the feedback holds still while x crosses the gap 2h",
    }
}

/// A caption of the run in words, computed from it: the mode now, the amplitude in units
/// of h and its growth or decay per cycle, the period, and the fate; for a run that
/// follows a command, the mode and how far x is behind x_a now.
pub fn caption(run: &Run, readouts: Option<&Readouts>) -> Vec<String> {
    let s = run.settings();
    let mut lines = Vec::new();
    if let Some(now) = run.current() {
        lines.push(format!("Now: {}.", mode_in_words(now.mode, now.v)));
    }
    if s.command != Command::None {
        // A run that follows a command: how far behind it x is now.
        if let Some(now) = run.current() {
            lines.push(format!(
                "Following the {} command: x_a = {:.3} µm, x = {:.3} µm, error x_a − x = {:+.3} µm.",
                s.command.kind(),
                now.xa * 1e6,
                now.x * 1e6,
                (now.xa - now.x) * 1e6
            ));
        }
        return lines;
    }
    let rev = reversals(run.events());
    if s.h > 0.0
        && let Some(last) = rev.last()
    {
        let mut line = format!(
            "Amplitude at the last reversal: {:.3}·h",
            last.amplitude / s.h
        );
        if let Some((g, period)) = growth_per_cycle(&rev) {
            let change = match Growth::of(g, 1e-6) {
                Growth::Grows => format!("grows ×{g:.4} a cycle"),
                Growth::Decays => format!("decays ×{g:.4} a cycle"),
                Growth::Holds => "holds from cycle to cycle".to_owned(),
            };
            write!(line, "; it {change}; period {:.4} ms", period * 1e3).ok();
        }
        line.push('.');
        lines.push(line);
    }
    if let Some(fate) = readouts.and_then(|r| fate_in_words(r, s)) {
        lines.push(fate);
    }
    lines
}

/// The fate of the run from x0, with the threshold it is measured against ("Fate: dies
/// out inside the play: x0 is 0.448 × the critical x0.").
pub fn fate_in_words(r: &Readouts, s: &Settings) -> Option<String> {
    let fate = r.fate.as_ref()?.as_ref().ok()?;
    let verb = match fate {
        Fate::Converged => "dies out inside the play",
        Fate::Diverged => "grows without bound",
        Fate::Undecided => "keeps oscillating",
    };
    Some(match s.order {
        Order::Third => match r.critical.as_ref().and_then(|c| c.x0_critical) {
            Some(x0c) if x0c > 0.0 => {
                format!("Fate: {verb}: x0 is {:.3} × the critical x0.", s.x0 / x0c)
            }
            _ => format!("Fate: {verb}."),
        },
        Order::Second => match r.cycle {
            Some(c) if s.h > 0.0 => format!(
                "Fate: {verb}; every motion tends to the limit cycle of amplitude {:.3}·h.",
                c.amplitude / s.h
            ),
            _ => format!("Fate: {verb}."),
        },
    })
}

/// Most ghosts kept.
pub const MAX_GHOSTS: usize = 8;

/// Most samples a ghost keeps (every n-th of its run's).
pub const GHOST_SAMPLES: usize = 4000;

/// A run replaced while a slider was dragged, kept to be drawn faintly beside the new one.
#[derive(Debug, Clone)]
pub struct Ghost {
    /// Which ghost it is (unique in the process): a drawing made of a ghost stays right
    /// while the ghost is kept.
    pub id: u64,
    /// Its settings.
    pub settings: Settings,
    /// Its samples, thinned to at most [`GHOST_SAMPLES`].
    pub samples: Vec<Sample>,
}

/// The ghosts of the current drag, newest last, at most [`MAX_GHOSTS`].
#[derive(Debug, Clone, Default)]
pub struct Ghosts {
    runs: VecDeque<Ghost>,
    dragging: bool,
    /// Changes whenever the ghosts do (for the caches of their drawings).
    generation: u64,
}

/// The id of the next ghost, counted over the process (every session's ghosts): a cache
/// that outlives a session never takes a new ghost for an old one.
static NEXT_GHOST: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl Ghosts {
    /// The ghosts, oldest first.
    pub fn runs(&self) -> impl DoubleEndedIterator<Item = &Ghost> + ExactSizeIterator {
        self.runs.iter()
    }

    /// Changes whenever the ghosts do.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// None is kept.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Whether a slider drag is in progress (as last set).
    pub fn dragging(&self) -> bool {
        self.dragging
    }

    /// Whether a slider is being dragged now; a new drag forgets the last one's ghosts.
    pub fn set_dragging(&mut self, dragging: bool) {
        if dragging && !self.dragging && !self.runs.is_empty() {
            self.runs.clear();
            self.generation += 1;
        }
        self.dragging = dragging;
    }

    /// Keeps `run` as a ghost, if a slider is being dragged.
    pub fn replaced(&mut self, run: &Run) {
        if !self.dragging || run.samples().is_empty() {
            return;
        }
        let stride = run.samples().len().div_ceil(GHOST_SAMPLES).max(1);
        self.runs.push_back(Ghost {
            id: NEXT_GHOST.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            settings: *run.settings(),
            samples: run.samples().iter().step_by(stride).copied().collect(),
        });
        while self.runs.len() > MAX_GHOSTS {
            self.runs.pop_front();
        }
        self.generation += 1;
    }

    /// Forgets every ghost.
    pub fn clear(&mut self) {
        self.runs.clear();
        self.generation += 1;
    }
}
