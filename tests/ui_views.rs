//! Contract (issue 12): every view reads at a glance at 1280×800 and at a phone's
//! 390×844: each looks as committed in `tests/snapshots/view_*.png`, rendered by wgpu on
//! Mesa's software renderer (`UPDATE_SNAPSHOTS=1 cargo test --test ui_views` rewrites
//! them after a deliberate change: look at each before committing); and the stability
//! map shades exactly its unstable region.

// Native only: it renders through kittest's wgpu renderer.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use hydroservo::App;
use hydroservo::session::progressive::Budget;
use hydroservo::session::{AnalysisView, Prefs, Tab, ViewMode};

const WIDE: egui::Vec2 = egui::vec2(1280.0, 800.0);
const PHONE: egui::Vec2 = egui::vec2(390.0, 844.0);

/// The app at `size` on `tab` (and analysis `view`) in the instant view, its run and its
/// analysis computed to the end before the frames that are drawn: the wide window in the
/// light theme, the phone in the dark one, so that both themes are looked at.
fn app(size: egui::Vec2, link: &str, tab: Tab, view: AnalysisView) -> Harness<'static, App> {
    let link = link.to_owned();
    let theme = if size.x > 800.0 {
        egui::Theme::Light
    } else {
        egui::Theme::Dark
    };
    let mut h = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .with_theme(theme)
        .wgpu()
        .build_eframe(move |cc| {
            let mut app = App::new(cc);
            let s = app.session_mut();
            s.open_link(&link);
            s.set_prefs(Prefs {
                mode: ViewMode::Instant,
                tab,
                ..*s.view().prefs()
            });
            s.view_mut().analysis_mut().view = view;
            // The literal axes' view is shown with the switching surface.
            if link.contains("axes=literal") {
                let mut prefs = *s.view().prefs();
                prefs.phase.surface = true;
                s.set_prefs(prefs);
            }
            app
        });
    let s = h.state_mut().session_mut();
    s.bench_mut().run_mut().run_to_end();
    let settings = *s.bench().settings();
    while s
        .view_mut()
        .analysis_mut()
        .advance(&settings, Budget::items(usize::MAX))
    {}
    for _ in 0..6 {
        h.step();
    }
    h
}

/// The views and their links: the third-order default scenario at a growing x0, and the
/// second-order limit cycle of Fig. 7b; the Motion tab; the 3D view on the literal axes
/// (x, ẍ, x⃛) with the switching surface; a sine command and the frequency response.
fn views() -> Vec<(&'static str, &'static str, Tab, AnalysisView)> {
    let third = "order=3&h=2e-5&v=0.02&x0=1.4e-4";
    let second = "order=2&h=1e-4&x0=4.81339e-3&manual=1&k=6226000&t=2.39e-4&duration=0.00956";
    let sine = "order=3&h=2e-5&v=0.01&x0=0&command=sine:4e-5:100&duration=0.06";
    vec![
        ("time_third", third, Tab::Time, AnalysisView::Paper),
        ("time_second", second, Tab::Time, AnalysisView::Paper),
        // On a phone the time plots stacked over the 3D view are too short for three
        // labels: two, never a lone "0".
        ("both_second", second, Tab::Both, AnalysisView::Paper),
        ("projections", third, Tab::Projections, AnalysisView::Paper),
        ("paper", third, Tab::Analysis, AnalysisView::Paper),
        ("map", third, Tab::Analysis, AnalysisView::Map),
        ("sweeps", third, Tab::Analysis, AnalysisView::Sweeps),
        ("describing", third, Tab::Analysis, AnalysisView::Describing),
        ("motion", third, Tab::Motion, AnalysisView::Paper),
        // A sine command on the v = 1 % plant: x_a dashed, x settled to its steady state;
        // the frequency response of the same plant, simulated over the describing function.
        ("time_sine", sine, Tab::Time, AnalysisView::Paper),
        ("bode", sine, Tab::Analysis, AnalysisView::Bode),
        (
            "phase_literal_surface",
            "order=3&h=2e-5&v=0.02&x0=1.4e-4&axes=literal",
            Tab::Phase,
            AnalysisView::Paper,
        ),
    ]
}

/// Contract: each view at each size looks as committed.
#[test]
fn every_view_at_both_sizes() {
    let mut failed = Vec::new();
    for (name, link, tab, view) in views() {
        for (size, label) in [(WIDE, "wide"), (PHONE, "phone")] {
            let mut h = app(size, link, tab, view);
            if let Err(e) = h.try_snapshot(format!("view_{name}_{label}")) {
                failed.push(e.to_string());
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// Contract (issue 12): the stability map shades exactly the unstable region, above the
/// critical line at the settings' v: at h = 40 µm the run from x0 = 100 µm (below the line,
/// x0_c = 223 µm) is unshaded and from x0 = 400 µm shaded, and so on along the line.
#[test]
fn the_map_shades_only_the_unstable_region() {
    let mut h = app(
        WIDE,
        "order=3&h=2e-5&v=0.02&x0=1.4e-4",
        Tab::Analysis,
        AnalysisView::Map,
    );
    let image = h.render().expect("rendered");
    let ctx = h.ctx.clone();
    let plot = h.state_mut().report(&ctx).plots["Stability map"];
    let k = 5.5757; // x0_c/h at v = 2 %, from below (the readouts)
    let ppp = ctx.pixels_per_point();
    // The median redness (R − G) of a 5×5 patch around the plotted point (h, x0), µm,
    // which steps over grid and dashed lines.
    let redness = |hh: f64, x0: f64| -> i32 {
        let [x, y] = plot.screen(hh, x0);
        let (cx, cy) = ((x * ppp) as i64, (y * ppp) as i64);
        let mut r: Vec<i32> = Vec::new();
        for dy in -2..=2 {
            for dx in -2..=2 {
                let p = image.get_pixel((cx + dx) as u32, (cy + dy) as u32);
                r.push(i32::from(p[0]) - i32::from(p[1]));
            }
        }
        r.sort_unstable();
        r[r.len() / 2]
    };
    for hh in [5.0, 15.0, 25.0, 40.0, 47.0] {
        let line = k * hh;
        let below = redness(hh, 0.45 * line);
        let above = redness(hh, 1.4 * line);
        assert!(
            below < 8,
            "h = {hh} µm, x0 = {:.0} µm: shaded ({below})",
            0.45 * line
        );
        assert!(
            above > 12,
            "h = {hh} µm, x0 = {:.0} µm: not shaded ({above})",
            1.4 * line
        );
    }
    assert!(
        redness(40.0, 100.0) < 8,
        "the issue's point (h = 40, x0 = 100 µm)"
    );
}
