//! The 2D projections y(x) and z(y) (Figs. 8 and 14), drawn with egui_plot.

use crate::ui::theme;
use egui::Ui;
use egui_plot::{Line, LineStyle, Plot, PlotPoints, Points};

use super::cache::SharedCache;
use super::{Coords, Curve, DASH};
use crate::sim::Sample;
use crate::ui::axis::{Axes, AxisSpec};
use crate::ui::clip;
use crate::ui::legend::{self, Entry, Mark};

/// The 2D projections y(x) and z(y), side by side (one above the other on a narrow
/// screen), dashed where ẍ < 0, of the visible traces (the 3D view's legend selects
/// them). Each is thinned like the 3D view
/// ([`Thinned`](crate::session::phase::Thinned)), to about a pixel of the plot's visible
/// range, and kept between frames. `words` describe the run shown for a screen reader.
pub fn projections(
    ui: &mut Ui,
    traces: &[Curve<'_>],
    coords: Coords,
    cursor: Option<Sample>,
    words: &str,
) {
    let avail = ui.available_size();
    let stacked = avail.x < 700.0;
    let size = if stacked {
        egui::vec2(avail.x, ((avail.y - 2.0 * 24.0) / 2.0).max(120.0))
    } else {
        egui::vec2((avail.x - 8.0) / 2.0, avail.y.max(120.0))
    };
    let planes = [("y(x)", (0usize, 1usize)), ("z(y)", (1, 2))];
    if stacked {
        for (name, axes) in planes {
            projection(ui, traces, (name, axes), coords, (cursor, words), size);
        }
    } else {
        ui.horizontal(|ui| {
            for (name, axes) in planes {
                ui.vertical(|ui| {
                    projection(ui, traces, (name, axes), coords, (cursor, words), size);
                });
            }
        });
    }
}

/// A few hundred points of each visible trace, in display units: what the legend's
/// placement looks at.
fn outline(traces: &[Curve<'_>], coords: Coords, (kx, ky): (usize, usize)) -> Vec<Vec<[f64; 2]>> {
    let scale = coords.scale();
    traces
        .iter()
        .filter(|t| t.visible)
        .map(|t| {
            let stride = (t.samples.len() / 300).max(1);
            t.samples
                .iter()
                .step_by(stride)
                .map(|s| {
                    let p = coords.point(s, t.plant.as_ref());
                    [p[kx] * scale[kx], p[ky] * scale[ky]]
                })
                .collect()
        })
        .collect()
}

/// One projection, `name` of the axes `kx`, `ky`, of the visible traces in a plot of
/// `size`, with the cursor's instant of the run shown marked.
fn projection(
    ui: &mut Ui,
    traces: &[Curve<'_>],
    (name, (kx, ky)): (&str, (usize, usize)),
    coords: Coords,
    (cursor, words): (Option<Sample>, &str),
    size: egui::Vec2,
) {
    ui.set_width(size.x);
    let (scale, labels, short) = (coords.scale(), coords.labels(), coords.short());
    let id = ui.scope_id().with(("projection cache", name, coords.0));
    let cache: SharedCache = ui.data_mut(|d| d.get_temp_mut_or_default::<SharedCache>(id).clone());
    let mut cache = cache.lock();
    cache.entries.truncate(traces.len());
    let outline = outline(traces, coords, (kx, ky));
    let refs: Vec<&[[f64; 2]]> = outline.iter().map(Vec::as_slice).collect();
    let under = legend::under(size.x, &refs);
    // Room under the plot for its legend's row.
    let size = if under {
        egui::vec2(size.x, (size.y - 24.0).max(100.0))
    } else {
        size
    };
    let cursor_color = ui.visuals().warn_fg_color;
    let mut plot = Plot::new(format!("projection {name}"))
        .width(size.x)
        .height(size.y);
    if let Some(l) = legend::placed(size.x, &refs) {
        plot = plot.legend(l);
    }
    let axes = Axes {
        y_width: 56.0,
        ..Axes::new(
            AxisSpec::linear(labels[kx]).or_short(short[kx]),
            AxisSpec::linear(labels[ky]).or_short(short[ky]),
        )
    };
    let shown = axes.apply(ui, plot, size).show(ui, |pu| {
        let (view, auto) = (pu.plot_bounds(), pu.auto_bounds());
        let px = pu.transform().frame().size();
        for (i, t) in traces.iter().enumerate() {
            let point = |s: &Sample| coords.point(s, t.plant.as_ref());
            let Some(e) = cache.entry(i, t.samples, &point) else {
                continue;
            };
            if !t.visible {
                continue;
            }
            let Some(b) = e.bounds else {
                continue;
            };
            // About 0.7 pixel of the visible range (or of the data's, when zoomed out
            // past it), in display units.
            let q = |k: usize, range: f64, pixels: f32| {
                let data = 2.0 * b.half_extent(k) * scale[k];
                let range = if range.is_finite() && range > 0.0 {
                    range.min(data)
                } else {
                    data
                };
                0.7 * range / f64::from(pixels.max(100.0))
            };
            let want = [q(kx, view.width(), px.x), q(ky, view.height(), px.y), 1.0];
            let thinned = e.thinned(t.samples, want, |s| {
                let p = coords.point(s, t.plant.as_ref());
                [p[kx] * scale[kx], p[ky] * scale[ky], 0.0]
            });
            let tail = thinned.tail();
            for piece in thinned.runs().iter().chain(tail.as_ref()) {
                let line: Vec<[f64; 2]> = piece.points.iter().map(|p| [p[0], p[1]]).collect();
                let (parts, style) = if piece.dashed {
                    (
                        clip::for_dashing(line, &view, auto),
                        LineStyle::Dashed { length: DASH },
                    )
                } else {
                    (vec![line], LineStyle::Solid)
                };
                for part in parts {
                    pu.add(
                        Line::new(t.name.to_owned(), PlotPoints::from(part))
                            .color(t.color)
                            .style(style)
                            .width(theme::line(pu.ctx(), 1.5)),
                    );
                }
            }
        }
        if let (Some(c), Some(run)) = (cursor, traces.first().filter(|t| t.visible)) {
            let p = coords.point(&c, run.plant.as_ref());
            pu.add(
                Points::new("", vec![[p[kx] * scale[kx], p[ky] * scale[ky]]])
                    .radius(5.0)
                    .filled(false)
                    .color(cursor_color),
            );
        }
    });
    let what = format!("{} against {}", labels[ky], labels[kx]);
    crate::ui::a11y::describe_image(&shown.response, &what, words);
    if under {
        let keys: Vec<Entry> = traces
            .iter()
            .filter(|t| t.visible)
            .map(|t| Entry::new(t.name, t.color, Mark::Line))
            .collect();
        legend::keys_row(ui, &keys);
    }
}
