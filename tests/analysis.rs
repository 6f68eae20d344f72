//! Contract of the analysis views: the Paper tab's numbers come from the model (a changed
//! physical parameter changes them); sweeps computed progressively finish in a bounded
//! number of frames within their per-frame budget, can be cancelled, and equal the
//! one-shot computation; CSV exports read back; each analysis view opens, and clicking the stability map loads that scenario.

// Native only: it drives the UI (kittest) or runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use hydroservo::App;
use hydroservo::session::Tab;
use hydroservo::session::progressive::Budget;
use hydroservo::session::studies::{self, PaperPart, spaced};
use hydroservo::session::table::Table;
use hydroservo::session::{Prefs, ViewMode};
use hydroservo::session::{Settings, StartBacklash};
use hydroservo::sim::{InitialBacklash, Order, PhysicalParams, paper::PaperValues, sweep};

fn paper_parts(phys: PhysicalParams) -> Vec<PaperPart> {
    let mut job = studies::paper_tab(phys, PaperValues::Runs);
    job.run_to_end();
    job.results()
        .iter()
        .map(|r| r.clone().expect("every part computes"))
        .collect()
}

fn table1_computed(parts: &[PaperPart]) -> Vec<f64> {
    let PaperPart::Tables(ts) = &parts[0] else {
        panic!("the first part is Table 1")
    };
    let t1 = ts.iter().find(|t| t.id == "table1").expect("Table 1");
    t1.rows
        .iter()
        .flat_map(|r| r.values.iter().map(|c| c.computed.expect("computed")))
        .collect()
}

/// Contract: the Paper tab's Table 1 and Figs. 4–6 follow the physical data: 10 % more
/// mass changes every T2 and 2ζ; the default data reproduce the printed Table 1 rows.
#[test]
fn paper_tab_numbers_come_from_the_model() {
    let base = paper_parts(PhysicalParams::default());
    let heavier = paper_parts(PhysicalParams {
        mass: PhysicalParams::default().mass * 1.1,
        ..PhysicalParams::default()
    });
    let (a, b) = (table1_computed(&base), table1_computed(&heavier));
    assert_eq!(a.len(), 36);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        // Columns: T2, 2ζ, K; the mass enters T2 and 2ζ (K is the valve's and the area's).
        if i % 3 != 2 {
            assert!((x - y).abs() > 1e-6 * x.abs(), "entry {i}: {x} vs {y}");
        }
    }
    // The default data reproduce T2 at v = 0 (printed 3.850e-4 s) to 1e-3.
    assert!((a[0] - 3.850).abs() / 3.850 < 1e-3, "T2(0) = {}", a[0]);
    let (PaperPart::Curves(c1), PaperPart::Curves(c2)) = (&base[4], &heavier[4]) else {
        panic!("the fifth part is Figs. 4–6")
    };
    assert!(c1[10].1.time_constant < c2[10].1.time_constant);
    // Fig. 12 (the paper's runs' values): the critical x0 is proportional to h, and
    // x0_c/h is within 0.5 % of the paper's 110.1 µm / 20 µm = 5.505 (Table 5).
    let PaperPart::Fig12(rows) = &base[6] else {
        panic!("the seventh part is Fig. 12")
    };
    let ks: Vec<f64> = rows
        .iter()
        .filter(|r| r.h > 0.0)
        .map(|r| r.x0_critical.expect("a critical x0") / r.h)
        .collect();
    assert!(ks.len() >= 4);
    for k in &ks {
        assert!(
            (k / ks[0] - 1.0).abs() < 1e-6,
            "x0_c/h = {k} against {}",
            ks[0]
        );
    }
    assert!((ks[0] / 5.505 - 1.0).abs() < 5e-3, "x0_c/h = {}", ks[0]);
}

