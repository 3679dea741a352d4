//! What a run writes: summaries, FOLD files, meshes and crease-pattern pictures (each through
//! a temporary file and a rename), and MCAP logs (streamed in compressed chunks, so a killed
//! run leaves every complete chunk readable).

pub mod fold;
pub mod mcap_log;
pub mod mesh;
pub mod report;
pub mod summary;
pub mod svg;

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so an
/// interrupted write never leaves a corrupt file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Checks, before a long computation starts, that `path` can be written: its folder exists
/// and takes a new file (a probe file is created and removed), so a typo in a path does not
/// lose the work.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other("is a folder: give a file name"),
        });
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let probe = dir.join(format!(".{name}.probe{}", std::process::id()));
    match std::fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => {
            let reason = format!("cannot be written, folder `{}`: {e}", dir.display());
            Err(Error::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(e.kind(), reason),
            })
        }
    }
}
