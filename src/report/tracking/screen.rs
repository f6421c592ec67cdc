//! The screen-space experiment of the paper's figure: two subjects tracked through a session
//! by both receivers, a canonical shot planned every few seconds from each receiver's
//! estimates, and what the camera would really see.
//!
//! Owns the session and the measurement:
//! - subjects: the scene's two templates (name, height, `d_min`, eye height, start position and
//!   gaze). The first sways on the spot with small head turns ([`MotionScript::Swaying`]); the
//!   second walks slowly ([`WALK_SPEED_M_S`], below the tracker's heading-from-motion speed)
//!   between seeded spots [`SPOT_DISTANCE_M`] from the first, pausing at each, facing roughly
//!   toward the first. Each subject wears two independently seeded receivers, one RTK and one
//!   conventional, with the same true motion;
//! - every [`ScreenConfig::shot_interval_s`] the next request of a fixed cycle (every shot
//!   type, single-subject types once per primary) is composed from each profile's latest
//!   estimates (`tracked_subject`, spheres grown by their uncertainty) on the session's side of
//!   the line of action, and from the true positions and gazes (the reference);
//! - screen-space error: the TRUE eye points projected through the planned camera with the
//!   normative projection, against where the reference shot puts them; per framed subject the
//!   distance in frame widths (`hypot(dx, dy / aspect)`), per shot the worst framed subject;
//!   an eye behind the planned camera has no screen position and makes the shot unmeasurable;
//! - safety: the planned camera's clearance from the TRUE safety spheres (template `d_min`
//!   about the true head centres); a negative one is the paper's "potentially violating our
//!   safety constraint";
//! - world-space error: every epoch's estimate against the truth, per subject and profile.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

use super::pipeline::{Estimate, REPORT_ORIGIN, SimulatedTracker};
use super::stats::Summary;
use super::{Profile, derived_seed};
use crate::core::geometry::{Side, Vec3, horizontal_unit};
use crate::core::model::{Scene, Subject};
use crate::core::projection::Projector;
use crate::core::shots::{Frame, Shot, ShotLibrary, ShotRequest, ShotType, compose, session_side};
use crate::sim::piksi::{Motion, MotionScript, MotionTarget, PiksiConfig};
use crate::tracking::tracked_subject;

/// Seed streams (see [`derived_seed`]).
const RECEIVER_STREAM: u64 = 10;
const WALK_STREAM: u64 = 11;
/// Epoch period of the receivers, seconds.
const EPOCH_S: f64 = 0.1;
/// The walking subject's peak speed, m/s (under the tracker's 0.8 m/s heading-from-motion
/// threshold: the gyro carries the heading).
pub const WALK_SPEED_M_S: f64 = 0.5;
/// Its turn rate, rad/s.
const WALK_YAW_RATE_RAD_S: f64 = 0.8;
/// The walker's spots: this far from the first subject's start, metres...
pub const SPOT_DISTANCE_M: (f64, f64) = (1.3, 3.5);
/// ... within this bearing either side of its own start bearing, degrees.
const SPOT_BEARING_DEG: f64 = 35.0;
/// ... facing the first subject give or take this, degrees.
const SPOT_FACING_DEG: f64 = 20.0;
/// Pauses at each spot, seconds.
const SPOT_PAUSE_S: (f64, f64) = (4.0, 12.0);

/// How the session runs.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenConfig {
    pub duration_s: f64,
    pub shot_interval_s: f64,
    pub seed: u64,
}

impl ScreenConfig {
    /// The paper's 8-minute session with a shot every 4 s.
    pub fn paper(seed: u64) -> Self {
        Self {
            duration_s: 480.0,
            shot_interval_s: 4.0,
            seed,
        }
    }
}

/// One profile's estimate error at one epoch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSample {
    pub t_s: f64,
    pub subject: usize,
    pub profile: Profile,
    /// Estimate minus true head centre, ENU metres.
    pub error_m: Vec3,
}

/// Where one framed subject's eyes were meant to be and where they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramedEye {
    pub subject: usize,
    /// Screen position in the reference shot (composed from the truth).
    pub intended: (f64, f64),
    /// The true eye point through the planned camera; `None` behind it.
    pub actual: Option<(f64, f64)>,
    /// Distance between the two in frame widths; `None` behind the camera.
    pub error_frame_widths: Option<f64>,
}

/// A planned shot measured against the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct ShotMeasurement {
    pub camera_m: Vec3,
    pub fov_deg: f64,
    pub framed: Vec<FramedEye>,
    /// Smallest `|camera - true head| - d_min` over both subjects, metres.
    pub true_clearance_m: f64,
}

