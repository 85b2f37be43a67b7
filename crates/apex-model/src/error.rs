//! Errors of the model crate: bad parameters, unreadable car files,
//! unknown model names.

/// Everything that can go wrong while setting up a model. Evaluations never
/// return errors: a point outside the domain of the equations yields
/// non-finite outputs (see [`crate::vehicle`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter has a physically impossible value.
    #[error("invalid parameter {field} = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the field, e.g. `chassis.mass_kg`.
        field: String,
        /// The offending value.
        value: f64,
        /// What is required of it.
        reason: String,
    },
    /// A car description could not be parsed (unknown or missing field,
    /// unknown `type`, wrong value type); the message names the field and
    /// the line.
    /// (The TOML error is part of the message, not a `source()`, so that
    /// `anyhow`'s `{:#}` does not print it twice; likewise the OS error of
    /// [`ModelError::Io`].)
    #[error("car description{}: {error}", origin.as_ref().map(|p| format!(" {p}")).unwrap_or_default())]
    Parse {
        /// The file, when read from one.
        origin: Option<String>,
        /// The TOML error (with line and column).
        error: toml::de::Error,
    },
    /// A field of a car description's component table could not be read:
    /// [`crate::locate`] found it where toml pointed at the table only.
    #[error(
        "car description{}, line {}, column {}: `{}`{}: {}",
        origin.as_ref().map(|p| format!(" {p}")).unwrap_or_default(),
        at.line,
        at.column,
        at.field,
        at.variant.as_ref().map(|v| format!(" ({v})")).unwrap_or_default(),
        at.message
    )]
    Field {
        /// The file, when read from one.
        origin: Option<String>,
        /// The field, its position and what is wrong.
        at: crate::locate::FieldError,
    },
    /// A car could not be written as TOML.
    #[error("writing the car as TOML: {0}")]
    Serialize(#[from] toml::ser::Error),
    /// A car file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// An unknown homotopy stage name (e.g. in [`crate::Stage::parse`]).
    #[error("unknown homotopy stage `{name}`, expected one of: {valid}")]
    UnknownStage {
        /// The name given.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// An unknown model name (e.g. in [`crate::ModelChoice::parse`]).
    #[error("unknown model `{name}`, expected one of: {valid}")]
    UnknownModel {
        /// The name given.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// Bad input to the quasi-steady-state lap.
    #[error("quasi-steady-state lap: {0}")]
    Qss(String),
}

impl ModelError {
    /// Shorthand for [`ModelError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: f64, reason: impl Into<String>) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value,
            reason: reason.into(),
        }
    }
}

/// Checks used by the `validate` methods of the parameter structs.
pub(crate) mod check {
    use super::ModelError;

    /// `value` must be finite and `> 0`.
    pub fn positive(section: &str, name: &str, value: f64) -> Result<(), ModelError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(ModelError::invalid(
                format!("{section}.{name}"),
                value,
                "must be finite and positive",
            ))
        }
    }

    /// `value` must be finite and `>= 0`.
    pub fn non_negative(section: &str, name: &str, value: f64) -> Result<(), ModelError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(ModelError::invalid(
                format!("{section}.{name}"),
                value,
                "must be finite and non-negative",
            ))
        }
    }

    /// An efficiency: `0 < value <= 1`.
    pub fn efficiency(section: &str, name: &str, value: f64) -> Result<(), ModelError> {
        if value.is_finite() && value > 0.0 && value <= 1.0 {
            Ok(())
        } else {
            Err(ModelError::invalid(
                format!("{section}.{name}"),
                value,
                "an efficiency must lie in (0, 1]",
            ))
        }
    }

    /// A fraction: `lo <= value <= hi` (closed interval).
    pub fn within(
        section: &str,
        name: &str,
        value: f64,
        lo: f64,
        hi: f64,
    ) -> Result<(), ModelError> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(())
        } else {
            Err(ModelError::invalid(
                format!("{section}.{name}"),
                value,
                format!("must lie in [{lo}, {hi}]"),
            ))
        }
    }
}
