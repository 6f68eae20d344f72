//! Computations of many independent items advanced a budget at a time, one step per
//! frame, so that a frame never waits for a whole sweep ([`Progressive`]); the budget of a
//! step is a count of items or a time ([`Budget`]). The analysis views' studies
//! ([`super::studies`]) and the pinned runs are built on it.

use std::sync::Arc;

/// How much work one step of a [`Progressive`] may do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Most items per step.
    pub items: usize,
    /// Wall-clock time per step (s) after which no new item is started (`None`: no limit).
    pub seconds: Option<f64>,
}

impl Budget {
    /// At most `n` items per step, whatever the time.
    pub fn items(n: usize) -> Self {
        Self {
            items: n.max(1),
            seconds: None,
        }
    }

    /// About `seconds` of work per step (at least one item).
    pub fn time(seconds: f64) -> Self {
        Self {
            items: usize::MAX,
            seconds: Some(seconds),
        }
    }
}

/// A computation of `n` independent items, advanced a budget at a time (one step per
/// frame), cancellable, whose result is the items in order.
pub struct Progressive<T> {
    f: Arc<dyn Fn(usize) -> T + Send + Sync>,
    n: usize,
    done: Vec<T>,
    cancelled: bool,
}

impl<T> Progressive<T> {
    /// `n` items, item `i` computed by `f(i)`.
    pub fn new(n: usize, f: impl Fn(usize) -> T + Send + Sync + 'static) -> Self {
        Self {
            f: Arc::new(f),
            n,
            done: Vec::with_capacity(n),
            cancelled: false,
        }
    }

    /// Computes items until the budget is spent or all are done; returns how many it did.
    pub fn step(&mut self, budget: Budget) -> usize {
        let start = web_time::Instant::now();
        let mut count = 0;
        while !self.finished() && count < budget.items {
            if count > 0
                && budget
                    .seconds
                    .is_some_and(|s| start.elapsed().as_secs_f64() >= s)
            {
                break;
            }
            let i = self.done.len();
            self.done.push((self.f)(i));
            count += 1;
        }
        count
    }

    /// Runs to the end in one go.
    pub fn run_to_end(&mut self) {
        self.step(Budget::items(usize::MAX));
    }

    /// Runs to the end with the items left computed on every core of the current pool
    /// ([`crate::parallel`]); the results are [`Progressive::run_to_end`]'s, in order.
    /// Natively only: the page steps its jobs a frame at a time.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn run_to_end_parallel(&mut self)
    where
        T: Send,
    {
        if self.finished() {
            return;
        }
        let left: Vec<usize> = (self.done.len()..self.n).collect();
        let f = &self.f;
        let made = crate::parallel::map(&left, |&i| f(i));
        self.done.extend(made);
    }

    /// Stops the computation: no further item is computed.
    pub fn cancel(&mut self) {
        self.cancelled = true;
    }

    /// Cancelled before the end.
    pub fn cancelled(&self) -> bool {
        self.cancelled && self.done.len() < self.n
    }

    /// All items are done, or the computation was cancelled.
    pub fn finished(&self) -> bool {
        self.cancelled || self.done.len() >= self.n
    }

    /// Fraction done, in [0, 1].
    pub fn progress(&self) -> f32 {
        if self.n == 0 {
            1.0
        } else {
            self.done.len() as f32 / self.n as f32
        }
    }

    /// The items computed so far, in order.
    pub fn results(&self) -> &[T] {
        &self.done
    }

    /// How many items in all.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No items at all.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: stepping with a budget of k items does at most k per step, finishes in
    /// ⌈n/k⌉ steps, and gives the one-shot result; cancel stops it.
    #[test]
    fn progressive_respects_its_budget() {
        let mut p = Progressive::new(10, |i| i * i);
        let mut steps = 0;
        while !p.finished() {
            let did = p.step(Budget::items(3));
            assert!(did <= 3 && did > 0);
            steps += 1;
        }
        assert_eq!(steps, 4);
        let mut q = Progressive::new(10, |i| i * i);
        q.run_to_end();
        assert_eq!(p.results(), q.results());
        let mut c = Progressive::new(10, |i| i);
        c.step(Budget::items(2));
        c.cancel();
        assert_eq!(c.step(Budget::items(5)), 0);
        assert!(c.cancelled() && c.finished());
        assert_eq!(c.results().len(), 2);
    }

    /// Contract: the items left after some steps, made on a pool of threads, give the
    /// one-thread result in order.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn parallel_rest_equals_serial() {
        let item = |i: usize| (i as f64).sqrt().sin();
        let mut serial = Progressive::new(257, item);
        serial.run_to_end();
        for threads in [1, 2, 5] {
            let mut p = Progressive::new(257, item);
            p.step(Budget::items(10));
            crate::parallel::with_threads(Some(threads), || p.run_to_end_parallel())
                .unwrap_or_default();
            assert!(p.finished());
            assert_eq!(p.results(), serial.results(), "{threads} threads");
        }
    }

    /// Contract: a time budget stops starting items once spent (but always does one).
    #[test]
    fn time_budget_stops() {
        // A busy wait: the browser has no `thread::sleep`.
        let mut p = Progressive::new(1000, |_| {
            let start = web_time::Instant::now();
            while start.elapsed() < std::time::Duration::from_millis(2) {}
        });
        let did = p.step(Budget::time(0.01));
        assert!((1..50).contains(&did), "{did} items in a 10 ms budget");
    }
}