impl ShotMeasurement {
    /// The worst framed subject's error, frame widths; `None` when an eye is behind the camera.
    pub fn error_frame_widths(&self) -> Option<f64> {
        self.framed
            .iter()
            .map(|f| f.error_frame_widths)
            .try_fold(0.0f64, |worst, e| e.map(|e| worst.max(e)))
    }

    /// The camera stands inside a true safety sphere.
    pub fn inside_true_sphere(&self) -> bool {
        self.true_clearance_m < 0.0
    }
}

/// One shot planned from one profile's estimates.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedShot {
    pub t_s: f64,
    pub shot: ShotType,
    /// Primary subject of single-subject shots.
    pub primary: Option<usize>,
    pub profile: Profile,
    /// The measurement, or why the shot (planned or reference) could not be composed.
    pub result: Result<ShotMeasurement, String>,
}

impl PlannedShot {
    pub fn error_frame_widths(&self) -> Option<f64> {
        self.result.as_ref().ok()?.error_frame_widths()
    }

    pub fn inside_true_sphere(&self) -> bool {
        self.result
            .as_ref()
            .is_ok_and(ShotMeasurement::inside_true_sphere)
    }
}

/// The whole session.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenExperiment {
    pub subject_names: [String; 2],
    pub duration_s: f64,
    pub shots: Vec<PlannedShot>,
    pub world: Vec<WorldSample>,
}

/// Per-profile (or per-profile and shot type) screen-space figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenSummary {
    pub planned: usize,
    /// Shots whose every framed eye could be measured.
    pub error: Summary,
    pub not_composed: usize,
    pub behind_camera: usize,
    pub inside_true_sphere: usize,
}

impl ScreenExperiment {
    fn summarise<'a>(shots: impl Iterator<Item = &'a PlannedShot>) -> ScreenSummary {
        let (mut planned, mut not_composed, mut behind, mut inside) = (0, 0, 0, 0);
        let mut errors = Vec::new();
        for s in shots {
            planned += 1;
            match &s.result {
                Err(_) => not_composed += 1,
                Ok(m) => {
                    match m.error_frame_widths() {
                        Some(e) => errors.push(e),
                        None => behind += 1,
                    }
                    inside += usize::from(m.inside_true_sphere());
                }
            }
        }
        ScreenSummary {
            planned,
            error: Summary::of(&errors),
            not_composed,
            behind_camera: behind,
            inside_true_sphere: inside,
        }
    }

    /// Screen-space error of `profile`'s shots.
    pub fn screen_summary(&self, profile: Profile) -> ScreenSummary {
        Self::summarise(self.shots.iter().filter(|s| s.profile == profile))
    }

    /// Screen-space error of `profile`'s shots of type `shot`.
    pub fn screen_summary_of(&self, profile: Profile, shot: ShotType) -> ScreenSummary {
        Self::summarise(
            self.shots
                .iter()
                .filter(|s| s.profile == profile && s.shot == shot),
        )
    }

    /// World-space error (3-D distance) of `profile`, one subject or both (`None`), metres.
    pub fn world_summary(&self, profile: Profile, subject: Option<usize>) -> Summary {
        let errors: Vec<f64> = self
            .world
            .iter()
            .filter(|w| w.profile == profile && subject.is_none_or(|s| w.subject == s))
            .map(|w| w.error_m.norm())
            .collect();
        Summary::of(&errors)
    }
}

/// The request cycle: every shot type in the library's order, single-subject types once per
/// primary.
pub fn request_cycle(library: &ShotLibrary, side: Side) -> Vec<ShotRequest> {
    let mut requests = Vec::new();
    for shot in ShotType::ALL {
        let Some(spec) = library.spec(shot) else {
            continue;
        };
        let primaries: &[Option<usize>] = match spec.frame {
            Frame::Both => &[None],
            Frame::Primary | Frame::OverShoulder => &[Some(0), Some(1)],
        };
        for &primary in primaries {
            requests.push(ShotRequest {
                shot,
                primary,
                side: Some(side),
            });
        }
    }
    requests
}

/// The subjects a shot frames (whose eyes it places on purpose).
fn framed_subjects(library: &ShotLibrary, request: &ShotRequest) -> Vec<usize> {
    match library.spec(request.shot).map(|s| s.frame) {
        Some(Frame::Primary) => vec![request.primary.unwrap_or(0)],
        _ => vec![0, 1],
    }
}

