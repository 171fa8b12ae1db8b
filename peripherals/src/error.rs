//! Typed errors for bad physical input or images.

use thiserror::Error;

/// What can go wrong when the outside world hands a device bad data.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PeripheralError {
    /// A probability outside [0, 1] (or NaN).
    #[error("bit error probability must be within [0, 1], got {0}")]
    BadProbability(f64),
    /// An EEPROM image of the wrong size.
    #[error("EEPROM image must be exactly {expected} bytes, got {got}")]
    ImageSize { expected: usize, got: usize },
    /// A physical quantity that is not a finite number or is out of its range.
    #[error("{what} must be finite and within {range}, got {value}")]
    BadQuantity { what: &'static str, range: &'static str, value: f64 },
}
