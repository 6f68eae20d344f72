//! The ticks of an axis, chosen without egui: where they are, which are labelled and with
//! what text, on a linear axis ([`linear_ticks`]: 1-2-5 steps, 2.5 when a short axis needs
//! it) or a log one ([`log_ticks`]: decades, with minor ticks at 2…9), so that every label
//! stands clear of its neighbours and at least three are shown.

use std::cell::RefCell;
use std::ops::RangeInclusive;

use egui::Ui;

/// Minor ticks closer than this (points) are not drawn.
const MINOR_MIN: f32 = 6.0;

/// How an axis maps its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// The plotted value is the value.
    Linear,
    /// The plotted value is log₁₀ of the value (which is > 0); ticks and hover show the
    /// value itself.
    Log10,
}

/// Which way an axis runs on screen (labels need their width along a horizontal axis,
/// their height along a vertical one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// An x axis.
    Horizontal,
    /// A y axis.
    Vertical,
}

/// The size of tick label text (points): the widest character a label may hold, and a
/// line's height. Labels are measured as characters × that width, which is never less
/// than the real width (a test checks it against the app's font).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextMetrics {
    /// Width of the widest character of a tick label.
    pub char_width: f32,
    /// Height of a line of tick labels.
    pub line_height: f32,
}

/// Every character a tick label may contain.
pub const LABEL_CHARS: &str = "0123456789.−e×⁰¹²³⁴⁵⁶⁷⁸⁹";

impl TextMetrics {
    /// The metrics of the font egui_plot draws tick labels with (the body text style).
    pub fn of(ui: &Ui) -> Self {
        Self::of_font(ui, &egui::TextStyle::Body.resolve(ui.style()))
    }

    /// The metrics of `font`.
    pub fn of_font(ui: &Ui, font: &egui::FontId) -> Self {
        let painter = ui.painter();
        let char_width = LABEL_CHARS
            .chars()
            .map(|c| {
                painter
                    .layout_no_wrap(c.to_string(), font.clone(), egui::Color32::WHITE)
                    .size()
                    .x
            })
            .fold(0.0, f32::max);
        let line_height = painter
            .layout_no_wrap("0".to_owned(), font.clone(), egui::Color32::WHITE)
            .size()
            .y;
        Self {
            char_width,
            line_height,
        }
    }

    /// The extent of `label` along an axis running in `dir` (points).
    pub fn extent(self, label: &str, dir: Direction) -> f32 {
        match dir {
            Direction::Horizontal => self.char_width * label.chars().count() as f32,
            Direction::Vertical => self.line_height,
        }
    }

    /// The least distance between two label centres for them not to touch (points).
    fn min_spacing(self, labels: &[String], dir: Direction) -> f32 {
        let widest = labels
            .iter()
            .map(|l| self.extent(l, dir))
            .fold(0.0, f32::max);
        widest + self.gap(dir)
    }

    /// The distance at which labels read comfortably (points).
    fn preferred_spacing(self, labels: &[String], dir: Direction) -> f32 {
        match dir {
            Direction::Horizontal => self.min_spacing(labels, dir) + 2.0 * self.char_width,
            Direction::Vertical => (2.2 * self.line_height).max(self.min_spacing(labels, dir)),
        }
    }

    /// The gap kept between neighbouring labels (points): a character across; none
    /// along a vertical axis, where a line's height already holds its leading.
    fn gap(self, dir: Direction) -> f32 {
        match dir {
            Direction::Horizontal => self.char_width,
            Direction::Vertical => 0.0,
        }
    }
}

/// One tick of an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Where it is, in plotted coordinates (log₁₀ of the value on a log axis).
    pub value: f64,
    /// Its label; empty for a minor tick.
    pub label: String,
    /// The distance to its nearest neighbour of the same kind (plotted units): sets the
    /// grid line's strength.
    pub step: f64,
}

impl Tick {
    /// A labelled (major) tick.
    pub fn is_major(&self) -> bool {
        !self.label.is_empty()
    }
}

/// The ticks of an axis: on a linear axis [`linear_ticks`], on a log axis [`log_ticks`].
/// Kept for the next frames (a plot asks for its ticks twice a frame, and again every
/// frame while its view does not change).
pub fn ticks(
    (lo, hi): (f64, f64),
    pixels: f32,
    dir: Direction,
    scale: Scale,
    m: TextMetrics,
) -> Vec<Tick> {
    type TicksKey = (u64, u64, u32, bool, bool, u32, u32);
    thread_local! {
        static KEPT: RefCell<rustc_hash::FxHashMap<TicksKey, Vec<Tick>>> = RefCell::default();
    }
    let key = (
        lo.to_bits(),
        hi.to_bits(),
        pixels.to_bits(),
        dir == Direction::Vertical,
        scale == Scale::Log10,
        m.char_width.to_bits(),
        m.line_height.to_bits(),
    );
    if let Some(t) = KEPT.with(|k| k.borrow().get(&key).cloned()) {
        return t;
    }
    let t = match scale {
        Scale::Linear => linear_ticks(lo, hi, pixels, dir, m),
        Scale::Log10 => log_ticks(lo, hi, pixels, dir, m),
    };
    KEPT.with(|k| {
        let mut k = k.borrow_mut();
        // A bound on what is kept: the app has a few dozen axes at a time.
        if k.len() > 512 {
            k.clear();
        }
        k.insert(key, t.clone());
    });
    t
}

