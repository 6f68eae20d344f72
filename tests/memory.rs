//! Held memory of the app under drags that leave ghosts far larger than the run shown
//! (issue 28): counted by a global allocator that keeps the bytes allocated now and their
//! high-water mark. This test binary holds only these tests, so that nothing else
//! allocates while they count; the two run one after the other under one lock.
#![cfg(not(target_arch = "wasm32"))]
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use egui_kittest::Harness;
use hydroservo::App;
use hydroservo::session::{Prefs, Settings, Tab, ViewMode};

/// The system allocator, counting.
struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on to the system allocator unchanged; only counters move.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = NOW.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract, passed on.
        unsafe { System.dealloc(ptr, layout) };
        NOW.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = NOW.fetch_add(new_size - layout.size(), Ordering::Relaxed)
                    + (new_size - layout.size());
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                NOW.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// One test counts at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

const MB: f64 = 1024.0 * 1024.0;

/// What the issue allows a drag's ghosts to hold above the idle app (bytes).
const BOUND: usize = 10 << 20;

/// The app in the instant view, its window the browser test's, on the Phase tab.
fn app() -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .build_eframe(|_cc| App::with_settings(Settings::default()));
    let prefs = Prefs {
        mode: ViewMode::Instant,
        ..*h.state().session().view().prefs()
    };
    h.state_mut().session_mut().set_prefs(prefs);
    h.state_mut().session_mut().view_mut().set_tab(Tab::Phase);
    settle(&mut h);
    h
}

fn settle(h: &mut Harness<'_, App>) {
    for _ in 0..4 {
        h.step();
    }
}

/// A drag of x0 through `values` (each run of the drag kept as a ghost, at most eight),
/// then `last` set after the drag, as a typed value would be. No frame is drawn during
/// the drag: the app ends a drag on a frame where no slider is held.
fn drag_x0(h: &mut Harness<'_, App>, values: &[f64], last: f64) {
    let base = *h.state().session().bench().settings();
    h.state_mut().session_mut().bench_mut().set_dragging(true);
    for &x0 in values {
        h.state_mut()
            .session_mut()
            .set_settings(Settings { x0, ..base });
    }
    h.state_mut().session_mut().bench_mut().set_dragging(false);
    h.state_mut()
        .session_mut()
        .set_settings(Settings { x0: last, ..base });
    settle(h);
}

/// Runs `sequence` on the idle app and checks what it leaves: eight ghosts, and less than
/// [`BOUND`] held above the idle app's bytes (printed, with the high-water mark while it
/// ran).
fn holds_little(sequence: impl FnOnce(&mut Harness<'_, App>)) {
    let _one = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let mut h = app();
    let idle = NOW.load(Ordering::Relaxed);
    PEAK.store(idle, Ordering::Relaxed);
    sequence(&mut h);
    let ghosts = h.state().session().bench().ghosts().len();
    let held = NOW.load(Ordering::Relaxed).saturating_sub(idle);
    let peak = PEAK.load(Ordering::Relaxed).saturating_sub(idle);
    println!(
        "idle {:.1} MB; held above it {:.1} MB, high-water mark {:.1} MB above it; {ghosts} ghosts",
        idle as f64 / MB,
        held as f64 / MB,
        peak as f64 / MB
    );
    drop(h);
    assert_eq!(ghosts, 8, "the drag leaves eight ghosts");
    assert!(
        held < BOUND,
        "held {:.1} MB above the idle app",
        held as f64 / MB
    );
}

/// Contract: a drag of x0 out to ±1.6 mm and back, then a run at x0 = 0.11 mm shown in the
/// 3D view with the drag's ghosts (up to 15× larger than it), holds less than
/// [`BOUND`] above the idle app. (Before the ghosts' level of detail, 18.6 MB.)
#[test]
fn a_drag_to_large_x0_holds_little() {
    holds_little(|h| {
        let values: Vec<f64> = [0.4, 0.8, 1.2, 1.6, -1.6, -1.2, -0.8, -0.4, 1.6]
            .iter()
            .map(|mm| mm * 1e-3)
            .collect();
        drag_x0(h, &values, 0.11e-3);
    });
}

/// Eight ghosts `ratio` times the run shown (x0 = 90 µm, a plant that decays at v = 1 %),
/// shown in the 3D view, the projections and the time plots, hold little ([`holds_little`]).
fn ghosts_times_the_view_hold_little(ratio: f64) {
    holds_little(|h| {
        let s = *h.state().session().bench().settings();
        h.state_mut()
            .session_mut()
            .set_settings(Settings { v: 0.01, ..s });
        let x0 = 0.09e-3;
        let values: Vec<f64> = (0..9)
            .map(|i| ratio * x0 * (1.0 - 0.02 * f64::from(i)))
            .collect();
        drag_x0(h, &values, x0);
        for tab in [Tab::Projections, Tab::Both, Tab::Phase] {
            h.state_mut().session_mut().view_mut().set_tab(tab);
            settle(h);
        }
    });
}

/// Contract: eight ghosts 1,000× the run shown hold less than [`BOUND`] above the idle
/// app (a segment of such a ghost spans more voxels than the thinning looks into).
#[test]
fn eight_ghosts_a_thousand_times_the_view_hold_little() {
    ghosts_times_the_view_hold_little(1000.0);
}

/// Contract: eight ghosts 100× the run shown, the worst of sizes for the thinning at the
/// view's own resolution (every segment's inside marked voxel by voxel), hold less than
/// [`BOUND`] above the idle app. (Before the ghosts' level of detail, 102.5 MB.)
#[test]
fn eight_ghosts_a_hundred_times_the_view_hold_little() {
    ghosts_times_the_view_hold_little(100.0);
}