/// Compass heading (clockwise from north) of a horizontal ENU direction.
fn compass_heading_rad(v: &Vec3) -> f64 {
    v.x.atan2(v.y)
}

/// A subject's receivers: index 0 RTK, 1 conventional, the same motion.
struct Wearer {
    receivers: [SimulatedTracker; 2],
    latest: [Option<Estimate>; 2],
}

impl Wearer {
    fn new(template: &Subject, script: MotionScript, subject: usize, seed: u64) -> Self {
        let ground = Vec3::new(template.position_m.x, template.position_m.y, 0.0);
        let heading = compass_heading_rad(&template.gaze);
        let mut motion = Motion::new(script, ground, heading);
        motion.eye_height_m = template.position_m.z;
        let receivers = Profile::BOTH.map(|profile| {
            let index = 2 * subject as u64 + profile.index();
            let config = PiksiConfig::new(
                0x2000 + index as u16,
                profile.noise(),
                motion.clone(),
                REPORT_ORIGIN,
                derived_seed(seed, RECEIVER_STREAM, index),
            );
            SimulatedTracker::new(config, &template.name)
        });
        Self {
            receivers,
            latest: [None, None],
        }
    }

    /// Advance both receivers to `t_s`, recording their world errors.
    fn advance_to(&mut self, t_s: f64, subject: usize, world: &mut Vec<WorldSample>) {
        for (k, profile) in Profile::BOTH.into_iter().enumerate() {
            for e in self.receivers[k].advance_to(t_s) {
                world.push(WorldSample {
                    t_s: e.sim_t_s,
                    subject,
                    profile,
                    error_m: e.error_m(),
                });
                self.latest[k] = Some(e);
            }
        }
    }

    fn set_target(&mut self, target: MotionTarget) {
        for r in &mut self.receivers {
            r.set_target(target)
                .expect("the walking subject is interactive");
        }
    }
}

/// The walking subject's plan: spots and pauses, drawn as it goes.
struct SpotWalk {
    rng: Xoshiro256PlusPlus,
    /// The first subject's ground point, and the walker's start bearing from it.
    centre: Vec3,
    start_bearing_rad: f64,
    /// When the walker next leaves (it stands until then), or `None` while walking.
    leave_at_s: Option<f64>,
    walking_since_s: f64,
}

impl SpotWalk {
    fn pause_s(&mut self) -> f64 {
        SPOT_PAUSE_S.0 + (SPOT_PAUSE_S.1 - SPOT_PAUSE_S.0) * self.rng.random::<f64>()
    }

    fn next_spot(&mut self) -> MotionTarget {
        let (lo, hi) = SPOT_DISTANCE_M;
        let d = lo + (hi - lo) * self.rng.random::<f64>();
        let spread = SPOT_BEARING_DEG.to_radians();
        let bearing = self.start_bearing_rad + spread * (2.0 * self.rng.random::<f64>() - 1.0);
        let offset = Vec3::new(d * bearing.cos(), d * bearing.sin(), 0.0);
        let facing = SPOT_FACING_DEG.to_radians() * (2.0 * self.rng.random::<f64>() - 1.0);
        MotionTarget {
            ground_m: self.centre + offset,
            heading_rad: compass_heading_rad(&-offset) + facing,
        }
    }

    /// Called every epoch: leave for the next spot when the pause is over, start the next
    /// pause on arrival.
    fn step(&mut self, t_s: f64, walker: &mut Wearer) {
        match self.leave_at_s {
            Some(leave) if t_s >= leave - 1e-9 => {
                let target = self.next_spot();
                walker.set_target(target);
                self.leave_at_s = None;
                self.walking_since_s = t_s;
            }
            Some(_) => {}
            None => {
                let truth = walker.receivers[0].truth(t_s);
                let still = truth.head_velocity_m_s.norm() < 1e-9
                    && truth.angular_rate_body_rad_s.norm() < 1e-9;
                if still && t_s > self.walking_since_s + 0.5 {
                    let pause = self.pause_s();
                    self.leave_at_s = Some(t_s + pause);
                }
            }
        }
    }
}

/// The true subjects at `t_s`: the templates at the true head centres, facing the true gaze.
fn true_subjects(templates: &[Subject; 2], wearers: &[Wearer; 2], t_s: f64) -> [Subject; 2] {
    std::array::from_fn(|i| {
        let truth = wearers[i].receivers[0].truth(t_s);
        Subject {
            position_m: truth.head_m,
            gaze: horizontal_unit(&truth.gaze()).unwrap_or(templates[i].gaze),
            ..templates[i].clone()
        }
    })
}

