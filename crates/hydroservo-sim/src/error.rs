//! The one error type of the core: bad input, said clearly.

/// Why the core refused a request. Every variant names the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A parameter is NaN or infinite.
    #[error("{name} must be a finite number, got {value}")]
    NotFinite {
        /// Parameter name as the user knows it.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is outside its valid range.
    #[error("{name} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Parameter name as the user knows it.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the valid range is, in words.
        expected: &'static str,
    },
    /// The request is inconsistent (for example ζ given for a second-order loop).
    #[error("{0}")]
    Invalid(String),
}

impl SimError {
    /// Checks that `value` is finite and satisfies `ok`, naming the parameter otherwise
    /// (the session checks its settings with it too).
    ///
    /// # Errors
    /// [`SimError::NotFinite`] or [`SimError::OutOfRange`], naming `name`.
    pub fn check(
        name: &'static str,
        value: f64,
        ok: impl FnOnce(f64) -> bool,
        expected: &'static str,
    ) -> Result<f64, Self> {
        if !value.is_finite() {
            return Err(Self::NotFinite { name, value });
        }
        if !ok(value) {
            return Err(Self::OutOfRange {
                name,
                value,
                expected,
            });
        }
        Ok(value)
    }

    /// Checks that `value` is finite and strictly positive.
    pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::check(name, value, |v| v > 0.0, "must be > 0")
    }
}
