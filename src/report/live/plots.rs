//! The live report's figures (PNG, plotters, the bundled font of [`crate::report::figure`]):
//! the framing error and the clearance to the true spheres against time since the shot went
//! live, one panel per shot type, one line per scene script.

use std::io;
use std::path::Path;

use plotters::prelude::*;

use super::measure::TickMeasure;
use super::{LiveReport, Run};
use crate::core::shots::ShotType;
use crate::report::figure::{FAMILY, WIDE, ensure_font, io_error};
use crate::sim::SceneScript;

fn colour(script: SceneScript) -> RGBColor {
    match script {
        SceneScript::WalkTogether => RGBColor(31, 90, 200),
        SceneScript::WalkAway => RGBColor(40, 160, 60),
        SceneScript::AtCamera => RGBColor(210, 40, 30),
        SceneScript::Circling => RGBColor(150, 60, 180),
        SceneScript::Jog => RGBColor(245, 150, 30),
        SceneScript::StopAndGo => RGBColor(90, 90, 90),
    }
}

/// The shot types of the report, in the order they were flown.
fn shots(report: &LiveReport) -> Vec<ShotType> {
    let mut shots = Vec::new();
    for run in &report.runs {
        if !shots.contains(&run.shot) {
            shots.push(run.shot);
        }
    }
    shots
}

/// One figure: a panel per shot type, `value` of every measured tick against time.
fn over_time(
    report: &LiveReport,
    path: &Path,
    what: &str,
    y_desc: &str,
    value: fn(&TickMeasure) -> Option<f64>,
    floor: Option<f64>,
) -> io::Result<()> {
    ensure_font()?;
    let shots = shots(report);
    let height = WIDE.1.max(360 * shots.len() as u32);
    let root = BitMapBackend::new(path, (WIDE.0, height)).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let panels = root.split_evenly((shots.len().max(1), 1));
    for (shot, panel) in shots.iter().zip(&panels) {
        let runs: Vec<&Run> = report.runs.iter().filter(|r| r.shot == *shot).collect();
        let points = |r: &Run| -> Vec<(f64, f64)> {
            r.measures
                .iter()
                .filter_map(|m| value(m).filter(|v| v.is_finite()).map(|v| (m.t_s, v)))
                .collect()
        };
        let all: Vec<(f64, f64)> = runs.iter().flat_map(|r| points(r)).collect();
        let t_max = all.iter().map(|p| p.0).fold(1.0, f64::max);
        let hi = all.iter().map(|p| p.1).fold(0.01, f64::max) * 1.05;
        let lo = floor.unwrap_or_else(|| all.iter().map(|p| p.1).fold(0.0, f64::min));
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{what}: {}", shot.as_str()), (FAMILY, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..t_max, lo..hi)
            .map_err(io_error)?;
        chart
            .configure_mesh()
            .x_desc("time since the shot went live (s)")
            .y_desc(y_desc)
            .label_style((FAMILY, 15))
            .draw()
            .map_err(io_error)?;
        for run in runs {
            let c = colour(run.script);
            chart
                .draw_series(LineSeries::new(points(run), c.stroke_width(2)))
                .map_err(io_error)?
                .label(run.script.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(io_error)?;
    }
    root.present().map_err(io_error)
}

/// `framing-error.png`: the framing error of DESIGN section 10 against time.
pub fn framing_error(report: &LiveReport, path: &Path) -> io::Result<()> {
    over_time(
        report,
        path,
        "Framing error (reported camera, true subjects)",
        "framing error (frame widths)",
        |m| m.framing_error,
        Some(0.0),
    )
}

/// `clearance.png`: the least clearance to the true spheres against time.
pub fn clearance(report: &LiveReport, path: &Path) -> io::Result<()> {
    over_time(
        report,
        path,
        "Clearance to the true safety spheres (reported position)",
        "clearance (m)",
        |m| m.clearance_m,
        None,
    )
}