/// Measure `planned` against the truth and the reference shot.
fn measure(planned: &Shot, reference: &Shot, truth: &Scene, framed: &[usize]) -> ShotMeasurement {
    let aspect = truth.camera.aspect;
    let projector =
        Projector::new(&planned.pose, aspect).expect("composed poses have a defined basis");
    let framed = framed
        .iter()
        .map(|&i| {
            let intended = reference.subjects[i]
                .eye_screen
                .expect("the reference frames its subjects in front of the camera");
            let actual = projector.project(&truth.subjects[i].position_m);
            FramedEye {
                subject: i,
                intended: (intended.x, intended.y),
                actual: actual.map(|p| (p.x, p.y)),
                error_frame_widths: actual
                    .map(|p| (p.x - intended.x).hypot((p.y - intended.y) / aspect)),
            }
        })
        .collect();
    let true_clearance_m = truth
        .subjects
        .iter()
        .map(|s| (planned.pose.look_from_m - s.position_m).norm() - s.d_min_m)
        .fold(f64::INFINITY, f64::min);
    ShotMeasurement {
        camera_m: planned.pose.look_from_m,
        fov_deg: planned.pose.fov_rad.to_degrees(),
        framed,
        true_clearance_m,
    }
}

/// Run the session on `scene`'s subjects and camera, composing with `library`.
pub fn run_screen_experiment(
    scene: &Scene,
    library: &ShotLibrary,
    config: &ScreenConfig,
) -> ScreenExperiment {
    let templates = &scene.subjects;
    let mut wearers = [
        Wearer::new(&templates[0], MotionScript::Swaying, 0, config.seed),
        Wearer::new(
            &templates[1],
            MotionScript::Interactive {
                speed_m_s: WALK_SPEED_M_S,
                yaw_rate_rad_s: WALK_YAW_RATE_RAD_S,
            },
            1,
            config.seed,
        ),
    ];
    let centre = Vec3::new(templates[0].position_m.x, templates[0].position_m.y, 0.0);
    let from_centre = templates[1].position_m - templates[0].position_m;
    let mut walk = SpotWalk {
        rng: Xoshiro256PlusPlus::seed_from_u64(derived_seed(config.seed, WALK_STREAM, 0)),
        centre,
        start_bearing_rad: from_centre.y.atan2(from_centre.x),
        leave_at_s: None,
        walking_since_s: 0.0,
    };
    walk.leave_at_s = Some(walk.pause_s());
    // The session keeps to one side of the line of action: the template scene's.
    let side = session_side(scene).unwrap_or(Side::Positive);
    let cycle = request_cycle(library, side);
    let epochs = (config.duration_s / EPOCH_S).round() as u64;
    let shot_every = ((config.shot_interval_s / EPOCH_S).round() as u64).max(1);
    let mut world = Vec::new();
    let mut shots = Vec::new();
    for epoch in 0..=epochs {
        let t_s = epoch as f64 * EPOCH_S;
        walk.step(t_s, &mut wearers[1]);
        for (i, w) in wearers.iter_mut().enumerate() {
            w.advance_to(t_s, i, &mut world);
        }
        if epoch == 0 || !epoch.is_multiple_of(shot_every) || cycle.is_empty() {
            continue;
        }
        let request = cycle[(epoch / shot_every - 1) as usize % cycle.len()];
        let truth = Scene {
            camera: scene.camera,
            subjects: true_subjects(templates, &wearers, t_s),
        };
        let reference = compose(&truth, library, &request);
        let framed = framed_subjects(library, &request);
        for (k, profile) in Profile::BOTH.into_iter().enumerate() {
            let estimated = Scene {
                camera: scene.camera,
                subjects: std::array::from_fn(|i| {
                    let e = wearers[i].latest[k]
                        .as_ref()
                        .expect("every receiver has an epoch at t = 0");
                    tracked_subject(&templates[i], &e.state)
                }),
            };
            let result = match (&reference, compose(&estimated, library, &request)) {
                (Err(e), _) => Err(format!("reference (truth): {e}")),
                (_, Err(e)) => Err(e.to_string()),
                (Ok(r), Ok(planned)) => Ok(measure(&planned, r, &truth, &framed)),
            };
            shots.push(PlannedShot {
                t_s,
                shot: request.shot,
                primary: request.primary,
                profile,
                result,
            });
        }
    }
    ScreenExperiment {
        subject_names: templates.each_ref().map(|s| s.name.clone()),
        duration_s: config.duration_s,
        shots,
        world,
    }
}
