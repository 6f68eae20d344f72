//! Independent items computed on every core natively, in order.
//!
//! Natively [`map`] runs on rayon's current pool: all the machine's cores by default,
//! the pool a caller installs otherwise (the CLI's `--threads N`, the Python package's
//! `threads=`). The page runs the items one after another on its one thread and compiles
//! no thread pool. Each item is computed alone from its inputs, so the results, and what
//! is printed of them, are the same bit for bit on any number of threads.

/// `f` of every item, in the items' order.
#[cfg(not(target_arch = "wasm32"))]
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    use rayon::prelude::*;
    items.par_iter().map(f).collect()
}

/// `f` of every item, in the items' order (one after another in the page).
#[cfg(target_arch = "wasm32")]
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    items.iter().map(f).collect()
}

/// `f` of every item, taken by value, in the items' order (for items that move to a
/// thread but are not shared: a copy of a cache each).
#[cfg(not(target_arch = "wasm32"))]
pub fn map_owned<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync + Send) -> Vec<R> {
    use rayon::prelude::*;
    items.into_par_iter().map(f).collect()
}

/// `f` of every item, taken by value, in the items' order (one after another in the page).
#[cfg(target_arch = "wasm32")]
pub fn map_owned<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync + Send) -> Vec<R> {
    items.into_iter().map(f).collect()
}

/// Runs `work` on a pool of `threads` threads (`None`: rayon's default, every core, or
/// `RAYON_NUM_THREADS`); every [`map`] inside it uses that pool.
#[cfg(not(target_arch = "wasm32"))]
pub fn with_threads<R: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> R + Send,
) -> Result<R, ThreadsError> {
    match threads {
        None => Ok(work()),
        Some(0) => Err(ThreadsError::Zero),
        Some(n) if n > MAX_THREADS => Err(ThreadsError::TooMany(n)),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| ThreadsError::Pool(e.to_string()))?;
            Ok(pool.install(work))
        }
    }
}

/// Most threads a caller may ask for.
pub const MAX_THREADS: usize = 1024;

/// Why a pool of threads was not made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ThreadsError {
    /// Zero threads were asked for.
    #[error("threads = 0: expected at least one thread")]
    Zero,
    /// More than [`MAX_THREADS`] were asked for.
    #[error("threads = {0}: expected at most 1024 threads")]
    TooMany(usize),
    /// The system refused the threads.
    #[error("cannot start the threads: {0}")]
    Pool(String),
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn map_keeps_the_order_on_any_pool() {
        let items: Vec<u64> = (0..1000).collect();
        let square = |x: &u64| x * x;
        let serial: Vec<u64> = items.iter().map(square).collect();
        for threads in [1, 2, 3, 7] {
            let par = with_threads(Some(threads), || map(&items, square));
            assert_eq!(par, Ok(serial.clone()), "{threads} threads");
        }
    }

    #[test]
    fn map_runs_on_the_pool_it_is_given() {
        let items: Vec<u8> = vec![0; 64];
        let seen = with_threads(Some(3), || map(&items, |_| rayon::current_thread_index()))
            .unwrap_or_default();
        assert!(seen.iter().all(|i| i.is_some_and(|i| i < 3)), "{seen:?}");
        let in_pool = with_threads(Some(3), rayon::current_num_threads);
        assert_eq!(in_pool, Ok(3));
    }

    #[test]
    fn bad_thread_counts_are_refused_by_name() {
        assert_eq!(with_threads(Some(0), || 1), Err(ThreadsError::Zero));
        assert_eq!(
            with_threads(Some(5000), || 1),
            Err(ThreadsError::TooMany(5000))
        );
    }
}