/// Mantissas of the steps, and whether each is used only when a short axis needs it.
const MANTISSAS: [(f64, bool); 4] = [(1.0, false), (2.0, false), (2.5, true), (5.0, false)];

/// The integers k with k·step in [lo, hi].
fn multiples(lo: f64, hi: f64, step: f64) -> RangeInclusive<i64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    first..=last
}

/// The ticks of a linear axis of `pixels` points showing [lo, hi]: labelled ticks at the
/// multiples of the smallest 1-2-5 step whose labels sit comfortably apart; if that leaves
/// fewer than three, the largest step (2.5 allowed) that gives three labels that still do
/// not touch; on an axis too short for three, the two outermost labels of the coarsest
/// step that has two standing clear; minor ticks between them.
pub fn linear_ticks(lo: f64, hi: f64, pixels: f32, dir: Direction, m: TextMetrics) -> Vec<Tick> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo && pixels > 0.0) {
        return Vec::new();
    }
    let per = f64::from(pixels) / (hi - lo);
    let e0 = (hi - lo).log10().floor() as i32;
    let mut candidates: Vec<(f64, bool)> = Vec::new();
    for e in (e0 - 7)..=(e0 + 1) {
        for (mantissa, fallback) in MANTISSAS {
            candidates.push((mantissa * 10f64.powi(e), fallback));
        }
    }
    // A label shows only if it lies wholly on the axis (egui_plot clips it otherwise).
    let inside = |v: f64, label: &str| {
        let at = (v - lo) * per;
        let half = f64::from(m.extent(label, dir)) / 2.0;
        at - half >= -0.5 && at + half <= f64::from(pixels) + 0.5
    };
    let shown = |step: f64| -> Vec<(i64, String)> {
        let ks = multiples(lo, hi, step);
        ks.clone()
            .zip(linear_labels(ks, step))
            .filter(|(k, l)| inside(*k as f64 * step, l))
            .collect()
    };
    // A step is considered only if its labels could fit at all: not closer than the
    // smallest label ("0") needs, so not too many to write out.
    let closest = match dir {
        Direction::Horizontal => m.char_width + m.gap(dir),
        Direction::Vertical => m.line_height,
    };
    let assess = |step: f64| -> Option<(usize, bool, bool)> {
        if ((step * per) as f32) < closest {
            return None;
        }
        let labels: Vec<String> = shown(step).into_iter().map(|(_, l)| l).collect();
        let spacing = (step * per) as f32;
        Some((
            labels.len(),
            spacing >= m.min_spacing(&labels, dir),
            spacing >= m.preferred_spacing(&labels, dir),
        ))
    };
    let assessed: Vec<(f64, bool, usize, bool, bool)> = candidates
        .iter()
        .filter_map(|&(s, fb)| assess(s).map(|(n, fits, ok)| (s, fb, n, fits, ok)))
        .collect();
    let comfortable = assessed
        .iter()
        .find(|(_, fallback, n, _, ok)| !fallback && *ok && *n >= 3);
    let three = || assessed.iter().rfind(|(_, _, n, fits, _)| *fits && *n >= 3);
    let any_fit = || assessed.iter().find(|(_, _, _, fits, _)| *fits);
    // On an axis too short for three, the two outermost labels of the coarsest step that
    // has two whose ends stand clear of each other (a scale to read, not a lone "0"); the
    // ticks between them are drawn unlabelled.
    let ends = || {
        candidates.iter().rev().find_map(|&(step, _)| {
            if (hi - lo) / step > 100.0 {
                return None;
            }
            let labels = shown(step);
            let (first, last) = (labels.first()?, labels.last()?);
            let apart = ((last.0 - first.0) as f64 * step * per) as f32;
            let pair = [first.1.clone(), last.1.clone()];
            (labels.len() >= 2 && apart >= m.min_spacing(&pair, dir))
                .then_some((step, first.0, last.0))
        })
    };
    let picked = comfortable.or_else(three).map(|&(step, ..)| (step, None));
    let picked = picked.or_else(|| {
        ends()
            .map(|(step, a, b)| (step, Some((a, b))))
            .or_else(|| any_fit().map(|&(step, ..)| (step, None)))
    });
    let Some((step, only)) = picked else {
        return Vec::new();
    };
    let ks = multiples(lo, hi, step);
    let mut out: Vec<Tick> = ks
        .clone()
        .zip(linear_labels(ks, step))
        .map(|(k, label)| {
            let value = k as f64 * step;
            let label = if inside(value, &label) && only.is_none_or(|(a, b)| k == a || k == b) {
                label
            } else {
                String::new()
            };
            // The two labelled ends of a short axis are each other's neighbours.
            let step = match only {
                Some((a, b)) if !label.is_empty() => (b - a) as f64 * step,
                _ => step,
            };
            Tick { value, label, step }
        })
        .collect();
    out.extend(minor_ticks(lo, hi, step, per));
    out
}

