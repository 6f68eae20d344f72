//! Contract: the "PNG" buttons of the Analysis tab, the 3D view and the time plots save a
//! valid PNG of what they show (natively: a file in the working folder), and say so in the
//! status bar; "CSV of this run" saves the run shown, which reads back.
//! (Its own test binary, since it changes the working folder.)

// Native only: it drives the UI (kittest) or runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::Tab;
use hydroservo::session::{Prefs, ViewMode};

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a valid PNG");
    let info = reader.info();
    (info.width, info.height)
}

#[test]
fn png_buttons_save_the_view() {
    let dir = std::env::temp_dir().join(format!("hydroservo-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .wgpu()
        .build_eframe(|cc| App::new(cc));
    let prefs = Prefs {
        mode: ViewMode::Instant,
        tab: Tab::Analysis,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.step();
    h.step();
    h.get_by_label("Describing function").click();
    h.step();
    h.step();
    h.get_by_label("PNG").click();
    for _ in 0..4 {
        h.step();
    }
    let (w, hh) = png_size(&dir.join("describing-function.png"));
    // The analysis area: most of the window right of the controls panel.
    assert!(w > 600 && w < 1280 && hh > 400 && hh < 800, "{w}×{hh}");
    assert!(
        h.query_by_label_contains("Saved describing-function.png")
            .is_some()
    );

    h.get_by_label("Phase space").click();
    h.step();
    h.step();
    h.get_by_label("PNG").click();
    for _ in 0..4 {
        h.step();
    }
    let (w, hh) = png_size(&dir.join("phase-space.png"));
    assert!(w > 300 && hh > 300, "{w}×{hh}");

    // The time plots: the run as CSV, the plots as PNG.
    h.get_by_label("Time plots").click();
    h.step();
    h.step();
    h.get_by_label("CSV of this run").click();
    h.step();
    let text = std::fs::read_to_string(dir.join("run.csv")).expect("run.csv written");
    let table = hydroservo::session::table::Table::from_csv(&text).expect("reads back");
    assert_eq!(
        table.rows.len(),
        h.state().session().bench().run().samples().len()
    );
    assert_eq!(table.headers[1], "x (um)");
    h.get_by_label("PNG of the plots").click();
    for _ in 0..4 {
        h.step();
    }
    let (w, hh) = png_size(&dir.join("time-plots.png"));
    assert!(w > 600 && hh > 400, "{w}×{hh}");
    std::fs::remove_dir_all(&dir).ok();
}
