//! The crate's one error type: every message names the bad field or element and what would fix it.

use std::path::PathBuf;

/// Everything that can go wrong between a scene file and a finished run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene or output file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The scene file is not valid TOML or has a key or type the scene does not know.
    #[error("{path}: {message}")]
    SceneSyntax {
        /// The scene file.
        path: PathBuf,
        /// Parser message, with the line and the offending key.
        message: String,
    },
    /// A scene value is out of its physical range.
    #[error("scene field `{field}` = {value}: {reason}")]
    InvalidField {
        /// Dotted name of the field, e.g. `material.thickness`.
        field: String,
        /// The rejected value as written.
        value: String,
        /// Why it is rejected and what would be accepted.
        reason: String,
    },
    /// A generated or imported pattern is not a valid crease pattern.
    #[error("pattern: {0}")]
    InvalidPattern(String),
    /// The run stopped because the state stopped being finite.
    #[error("unstable at step {step} (t = {time:.6e} s): {what}; try a smaller solver.dt (below {suggested_dt:.3e} s) or more mass_scaling")]
    Unstable {
        /// Step at which non-finite values were detected.
        step: u64,
        /// Simulated time of that step, s.
        time: f64,
        /// The first bad element or particle.
        what: String,
        /// A time step that should be stable, s.
        suggested_dt: f64,
    },
    /// The solver's thread pool could not be built.
    #[error("solver.threads: could not start a thread pool: {0}")]
    ThreadPool(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::InvalidField`] from displayable parts.
    pub fn field(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidField {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
