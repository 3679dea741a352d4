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
        /// Dotted name of the offending key (e.g. `solver.dt`), where the parser points at one.
        field: Option<String>,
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
    /// The run was stopped before its numbers went non-finite or unphysical.
    #[error("{0}")]
    Unstable(Instability),
    /// The solver's thread pool could not be built.
    #[error("solver.threads: could not start a thread pool: {0}")]
    ThreadPool(String),
}

/// What made the solver stop a run (NaN/Inf, energy growth, bar strain, rigid bars that do not
/// converge), where, and a time step that should work (fields in alphabetical order: the
/// summary's JSON keys come out sorted).
#[derive(Clone, Debug, PartialEq, serde::Serialize, thiserror::Error)]
#[error("unstable at step {step} (t = {time:.6e} s), {element}: {what}{}", remedy(.what, *.suggested_dt))]
pub struct Instability {
    /// The worst element, e.g. `bar 17` or `particle 3`.
    pub element: String,
    /// Step at which it was detected.
    pub step: u64,
    /// A time step that should be stable: min(dt_safety × critical step, Δt/2), s.
    pub suggested_dt: f64,
    /// Simulated time of that step, s.
    pub time: f64,
    /// What was detected, with the numbers.
    pub what: String,
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The dotted scene field the error names, if it names one.
    pub fn field(&self) -> Option<&str> {
        match self {
            Error::InvalidField { field, .. } => Some(field),
            Error::SceneSyntax { field, .. } => field.as_deref(),
            _ => None,
        }
    }

    /// An [`Error::InvalidField`] from displayable parts.
    pub fn invalid(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidField {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// What to try after an instability: the generic knobs (a smaller Δt, more mass scaling, rigid
/// bars), unless the detector's message already says what to change (it then contains "; use").
fn remedy(what: &str, suggested_dt: f64) -> String {
    if what.contains("; use ") {
        String::new()
    } else {
        format!("; try solver.dt = {suggested_dt:.3e} s (or \"auto\"), more mass_scaling, or bars = \"rigid\"")
    }
}