/// The minor ticks of labelled ticks `step` apart on [lo, hi] at `per` points per unit:
/// a quarter of a 2 step, a fifth of others, if they stand [`MINOR_MIN`] apart.
fn minor_ticks(lo: f64, hi: f64, step: f64, per: f64) -> Vec<Tick> {
    let mantissa = step / 10f64.powi(step.log10().floor() as i32);
    let minor = step
        / if (mantissa - 2.0).abs() < 1e-9 {
            4.0
        } else {
            5.0
        };
    if ((minor * per) as f32) < MINOR_MIN {
        return Vec::new();
    }
    let per_major = (step / minor).round() as i64;
    multiples(lo, hi, minor)
        .filter(|k| k % per_major != 0)
        .map(|k| Tick {
            value: k as f64 * minor,
            label: String::new(),
            step: minor,
        })
        .collect()
}

/// The labels of the multiples `ks` of `step`: as many decimals as the step needs, a
/// common power of ten ("2e7") for very large or very small values.
fn linear_labels(ks: RangeInclusive<i64>, step: f64) -> Vec<String> {
    let biggest = ks
        .clone()
        .map(|k| (k as f64 * step).abs())
        .fold(0.0, f64::max);
    let exponent = if biggest >= 1e5 || (biggest > 0.0 && biggest < 1e-3) {
        biggest.log10().floor() as i32
    } else {
        0
    };
    let unit = 10f64.powi(exponent);
    let decimals = decimals_of(step / unit);
    ks.map(|k| {
        let v = k as f64 * step;
        if k == 0 {
            return "0".to_owned();
        }
        let text = format!("{:.decimals$}", v / unit);
        let text = if exponent == 0 {
            text
        } else {
            format!("{text}e{exponent}")
        };
        text.replace('-', "−")
    })
    .collect()
}

/// The fewest decimals that write `step` (and so its multiples) exactly enough.
fn decimals_of(step: f64) -> usize {
    (0..=12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
        })
        .map_or(12, |d| d as usize)
}

/// A power of ten as a label: 0.001, 0.01, 0.1, 1, 10, 100, 10³, 10⁴, …; 1e-4 below.
pub fn decade_label(n: i32) -> String {
    match n {
        -3..=2 => {
            let v = 10f64.powi(n);
            format!("{v:.prec$}", prec = usize::try_from(-n).unwrap_or(0))
        }
        3.. => format!("10{}", superscript(n)),
        _ => format!("1e{n}").replace('-', "−"),
    }
}

/// `n ≥ 0` in superscript digits.
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    n.to_string()
        .chars()
        .filter_map(|c| c.to_digit(10).map(|d| DIGITS[d as usize]))
        .collect()
}

/// The label of a value d·10ⁿ of a log axis (d = 1…9).
fn log_label(d: u32, n: i32) -> String {
    if d == 1 {
        return decade_label(n);
    }
    match n {
        -3..=2 => {
            let v = f64::from(d) * 10f64.powi(n);
            format!("{v:.prec$}", prec = usize::try_from(-n).unwrap_or(0))
        }
        3.. => format!("{d}×10{}", superscript(n)),
        _ => format!("{d}e{n}").replace('-', "−"),
    }
}

