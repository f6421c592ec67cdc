//! The preview of a planned move before it flies: a timeline to scrub it (with play and pause),
//! and plots over the move of each subject's clearance against its safety sphere, of the
//! vehicle limits the move uses most (speed, tilt, yaw rate, the link-loss rule) against 1, and
//! of each subject's screen-space track.

use egui::Ui;
use egui_plot::{HLine, Line, Plot, PlotPoints, VLine};

use crate::core::flight::{Limit, limit_usage};
use crate::core::projection::Projector;
use crate::core::transition::blend::BlendSubject;
use crate::director::{FLIGHT_MARGIN_M, Preview};

/// Where the scrubber is, and whether it plays.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timeline {
    pub t_s: f64,
    pub playing: bool,
}

/// The limits plotted, with their labels.
const PLOTTED: [(Limit, &str); 4] = [
    (Limit::HorizontalSpeed, "speed"),
    (Limit::Tilt, "tilt"),
    (Limit::YawRate, "yaw rate"),
    (Limit::LinkLossRestPoint, "link-loss excursion"),
];

/// Advance a playing timeline by `dt_s`, stopping at the end.
pub fn advance(timeline: &mut Timeline, duration_s: f64, dt_s: f64) {
    if timeline.playing {
        timeline.t_s += dt_s;
        if timeline.t_s >= duration_s {
            timeline.t_s = duration_s;
            timeline.playing = false;
        }
    }
    timeline.t_s = timeline.t_s.clamp(0.0, duration_s.max(0.0));
}

/// The timeline and the plots for `preview`.
pub fn show(
    ui: &mut Ui,
    preview: &Preview,
    timeline: &mut Timeline,
    profile: &crate::core::flight::VehicleProfile,
) {
    let samples = &preview.plan.trajectory.samples;
    let duration_s = preview.plan.trajectory.timing.duration_s;
    ui.horizontal(|ui| {
        let label = if timeline.playing { "Pause" } else { "Play" };
        if ui.button(label).clicked() {
            if !timeline.playing && timeline.t_s >= duration_s {
                timeline.t_s = 0.0;
            }
            timeline.playing = !timeline.playing;
        }
        ui.add(
            egui::Slider::new(&mut timeline.t_s, 0.0..=duration_s.max(1e-3))
                .text("s")
                .fixed_decimals(1),
        );
    });
    // The true spheres: the planning scene's, less the flight margin.
    let spheres: Vec<BlendSubject> = preview
        .planning_scene
        .subjects
        .iter()
        .map(|s| BlendSubject {
            position_m: s.position_m,
            d_min_m: s.d_min_m - FLIGHT_MARGIN_M,
        })
        .collect();
    let clearance = |i: usize| -> PlotPoints<'static> {
        samples
            .iter()
            .map(|s| {
                let b = &spheres[i];
                [s.t_s, (s.look_from_m - b.position_m).norm() - b.d_min_m]
            })
            .collect()
    };
    let t = timeline.t_s;
    ui.columns(3, |columns| {
        clearance_plot(&mut columns[0], preview, &clearance, t);
        limits_plot(&mut columns[1], preview, profile, &spheres, t);
        screen_plot(&mut columns[2], preview, t);
    });
}

const PLOT_HEIGHT: f32 = 130.0;

/// A preview plot, with its legend. The plots and their legends fill no background: on a
/// software rasteriser every filled pixel costs (see `app::bare`).
fn plot(id: &str) -> Plot<'static> {
    Plot::new(id)
        .height(PLOT_HEIGHT)
        .show_background(false)
        .legend(egui_plot::Legend::default().background_alpha(0.0))
}

fn clearance_plot(
    ui: &mut Ui,
    preview: &Preview,
    clearance: &dyn Fn(usize) -> PlotPoints<'static>,
    t: f64,
) {
    plot("clearance").show(ui, |plot| {
        for (i, subject) in preview.planning_scene.subjects.iter().enumerate() {
            plot.line(Line::new(
                format!("clearance to {} (m)", subject.name),
                clearance(i),
            ));
        }
        plot.hline(HLine::new("sphere", 0.0));
        plot.vline(VLine::new("now", t));
    });
}

fn limits_plot(
    ui: &mut Ui,
    preview: &Preview,
    profile: &crate::core::flight::VehicleProfile,
    spheres: &[BlendSubject],
    t: f64,
) {
    let samples = &preview.plan.trajectory.samples;
    let usage: Vec<_> = samples
        .iter()
        .map(|s| (s.t_s, limit_usage(&s.flight(), profile, spheres)))
        .collect();
    plot("limits")
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |plot| {
            for (limit, label) in PLOTTED {
                let points: PlotPoints = usage
                    .iter()
                    .map(|(t, u)| [*t, u.iter().find(|(l, _)| *l == limit).map_or(0.0, |x| x.1)])
                    .collect();
                plot.line(Line::new(format!("{label} (use of limit)"), points));
            }
            plot.hline(HLine::new("limit", 1.0));
            plot.vline(VLine::new("now", t));
        });
}

/// Each subject's eye point on the previewed camera's frame over the move (DESIGN section 3's
/// screen coordinates: x from the left, y from the top), with the thirds marked.
fn screen_plot(ui: &mut Ui, preview: &Preview, t: f64) {
    let samples = &preview.plan.trajectory.samples;
    let aspect = preview.planning_scene.camera.aspect;
    let projectors: Vec<(f64, Option<Projector>)> = samples
        .iter()
        .map(|s| (s.t_s, Projector::new(&s.pose(), aspect)))
        .collect();
    plot("screen")
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |plot| {
            for subject in &preview.planning_scene.subjects {
                for (axis, label) in [(0, "x"), (1, "y")] {
                    let points: PlotPoints = projectors
                        .iter()
                        .filter_map(|(t, p)| {
                            let s = p.as_ref()?.project(&subject.position_m)?;
                            Some([*t, if axis == 0 { s.x } else { s.y }])
                        })
                        .collect();
                    plot.line(Line::new(
                        format!("{} screen {label}", subject.name),
                        points,
                    ));
                }
            }
            for third in [1.0 / 3.0, 2.0 / 3.0] {
                plot.hline(HLine::new("thirds", third));
            }
            plot.vline(VLine::new("now", t));
        });
}
