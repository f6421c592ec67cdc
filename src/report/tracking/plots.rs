//! The report's figures, PNG files drawn with plotters: world-space error against time,
//! screen-space error of every planned shot against time, and Table 1's north-east error
//! scatter with its CEP95 circles.
//!
//! Owns the figure layout (the font is [`crate::report::figure`]'s). Errors span orders of
//! magnitude between the profiles, so the time plots use a log scale; values below its floor
//! are drawn on the floor.

use std::io;
use std::path::Path;

use plotters::prelude::*;

use super::Profile;
use super::screen::ScreenExperiment;
use super::table1::Table1Row;
use crate::report::figure::{FAMILY, WIDE, ensure_font, io_error};

fn colour(profile: Profile, subject: usize) -> RGBColor {
    match (profile, subject) {
        (Profile::Rtk, 0) => RGBColor(31, 90, 200),
        (Profile::Rtk, _) => RGBColor(80, 170, 240),
        (Profile::Conventional, 0) => RGBColor(210, 40, 30),
        (Profile::Conventional, _) => RGBColor(245, 150, 30),
    }
}

/// A log axis `[10^floor(log10 lo), 10^ceil(log10 hi)]` holding the positive values.
fn log_range(values: impl Iterator<Item = f64>, floor: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let lo = if lo.is_finite() { lo.max(floor) } else { floor };
    let hi = hi.max(lo * 10.0);
    (
        10f64.powf(lo.log10().floor()),
        10f64.powf(hi.log10().ceil()),
    )
}

/// `world-error.png`: |estimate - truth| of every epoch, per subject and profile.
pub fn world_error(e: &ScreenExperiment, path: &Path) -> io::Result<()> {
    ensure_font()?;
    let (lo, hi) = log_range(e.world.iter().map(|w| w.error_m.norm()), 1e-4);
    let root = BitMapBackend::new(path, WIDE).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "World-space error of the head-centre estimate",
            (FAMILY, 26),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64..e.duration_s.max(1.0), (lo..hi).log_scale())
        .map_err(io_error)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("|estimate - truth| (m)")
        .label_style((FAMILY, 16))
        .draw()
        .map_err(io_error)?;
    for profile in Profile::BOTH {
        for (i, name) in e.subject_names.iter().enumerate() {
            let c = colour(profile, i);
            let points = e
                .world
                .iter()
                .filter(|w| w.profile == profile && w.subject == i)
                .map(|w| (w.t_s, w.error_m.norm().max(lo)));
            chart
                .draw_series(LineSeries::new(points, c.stroke_width(2)))
                .map_err(io_error)?
                .label(format!("{name}, {}", profile.name()))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(io_error)?;
    root.present().map_err(io_error)
}

/// `screen-error.png`: the screen-space error of every planned shot, per profile; crosses mark
/// cameras inside a true safety sphere; shots with an eye behind the camera sit on the top edge
/// as triangles.
pub fn screen_error(e: &ScreenExperiment, path: &Path) -> io::Result<()> {
    ensure_font()?;
    let (lo, hi) = log_range(e.shots.iter().filter_map(|s| s.error_frame_widths()), 1e-5);
    let hi = hi.max(1.0);
    let root = BitMapBackend::new(path, WIDE).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Screen-space error of the planned shots (one every few seconds)",
            (FAMILY, 26),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64..e.duration_s.max(1.0), (lo..hi).log_scale())
        .map_err(io_error)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("eye error (frame widths)")
        .label_style((FAMILY, 16))
        .draw()
        .map_err(io_error)?;
    let grey = RGBColor(140, 140, 140);
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.5), (e.duration_s.max(1.0), 0.5)],
            grey.stroke_width(1),
        ))
        .map_err(io_error)?
        .label("half the frame width")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], grey));
    for profile in Profile::BOTH {
        let c = colour(profile, 0);
        let shots: Vec<_> = e.shots.iter().filter(|s| s.profile == profile).collect();
        let line = shots
            .iter()
            .filter_map(|s| s.error_frame_widths().map(|v| (s.t_s, v.max(lo))));
        chart
            .draw_series(LineSeries::new(line, c.mix(0.35).stroke_width(1)))
            .map_err(io_error)?;
        chart
            .draw_series(shots.iter().filter_map(|s| {
                s.error_frame_widths()
                    .map(|v| Circle::new((s.t_s, v.max(lo)), 4, c.filled()))
            }))
            .map_err(io_error)?
            .label(format!("{} estimates", profile.name()))
            .legend(move |(x, y)| Circle::new((x + 12, y), 5, c.filled()));
        chart
            .draw_series(shots.iter().filter(|s| s.inside_true_sphere()).map(|s| {
                let v = s.error_frame_widths().unwrap_or(hi).clamp(lo, hi);
                Cross::new((s.t_s, v), 8, BLACK.stroke_width(2))
            }))
            .map_err(io_error)?;
        chart
            .draw_series(
                shots
                    .iter()
                    .filter(|s| s.result.is_ok() && s.error_frame_widths().is_none())
                    .map(|s| TriangleMarker::new((s.t_s, hi), 7, c.filled())),
            )
            .map_err(io_error)?;
    }
    chart
        .draw_series(std::iter::empty::<Cross<(f64, f64), i32>>())
        .map_err(io_error)?
        .label("camera inside a true safety sphere")
        .legend(|(x, y)| Cross::new((x + 12, y), 6, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FAMILY, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(io_error)?;
    root.present().map_err(io_error)
}

fn circle(radius: f64) -> Vec<(f64, f64)> {
    (0..=180)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 180.0;
            (radius * a.cos(), radius * a.sin())
        })
        .collect()
}

/// `table1-scatter.png`: north-east errors of the stationary trials, one panel per profile,
/// with our CEP95 circle and the paper's.
pub fn table1_scatter(rows: &[Table1Row], path: &Path) -> io::Result<()> {
    ensure_font()?;
    let root = BitMapBackend::new(path, WIDE).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let panels = root.split_evenly((1, rows.len().max(1)));
    for (row, panel) in rows.iter().zip(&panels) {
        let paper = row.profile.paper().cep95_m;
        let extent = row
            .stationary_errors_m
            .iter()
            .map(|e| e.x.abs().max(e.y.abs()))
            .fold(paper.max(row.cep95_m) * 1.3, f64::max);
        let c = colour(row.profile, 0);
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "{}: north-east error, CEP95 {:.3} m (paper {:.3} m)",
                    row.profile.name(),
                    row.cep95_m,
                    paper
                ),
                (FAMILY, 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-extent..extent, -extent..extent)
            .map_err(io_error)?;
        chart
            .configure_mesh()
            .x_desc("east error (m)")
            .y_desc("north error (m)")
            .label_style((FAMILY, 14))
            .draw()
            .map_err(io_error)?;
        chart
            .draw_series(
                row.stationary_errors_m
                    .iter()
                    .map(|e| Circle::new((e.x, e.y), 1, c.mix(0.35).filled())),
            )
            .map_err(io_error)?
            .label(format!(
                "{} estimates, {} trials",
                row.stationary_errors_m.len(),
                row.per_trial.len()
            ))
            .legend(move |(x, y)| Circle::new((x + 12, y), 4, c.filled()));
        chart
            .draw_series(LineSeries::new(circle(row.cep95_m), BLACK.stroke_width(2)))
            .map_err(io_error)?
            .label("our CEP95")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(circle(paper), grey.stroke_width(2)))
            .map_err(io_error)?
            .label("the paper's CEP95")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], grey.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(io_error)?;
    }
    root.present().map_err(io_error)
}