/// The ticks of a log axis of `pixels` points showing log₁₀ values [lo, hi]: the decades
/// (every one, or every 2nd, 3rd, 5th… when dense) with minor ticks at 2…9, or where the
/// range is short the values 1, 2, 5 × 10ⁿ, or all of 1…9 × 10ⁿ, or else linear ticks of
/// the values themselves: whichever gives three labels that do not touch.
pub fn log_ticks(lo: f64, hi: f64, pixels: f32, dir: Direction, m: TextMetrics) -> Vec<Tick> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo && pixels > 0.0) {
        return Vec::new();
    }
    let per = f64::from(pixels) / (hi - lo);
    let (n0, n1) = ((lo - 1e-9).floor() as i32, (hi + 1e-9).ceil() as i32);
    // Every value d·10ⁿ in range, with its position.
    let points = |digits: &[u32]| -> Vec<(f64, u32, i32)> {
        (n0..=n1)
            .flat_map(|n| digits.iter().map(move |&d| (n, d)))
            .map(|(n, d)| (f64::from(n) + f64::from(d).log10(), d, n))
            .filter(|(u, _, _)| *u >= lo - 1e-9 && *u <= hi + 1e-9)
            .collect()
    };
    let spaced = |pts: &[(f64, u32, i32)], preferred: bool| -> bool {
        let labels: Vec<String> = pts.iter().map(|(_, d, n)| log_label(*d, *n)).collect();
        let need = if preferred {
            m.preferred_spacing(&labels, dir)
        } else {
            m.min_spacing(&labels, dir)
        };
        pts.windows(2)
            .all(|w| ((w[1].0 - w[0].0) * per) as f32 >= need)
    };
    let fits = |pts: &[(f64, u32, i32)], preferred: bool| pts.len() >= 3 && spaced(pts, preferred);
    // Decades, every `stride`-th.
    for stride in [1, 2, 3, 5, 10, 20, 50, 100] {
        let pts: Vec<(f64, u32, i32)> = points(&[1])
            .into_iter()
            .filter(|(_, _, n)| n.rem_euclid(stride) == 0)
            .collect();
        if fits(&pts, true) {
            return with_log_minors(&pts, stride, per, lo, hi, &points);
        }
    }
    // Within decades: the values d·10ⁿ taken group by group in order of roundness
    // (decades, 5, 2, 3, then 4, 6, 8, then 7, 9), each group kept whole if its labels fit
    // among those kept; groups are added while they read comfortably, or until there are
    // three labels that do not touch.
    let mut kept: Places = Vec::new();
    for group in [&[1][..], &[5], &[2], &[3], &[4, 6, 8], &[7, 9]] {
        let mut with: Places = kept.iter().copied().chain(points(group)).collect();
        with.sort_by(|a, b| a.0.total_cmp(&b.0));
        let enough = kept.len() >= 3;
        let ok = if enough {
            spaced(&with, true)
        } else {
            spaced(&with, false)
        };
        if ok {
            kept = with;
        } else if enough {
            break;
        }
    }
    if kept.len() >= 3 {
        return with_log_minors(&kept, 0, per, lo, hi, &points);
    }
    // A short range: linear ticks of the values, placed at their logarithms.
    let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
    linear_ticks(a, b, pixels, dir, m)
        .into_iter()
        .filter(|t| t.value > 0.0)
        .map(|t| Tick {
            value: t.value.log10(),
            step: t.step / (t.value * std::f64::consts::LN_10),
            ..t
        })
        .collect()
}

/// Values d·10ⁿ of a log axis: (log₁₀ of the value, d, n).
type Places = Vec<(f64, u32, i32)>;

/// The labelled log ticks `major`, each with the distance to its nearest neighbour, and
/// unlabelled minor ticks: at 2…9 × 10ⁿ when the majors are every decade (`stride` 1),
/// at the skipped decades for a larger stride, and at the remaining digits for majors
/// that are not decades (`stride` 0); each only where it is at least [`MINOR_MIN`] apart.
fn with_log_minors(
    major: &[(f64, u32, i32)],
    stride: i32,
    per: f64,
    lo: f64,
    hi: f64,
    points: &dyn Fn(&[u32]) -> Places,
) -> Vec<Tick> {
    let nearest = |i: usize| -> f64 {
        let before = i.checked_sub(1).map(|j| major[i].0 - major[j].0);
        let after = major.get(i + 1).map(|p| p.0 - major[i].0);
        before
            .into_iter()
            .chain(after)
            .fold(f64::INFINITY, f64::min)
    };
    let mut out: Vec<Tick> = major
        .iter()
        .enumerate()
        .map(|(i, &(u, d, n))| Tick {
            value: u,
            label: log_label(d, n),
            step: nearest(i),
        })
        .collect();
    let is_major = |u: f64| major.iter().any(|p| (p.0 - u).abs() < 1e-9);
    let minors: Vec<(f64, u32, i32)> = match stride {
        1 | 0 => points(&[1, 2, 3, 4, 5, 6, 7, 8, 9]),
        _ => points(&[1]),
    };
    let closest = |u: f64| {
        minors
            .iter()
            .filter(|p| (p.0 - u).abs() > 1e-9)
            .map(|p| (p.0 - u).abs())
            .fold(f64::INFINITY, f64::min)
    };
    out.extend(
        minors
            .iter()
            .filter(|p| !is_major(p.0) && p.0 >= lo - 1e-9 && p.0 <= hi + 1e-9)
            .filter(|p| (closest(p.0) * per) as f32 >= MINOR_MIN)
            .map(|p| Tick {
                value: p.0,
                label: String::new(),
                step: closest(p.0),
            }),
    );
    out
}