/// Contract: a v sweep stepped k items a frame finishes in ⌈n/k⌉ frames, never does more
/// than k in one, and equals `sweep::over_v`; cancelled, it stops where it was.
#[test]
fn progressive_sweep_equals_one_shot() {
    let phys = PhysicalParams::default();
    let vs = spaced(0.016, 0.04, 7, true);
    let mut job = studies::v_sweep(phys, vs.clone(), InitialBacklash::FromBelow);
    let mut frames = 0;
    while !job.finished() {
        let did = job.step(Budget::items(2));
        assert!((1..=2).contains(&did));
        frames += 1;
        assert!(frames <= 4, "more frames than ⌈7/2⌉");
    }
    assert_eq!(frames, 4);
    let once = sweep::over_v(&phys, &vs, InitialBacklash::FromBelow).unwrap();
    let got: Vec<_> = job
        .results()
        .iter()
        .map(|(_, r)| *r.as_ref().unwrap())
        .collect();
    assert_eq!(got, once);
    let mut cancelled = studies::v_sweep(phys, vs, InitialBacklash::FromBelow);
    cancelled.step(Budget::items(3));
    cancelled.cancel();
    assert_eq!(cancelled.step(Budget::items(3)), 0);
    assert!(cancelled.cancelled());
    assert_eq!(cancelled.results().len(), 3);
}

/// Contract: the exported sweep and trajectory CSVs read back as the same numbers, bit
/// for bit, empty cells (no critical x0 below v*) included.
#[test]
fn csv_exports_round_trip() {
    let phys = PhysicalParams::default();
    let mut job = studies::v_sweep(phys, vec![0.01, 0.02], InitialBacklash::FromBelow);
    job.run_to_end();
    let t = Table::of_v_sweep(job.results());
    assert_eq!(t.rows[0][5], None, "no critical x0 below v*");
    assert!(t.rows[1][5].is_some());
    assert_eq!(Table::from_csv(&t.to_csv()).unwrap(), t);
    let mut run = hydroservo::session::Run::new(Settings::default());
    run.run_to_end();
    let s = Table::of_samples(run.samples());
    assert_eq!(s.rows.len(), run.samples().len());
    assert_eq!(Table::from_csv(&s.to_csv()).unwrap(), s);
}

fn harness() -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|cc| App::new(cc));
    let prefs = Prefs {
        mode: ViewMode::Instant,
        tab: Tab::Analysis,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.step();
    h.step();
    h
}

/// Contract: each analysis view opens and draws (the Paper tab's tables appear once
/// computed across frames).
#[test]
fn every_analysis_view_opens() {
    let mut h = harness();
    for view in ["Paper", "Stability map", "Sweeps", "Describing function"] {
        h.get_by_label(view).click();
        for _ in 0..40 {
            h.step();
        }
    }
    h.get_by_label("Paper").click();
    for _ in 0..40 {
        h.step();
    }
    assert!(
        h.query_by_label_contains("Table 5: critical initial displacement")
            .is_some()
    );
    // One summary line per reproduced table (1, 3, 5, 6; Table 4 starts folded).
    assert!(
        h.query_all_by_label_contains("Largest relative error")
            .count()
            >= 4
    );
}

/// Contract: clicking the stability map loads a third-order scenario at the settings' v,
/// with the h and x0 under the pointer, and shows it in the simulation view.
#[test]
fn clicking_the_map_loads_that_scenario() {
    let mut h = harness();
    let before = Settings {
        order: Order::Second,
        start: StartBacklash::FromBelow,
        ..Settings::default()
    };
    h.state_mut().session_mut().set_settings(before);
    h.get_by_label("Stability map").click();
    for _ in 0..60 {
        h.step();
    }
    // The map is the plot above the v-axis plot's heading.
    let heading = h.get_by_label_contains("Critical x0/h versus v").rect();
    let at = egui::pos2(heading.center().x + 100.0, heading.top() - 150.0);
    h.event(egui::Event::PointerMoved(at));
    h.step();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.step();
    }
    h.step();
    let s = *h.state().session().bench().settings();
    assert_eq!(s.order, Order::Third);
    assert_eq!(h.state().session().view().prefs().tab, Tab::Both);
    assert!(s.h > 0.0 && s.h != before.h, "h = {}", s.h);
    assert!(s.x0 >= 0.0 && s.x0 != before.x0, "x0 = {}", s.x0);
    assert!(
        (s.v - before.v).abs() < 0.002,
        "v = {} near the settings' {}",
        s.v,
        before.v
    );
}

