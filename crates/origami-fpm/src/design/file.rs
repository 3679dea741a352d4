//! Reading a design file: the base scene (a file, or its tables inline), the `[target]` and
//! the `[design]` settings; an error names the key and what would fix it.

use super::target::TargetSpec;
use super::variables::Tying;
use crate::error::{Error, Result};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `[design]` table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Which tucks share an angle: `"uniform"` (all), `"ring"`, `"symmetric"` (D3 orbits) or
    /// `"tuck"` (none).
    pub variables: Tying,
    /// Bounds of every programmed angle, the paper's dihedral, degrees. The default lower
    /// bound, 90°, keeps the sheet deployed: the objective measures distance, not extent, and
    /// a sheet whose tucks stay nearly folded is small enough to fit any surface closely.
    pub bounds_deg: [f64; 2],
    /// The uniform program the optimisation starts from, degrees.
    pub start_deg: f64,
    /// Weight of the smoothness term: the mean squared difference of neighbouring tucks'
    /// angles (rad²) added to the squared relative RMS.
    pub smoothness: f64,
    /// Most L-BFGS iterations.
    pub max_iterations: u64,
    /// The target counts as reached when the verified RMS is at most this fraction of the
    /// pattern radius.
    pub tolerance: f64,
    /// Whether to verify the design by a full unfolding from the folded state.
    pub verify: bool,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            variables: Tying::Symmetric,
            bounds_deg: [90.0, 170.0],
            start_deg: 120.0,
            smoothness: 0.0,
            max_iterations: 40,
            tolerance: 0.01,
            verify: true,
        }
    }
}

impl Settings {
    /// Checks the values; errors name the key.
    pub fn validate(&self) -> Result<()> {
        let [lo, hi] = self.bounds_deg;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi && hi < 180.0) {
            return Err(Error::invalid_design(
                "design.bounds_deg",
                format!("[{lo}, {hi}]"),
                "give [lower, upper] with 0 < lower < upper < 180 (degrees, 180 = flat)",
            ));
        }
        if !(lo..=hi).contains(&self.start_deg) {
            return Err(Error::invalid_design(
                "design.start_deg",
                self.start_deg,
                format!("must lie within design.bounds_deg [{lo}, {hi}]"),
            ));
        }
        if !(self.smoothness.is_finite() && self.smoothness >= 0.0) {
            return Err(Error::invalid_design(
                "design.smoothness",
                self.smoothness,
                "must be finite and ≥ 0 (0 = no smoothness term)",
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::invalid_design("design.max_iterations", 0, "must be at least 1"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(Error::invalid_design(
                "design.tolerance",
                self.tolerance,
                "must be a positive fraction of the pattern radius (0.01 = 1%)",
            ));
        }
        Ok(())
    }
}

/// A design file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    /// Path of the base scene, relative to the design file.
    scene: Option<PathBuf>,
    target: TargetSpec,
    #[serde(default)]
    design: Settings,
    // The scene's own tables, when it is given inline.
    pattern: Option<toml::Value>,
    material: Option<toml::Value>,
    creases: Option<toml::Value>,
    solver: Option<toml::Value>,
    contact: Option<toml::Value>,
    crease_group: Option<toml::Value>,
    support: Option<toml::Value>,
    output: Option<toml::Value>,
}

/// A design: the base scene, the target and the settings.
#[derive(Clone, Debug)]
pub struct DesignFile {
    /// The base scene (its relative paths resolved).
    pub scene: Scene,
    /// The target as written.
    pub target: TargetSpec,
    /// The `[design]` table.
    pub settings: Settings,
    /// The design file's folder: the target's files are relative to it.
    pub folder: PathBuf,
}

impl DesignFile {
    /// Reads and checks a design file.
    pub fn load(path: &Path) -> Result<DesignFile> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        DesignFile::parse(&text, path)
    }

    /// Parses design text; `path` labels messages and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<DesignFile> {
        let raw: Raw = toml::from_str(text).map_err(|e| crate::scene::parse::syntax_error(text, path, &e))?;
        raw.design.validate()?;
        let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let mut inline = toml::Table::new();
        let tables = [
            ("pattern", &raw.pattern),
            ("material", &raw.material),
            ("creases", &raw.creases),
            ("solver", &raw.solver),
            ("contact", &raw.contact),
            ("crease_group", &raw.crease_group),
            ("support", &raw.support),
            ("output", &raw.output),
        ];
        for (key, value) in tables {
            if let Some(v) = value {
                inline.insert(key.to_string(), v.clone());
            }
        }
        let scene = match (&raw.scene, inline.is_empty()) {
            (Some(file), true) => Scene::load(&folder.join(file))?,
            (None, false) => {
                let mut scene = Scene::parse(&toml::to_string(&inline).unwrap_or_default(), path)?;
                if let Some(file) = scene.pattern.path.as_mut() {
                    if Path::new(file.as_str()).is_relative() {
                        *file = folder.join(&*file).to_string_lossy().into_owned();
                    }
                }
                scene
            }
            (Some(_), false) => {
                return Err(Error::invalid_design(
                    "scene",
                    "a file and inline tables",
                    "give either `scene = \"base.toml\"` or the scene's tables inline, not both",
                ))
            }
            (None, true) => {
                return Err(Error::invalid_design(
                    "scene",
                    "missing",
                    "give `scene = \"base.toml\"` (relative to the design file) or the scene's tables inline",
                ))
            }
        };
        Ok(DesignFile {
            scene,
            target: raw.target,
            settings: raw.design,
            folder,
        })
    }
}
