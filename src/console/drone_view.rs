//! What the drone-camera view looks through: the preview's virtual camera while its timeline
//! plays or is scrubbed, the vehicle's camera, or, while the vehicle stands on the ground, its
//! camera as it will be after take-off (on the ground it would show the grass in front of it).

use crate::console::preview::Timeline;
use crate::core::model::CameraPose;
use crate::core::timing::TrajectorySample;
use crate::director::{FlightState, Snapshot, pose};

/// What the drone-camera view looks through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewSource {
    /// The vehicle's camera, live.
    Vehicle,
    /// The preview's virtual camera at the timeline's time.
    Preview,
    /// The vehicle stands on the ground: its camera as it will be once it has taken off to
    /// this height (the take-off slider's), facing the way it faces.
    AfterTakeOff { height_m: f64 },
}

/// The drone-camera view's camera, and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct DroneView {
    pub camera: CameraPose,
    pub source: ViewSource,
}

/// The view for `snapshot`, with the preview's sample at the timeline's time (`scrubbed`), a
/// take-off to `takeoff_height_m` and the geofence's floor `floor_m` (below it the vehicle is on
/// the ground); `None` while no camera is known.
pub fn of(
    snapshot: &Snapshot,
    scrubbed: Option<&TrajectorySample>,
    timeline: &Timeline,
    takeoff_height_m: f64,
    floor_m: f64,
) -> Option<DroneView> {
    let flying = matches!(snapshot.flight, FlightState::Flying { .. });
    let follow_preview = !flying && (timeline.playing || timeline.t_s > 0.0);
    if follow_preview && let Some(sample) = scrubbed {
        return Some(DroneView {
            camera: sample.pose(),
            source: ViewSource::Preview,
        });
    }
    let live = snapshot.camera.as_ref()?;
    if pose::on_the_ground(live, floor_m) {
        return Some(DroneView {
            camera: pose::after_takeoff(live, takeoff_height_m, floor_m, &snapshot.scene),
            source: ViewSource::AfterTakeOff {
                height_m: takeoff_height_m,
            },
        });
    }
    Some(DroneView {
        camera: *live,
        source: ViewSource::Vehicle,
    })
}
