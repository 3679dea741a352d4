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
    /// The tangent stiffness of a state could not be built or used (the message says why).
    #[error("tangent stiffness: {0}")]
    Stiffness(String),
    /// A design file's value is out of range or inconsistent (the dotted key is named).
    #[error("design field `{field}` = {value}: {reason}")]
    InvalidDesign {
        /// Dotted name of the key, e.g. `target.radius`.
        field: String,
        /// The rejected value as written.
        value: String,
        /// Why it is rejected and what would be accepted.
        reason: String,
    },
    /// An inverse design could not be carried out (the message says why).
    #[error("design: {0}")]
    Design(String),
    /// A long computation was stopped by the user (Ctrl-C or a progress callback).
    #[error("{0}")]
    Interrupted(String),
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
            Error::InvalidField { field, .. } | Error::InvalidDesign { field, .. } => Some(field),
            Error::SceneSyntax { field, .. } => field.as_deref(),
            _ => None,
        }
    }

    /// An [`Error::InvalidDesign`] from displayable parts.
    pub fn invalid_design(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidDesign {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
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

/// `n` and the noun in the number it takes: "1 step", "2 steps", "0 steps".
pub fn count(n: u64, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}

/// A deserialiser's message (serde through TOML, JSON or Python) in the scene's terms: the Rust
/// types it names (`u32`, `f64`, `usize`, `struct Material`, `a sequence`, untagged enums)
/// become what a scene file can hold, and "invalid type: F, expected E" becomes "expected E,
/// found F": ``invalid value: integer `-1`, expected u32`` reads "expected a whole number >= 0,
/// found -1". Other messages pass through unchanged.
pub fn in_user_terms(message: &str) -> String {
    let message = message.trim();
    for label in ["invalid type: ", "invalid value: "] {
        if let Some(at) = message.find(label) {
            let (prefix, rest) = (&message[..at], &message[at + label.len()..]);
            if let Some((found, expected)) = rest.split_once(", expected ") {
                // serde_json appends the position: " at line 3 column 9".
                let (expected, tail) = match expected.find(" at line ") {
                    Some(p) => expected.split_at(p),
                    None => (expected, ""),
                };
                return format!(
                    "{prefix}expected {}, found {}{tail}",
                    expected_in_user_terms(expected, found),
                    found_in_user_terms(found)
                );
            }
        }
    }
    // TOML's word for a name (`kind = 1` where `kind = "resch"` belongs).
    if let Some(at) = message.find("wanted string or table") {
        return format!("{}expected a name in quotes", &message[..at]);
    }
    if let Some(at) = message.find("data did not match any variant of untagged enum ") {
        let name = message[at..].rsplit(' ').next().unwrap_or("");
        let wanted = match name {
            "OneOrMany" => "expected one value or an array of values",
            "OrAuto" => "expected a number or \"auto\"",
            _ => "expected a value of another form",
        };
        return format!("{}{wanted}", &message[..at]);
    }
    message.to_string()
}

/// What serde's `expected` part asks for, in a scene's terms; `found` tells a too large whole
/// number from a negative or fractional one.
fn expected_in_user_terms(expected: &str, found: &str) -> String {
    let whole_found = found.strip_prefix("integer `").is_some_and(|v| !v.starts_with('-'));
    let unsigned = |max: u64| {
        if whole_found {
            format!("a whole number <= {max}")
        } else {
            "a whole number >= 0".to_string()
        }
    };
    let signed = |min: i64, max: i64| format!("a whole number from {min} to {max}");
    match expected {
        "u8" => unsigned(u8::MAX.into()),
        "u16" => unsigned(u16::MAX.into()),
        "u32" => unsigned(u32::MAX.into()),
        "u64" | "usize" | "u128" => unsigned(u64::MAX),
        "i8" => signed(i8::MIN.into(), i8::MAX.into()),
        "i16" => signed(i16::MIN.into(), i16::MAX.into()),
        "i32" => signed(i32::MIN.into(), i32::MAX.into()),
        "i64" | "isize" | "i128" => "a whole number".to_string(),
        "f32" | "f64" => "a number".to_string(),
        "a boolean" => "true or false".to_string(),
        "a string" | "a borrowed string" | "path string" => "text in quotes".to_string(),
        "a character" => "one character in quotes".to_string(),
        "a sequence" => "an array".to_string(),
        "a map" => "a table".to_string(),
        "option" => "a value".to_string(),
        "unit" => "no value".to_string(),
        e if e.starts_with("struct ") => "a table".to_string(),
        e if e.starts_with("enum ") => "a name in quotes".to_string(),
        e => e.to_string(),
    }
}

/// What serde's `found` part (its `Unexpected` value) names, in a scene's terms.
fn found_in_user_terms(found: &str) -> String {
    let quoted = |prefix: &str| {
        found
            .strip_prefix(prefix)
            .and_then(|v| v.strip_suffix('`'))
            .map(str::to_string)
    };
    if let Some(v) = quoted("integer `")
        .or_else(|| quoted("floating point `"))
        .or_else(|| quoted("boolean `"))
    {
        return v;
    }
    if let Some(v) = found.strip_prefix("string ") {
        return v.to_string();
    }
    match found {
        "sequence" => "an array".to_string(),
        "map" => "a table".to_string(),
        "unit value" => "no value".to_string(),
        "Option value" => "a value".to_string(),
        f => f.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::{count, in_user_terms};

    #[test]
    fn counts_take_the_noun_in_their_number() {
        assert_eq!(count(1, "pass", "passes"), "1 pass");
        assert_eq!(count(0, "pass", "passes"), "0 passes");
        assert_eq!(count(2, "step", "steps"), "2 steps");
    }

    /// Serde's wordings for the scene's value types, as TOML and JSON deliver them.
    #[test]
    fn rust_type_names_become_what_a_scene_holds() {
        for (serde, user) in [
            (
                "invalid value: integer `-1`, expected u32",
                "expected a whole number >= 0, found -1",
            ),
            (
                "invalid type: floating point `2.5`, expected u32",
                "expected a whole number >= 0, found 2.5",
            ),
            (
                "invalid value: integer `5000000000`, expected u32",
                "expected a whole number <= 4294967295, found 5000000000",
            ),
            (
                "invalid type: string \"three\", expected usize",
                "expected a whole number >= 0, found \"three\"",
            ),
            (
                "invalid type: string \"x\", expected f64",
                "expected a number, found \"x\"",
            ),
            (
                "invalid type: integer `1`, expected a boolean",
                "expected true or false, found 1",
            ),
            (
                "invalid type: integer `1`, expected struct Material",
                "expected a table, found 1",
            ),
            (
                "invalid type: sequence, expected f64 at line 1 column 12",
                "expected a number, found an array at line 1 column 12",
            ),
            (
                "data did not match any variant of untagged enum OneOrMany",
                "expected one value or an array of values",
            ),
            ("wanted string or table", "expected a name in quotes"),
            ("unknown field `dtt`", "unknown field `dtt`"),
        ] {
            assert_eq!(in_user_terms(serde), user, "{serde}");
        }
    }
}
