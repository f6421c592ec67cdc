//! The live-shot indicator (live, locked, or flying the move to the shot; what the live shot
//! says, warnings in red) and the framing error meter: DESIGN section 10's error now, as a
//! share of the frame width against the targets (2% RMS, 4% p95 for a walk), and a
//! plot of it over the last seconds, for live shots and moves alike.

use egui::{Color32, ProgressBar, RichText, Ui};
use egui_plot::{Line, Plot, PlotPoints};

use crate::core::live::LiveMode;
use crate::director::{LiveSnapshot, LiveView};

/// The framing error the meter's bar spans, frame widths.
const FULL_SCALE: f64 = 0.10;
/// At most this is good (green), frame widths; above `FAIR`, poor (red).
const GOOD: f64 = 0.02;
const FAIR: f64 = 0.04;
const PLOT_HEIGHT: f32 = 90.0;

/// The colour of an error of `e` frame widths.
pub fn colour(e: f64) -> Color32 {
    if e <= GOOD {
        Color32::from_rgb(80, 180, 90)
    } else if e <= FAIR {
        Color32::from_rgb(220, 170, 40)
    } else {
        Color32::from_rgb(220, 70, 60)
    }
}

/// The indicator beside the flight state.
pub fn indicator(ui: &mut Ui, view: &LiveView) {
    let (text, colour) = match (view.moving, view.mode) {
        (true, _) => (format!("● MOVING to {}", view.label), Color32::LIGHT_BLUE),
        (false, LiveMode::Live) => (
            format!("● LIVE {}", view.label),
            Color32::from_rgb(80, 200, 90),
        ),
        (false, LiveMode::Locked) => (format!("■ LOCKED {}", view.label), Color32::GRAY),
    };
    ui.label(RichText::new(text).strong().color(colour));
    if view.replans > 0 {
        ui.label(format!("(planned again {}×)", view.replans));
    }
    if let Some(status) = &view.status {
        let text = RichText::new(status);
        ui.label(if view.warning {
            text.strong().color(Color32::from_rgb(230, 60, 50))
        } else {
            text
        });
    }
}

/// The meter and the plot, where anything flies.
pub fn show(ui: &mut Ui, live: &LiveSnapshot) {
    let Some(&(_, now)) = live.framing.last() else {
        return;
    };
    ui.label(RichText::new("Framing error").strong());
    ui.add(
        ProgressBar::new((now / FULL_SCALE).clamp(0.0, 1.0) as f32)
            .fill(colour(now))
            .text(format!("{:.1}% of the frame width", 100.0 * now)),
    );
    let points: PlotPoints = live.framing.iter().map(|&(t, e)| [t, 100.0 * e]).collect();
    Plot::new("framing error")
        .height(PLOT_HEIGHT)
        .show_background(false)
        .include_y(0.0)
        .include_y(100.0 * FAIR)
        .y_axis_label("% width")
        .allow_scroll(false)
        .show(ui, |plot| {
            plot.line(Line::new("framing", points).color(colour(now)));
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_meter_goes_from_green_to_red_at_the_targets() {
        assert_eq!(colour(0.01), colour(GOOD));
        assert_ne!(colour(0.03), colour(0.01));
        assert_ne!(colour(0.05), colour(0.03));
    }
}
