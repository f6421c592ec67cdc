//! The shot library file, `assets/shots.toml` by default.

use std::path::{Path, PathBuf};

use crate::core::shots::ShotLibrary;
use crate::files::FileError;
use crate::files::document::{Format, deserialize, locate, read_text};

/// The bundled assets folder: `$CINEPILOT_ASSETS` when that variable is set, else the `assets/`
/// folder of the source tree the binary was built from.
pub fn assets_dir() -> PathBuf {
    std::env::var_os("CINEPILOT_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"))
}

/// Where the shot library is read from when no `--shots` is given: `shots.toml` in
/// [`assets_dir`].
pub fn default_shots_path() -> PathBuf {
    assets_dir().join("shots.toml")
}

/// Parse and validate the text of a shot library file.
pub fn parse_shot_library(path: &Path, text: &str) -> Result<ShotLibrary, FileError> {
    let format = Format::of(path)?;
    let library: ShotLibrary = deserialize(path, text, format)?;
    library
        .validate()
        .map_err(|e| locate(path, text, format, e))
}

/// Read, parse and validate a shot library file.
pub fn load_shot_library(path: &Path) -> Result<ShotLibrary, FileError> {
    Format::of(path)?;
    parse_shot_library(path, &read_text(path)?)
}
