//! The 2D projections y(x) and z(y) (Figs. 8 and 14), drawn with egui_plot.

use egui::Ui;
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use super::cache::SharedCache;
use super::{DASH, LABELS, SCALE, Trace};

/// The 2D projections y(x) and z(y) side by side, dashed where ẍ < 0, of the visible
/// traces (the 3D view's legend selects them). Each is thinned like the 3D view
/// ([`Thinned`](crate::session::phase::Thinned)), to about a pixel of the plot's visible range, and kept between frames.
pub fn projections(ui: &mut Ui, traces: &[Trace<'_>]) {
    let w = (ui.available_width() - 8.0) / 2.0;
    let h = ui.available_height().max(120.0);
    ui.horizontal(|ui| {
        for (name, (kx, ky)) in [("y(x)", (0usize, 1usize)), ("z(y)", (1, 2))] {
            ui.vertical(|ui| {
                ui.set_width(w);
                let id = ui.scope_id().with(("projection cache", name));
                let cache: SharedCache =
                    ui.data_mut(|d| d.get_temp_mut_or_default::<SharedCache>(id).clone());
                let mut cache = cache.lock();
                cache.entries.truncate(traces.len());
                Plot::new(format!("projection {name}"))
                    .width(w)
                    .height(h)
                    .x_axis_label(LABELS[kx])
                    .y_axis_label(LABELS[ky])
                    .legend(Legend::default())
                    .y_axis_min_width(56.0)
                    .show(ui, |pu| {
                        let view = pu.plot_bounds();
                        let px = pu.transform().frame().size();
                        for (i, t) in traces.iter().enumerate() {
                            let Some(e) = cache.entry(i, t.samples) else {
                                continue;
                            };
                            if !t.visible {
                                continue;
                            }
                            let Some(b) = e.bounds else {
                                continue;
                            };
                            // About 0.7 pixel of the visible range (or of the data's, when
                            // zoomed out past it), in display units.
                            let q = |k: usize, range: f64, pixels: f32| {
                                let data = 2.0 * b.half_extent(k) * SCALE[k];
                                let range = if range.is_finite() && range > 0.0 {
                                    range.min(data)
                                } else {
                                    data
                                };
                                0.7 * range / f64::from(pixels.max(100.0))
                            };
                            let want = [q(kx, view.width(), px.x), q(ky, view.height(), px.y), 1.0];
                            let thinned = e.thinned(t.samples, want, |s| {
                                let p = [s.x * SCALE[0], s.v * SCALE[1], s.a * SCALE[2]];
                                [p[kx], p[ky], 0.0]
                            });
                            let tail = thinned.tail();
                            for piece in thinned.runs().iter().chain(tail.as_ref()) {
                                let line: Vec<[f64; 2]> =
                                    piece.points.iter().map(|p| [p[0], p[1]]).collect();
                                let style = if piece.dashed {
                                    LineStyle::Dashed { length: DASH }
                                } else {
                                    LineStyle::Solid
                                };
                                pu.add(
                                    Line::new(t.name.to_owned(), PlotPoints::from(line))
                                        .color(t.color)
                                        .style(style)
                                        .width(1.5),
                                );
                            }
                        }
                    });
            });
        }
    });
}
