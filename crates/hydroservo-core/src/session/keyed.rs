//! The one caching rule of the session layer: a value kept with the key it was computed
//! for, and computed again when asked for under another key.

/// A value and the key it was computed for (the settings, the physical data…).
///
/// ```
/// use hydroservo_core::session::keyed::Keyed;
/// let mut squares = Keyed::default();
/// let mut calls = 0;
/// for k in [3, 3, 4] {
///     let v = *squares.get_or_compute(k, || {
///         calls += 1;
///         k * k
///     });
///     assert_eq!(v, k * k);
/// }
/// assert_eq!(calls, 2, "the second 3 was kept");
/// ```
#[derive(Debug, Clone)]
pub struct Keyed<K, T> {
    slot: Option<(K, T)>,
}

impl<K, T> Default for Keyed<K, T> {
    fn default() -> Self {
        Self { slot: None }
    }
}

impl<K: PartialEq, T> Keyed<K, T> {
    /// The value for `key`: the one kept if it was computed for `key`, else `make()`,
    /// which is then kept.
    pub fn get_or_compute(&mut self, key: K, make: impl FnOnce() -> T) -> &mut T {
        if self.slot.as_ref().is_some_and(|(k, _)| *k != key) {
            self.slot = None;
        }
        &mut self.slot.get_or_insert_with(|| (key, make())).1
    }

    /// The value kept, if it was computed for `key`.
    pub fn get(&self, key: &K) -> Option<&T> {
        self.slot.as_ref().filter(|(k, _)| k == key).map(|(_, t)| t)
    }

    /// The value kept, whatever key it was computed for.
    pub fn value(&self) -> Option<&T> {
        self.slot.as_ref().map(|(_, t)| t)
    }

    /// Forgets the value.
    pub fn clear(&mut self) {
        self.slot = None;
    }
}
