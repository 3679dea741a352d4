//! Reading a scene: TOML text to a validated [`Scene`]; a syntax error names its line and key.

use super::Scene;
use crate::error::{in_user_terms, Error, Result};
use std::path::Path;

impl Scene {
    /// Reads and validates a scene file. Relative paths in it (`pattern.path`, `output.mcap`)
    /// are taken relative to the scene file's folder, so a scene runs the same from any
    /// working directory.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::parse(&text, path)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for file in [&mut scene.pattern.path, &mut scene.output.mcap].into_iter().flatten() {
            if Path::new(file.as_str()).is_relative() {
                *file = dir.join(&*file).to_string_lossy().into_owned();
            }
        }
        Ok(scene)
    }

    /// Parses and validates scene text; `path` only labels messages.
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let scene: Scene = toml::from_str(text).map_err(|e| syntax_error(text, path, &e))?;
        scene.validate()?;
        Ok(scene)
    }
}

/// The error of TOML text that does not parse into its type (a scene, a design file): the
/// message in the user's terms with "line N: `table.key`: " before it, and the key.
pub(crate) fn syntax_error(text: &str, path: &Path, e: &toml::de::Error) -> Error {
    let message = in_user_terms(e.message()).replace('\n', " ");
    let (prefix, field) = match e.span() {
        Some(span) => match missing(text, span.clone(), &message) {
            Some(f) => (format!("line {}: `{f}`: ", line_of(text, span.start)), Some(f)),
            None => locate(text, span.start, &message),
        },
        None => (String::new(), None),
    };
    Error::SceneSyntax {
        path: path.to_path_buf(),
        field,
        message: format!("{prefix}{message}"),
    }
}

/// The dotted name of the key a "missing field `key`" error is about: the parser points at the
/// table that lacks it (its header; an empty span for the top level), and a table of an array
/// (`[[crease_group]]`) is named with its index, as validation names it.
fn missing(text: &str, span: std::ops::Range<usize>, message: &str) -> Option<String> {
    let key = message.strip_prefix("missing field `")?.split('`').next()?;
    if span.is_empty() {
        return Some(key.to_string());
    }
    let header = text.get(span.start..)?.lines().next()?.trim();
    if let Some(name) = header.strip_prefix("[[").and_then(|h| h.split("]]").next()) {
        let name = name.trim();
        let index = text[..span.start]
            .lines()
            .filter(|l| {
                l.trim()
                    .strip_prefix("[[")
                    .and_then(|h| h.split("]]").next())
                    .map(str::trim)
                    == Some(name)
            })
            .count();
        Some(format!("{name}[{index}].{key}"))
    } else {
        let name = header.strip_prefix('[')?.split(']').next()?.trim();
        Some(format!("{name}.{key}"))
    }
}

/// The 1-based line of byte `offset` of `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text.get(..offset).unwrap_or(text).matches('\n').count() + 1
}

/// "line N: `table.key`: " for a byte offset into scene text, and the dotted key the offset
/// is on: that of a `key = value` line, or the name of a `[table]` header (named in the prefix
/// too unless `message` names it). A name that is not a plain dotted key (broken text) is
/// left out.
fn locate(text: &str, offset: usize, message: &str) -> (String, Option<String>) {
    let offset = offset.min(text.len());
    let line_no = line_of(text, offset);
    let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
    let table = text[..offset]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = match (line.split_once('='), table) {
        (Some((key, _)), Some(t)) if !line.starts_with('[') => Some(format!("{t}.{}", key.trim())),
        (Some((key, _)), None) => Some(key.trim().to_string()),
        _ => None,
    };
    match key.filter(|k| plain(k)) {
        Some(f) => (format!("line {line_no}: `{f}`: "), Some(f)),
        None => {
            let header = line
                .starts_with('[')
                .then(|| line.trim_matches(|c| c == '[' || c == ']').trim())
                .filter(|h| plain(h));
            match header {
                Some(h) if !message.contains(&format!("`{h}`")) => {
                    (format!("line {line_no}: `{h}`: "), Some(h.to_string()))
                }
                _ => (format!("line {line_no}: "), header.map(str::to_string)),
            }
        }
    }
}

/// Whether `name` is a plain dotted key (`solver.dt`, `crease_group`).
fn plain(name: &str) -> bool {
    !name.is_empty()
        && name.split('.').all(|k| {
            !k.trim().is_empty()
                && k.trim()
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        })
}
