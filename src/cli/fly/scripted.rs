//! `fly --script`: the simulated trackers for the scene's subjects, moving as a scene script
//! says, and what a watcher of the live segment (`report live`) is given with each tick: the
//! tick as measured and the scripted subjects' true positions at that moment.

use crate::cli::CliError;
use crate::cli::fly::FlyArgs;
use crate::core::geometry::Vec3;
use crate::core::model::Scene;
use crate::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::director::field::{SubjectTrackers, SubjectTruth, TrueSubject};
use crate::director::live::{LiveObservation, LiveObserver};
use crate::director::{FLIGHT_MARGIN_M, subjects};
use crate::sim::SceneScript;
use crate::tracking::GeodeticOrigin;

/// Sees every tick of the live segment: the tick as measured, and where the scripted subjects
/// truly are at that moment (in scene order; `None` without `--script`).
pub type LiveWatch = Box<dyn FnMut(&LiveObservation, Option<&[TrueSubject]>) + Send>;

/// The live source's observer that hands `watch` each tick with the subjects' truth.
pub(super) fn observer_of(
    mut watch: LiveWatch,
    scripted: Option<&SubjectTrackers>,
) -> LiveObserver {
    let truth: Option<SubjectTruth> = scripted.map(SubjectTrackers::truth);
    Box::new(move |observation: &LiveObservation| {
        let subjects = truth.as_ref().map(SubjectTruth::subjects);
        watch(observation, subjects.as_deref());
    })
}

/// Simulated trackers for the scene's subjects, moving as `script` says once started, around
/// the simulated Solo's origin (or `--base`).
pub(super) fn scripted_trackers(
    args: &FlyArgs,
    scene: &Scene,
    library: &ShotLibrary,
    script: SceneScript,
) -> Result<SubjectTrackers, CliError> {
    if args.vehicle.is_some() && args.base.is_none() {
        return Err(CliError::BadInput(
            "--script with --vehicle needs --base: the simulated trackers' ENU origin".into(),
        ));
    }
    let origin = match &args.base {
        Some(b) => GeodeticOrigin {
            lat_deg: b[0],
            lon_deg: b[1],
            height_m: b[2],
        },
        None => crate::sim::solo::DEFAULT_HOME,
    };
    let camera_m = script_camera_m(scene, library, args.to[0].0)?;
    SubjectTrackers::start(scene, &script.motions(scene, camera_m), origin, args.seed)
        .map_err(|e| CliError::BadInput(format!("cannot start the simulated trackers: {e}")))
}

/// Where a scene script is laid out around: the camera of the first shot, `shot`, as composed
/// in the scene (the pair's midpoint where it cannot be).
pub fn script_camera_m(
    scene: &Scene,
    library: &ShotLibrary,
    shot: ShotType,
) -> Result<Vec3, CliError> {
    let planning =
        subjects::planning_scene(scene, None, FLIGHT_MARGIN_M).map_err(CliError::NoSafeResult)?;
    let side = session_side(&planning).map_err(|e| CliError::NoSafeResult(e.to_string()))?;
    let request = ShotRequest {
        shot,
        primary: None,
        side: Some(side),
    };
    Ok(compose(&planning, library, &request)
        .map(|shot| shot.pose.look_from_m)
        .unwrap_or_else(|_| {
            let [a, b] = &scene.subjects;
            0.5 * (a.position_m + b.position_m)
        }))
}
