//! The preview of a planned move before it flies: a timeline to scrub it (with play and pause),
//! and plots over the move of each subject's clearance against its safety sphere, of the
//! vehicle limits the move uses most (speed, tilt, yaw rate, the link-loss rule) against 1, and
//! of each subject's screen-space track.

use egui::Ui;
use egui_plot::{HLine, Line, Plot, PlotPoints, VLine};

use crate::core::flight::{Limit, limit_usage};
use crate::core::projection::{Projector, ScreenPoint};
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

/// A plotted line: its legend label and its `[t, value]` points.
type Series = (String, Vec<[f64; 2]>);

/// What the preview's plots draw, computed once per preview (not every frame): each subject's
/// clearance to its true sphere, the use of each plotted limit, and each subject's eye point on
/// the frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PreviewPlots {
    clearance: Vec<Series>,
    limits: Vec<Series>,
    screen: Vec<Series>,
}

impl PreviewPlots {
    pub fn of(preview: &Preview, profile: &crate::core::flight::VehicleProfile) -> PreviewPlots {
        let samples = &preview.plan.trajectory.samples;
        let subjects = &preview.planning_scene.subjects;
        // The true spheres: the planning scene's, less the flight margin.
        let spheres: Vec<BlendSubject> = subjects
            .iter()
            .map(|s| BlendSubject {
                position_m: s.position_m,
                d_min_m: s.d_min_m - FLIGHT_MARGIN_M,
            })
            .collect();
        let clearance = subjects
            .iter()
            .zip(&spheres)
            .map(|(subject, b)| {
                let points = samples
                    .iter()
                    .map(|s| [s.t_s, (s.look_from_m - b.position_m).norm() - b.d_min_m])
                    .collect();
                (format!("clearance to {} (m)", subject.name), points)
            })
            .collect();
        let usage: Vec<_> = samples
            .iter()
            .map(|s| (s.t_s, limit_usage(&s.flight(), profile, &spheres)))
            .collect();
        let limits = PLOTTED
            .iter()
            .map(|(limit, label)| {
                let points = usage
                    .iter()
                    .map(|(t, u)| [*t, u.iter().find(|(l, _)| l == limit).map_or(0.0, |x| x.1)])
                    .collect();
                (format!("{label} (use of limit)"), points)
            })
            .collect();
        let aspect = preview.planning_scene.camera.aspect;
        let projected: Vec<(f64, Vec<Option<ScreenPoint>>)> = samples
            .iter()
            .map(|s| {
                let projector = Projector::new(&s.pose(), aspect);
                let eyes = subjects
                    .iter()
                    .map(|subject| projector.as_ref()?.project(&subject.position_m))
                    .collect();
                (s.t_s, eyes)
            })
            .collect();
        let mut screen = Vec::new();
        for (i, subject) in subjects.iter().enumerate() {
            for (axis, label) in [(0, "x"), (1, "y")] {
                let points = projected
                    .iter()
                    .filter_map(|(t, eyes)| {
                        let e = eyes[i]?;
                        Some([*t, if axis == 0 { e.x } else { e.y }])
                    })
                    .collect();
                screen.push((format!("{} screen {label}", subject.name), points));
            }
        }
        PreviewPlots {
            clearance,
            limits,
            screen,
        }
    }
}

/// The timeline and the plots of a preview of `duration_s`.
pub fn show(ui: &mut Ui, duration_s: f64, plots: &PreviewPlots, timeline: &mut Timeline) {
    ui.horizontal(|ui| {
        let label = if timeline.playing { "Pause" } else { "Play" };
        if ui.button(label).clicked() {
            if !timeline.playing && timeline.t_s >= duration_s {
                timeline.t_s = 0.0;
            }
            timeline.playing = !timeline.playing;
        }
        // The slider shows the time to 0.1 s but must not store it so: a slider with a number
        // of decimals rounds its value every frame, which undid each frame's advance (16-25 ms)
        // and kept a playing timeline where it was. It edits a copy, written back only when
        // the director moves it.
        let mut scrub_s = timeline.t_s;
        let slider = egui::Slider::new(&mut scrub_s, 0.0..=duration_s.max(1e-3))
            .text("s")
            .custom_formatter(|t, _| format!("{t:.1}"));
        if ui.add(slider).changed() {
            timeline.t_s = scrub_s;
        }
    });
    let t = timeline.t_s;
    ui.columns(3, |columns| {
        plot("clearance").show(&mut columns[0], |plot| {
            lines(plot, &plots.clearance);
            plot.hline(HLine::new("sphere", 0.0));
            plot.vline(VLine::new("now", t));
        });
        plot("limits")
            .include_y(0.0)
            .include_y(1.0)
            .show(&mut columns[1], |plot| {
                lines(plot, &plots.limits);
                plot.hline(HLine::new("limit", 1.0));
                plot.vline(VLine::new("now", t));
            });
        // DESIGN section 3's screen coordinates (x from the left, y from the top), with the
        // thirds marked.
        plot("screen")
            .include_y(0.0)
            .include_y(1.0)
            .show(&mut columns[2], |plot| {
                lines(plot, &plots.screen);
                for third in [1.0 / 3.0, 2.0 / 3.0] {
                    plot.hline(HLine::new("thirds", third));
                }
                plot.vline(VLine::new("now", t));
            });
    });
}

fn lines(plot: &mut egui_plot::PlotUi, series: &[Series]) {
    for (label, points) in series {
        plot.line(Line::new(label.as_str(), PlotPoints::from(points.clone())));
    }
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
