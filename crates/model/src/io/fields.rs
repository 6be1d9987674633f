//! Field specifications: the unit and valid range of every numeric input, stated once and used
//! both by validation (`FieldSpec::check`) and by the JSON parser's error messages (a missing
//! field or a string where a number belongs still gets its unit and range).

use crate::error::{invalid, ModelError, Result};
use std::fmt;

/// The valid range of a numeric field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// `x > 0`.
    Positive,
    /// `x ≥ 0`.
    NonNegative,
    /// `lo ≤ x ≤ hi`.
    Closed(f64, f64),
    /// `lo < x ≤ hi`.
    LeftOpen(f64, f64),
    /// `lo ≤ x < hi`.
    RightOpen(f64, f64),
    /// `lo < x < hi`.
    Open(f64, f64),
    /// An integer `lo ≤ n ≤ hi`.
    Count(usize, usize),
}

impl Bound {
    /// Whether `x` (finite) is inside the range.
    pub fn contains(self, x: f64) -> bool {
        if !x.is_finite() {
            return false;
        }
        match self {
            Bound::Positive => x > 0.0,
            Bound::NonNegative => x >= 0.0,
            Bound::Closed(lo, hi) => (lo..=hi).contains(&x),
            Bound::LeftOpen(lo, hi) => x > lo && x <= hi,
            Bound::RightOpen(lo, hi) => x >= lo && x < hi,
            Bound::Open(lo, hi) => x > lo && x < hi,
            Bound::Count(lo, hi) => x.fract() == 0.0 && x >= lo as f64 && x <= hi as f64,
        }
    }
}

/// A bound value, in scientific notation when large.
fn show(x: f64) -> String {
    if x.is_infinite() {
        "∞".into()
    } else if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, hi) = match *self {
            Bound::Closed(a, b)
            | Bound::LeftOpen(a, b)
            | Bound::RightOpen(a, b)
            | Bound::Open(a, b) => (show(a), show(b)),
            _ => (String::new(), String::new()),
        };
        match *self {
            Bound::Positive => write!(f, "> 0 (finite)"),
            Bound::NonNegative => write!(f, "≥ 0 (finite)"),
            Bound::Closed(..) => write!(f, "{lo} ≤ x ≤ {hi}"),
            Bound::LeftOpen(..) => write!(f, "{lo} < x ≤ {hi}"),
            Bound::RightOpen(..) => write!(f, "{lo} ≤ x < {hi}"),
            Bound::Open(..) => write!(f, "{lo} < x < {hi}"),
            Bound::Count(lo, hi) => write!(f, "integer {lo} ≤ n ≤ {hi}"),
        }
    }
}

/// One numeric field of a configuration document.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    /// Dotted JSON path; array elements are written `[]` (e.g. `clusters[].centre_m`).
    pub path: &'static str,
    /// Physical unit (`-` for pure numbers).
    pub unit: &'static str,
    /// Valid range.
    pub bound: Bound,
}

impl FieldSpec {
    /// A new specification.
    pub const fn new(path: &'static str, unit: &'static str, bound: Bound) -> Self {
        FieldSpec { path, unit, bound }
    }

    /// Checks `value`; `path` is the concrete path (with array indices) used in the message.
    pub fn check_at(&self, path: &str, value: f64) -> Result<f64> {
        if self.bound.contains(value) {
            Ok(value)
        } else {
            Err(invalid(path, value, self.unit, self.bound.to_string()))
        }
    }

    /// Checks `value` at the specification's own path.
    pub fn check(&self, value: f64) -> Result<f64> {
        self.check_at(self.path, value)
    }

    /// Checks an integer count.
    pub fn check_count_at(&self, path: &str, value: usize) -> Result<usize> {
        self.check_at(path, value as f64).map(|_| value)
    }

    /// Builds the error for a value that is in range on its own but inconsistent with other
    /// input; `valid` replaces the generic range.
    pub fn reject_at(&self, path: &str, value: impl fmt::Display, valid: &str) -> ModelError {
        invalid(path, value, self.unit, valid)
    }
}

/// A number as a message shows it: plainly between 10⁻⁴ and 10⁶, else in exponent form
/// (`1e-300`, not three hundred zeros).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Replaces array indices by `[]`: `clusters[2].law.exponent` → `clusters[].law.exponent`.
pub fn generic_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_reject_non_finite_and_out_of_range() {
        assert!(!Bound::Positive.contains(0.0));
        assert!(!Bound::Positive.contains(f64::NAN));
        assert!(!Bound::NonNegative.contains(f64::INFINITY));
        assert!(Bound::Closed(0.5, 1.0).contains(1.0));
        assert!(!Bound::Open(0.0, 1.0).contains(1.0));
        assert!(!Bound::Count(1, 40).contains(1.5));
        assert!(Bound::Count(1, 40).contains(40.0));
    }

    #[test]
    fn message_names_field_value_unit_and_range() {
        let spec = FieldSpec::new("deck.mass_per_length_kg_m", "kg/m", Bound::Positive);
        let err = spec.check(-5.0).unwrap_err().to_string();
        assert_eq!(
            err,
            "deck.mass_per_length_kg_m = -5 [kg/m] is invalid: valid range > 0 (finite)"
        );
        assert_eq!(Bound::LeftOpen(0.0, 1e12).to_string(), "0 < x ≤ 1e12");
    }

    #[test]
    fn generic_path_strips_indices() {
        assert_eq!(
            generic_path("clusters[12].law.exponent"),
            "clusters[].law.exponent"
        );
    }
}
