//! The crate's error type: every bad input is reported here with the field and the value, instead
//! of failing deep inside a system.

use core::fmt;

use bevy::math::Vec2;

/// An invalid value given to `bevy_ips`: a configuration field, a pool capacity, an emitter rate, a
/// rule that names a system that does not exist, ...
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum IpsError {
    /// A numeric field that must be finite and strictly positive was not.
    NotPositive {
        /// Which field, e.g. `"IpsConfig::cell_size"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// A numeric field that must be finite and `>= 0` was negative.
    Negative {
        /// Which field, e.g. `"ReactionRule::partners weight"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// A numeric field that must be finite was not (NaN or infinite).
    NotFinite {
        /// Which field, e.g. `"Emitter::position"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// A numeric field above the largest value the crate accepts (e.g. a capacity beyond what
    /// its `u32` indices hold, an emission rate no pool could take).
    TooLarge {
        /// Which field, e.g. `"ParticlePool::capacity"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The largest value accepted.
        max: f64,
    },
    /// Storage for a value could not be reserved (the allocation was refused).
    OutOfMemory {
        /// Which field, e.g. `"ParticlePool::capacity"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The bytes it needed.
        bytes: f64,
    },
    /// A setting that cannot be used together with the others.
    Unsupported {
        /// Which field, e.g. `"ReactionRule::partner_outcome"`.
        field: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A range whose minimum is above its maximum.
    EmptyRange {
        /// Which field, e.g. `"ParticleTemplate::lifetime"`.
        field: &'static str,
        /// The minimum that was given.
        min: f64,
        /// The maximum that was given.
        max: f64,
    },
    /// World bounds with no area.
    EmptyBounds,
    /// The cell size is so small for the bounds that the grid would have more cells than
    /// `config::MAX_CELLS` (or more than `config::MAX_AXIS_CELLS` a side).
    TooManyCells {
        /// The cell size asked for.
        cell_size: f32,
        /// The bounds' size.
        bounds: Vec2,
    },
    /// A rule or a query named a particle system that does not exist.
    UnknownSystem {
        /// Who asked, e.g. the rule's name.
        context: String,
        /// The system name that was not found.
        name: String,
    },
    /// A rule index past the end of the rules.
    UnknownRule {
        /// The index given.
        index: usize,
        /// How many rules there are.
        len: usize,
    },
    /// Two particle systems share one name, so rules that name it would be ambiguous.
    DuplicateSystem {
        /// The shared name.
        name: String,
    },
    /// A field's parameter was bad: `error` says which and why.
    InField {
        /// The field's name.
        name: String,
        /// What was wrong.
        error: Box<IpsError>,
    },
}

impl fmt::Display for IpsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IpsError::NotPositive { field, value } => write!(
                f,
                "bevy_ips: {field} must be finite and greater than zero, got {value}"
            ),
            IpsError::Negative { field, value } => {
                write!(f, "bevy_ips: {field} must be zero or more, got {value}")
            }
            IpsError::NotFinite { field, value } => {
                write!(f, "bevy_ips: {field} must be finite, got {value}")
            }
            IpsError::TooLarge { field, value, max } => {
                write!(f, "bevy_ips: {field} must be at most {max}, got {value}")
            }
            IpsError::OutOfMemory {
                field,
                value,
                bytes,
            } => write!(
                f,
                "bevy_ips: {field} {value} needs {:.1} MiB, which could not be reserved",
                bytes / (1024.0 * 1024.0)
            ),
            IpsError::Unsupported { field, reason } => {
                write!(f, "bevy_ips: {field} is not allowed here: it {reason}")
            }
            IpsError::EmptyRange { field, min, max } => write!(
                f,
                "bevy_ips: {field} must have min <= max (both finite), got {min}..{max}"
            ),
            IpsError::EmptyBounds => write!(
                f,
                "bevy_ips: IpsConfig::bounds must be finite with min < max on both axes"
            ),
            IpsError::TooManyCells { cell_size, bounds } => write!(
                f,
                "bevy_ips: IpsConfig::cell_size {cell_size} is too small for bounds of size \
                 {bounds}: the grid would exceed {} cells ({} a side)",
                crate::math::MAX_CELLS,
                crate::math::MAX_AXIS_CELLS
            ),
            IpsError::UnknownSystem { context, name } => write!(
                f,
                "bevy_ips: {context} names the particle system '{name}', which does not exist"
            ),
            IpsError::UnknownRule { index, len } => write!(
                f,
                "bevy_ips: there is no reaction rule {index} (there are {len})"
            ),
            IpsError::DuplicateSystem { name } => write!(
                f,
                "bevy_ips: two particle systems are named '{name}'; system names must be unique"
            ),
            IpsError::InField { name, error } => {
                let inner = error.to_string();
                let inner = inner.strip_prefix("bevy_ips: ").unwrap_or(&inner);
                write!(f, "bevy_ips: field '{name}': {inner}")
            }
        }
    }
}

impl std::error::Error for IpsError {}

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), IpsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(IpsError::NotPositive { field, value })
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f32) -> Result<(), IpsError> {
    finite(field, value as f64)?;
    if value < 0.0 {
        return Err(IpsError::Negative {
            field,
            value: value as f64,
        });
    }
    Ok(())
}

/// Checks that `value` is finite and at most `max`.
pub(crate) fn at_most(field: &'static str, value: f64, max: f64) -> Result<(), IpsError> {
    finite(field, value)?;
    if value > max {
        return Err(IpsError::TooLarge { field, value, max });
    }
    Ok(())
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), IpsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(IpsError::NotFinite { field, value })
    }
}
