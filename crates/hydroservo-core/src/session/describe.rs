//! The run in words, for those who cannot see its plots: a description of each time plot
//! and of the phase-space view, computed from the run's samples and switchings (what PhET
//! calls interactive description). A screen reader reads them as the plots' descriptions;
//! the page's report gives them too.
//!
//! Units in the words are the plots' own (µm, ms, mm/s, m/s²); the amplitudes also in units
//! of h, the paper's scale.

use std::fmt::Write as _;

use super::motion::{Growth, Reversal, growth_per_cycle, reversals};
use super::run::Run;
use crate::sound::plot::{self, PlotSoundOptions, TimePlot};
use hydroservo_sim::{Command, Sample};

/// What a screen reader is told of the run's plots and views.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Described {
    /// The x(t) plot.
    pub x: String,
    /// The ẋ(t) plot.
    pub v: String,
    /// The ẍ(t) plot.
    pub a: String,
    /// The 3D phase-space view and its projections.
    pub phase: String,
}

/// Figures of the samples that the words are made of, in one pass.
#[derive(Debug, Clone, Copy)]
struct Extremes {
    x: (f64, f64),
    v: (f64, f64),
    a: (f64, f64),
    /// Sign changes of ẋ.
    v_zeros: usize,
    /// The time with ẍ < 0 (s).
    a_negative: f64,
}

fn extremes(samples: &[Sample]) -> Option<Extremes> {
    let first = samples.first()?;
    let mut e = Extremes {
        x: (first.x, first.x),
        v: (first.v, first.v),
        a: (first.a, first.a),
        v_zeros: 0,
        a_negative: 0.0,
    };
    for w in samples.windows(2) {
        let s = w[1];
        e.x = (e.x.0.min(s.x), e.x.1.max(s.x));
        e.v = (e.v.0.min(s.v), e.v.1.max(s.v));
        e.a = (e.a.0.min(s.a), e.a.1.max(s.a));
        if (w[0].v < 0.0 && s.v > 0.0) || (w[0].v > 0.0 && s.v < 0.0) {
            e.v_zeros += 1;
        }
        if w[0].a < 0.0 {
            e.a_negative += s.t - w[0].t;
        }
    }
    Some(e)
}

/// The run's engaged reversals and its growth over the last cycle (with its period, s),
/// found once for all the words.
struct Turns {
    reversals: Vec<Reversal>,
    growth: Option<(f64, f64)>,
}

/// A growth per cycle nearer 1 than this holds (the words give three decimals).
const HOLDS: f64 = 1e-4;

impl Turns {
    fn of(run: &Run) -> Self {
        let reversals = reversals(run.events());
        let growth = growth_per_cycle(&reversals);
        Self { reversals, growth }
    }

    /// How the oscillation changes from cycle to cycle, if it has made one.
    fn change(&self) -> Option<(Growth, f64, f64)> {
        self.growth
            .map(|(g, period)| (Growth::of(g, HOLDS), g, period))
    }
}

/// A length in µm, with 3 significant figures at most.
fn um(x: f64) -> String {
    number(x * 1e6, "µm")
}

/// A velocity in mm/s, as the plot of y = ẋ shows it.
fn mm_s(v: f64) -> String {
    number(v * 1e3, "mm/s")
}

