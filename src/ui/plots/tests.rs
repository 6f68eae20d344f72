//! Contract of the time plots' series cache: a series is computed once per run and view, and a changed run or zoom recomputes it.

use super::*;
use crate::session::{Run, Settings};

/// Contract: the ghosts' series the cache lends are those of the ghosts kept now, in
/// their order, whichever came and went since (each as a fresh cache makes them), and a
/// ghost that stays keeps its series, not made again (the same buffer).
#[test]
fn ghost_series_follow_the_ghosts() {
    let base = Settings::from_query(
        "order=3&h=2e-5&v=0.01&x0=1e-4&duration=0.05",
        &Settings::default(),
    )
    .unwrap();
    let mut run = Run::new(base);
    run.run_to_end();
    let mut ghosts = Ghosts::default();
    ghosts.set_dragging(true);
    let mut cache = PlotCache::default();
    let window = (0.0, 0.05);
    let mut buffers: Vec<*const PlotPoint> = Vec::new();
    for i in 0..12 {
        ghosts.replaced(&run);
        let s = Settings {
            v: 0.006 + 0.0005 * f64::from(i),
            ..base
        };
        run.restart(s);
        run.run_to_end();
        let (_, kept) = cache.frame(&run, &ghosts, window, 200);
        let now: Vec<*const PlotPoint> = kept.iter().map(|g| g[0].as_ptr()).collect();
        let kept: Vec<[Series; 3]> = kept.to_vec();
        let mut fresh = PlotCache::default();
        let (_, fresh) = fresh.frame(&run, &ghosts, window, 200);
        assert_eq!(kept.len(), ghosts.len());
        assert!(
            kept == fresh,
            "after ghost {i}, the kept series differ from fresh ones"
        );
        // The oldest is dropped once there are MAX_GHOSTS; the others stay, moved up.
        let dropped = buffers.len() + 1 - now.len();
        assert_eq!(now[..now.len() - 1], buffers[dropped..], "after ghost {i}");
        buffers = now;
    }
    assert_eq!(ghosts.len(), crate::session::motion::MAX_GHOSTS);
}
