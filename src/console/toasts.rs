//! Warnings as toasts: each new warning the director publishes shows in the top-right corner
//! for a few seconds (all of them stay in the log panel).

use egui::{Align2, Color32, Context, RichText};

use crate::director::Snapshot;

/// How long a toast shows, seconds.
const SHOW_S: f64 = 8.0;
/// At most this many at once (the newest).
const MAX_SHOWN: usize = 4;

/// The toasts showing now.
#[derive(Debug, Default)]
pub struct Toasts {
    seen: u64,
    showing: Vec<(String, f64)>,
}

impl Toasts {
    /// The warnings showing now, oldest first.
    pub fn showing(&self) -> impl Iterator<Item = &str> {
        self.showing.iter().map(|(w, _)| w.as_str())
    }

    /// Take the snapshot's new warnings and draw what is showing.
    pub fn show(&mut self, ctx: &Context, snapshot: &Snapshot) {
        let now = ctx.input(|i| i.time);
        for (n, warning) in &snapshot.warnings {
            if *n > self.seen {
                self.showing.push((warning.clone(), now + SHOW_S));
            }
        }
        self.seen = self.seen.max(snapshot.warnings_seen);
        self.showing.retain(|(_, until)| *until > now);
        let extra = self.showing.len().saturating_sub(MAX_SHOWN);
        self.showing.drain(..extra);
        if self.showing.is_empty() {
            return;
        }
        egui::Area::new(egui::Id::unique("toasts"))
            .anchor(Align2::RIGHT_TOP, egui::vec2(-12.0, 64.0))
            .interactable(false)
            .show(ctx, |ui| {
                for (warning, _) in &self.showing {
                    egui::Frame::popup(ui.style())
                        .fill(Color32::from_rgb(70, 20, 16))
                        .show(ui, |ui| {
                            ui.set_max_width(360.0);
                            ui.label(
                                RichText::new(warning).color(Color32::from_rgb(255, 200, 190)),
                            );
                        });
                }
            });
        ctx.request_repaint_after(std::time::Duration::from_millis(250));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geometry::Vec3;
    use crate::core::model::{CameraIntrinsics, Scene, Subject};
    use crate::director::FlightState;

    fn snapshot(warnings: &[(u64, &str)]) -> Snapshot {
        let subject = |name: &str, x: f64| Subject {
            name: name.into(),
            position_m: Vec3::new(x, 0.0, 1.6),
            gaze: Vec3::new(0.0, -1.0, 0.0),
            height_m: 1.7,
            d_min_m: 1.0,
        };
        Snapshot {
            scene: Scene {
                camera: CameraIntrinsics {
                    fov_max_rad: 1.6,
                    aspect: 16.0 / 9.0,
                },
                subjects: [subject("A", -1.0), subject("B", 1.0)],
            },
            side: None,
            shots: Vec::new(),
            preview: None,
            flight: FlightState::Idle,
            camera: None,
            flown_m: Vec::new(),
            log: Vec::new(),
            warnings: warnings.iter().map(|(n, w)| (*n, w.to_string())).collect(),
            warnings_seen: warnings.last().map_or(0, |w| w.0),
            live: Default::default(),
        }
    }

    fn frame(ctx: &Context, toasts: &mut Toasts, snapshot: &Snapshot, time_s: f64) {
        let input = egui::RawInput {
            time: Some(time_s),
            ..Default::default()
        };
        let mut output = ctx.run_ui(input, |ui| toasts.show(ui.ctx(), snapshot));
        output.textures_delta.clear();
    }

    #[test]
    fn each_new_warning_shows_once_for_a_few_seconds() {
        let ctx = Context::default();
        let mut toasts = Toasts::default();
        frame(
            &ctx,
            &mut toasts,
            &snapshot(&[(1, "BRAKE not confirmed")]),
            0.0,
        );
        assert_eq!(
            toasts.showing().collect::<Vec<_>>(),
            ["BRAKE not confirmed"]
        );
        // The same snapshot again adds nothing; a new warning joins it.
        let both = snapshot(&[(1, "BRAKE not confirmed"), (2, "fly stopped")]);
        frame(&ctx, &mut toasts, &both, 1.0);
        frame(&ctx, &mut toasts, &both, 2.0);
        assert_eq!(toasts.showing().count(), 2);
        // After the first has shown long enough, only the second is left; then none.
        frame(&ctx, &mut toasts, &both, SHOW_S + 0.5);
        assert_eq!(toasts.showing().collect::<Vec<_>>(), ["fly stopped"]);
        frame(&ctx, &mut toasts, &both, SHOW_S + 2.0);
        assert_eq!(toasts.showing().count(), 0);
    }
}
