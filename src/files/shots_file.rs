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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::shots::ShotType;

    fn bundled() -> String {
        std::fs::read_to_string(default_shots_path()).expect("the bundled shot library")
    }

    #[test]
    fn a_library_without_pitch_ranges_or_other_windows_still_loads() {
        let text = bundled();
        let old: String = text
            .lines()
            .filter(|l| !l.starts_with("phi_range_deg") && !l.starts_with("other_y_range"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert!(
            old.len() < text.len(),
            "the bundled library has the new fields"
        );
        let library = parse_shot_library(Path::new("old.toml"), &old).expect("old files load");
        for shot in [ShotType::External, ShotType::ExternalAbove] {
            let spec = library.spec(shot).unwrap();
            assert_eq!(spec.phi_range_deg, None);
            assert_eq!(spec.phi_bounds_deg(), [spec.phi_deg; 2]);
            assert_eq!(spec.other_y_range, None);
        }
    }

    /// The error for `text`, which must fail, with its field and line.
    fn error(text: &str) -> FileError {
        parse_shot_library(Path::new("shots.toml"), text).expect_err("a bad library")
    }

    /// 1-based line of the first line containing `needle`.
    fn line_of(text: &str, needle: &str) -> usize {
        text.lines()
            .position(|l| l.contains(needle))
            .expect("needle")
            + 1
    }

    #[test]
    fn bad_pitch_ranges_and_windows_name_field_and_line() {
        let text = bundled();
        let index = |shot: &str| {
            let at = text.find(&format!("type = \"{shot}\"")).unwrap();
            text[..at].matches("[[shots]]").count() - 1
        };
        let above = index("external-above");
        let cases = [
            (
                "phi_range_deg = [-55.0, -25.0]",
                "phi_range_deg = [-30.0, -25.0]",
                format!("shots[{above}].phi_range_deg"),
                "holding phi_deg = -40",
            ),
            (
                "phi_range_deg = [-55.0, -25.0]",
                "phi_range_deg = [-95.0, -25.0]",
                format!("shots[{above}].phi_range_deg[0]"),
                "(-89, 89)",
            ),
            (
                "other_y_range = [0.3333333333333333, 0.92]",
                "other_y_range = [0.92, 0.3333333333333333]",
                format!("shots[{above}].other_y_range"),
                "top < bottom",
            ),
            (
                "other_y_range = [0.3333333333333333, 0.92]",
                "other_y_range = [0.3333333333333333, 1.5]",
                format!("shots[{above}].other_y_range[1]"),
                "[0, 1]",
            ),
        ];
        for (from, to, field, problem) in cases {
            assert!(text.contains(from), "{from}");
            let bad = text.replacen(from, to, 1);
            let e = error(&bad);
            assert_eq!(e.field.as_deref(), Some(field.as_str()), "{e}");
            assert_eq!(e.line, Some(line_of(&bad, to)), "{e}");
            assert!(e.problem.contains(problem), "{e}");
        }
        // Only over-shoulder shots search their pitch.
        let apex = index("apex-above");
        let bad = text.replacen(
            "phi_deg = -40.0\ntarget = [0.5,",
            "phi_deg = -40.0\nphi_range_deg = [-50.0, -30.0]\ntarget = [0.5,",
            1,
        );
        assert_ne!(bad, text);
        let e = error(&bad);
        assert_eq!(
            e.field.as_deref(),
            Some(format!("shots[{apex}].phi_range_deg").as_str()),
            "{e}"
        );
        assert!(e.problem.contains("only applies to over-shoulder"), "{e}");
        // The other subject's x must keep the frame margin it is held to.
        let bad = text.replacen("other_target_x = 0.8", "other_target_x = 0.95", 1);
        let e = error(&bad);
        assert!(e.problem.contains("frame_margin"), "{e}");
    }
}
