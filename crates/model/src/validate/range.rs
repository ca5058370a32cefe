//! The one range type of the validation: every bounded check of the file takes an [`AllowedRange`]
//! (shaped like the slosh crate's), so no check passes an inclusiveness flag as a bare `bool`.

use super::readable;
use std::fmt;

/// An interval of allowed values; `Display` is the bracket notation of the error messages, e.g.
/// `(0, 50]`, `[1, 10]`, `[-3.2, 3.2]` (ends written by [`readable`], an infinite upper end as `∞)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AllowedRange {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
}

impl AllowedRange {
    /// The closed interval [min, max].
    pub const fn closed(min: f64, max: f64) -> Self {
        AllowedRange {
            min,
            max,
            min_inclusive: true,
            max_inclusive: true,
        }
    }

    /// The interval (min, max].
    pub const fn open_closed(min: f64, max: f64) -> Self {
        AllowedRange {
            min,
            max,
            min_inclusive: false,
            max_inclusive: true,
        }
    }

    /// The symmetric closed interval [−bound, bound].
    pub const fn symmetric(bound: f64) -> Self {
        AllowedRange::closed(-bound, bound)
    }

    /// Whether `value` lies in the range; NaN and infinities never do.
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.min_inclusive {
            value >= self.min
        } else {
            value > self.min
        };
        let below = if self.max_inclusive {
            value <= self.max
        } else {
            value < self.max
        };
        value.is_finite() && above && below
    }

    /// Whether a count lies in the range (counts are exact in an f64 far beyond any limit here).
    pub fn contains_count(&self, count: usize) -> bool {
        self.contains(count as f64)
    }

    /// Whether a finite `value` lies above the range: a unit mistake rather than a wrong number.
    pub fn is_above(&self, value: f64) -> bool {
        value.is_finite() && !self.contains(value) && value >= self.max
    }
}

impl fmt::Display for AllowedRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_inclusive { '[' } else { '(' };
        write!(f, "{open}{}, ", readable(self.min))?;
        if self.max >= f64::MAX {
            f.write_str("∞)")
        } else {
            let close = if self.max_inclusive { ']' } else { ')' };
            write!(f, "{}{close}", readable(self.max))
        }
    }
}
