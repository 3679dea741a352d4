//! The pattern a scene names: a Resch pattern (its locked tucks rebuilt closed), a simple
//! fold, or a FOLD file.

use crate::error::{Error, Result};
use crate::pattern::{self, selection, Pattern};
use crate::scene::{PatternKind, Scene};

/// Builds the pattern of `scene.pattern`.
pub(super) fn build(scene: &Scene) -> Result<Pattern> {
    let p = &scene.pattern;
    Ok(match p.kind {
        PatternKind::Resch => resch(scene)?,
        PatternKind::SimpleFold => {
            pattern::simple_fold::build(p.side, p.initial_dihedral_deg.unwrap_or(180.0).to_radians())
        }
        PatternKind::Fold => fold_file(scene)?,
    })
}

/// The Resch pattern of the scene. Locked tucks stay exactly folded: if any crease group
/// locks tucks, the pattern is built again with those tucks closed (no opening).
fn resch(scene: &Scene) -> Result<Pattern> {
    let p = &scene.pattern;
    let (loops, opening) = (p.loops.unwrap_or(1), scene.opening_deg().to_radians());
    let pattern = pattern::resch::build(loops, p.side, opening, &[])?;
    let mut closed = Vec::new();
    for (g, group) in scene.crease_group.iter().enumerate().filter(|(_, g)| g.lock) {
        for t in selection::select(&pattern, &group.select, &format!("crease_group[{g}].select"))? {
            closed.push(pattern.tucks[t as usize].lattice);
        }
    }
    if closed.is_empty() {
        Ok(pattern)
    } else {
        pattern::resch::build(loops, p.side, opening, &closed)
    }
}

/// The pattern of the FOLD file `pattern.path`, started from its folded frame unless
/// `pattern.start = "flat"`.
fn fold_file(scene: &Scene) -> Result<Pattern> {
    let p = &scene.pattern;
    let path = p.path.as_deref().unwrap_or_default();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    pattern::fold::import(&text, path, p.side, p.start.as_deref() != Some("flat"))
}
