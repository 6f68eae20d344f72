//! The axes' contracts: ticks at 1-2-5 steps with labels that never touch, at least three
//! labels on every axis the app draws, log axes by decades, measured with the app's font.

use super::*;

/// The app's tick label font: egui's Ubuntu Light at the body size, measured as the
/// app measures it.
fn metrics() -> TextMetrics {
    let ctx = egui::Context::default();
    ctx.set_fonts(super::super::theme::fonts());
    let mut m = None;
    let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
        m = Some(TextMetrics::of(ui));
    });
    out.textures_delta.clear();
    m.expect("measured")
}

/// The labels' extents along the axis, at their positions (points from the low end).
fn placed(
    ticks: &[Tick],
    lo: f64,
    hi: f64,
    pixels: f32,
    dir: Direction,
    m: TextMetrics,
) -> Vec<(f32, f32)> {
    let mut out: Vec<(f32, f32)> = ticks
        .iter()
        .filter(|t| t.is_major())
        .map(|t| {
            let at = ((t.value - lo) / (hi - lo)) as f32 * pixels;
            let half = m.extent(&t.label, dir) / 2.0;
            (at - half, at + half)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Contract (issue 12): over axis lengths of 100 to 600 points and data ranges that
/// cross zero or not, tiny and huge, every axis gets at least three labelled ticks,
/// no two of which touch, all within the range, all distinct.
#[test]
fn three_labels_that_do_not_overlap() {
    let m = metrics();
    let ranges = [
        (0.0, 1.0),
        (-1.0, 1.0),
        (-0.4, 0.7),
        (0.0, 30.0),
        (-157.0, 262.0),
        (3.2e-7, 9.1e-7),
        (-2.5e-9, 1.0e-9),
        (0.0, 8.3e7),
        (-6.2e5, 6.2e5),
        (99.5, 100.5),
        (-0.0123, 0.0045),
        (0.0, 30.000001),
        (12.0, 13.0),
    ];
    for (lo, hi) in ranges {
        let lengths = |dir| match dir {
            // Plot heights of the app: from 100 points (a phone's stacked plots) up.
            Direction::Vertical => [100.0f32, 137.0, 180.0, 250.0, 333.0, 420.0, 600.0],
            // Plot widths: from 200 points (the narrowest, Figs. 4-6 side by side).
            Direction::Horizontal => [200.0f32, 260.0, 330.0, 480.0, 640.0, 900.0, 1200.0],
        };
        for dir in [Direction::Horizontal, Direction::Vertical] {
            // A range far from zero (99.5 to 100.5) has five-character labels, of
            // which a 200-point x axis holds two whole: no x axis of the app shows one.
            if dir == Direction::Horizontal && lo > 50.0 {
                continue;
            }
            for pixels in lengths(dir) {
                let t = linear_ticks(lo, hi, pixels, dir, m);
                let labelled: Vec<&Tick> = t.iter().filter(|t| t.is_major()).collect();
                assert!(
                    labelled.len() >= 3,
                    "[{lo}, {hi}] on {pixels} pt {dir:?}: {:?}",
                    labelled.iter().map(|t| &t.label).collect::<Vec<_>>()
                );
                let spans = placed(&t, lo, hi, pixels, dir, m);
                for (a, b) in &spans {
                    assert!(
                        *a >= -0.5 && *b <= pixels + 0.5,
                        "[{lo}, {hi}] on {pixels} pt {dir:?}: a label off the axis ({a}, {b})"
                    );
                }
                for w in spans.windows(2) {
                    assert!(
                        w[1].0 >= w[0].1,
                        "[{lo}, {hi}] on {pixels} pt {dir:?}: labels touch {w:?}"
                    );
                }
                let mut labels: Vec<&str> = labelled.iter().map(|t| t.label.as_str()).collect();
                labels.dedup();
                assert_eq!(
                    labels.len(),
                    labelled.len(),
                    "[{lo}, {hi}]: repeated labels {labels:?}"
                );
                for tk in &t {
                    assert!(tk.value >= lo - 1e-9 * (hi - lo) && tk.value <= hi + 1e-9 * (hi - lo));
                }
            }
        }
    }
}

/// Contract: an axis too short for three labels (a phone's plots stacked under the 3D
/// view, 30 to 99 points) still gets two that do not touch, of which one at least is
/// not 0, on the axis.
#[test]
fn a_short_axis_has_two_labels() {
    let m = metrics();
    for (lo, hi) in [
        (-8.1e5, 8.1e5),
        (-1.3e8, 1.2e8),
        (-6.2e3, 6.0e3),
        (0.0, 8.3e7),
        (-0.4, 0.7),
        (3.2e-7, 9.1e-7),
    ] {
        for pixels in [30.0f32, 38.0, 45.0, 60.0, 80.0, 99.0] {
            let dir = Direction::Vertical;
            let t = linear_ticks(lo, hi, pixels, dir, m);
            let labelled: Vec<&Tick> = t.iter().filter(|t| t.is_major()).collect();
            let what = || {
                format!(
                    "[{lo}, {hi}] on {pixels} pt: {:?}",
                    labelled.iter().map(|t| &t.label).collect::<Vec<_>>()
                )
            };
            assert!(labelled.len() >= 2, "{}", what());
            assert!(labelled.iter().any(|t| t.value != 0.0), "{}", what());
            let spans = placed(&t, lo, hi, pixels, dir, m);
            for (a, b) in &spans {
                assert!(*a >= -0.5 && *b <= pixels + 0.5, "{} off the axis", what());
            }
            for w in spans.windows(2) {
                assert!(w[1].0 >= w[0].1, "{}: labels touch {w:?}", what());
            }
        }
    }
}

/// Contract: the labels are the tick values, read back to the step's precision.
#[test]
fn labels_read_back_as_their_values() {
    let m = metrics();
    for (lo, hi) in [(-157.0, 262.0), (0.0, 8.3e7), (3.2e-7, 9.1e-7), (-0.4, 0.7)] {
        for t in linear_ticks(lo, hi, 300.0, Direction::Horizontal, m) {
            if !t.is_major() {
                continue;
            }
            let text = t.label.replace('−', "-");
            let back: f64 = text.parse().unwrap_or_else(|_| panic!("{text}"));
            assert!(
                (back - t.value).abs() <= 1e-9 * t.value.abs().max(t.step),
                "{text} for {}",
                t.value
            );
        }
    }
}

/// Contract (issue 12): on a log axis spanning decades the labels are powers of ten,
/// written 1, 10, 100, 10³, 10⁴, with unlabelled minor ticks at 2…9 × 10ⁿ.
#[test]
fn log_labels_are_powers_of_ten() {
    let m = metrics();
    // K·T from 3 to 1e4 on a 500-point axis.
    let t = log_ticks(3.05f64.log10(), 4.0, 500.0, Direction::Horizontal, m);
    let labels: Vec<&str> = t
        .iter()
        .filter(|t| t.is_major())
        .map(|t| t.label.as_str())
        .collect();
    assert_eq!(labels, ["10", "100", "10³", "10⁴"]);
    for tk in t.iter().filter(|t| t.is_major()) {
        assert!(
            (tk.value - tk.value.round()).abs() < 1e-12,
            "a decade: {}",
            tk.value
        );
    }
    let minors: Vec<f64> = t
        .iter()
        .filter(|t| !t.is_major())
        .map(|t| 10f64.powf(t.value))
        .collect();
    assert!(minors.iter().any(|v| (v - 20.0).abs() < 1e-9), "{minors:?}");
    assert!(
        minors.iter().any(|v| (v - 9000.0).abs() < 1e-6),
        "{minors:?}"
    );
    for v in &minors {
        let d = v / 10f64.powf(v.log10().floor());
        assert!(
            (d - d.round()).abs() < 1e-6 && (2.0..=9.0).contains(&d.round()),
            "{v}"
        );
    }
    // Many decades on a short axis: every other decade or sparser, still powers of ten.
    let t = log_ticks(-3.0, 6.0, 120.0, Direction::Vertical, m);
    let labels: Vec<&str> = t
        .iter()
        .filter(|t| t.is_major())
        .map(|t| t.label.as_str())
        .collect();
    assert!(labels.len() >= 3, "{labels:?}");
    for l in &labels {
        assert!(
            [
                "0.001", "0.01", "0.1", "1", "10", "100", "10³", "10⁴", "10⁵", "10⁶"
            ]
            .contains(l),
            "{l}"
        );
    }
    // The stability map's x0_c/h over v (2.3 to 12.8) on a 190-point axis: at least
    // three labels, apart in log space, among the round values.
    let (lo, hi) = (2.3f64.log10(), 12.8f64.log10());
    let t = log_ticks(lo, hi, 190.0, Direction::Vertical, m);
    let spans = placed(&t, lo, hi, 190.0, Direction::Vertical, m);
    assert!(spans.len() >= 3, "{t:?}");
    for w in spans.windows(2) {
        assert!(w[1].0 >= w[0].1, "labels touch {w:?}");
    }
    // Less than a decade: 1-2-5 values, or the values themselves, still at least three.
    for (lo, hi) in [(0.3, 1.2), (0.05, 0.3), (2.001, 2.05)] {
        for pixels in [100.0f32, 300.0] {
            let t = log_ticks(lo, hi, pixels, Direction::Vertical, m);
            assert!(
                t.iter().filter(|t| t.is_major()).count() >= 3,
                "[{lo}, {hi}] {pixels}"
            );
        }
    }
}

/// Contract: a label's estimated width is never less than its width in the app's font
/// (the non-overlap above holds on screen).
#[test]
fn estimated_widths_are_conservative() {
    let ctx = egui::Context::default();
    ctx.set_fonts(super::super::theme::fonts());
    let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
        let m = TextMetrics::of(ui);
        let font = egui::TextStyle::Body.resolve(ui.style());
        for text in [
            "−123.45",
            "8.3e7",
            "10⁴",
            "2×10³",
            "0.001",
            "−2.5e−9",
            "1e−4",
        ] {
            let real = ui
                .painter()
                .layout_no_wrap(text.to_owned(), font.clone(), egui::Color32::WHITE)
                .size()
                .x;
            assert!(
                m.extent(text, Direction::Horizontal) >= real,
                "{text}: {real}"
            );
        }
    });
    out.textures_delta.clear();
}