/// Contract: the PNG export writes a valid PNG of the image's size whose pixels decode
/// back to the image.
#[test]
fn png_export_writes_a_valid_image() {
    let (w, h) = (5usize, 3usize);
    let pixels: Vec<egui::Color32> = (0..w * h)
        .map(|i| egui::Color32::from_rgba_unmultiplied((i * 17) as u8, 200, (i * 3) as u8, 255))
        .collect();
    let img = egui::ColorImage::new([w, h], pixels.clone());
    let bytes = hydroservo::ui::png_bytes(&img).expect("encodes");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("sized")];
    let info = reader.next_frame(&mut buf).expect("decodes");
    assert_eq!((info.width as usize, info.height as usize), (w, h));
    let back: Vec<egui::Color32> = buf[..info.buffer_size()]
        .chunks(4)
        .map(|c| egui::Color32::from_rgba_unmultiplied(c[0], c[1], c[2], c[3]))
        .collect();
    assert_eq!(back, pixels);
}

/// Contract: a link can open an analysis view (`tab=analysis&view=map`), the app's link
/// says which view is shown, and a bad view value is a notice, not a panic.
#[test]
fn links_open_an_analysis_view() {
    use hydroservo::session::AnalysisView as View;
    let mut app = App::with_settings(Settings::default());
    app.session_mut()
        .open_link("#order=3&h=2e-5&tab=analysis&view=map");
    assert_eq!(app.session().view().prefs().tab, Tab::Analysis);
    assert_eq!(app.session().view().analysis_view(), View::Map);
    assert_eq!(app.session().bench().settings().h, 2e-5);
    assert!(app.session().view().notice().is_none());
    let link = app.session().link();
    assert!(link.ends_with("&tab=analysis&view=map"), "{link}");
    let mut again = App::with_settings(Settings::default());
    again.session_mut().open_link(&link);
    assert_eq!(
        *again.session().bench().settings(),
        *app.session().bench().settings()
    );
    assert_eq!(again.session().view().analysis_view(), View::Map);
    let mut bad = App::with_settings(Settings::default());
    bad.session_mut().open_link("#h=2e-5&view=nowhere");
    let notice = bad.session().view().notice().expect("a notice");
    assert!(
        notice.contains("view") && notice.contains("nowhere"),
        "{notice}"
    );
    assert_eq!(*bad.session().bench().settings(), Settings::default());
}

/// Contract (issue 17): the describing-function view is computed once per linear element,
/// progressively (its picture, then the exact amplitude), and gives the same numbers as
/// the core: A*/h of the exact orbit at the default settings, and the DF prediction.
#[test]
fn describing_view_is_a_cached_progressive_job() {
    use hydroservo::session::studies::DfPart;
    use hydroservo::sim::{InitialBacklash, Method, analysis, describing};
    let mut session = hydroservo::session::Session::new(Settings::default());
    let s = *session.bench().settings();
    let job = session.view_mut().analysis_mut().df_job(&s).unwrap();
    assert_eq!(job.step(Budget::items(1)), 1);
    assert!(!job.finished(), "two parts: no frame waits for both");
    job.step(Budget::items(1));
    let mut exact = None;
    let mut predicted = Vec::new();
    for part in job.results() {
        match part.as_ref().unwrap() {
            DfPart::Picture(p) => predicted = p.predictions.clone(),
            DfPart::Exact(e) => exact = *e,
        }
    }
    let plant = s.plant().unwrap();
    let orbit = analysis::critical(&plant, 1.0, InitialBacklash::FromBelow, Method::Exact, 1e-9)
        .unwrap()
        .orbit
        .unwrap();
    assert_eq!(exact.unwrap().ratio, orbit.amplitude);
    assert_eq!(predicted, describing::predict(&plant).unwrap());
    // Asked again for the same element, it is the same finished job.
    assert!(
        session
            .view_mut()
            .analysis_mut()
            .df_job(&s)
            .unwrap()
            .finished()
    );
}
