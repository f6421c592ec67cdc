//! The human-readable table of shots that `cargo run --release` prints.

use std::io::Write;
use std::path::Path;

use crate::cli::CliError;
use crate::cli::shot::{Outcome, compose_all};
use crate::core::model::Scene;
use crate::core::shots::ShotLibrary;
use crate::files::load_scene;

/// Compose every shot of the bundled scene and print the table.
pub(super) fn run_bundled(
    scene_path: &Path,
    library: &ShotLibrary,
    out: &mut impl Write,
) -> Result<(), CliError> {
    let scene = load_scene(scene_path)?;
    writeln!(
        out,
        "cinepilot: every canonical shot of {}",
        scene_path.display()
    )?;
    writeln!(
        out,
        "(the director console arrives with a later release; `cinepilot shot --help` for the JSON interface)\n"
    )?;
    write(&scene, &compose_all(&scene, library, None), out)
}

/// Write `outcomes` as a table, then the warnings and errors below it.
pub(super) fn write(
    scene: &Scene,
    outcomes: &[Outcome],
    out: &mut impl Write,
) -> Result<(), CliError> {
    writeln!(
        out,
        "{:<15} {:<8} {:>24} {:>24} {:>6} {:>6} {:>7} {:>6} {:>5}",
        "shot",
        "primary",
        "look_from (E, N, U) m",
        "look_at (E, N, U) m",
        "fov",
        "crop",
        "clear m",
        "heads",
        "side"
    )?;
    let mut notes = Vec::new();
    for o in outcomes {
        let primary = o
            .request
            .primary
            .map_or("-", |p| scene.subjects[p].name.as_str());
        let label = format!("{} {}", o.request.shot, primary);
        match &o.result {
            Ok(s) => {
                let p = |v: &crate::core::geometry::Vec3| {
                    format!("{:7.2} {:7.2} {:7.2}", v.x, v.y, v.z)
                };
                writeln!(
                    out,
                    "{:<15} {:<8} {:>24} {:>24} {:>5.1}° {:>5.0}% {:>7.2} {:>6.2} {:>5}",
                    o.request.shot.as_str(),
                    if s.primary.is_some() { primary } else { "-" },
                    p(&s.pose.look_from_m),
                    p(&s.pose.look_at_m),
                    s.pose.fov_rad.to_degrees(),
                    100.0 * s.crop.resolution(),
                    s.min_clearance_m(),
                    s.heads_below_eye_line,
                    format!("{:+}", s.side.as_i8()),
                )?;
                notes.extend(s.warnings.iter().map(|w| format!("{label}: {w}")));
            }
            Err(e) => {
                writeln!(
                    out,
                    "{:<15} {:<8} no safe shot (see below)",
                    o.request.shot.as_str(),
                    primary,
                )?;
                notes.push(format!("{label}: {e}"));
            }
        }
    }
    if !notes.is_empty() {
        writeln!(out)?;
        for n in notes {
            writeln!(out, "  ! {n}")?;
        }
    }
    writeln!(
        out,
        "\ncrop = linear fraction of the sensor's resolution kept; clear = metres outside the nearest safety sphere"
    )?;
    Ok(())
}