/// `value` with 3 significant figures (no exponent between 1e-3 and 1e5) and its unit.
fn number(value: f64, unit: &str) -> String {
    let a = value.abs();
    let text = if a == 0.0 {
        "0".to_owned()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{value:.2e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{value:.decimals$}")
    };
    // A minus sign, not a hyphen, as the readouts write it.
    format!("{} {unit}", text.replace('-', "−"))
}

/// How the oscillation changes from cycle to cycle, in words ("decays ×0.873 a cycle,
/// period 3.57 ms"), or None before a full cycle.
fn trend(turns: &Turns) -> Option<String> {
    let (change, g, period) = turns.change()?;
    let change = match change {
        Growth::Grows => format!("the oscillation grows ×{g:.3} a cycle"),
        Growth::Decays => format!("the oscillation decays ×{g:.3} a cycle"),
        Growth::Holds => "the oscillation holds its amplitude from cycle to cycle".to_owned(),
    };
    Some(format!("{change}, period {}", number(period * 1e3, "ms")))
}

/// Where x ended, in words: settling inside the play (within ±h of the origin or at its
/// edge), still oscillating, or following the command.
fn ending(run: &Run, settled: bool) -> String {
    let s = run.settings();
    let Some(last) = run.current() else {
        return String::new();
    };
    if s.command != Command::None {
        return format!(
            "at the end x = {}, the command x_a = {}, error {}",
            um(last.x),
            um(last.xa),
            um(last.xa - last.x)
        );
    }
    if settled {
        let edge = if last.x.abs() < 0.99 * s.h {
            "within ±h"
        } else {
            "at the edge of the play"
        };
        format!(
            "x settles inside the play, final offset {}, {edge} (h = {})",
            um(last.x),
            um(s.h)
        )
    } else {
        format!("at the end x = {}, still oscillating", um(last.x))
    }
}

/// The motion is dying out inside the play: its oscillation decays, its last engaged
/// reversal was within 5 % of h beyond the play's edge and x is inside the play now (the
/// third-order loop's x_k tends to 0 as x crawls from edge to edge ever more slowly).
fn settles(run: &Run, turns: &Turns) -> bool {
    let h = run.settings().h;
    let (Some(last), Some(now)) = (turns.reversals.last(), run.current()) else {
        return false;
    };
    let decays = turns.change().is_some_and(|(c, _, _)| c == Growth::Decays);
    h > 0.0 && decays && last.amplitude <= 1.05 * h && now.x.abs() <= 1.01 * h
}

/// The words of the run's plots and views (empty words for a run with no samples yet).
pub fn describe(run: &Run) -> Described {
    let samples = run.samples();
    let Some(e) = extremes(samples) else {
        return Described::default();
    };
    let s = run.settings();
    let t_end = number(run.time() * 1e3, "ms");
    let turns = Turns::of(run);
    let settled = s.command == Command::None && settles(run, &turns);
    let rev = &turns.reversals;
    let in_h = |x: f64| {
        if s.h > 0.0 {
            format!(" ({:.3}·h)", x / s.h)
        } else {
            String::new()
        }
    };
    let mut x = format!(
        "Position x over 0 to {t_end}: starts at {}, ranges from {} to {}",
        um(samples[0].x),
        um(e.x.0),
        um(e.x.1)
    );
    if s.command == Command::None {
        write!(x, "; {} engaged reversals", rev.len()).ok();
        if let Some(last) = rev.last() {
            write!(
                x,
                ", the last at amplitude {}{}",
                um(last.amplitude),
                in_h(last.amplitude)
            )
            .ok();
        }
        if let Some(t) = trend(&turns) {
            write!(x, "; {t}").ok();
        }
    } else {
        write!(x, "; it follows a {} command", s.command.kind()).ok();
    }
    write!(x, "; {}.", ending(run, settled)).ok();
    let v = format!(
        "Velocity y = dx/dt over 0 to {t_end}: from {} to {}, changing sign {} times; now {}.",
        mm_s(e.v.0),
        mm_s(e.v.1),
        e.v_zeros,
        mm_s(run.current().map_or(0.0, |c| c.v))
    );
    let share = if run.time() > 0.0 {
        100.0 * e.a_negative / run.time()
    } else {
        0.0
    };
    let a = format!(
        "Acceleration z = d²x/dt² over 0 to {t_end}: from {} to {}; negative {share:.0} % of the time (dashed in the phase views).",
        number(e.a.0, "m/s²"),
        number(e.a.1, "m/s²"),
    );
    let phase = phase_words(run, &e, (&turns, settled), share);
    // What listening to each plot lets one hear (its Listen button says it too).
    let heard =
        |words: String, curve| match plot::plot_words(samples, curve, &PlotSoundOptions::default())
        {
            Some(listen) => format!("{words} {listen}"),
            None => words,
        };
    Described {
        x: heard(x, TimePlot::X),
        v: heard(v, TimePlot::V),
        a: heard(a, TimePlot::A),
        phase,
    }
}

/// The phase-space view's words: the shape the trajectory draws.
fn phase_words(
    run: &Run,
    e: &Extremes,
    (turns, settled): (&Turns, bool),
    negative_share: f64,
) -> String {
    let s = run.settings();
    let start = &run.samples()[0];
    let shape = match turns.change() {
        _ if s.command != Command::None => "follows the command".to_owned(),
        Some((Growth::Grows, g, _)) => format!("spirals outward, ×{g:.3} a cycle"),
        Some((Growth::Decays, g, _)) => format!("spirals inward, ×{g:.3} a cycle"),
        Some((Growth::Holds, _, _)) => "closes on itself: a limit cycle".to_owned(),
        None => "has not yet made a full turn".to_owned(),
    };
    let rest = match run.current() {
        Some(c) if settled => format!(", and settles inside the play at x = {}", um(c.x)),
        _ => String::new(),
    };
    format!(
        "Phase space (x, y = dx/dt, z = d²x/dt²): the trajectory starts at x = {} and {shape}{rest}; x spans {} to {}, y {} to {}; dashed where z < 0, {negative_share:.0} % of the run.",
        um(start.x),
        um(e.x.0),
        um(e.x.1),
        mm_s(e.v.0),
        mm_s(e.v.1),
    )
}

/// A plotted series in words, for a plot that shows data rather than the run (the
/// analysis figures, the return map): its name, its points, the range of x and where y
/// is least and greatest ("Table 5: 8 points, x from 1.60 to 5.00; y least 3.01 at x =
/// 5.00, greatest 11.9 at x = 1.60."). Non-finite points are left out; `unit_x` and
/// `unit_y` follow the numbers (empty for none).
pub fn series(name: &str, points: &[[f64; 2]], (unit_x, unit_y): (&str, &str)) -> String {
    let finite: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let (Some(first), Some(last)) = (finite.first(), finite.last()) else {
        return format!("{name}: no points.");
    };
    if finite.len() == 1 {
        return format!(
            "{name}: one point, x = {}, y = {}.",
            number(first[0], unit_x).trim_end(),
            number(first[1], unit_y).trim_end()
        );
    }
    let by_y = |a: &&[f64; 2], b: &&[f64; 2]| a[1].total_cmp(&b[1]);
    let low = finite.iter().min_by(by_y).unwrap_or(first);
    let high = finite.iter().max_by(by_y).unwrap_or(first);
    let n = |v: f64, unit: &str| number(v, unit).trim_end().to_owned();
    format!(
        "{name}: {} points, x from {} to {}; y least {} at x = {}, greatest {} at x = {}.",
        finite.len(),
        n(first[0], unit_x),
        n(last[0], unit_x),
        n(low[1], unit_y),
        n(low[0], unit_x),
        n(high[1], unit_y),
        n(high[0], unit_x),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::Settings;

    fn finished(settings: Settings) -> Run {
        let mut run = Run::new(settings);
        run.run_to_end();
        run
    }

    #[test]
    fn numbers_keep_three_figures_and_a_minus_sign() {
        assert_eq!(number(12.345, "µm"), "12.3 µm");
        assert_eq!(number(-0.0123, "m/s"), "−0.0123 m/s");
        assert_eq!(number(3571.0, "ms"), "3571 ms");
        assert_eq!(number(0.0, "m/s"), "0 m/s");
        assert_eq!(number(2.5e-5, "m"), "2.50e−5 m");
    }

    /// A third-order release below the critical x0 dies out in the play: the words say
    /// so, with the final offset within ±h; one above it grows.
    #[test]
    fn a_decaying_release_rests_in_the_play_and_a_growing_one_spirals_out() {
        let base = Settings::default();
        assert_eq!(base.order, hydroservo_sim::Order::Third);
        let x0c = crate::session::Readouts::compute(&base)
            .unwrap()
            .critical
            .and_then(|c| c.x0_critical)
            .expect("the default case has a critical x0");
        let below = finished(Settings {
            x0: 0.7 * x0c,
            ..base
        });
        let d = describe(&below);
        assert!(d.x.contains("decays ×0."), "{}", d.x);
        assert!(d.x.contains("settles inside the play"), "{}", d.x);
        assert!(d.phase.contains("spirals inward"), "{}", d.phase);
        assert!(d.phase.contains("settles inside the play"), "{}", d.phase);
        let above = finished(Settings {
            x0: 1.3 * x0c,
            ..base
        });
        let d = describe(&above);
        assert!(d.x.contains("grows ×1."), "{}", d.x);
        assert!(d.phase.contains("spirals outward"), "{}", d.phase);
        assert!(!d.x.contains("settles"), "{}", d.x);
    }

    /// The figures in the words are the run's: the range of x is its samples' extremes,
    /// the reversal count its engaged reversals, the negative share its time with ẍ < 0.
    #[test]
    fn the_figures_are_the_runs() {
        let run = finished(Settings::default());
        let d = describe(&run);
        let xs: Vec<f64> = run.samples().iter().map(|s| s.x).collect();
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            d.x.contains(&format!("from {} to {}", um(lo), um(hi))),
            "{}",
            d.x
        );
        let n = reversals(run.events()).len();
        assert!(n > 2);
        assert!(d.x.contains(&format!("; {n} engaged reversals")), "{}", d.x);
        let negative: f64 = run
            .samples()
            .windows(2)
            .filter(|w| w[0].a < 0.0)
            .map(|w| w[1].t - w[0].t)
            .sum();
        let share = format!("negative {:.0} %", 100.0 * negative / run.time());
        assert!(d.a.contains(&share), "{} / {share}", d.a);
    }

    /// The paper's Fig. 7b, a second-order release on the limit cycle: the words say it
    /// closes on itself and holds its amplitude.
    #[test]
    fn a_second_order_limit_cycle_closes_on_itself() {
        let preset = crate::session::presets::all()
            .into_iter()
            .find(|p| p.name.starts_with("Fig. 7b"))
            .expect("the preset of Fig. 7b");
        let d = describe(&finished(preset.settings));
        assert!(d.phase.contains("a limit cycle"), "{}", d.phase);
        assert!(d.x.contains("holds its amplitude"), "{}", d.x);
    }

    /// Contract: a series is told by its extremes, with the x where they are.
    #[test]
    fn a_series_in_words() {
        let pts = [[1.6, 11.9], [2.0, 8.0], [f64::NAN, 1.0], [5.0, 3.01]];
        assert_eq!(
            series("Table 5", &pts, ("%", "")),
            "Table 5: 3 points, x from 1.60 % to 5.00 %; y least 3.01 at x = 5.00 %, \
             greatest 11.9 at x = 1.60 %."
        );
        assert_eq!(series("none", &[], ("", "")), "none: no points.");
        assert_eq!(
            series("one", &[[2.0, 3.0]], ("µm", "")),
            "one: one point, x = 2.00 µm, y = 3.00."
        );
    }

    /// A run that has not started has only its first sample: the words say where it
    /// starts and that it has not turned yet.
    #[test]
    fn a_run_just_started_says_where_it_starts() {
        let run = Run::new(Settings::default());
        let d = describe(&run);
        assert!(d.x.contains("starts at 50.0 µm"), "{}", d.x);
        assert!(
            d.phase.contains("has not yet made a full turn"),
            "{}",
            d.phase
        );
        assert!(extremes(&[]).is_none());
    }
}
