//! Parameter validation shared by every model: [`Range`] checks a value against its valid range,
//! [`ParamError`] names the parameter, the offending value and what is valid.

use std::fmt;

/// A parameter outside its valid range (or a combination that cannot run).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name in the FMU contract (`phi`, `K`, …).
    pub name: &'static str,
    /// The offending value, as text (numbers, or an enumeration literal).
    pub value: String,
    /// What is valid, in words (`0 < phi <= 0.5`).
    pub valid: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter {} = {} is invalid; valid: {}",
            self.name, self.value, self.valid
        )
    }
}

impl std::error::Error for ParamError {}

/// Checks `lo < x <= hi` style ranges and finiteness in one place.
pub struct Range {
    pub name: &'static str,
    pub lo: f64,
    pub lo_inclusive: bool,
    pub hi: f64,
    pub hi_inclusive: bool,
}

impl Range {
    pub const fn positive(name: &'static str) -> Self {
        Self {
            name,
            lo: 0.0,
            lo_inclusive: false,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
    }
    pub const fn non_negative(name: &'static str) -> Self {
        Self {
            name,
            lo: 0.0,
            lo_inclusive: true,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
    }

    pub fn describe(&self) -> String {
        let lo = if self.lo_inclusive { "<=" } else { "<" };
        let hi = if self.hi_inclusive { "<=" } else { "<" };
        if self.hi.is_infinite() {
            format!("{} {lo} {} (finite)", self.lo, self.name)
        } else {
            format!("{} {lo} {} {hi} {}", self.lo, self.name, self.hi)
        }
    }

    pub fn check(&self, x: f64) -> Result<(), ParamError> {
        let above = if self.lo_inclusive {
            x >= self.lo
        } else {
            x > self.lo
        };
        let below = if self.hi_inclusive {
            x <= self.hi
        } else {
            x < self.hi
        };
        if x.is_finite() && above && below {
            Ok(())
        } else {
            Err(ParamError {
                name: self.name,
                value: format!("{x}"),
                valid: self.describe(),
            })
        }
    }
}
