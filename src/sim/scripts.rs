//! Scene scripts: named ways for the two subjects of a scene to move, as path motions for the
//! simulated trackers.
//!
//! Owns [`SceneScript`] (the names, their descriptions and parsing) and the choreography: each
//! script turns into one [`Motion`] per subject, a [`MotionScript::Path`] (or standing), starting
//! exactly at the subject's scene position and facing its scene gaze. Every walker first stands
//! for a moment, turns on the spot to its walking direction (the gaze turning with it, or kept
//! on the partner when circling), moves, and ends standing. Paths start on command: start both
//! subjects' at the same instant (`start_path`), so scripts that keep the pair side by side do
//! so.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::fmt;
use std::str::FromStr;

use crate::core::attitude::wrap_pi;
use crate::core::geometry::{LineOfAction, Vec3, horizontal, horizontal_unit};
use crate::core::model::{Scene, Subject};
use crate::sim::piksi::{Motion, MotionScript, PathLeg, PathScript};

/// Standing still at the start, before anyone moves.
const LEAD_IN_S: f64 = 3.0;
/// Turning on the spot to the walking direction, and the shape of the turn rate over it (in
/// equal pieces, rising, holding, falling; 0 after the last).
const TURN_S: f64 = 4.5;
const TURN_RATE_SHAPE: [f64; 8] = [
    1.0 / 3.0,
    2.0 / 3.0,
    1.0,
    1.0,
    1.0,
    1.0,
    2.0 / 3.0,
    1.0 / 3.0,
];
/// How long speeds and turn rates take to change.
const BLEND_S: f64 = 1.5;
/// Walking pace.
const WALK_M_S: f64 = 1.4;
/// Walking between turns (walk-together) and away (walk-away).
const WALK_S: f64 = 6.0;
/// The turn walk-together makes partway, and the shortest time it takes.
const PAIR_TURN_RAD: f64 = FRAC_PI_4;
const PAIR_TURN_S: f64 = 3.0;
/// In a turn the inner walker keeps at least this share of the outer one's speed.
const INNER_SPEED_SHARE: f64 = 0.5;
/// Walk-away's pause before turning back.
const PAUSE_S: f64 = 3.0;
/// At-camera stops this far from the camera, on the ground.
const AT_CAMERA_STOP_M: f64 = 1.0;
/// Circling pace, and the fastest turn it may need (close subjects circle slower).
const CIRCLING_M_S: f64 = 1.0;
const CIRCLING_MAX_YAW_RATE_RAD_S: f64 = 1.0;
/// Jogging pace, its ramp up and down, and how long it holds.
const JOG_M_S: f64 = 3.0;
const JOG_BLEND_S: f64 = 2.0;
const JOG_S: f64 = 6.0;
/// Stop-and-go: walking, stopping, and its quicker blends.
const STOP_AND_GO_WALK_S: f64 = 3.0;
const STOP_AND_GO_STOP_S: f64 = 2.0;
const STOP_AND_GO_BLEND_S: f64 = 1.0;

/// What the two subjects of a scene do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneScript {
    WalkTogether,
    WalkAway,
    AtCamera,
    Circling,
    Jog,
    StopAndGo,
}

impl SceneScript {
    pub const ALL: [SceneScript; 6] = [
        SceneScript::WalkTogether,
        SceneScript::WalkAway,
        SceneScript::AtCamera,
        SceneScript::Circling,
        SceneScript::Jog,
        SceneScript::StopAndGo,
    ];

    /// The name used on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            SceneScript::WalkTogether => "walk-together",
            SceneScript::WalkAway => "walk-away",
            SceneScript::AtCamera => "at-camera",
            SceneScript::Circling => "circling",
            SceneScript::Jog => "jog",
            SceneScript::StopAndGo => "stop-and-go",
        }
    }

    /// One line on what happens.
    pub fn describe(self) -> &'static str {
        match self {
            SceneScript::WalkTogether => {
                "both turn to the left-hand perpendicular of A->B and walk side by side at \
                 1.4 m/s, turn 45 degrees together away from the camera's side, walk on, stop"
            }
            SceneScript::WalkAway => {
                "B walks away from A at 1.4 m/s for 6 s, stops and turns back to face A; A stands"
            }
            SceneScript::AtCamera => {
                "A walks straight at the camera at 1.4 m/s and stops 1 m from it (ground \
                 distance), through its safety sphere; B stands"
            }
            SceneScript::Circling => {
                "both walk half a circle counter-clockwise around their midpoint at 1 m/s, \
                 looking at each other"
            }
            SceneScript::Jog => {
                "A turns to its side away from the camera and jogs at 3 m/s for 6 s, ramping up \
                 and easing to a stop over 2 s; B stands"
            }
            SceneScript::StopAndGo => {
                "both walk side by side at 1.4 m/s for 3 s, stop for 2 s, three times, and stop"
            }
        }
    }

    /// The fastest any subject walks in this script, m/s.
    pub fn speed_m_s(self) -> f64 {
        match self {
            SceneScript::Circling => CIRCLING_M_S,
            SceneScript::Jog => JOG_M_S,
            _ => WALK_M_S,
        }
    }

    /// Each subject's motion, A first, with the camera at `camera_m` (ENU). Each starts with its
    /// head centre at the subject's `position_m`, facing its gaze, until its path is started.
    pub fn motions(&self, scene: &Scene, camera_m: Vec3) -> [Motion; 2] {
        let [a, b] = &scene.subjects;
        let paths = match self {
            SceneScript::WalkTogether => side_by_side(scene, camera_m, walk_together_legs),
            SceneScript::StopAndGo => side_by_side(scene, camera_m, stop_and_go_legs),
            SceneScript::WalkAway => [None, Some(walk_away(a, b))],
            SceneScript::AtCamera => [at_camera(a, camera_m), None],
            SceneScript::Circling => circling(scene),
            SceneScript::Jog => [Some(jog(a, camera_m)), None],
        };
        let [path_a, path_b] = paths;
        [subject_motion(a, path_a), subject_motion(b, path_b)]
    }

    /// From the start of the paths to when every subject has stopped, seconds.
    pub fn duration_s(&self, scene: &Scene, camera_m: Vec3) -> f64 {
        self.motions(scene, camera_m)
            .iter()
            .map(|motion| match &motion.script {
                MotionScript::Path(path) => path.duration_s(),
                _ => 0.0,
            })
            .fold(0.0, f64::max)
    }
}

impl fmt::Display for SceneScript {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A name that is no scene script.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown scene script {name:?}: expected one of {}", valid_names())]
pub struct UnknownSceneScript {
    pub name: String,
}

fn valid_names() -> String {
    SceneScript::ALL.map(SceneScript::as_str).join(", ")
}

impl FromStr for SceneScript {
    type Err = UnknownSceneScript;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        SceneScript::ALL
            .into_iter()
            .find(|script| script.as_str() == name)
            .ok_or_else(|| UnknownSceneScript {
                name: name.to_owned(),
            })
    }
}

/// Compass heading of a horizontal direction, radians clockwise from north.
fn compass_heading_rad(v: &Vec3) -> f64 {
    v.x.atan2(v.y)
}

/// The horizontal unit vector at compass heading `heading_rad`.
fn direction(heading_rad: f64) -> Vec3 {
    Vec3::new(heading_rad.sin(), heading_rad.cos(), 0.0)
}

/// The right-hand horizontal perpendicular of `v` (a compass turn of +90°).
fn right_of(v: &Vec3) -> Vec3 {
    Vec3::new(v.y, -v.x, 0.0)
}

fn gaze_heading_rad(subject: &Subject) -> f64 {
    compass_heading_rad(&subject.gaze)
}

/// `subject` standing, or walking `path`, from its scene pose.
fn subject_motion(subject: &Subject, path: Option<PathScript>) -> Motion {
    let eye_height_m = subject.position_m.z - subject.ground_z_m();
    let p = subject.position_m;
    Motion {
        script: path.map_or(MotionScript::Standing, MotionScript::Path),
        start_ground_m: Vec3::new(p.x, p.y, p.z - eye_height_m),
        start_heading_rad: gaze_heading_rad(subject),
        eye_height_m,
    }
}

/// Builds a path leg by leg, remembering the gaze offset.
struct Legs {
    legs: Vec<PathLeg>,
    blend_s: f64,
    gaze_offset_rad: f64,
}

impl Legs {
    /// Standing through the lead-in; later changes take `blend_s`.
    fn new(blend_s: f64) -> Self {
        let mut legs = Self {
            legs: Vec::new(),
            blend_s,
            gaze_offset_rad: 0.0,
        };
        legs.stand(LEAD_IN_S);
        legs
    }

    fn push(&mut self, duration_s: f64, blend_s: f64, speed_m_s: f64, yaw_rate_rad_s: f64) {
        self.legs.push(PathLeg {
            duration_s,
            blend_s: blend_s.min(duration_s),
            speed_m_s,
            yaw_rate_rad_s,
            gaze_offset_rad: self.gaze_offset_rad,
        });
    }

    /// Move at `speed_m_s`, turning at `yaw_rate_rad_s`, for `duration_s` (the change blending
    /// in at its start).
    fn go(&mut self, duration_s: f64, speed_m_s: f64, yaw_rate_rad_s: f64) {
        self.push(duration_s, self.blend_s, speed_m_s, yaw_rate_rad_s);
    }

    /// Come to a stand (if moving) and stand for `duration_s`. A stop after moving at a speed
    /// for `D` seconds leaves `speed · D` walked: the blends' halves make up for each other.
    fn stand(&mut self, duration_s: f64) {
        self.go(duration_s, 0.0, 0.0);
    }

    /// Turn on the spot (from standing) so that the gaze turns by `gaze_turn_rad` (compass
    /// sense) and the gaze offset ends at `gaze_offset_rad`: the body turns by the difference.
    /// The turn rate rises and falls through [`TURN_RATE_SHAPE`], one smoothstep piece each;
    /// at every piece's end the gaze has turned the body's share of its turn, so a gaze held
    /// while the body turns under it strays by only a degree or two in between.
    fn turn_on_the_spot(&mut self, gaze_turn_rad: f64, gaze_offset_rad: f64) {
        let start_offset_rad = self.gaze_offset_rad;
        let body_turn_rad = gaze_turn_rad + start_offset_rad - gaze_offset_rad;
        if body_turn_rad == 0.0 {
            // Only the head turns: one smoothstep.
            self.gaze_offset_rad = gaze_offset_rad;
            self.push(TURN_S, TURN_S, 0.0, 0.0);
            return;
        }
        let piece_s = TURN_S / (TURN_RATE_SHAPE.len() + 1) as f64;
        let shape_sum: f64 = TURN_RATE_SHAPE.iter().sum();
        let peak_rad_s = body_turn_rad / (piece_s * shape_sum);
        let pieces = TURN_RATE_SHAPE.len() + 1;
        let (mut rate_rad_s, mut turned_rad) = (0.0, 0.0);
        for k in 1..=pieces {
            let next_rad_s = TURN_RATE_SHAPE.get(k - 1).map_or(0.0, |w| w * peak_rad_s);
            turned_rad += piece_s * 0.5 * (rate_rad_s + next_rad_s);
            rate_rad_s = next_rad_s;
            let share = turned_rad / body_turn_rad;
            self.gaze_offset_rad = start_offset_rad + (gaze_offset_rad - start_offset_rad) * share;
            self.push(piece_s, piece_s, 0.0, rate_rad_s);
        }
        self.gaze_offset_rad = gaze_offset_rad;
    }

    /// Turn on the spot from compass `from_rad` to `to_rad` the short way, looking ahead.
    fn face(&mut self, from_rad: f64, to_rad: f64) {
        self.turn_on_the_spot(wrap_pi(to_rad - from_rad), 0.0);
    }

    fn script(self) -> PathScript {
        PathScript::new(self.legs)
    }
}

/// Where a side-by-side pair walks: the left-hand perpendicular of A->B (both perpendiculars are
/// equally square to any camera's view across the pair, so the camera does not choose), and
/// which way it turns: away from the camera's side of the walk (left when it is dead ahead).
fn pair_walk(scene: &Scene, camera_m: Vec3) -> (Vec3, f64) {
    let [a, b] = &scene.subjects;
    let walk = LineOfAction::through(&a.position_m, &b.position_m)
        .map_or_else(|| direction(gaze_heading_rad(a)), |line| line.normal);
    let midpoint_m = 0.5 * (a.position_m + b.position_m);
    let camera_side = horizontal(&(camera_m - midpoint_m)).dot(&right_of(&walk));
    let turn_sign = if camera_side >= 0.0 { -1.0 } else { 1.0 };
    (walk, turn_sign)
}

/// Both subjects face the pair's walking direction, then follow `moves` with their offset to
/// the right of the midpoint (metres) and the pair's separation.
fn side_by_side(
    scene: &Scene,
    camera_m: Vec3,
    moves: fn(&mut Legs, f64, f64, f64),
) -> [Option<PathScript>; 2] {
    let (walk, turn_sign) = pair_walk(scene, camera_m);
    let heading_rad = compass_heading_rad(&walk);
    let [a, b] = &scene.subjects;
    let midpoint_m = 0.5 * (a.position_m + b.position_m);
    let separation_m = horizontal(&(b.position_m - a.position_m)).norm();
    [a, b].map(|subject| {
        let mut legs = Legs::new(BLEND_S);
        legs.face(gaze_heading_rad(subject), heading_rad);
        let right_m = horizontal(&(subject.position_m - midpoint_m)).dot(&right_of(&walk));
        moves(&mut legs, right_m, separation_m, turn_sign);
        Some(legs.script())
    })
}

/// Walk, turn 45° as a rigid pair (the outer walker at the walking pace), walk, stop.
fn walk_together_legs(legs: &mut Legs, right_m: f64, separation_m: f64, turn_sign: f64) {
    // The inner walker, `separation` nearer the centre, keeps its share of the outer's speed.
    let turn_s =
        PAIR_TURN_S.max(PAIR_TURN_RAD * separation_m / ((1.0 - INNER_SPEED_SHARE) * WALK_M_S));
    let yaw_rate_rad_s = turn_sign * PAIR_TURN_RAD / turn_s;
    let midpoint_m_s = WALK_M_S - yaw_rate_rad_s.abs() * 0.5 * separation_m;
    // Turning right (positive), a walker to the right is nearer the centre.
    let speed_m_s = midpoint_m_s - yaw_rate_rad_s * right_m;
    legs.go(WALK_S, WALK_M_S, 0.0);
    legs.go(turn_s, speed_m_s, yaw_rate_rad_s);
    legs.go(WALK_S, WALK_M_S, 0.0);
    legs.stand(BLEND_S);
}

/// Walk 3 s, stop 2 s, three times over, and stop.
fn stop_and_go_legs(legs: &mut Legs, _right_m: f64, _separation_m: f64, _turn_sign: f64) {
    legs.blend_s = STOP_AND_GO_BLEND_S;
    for stop_s in [STOP_AND_GO_STOP_S, STOP_AND_GO_STOP_S, STOP_AND_GO_BLEND_S] {
        legs.go(STOP_AND_GO_WALK_S, WALK_M_S, 0.0);
        legs.stand(stop_s);
    }
}

/// B turns away from A, walks 6 s, stops, pauses and turns back to face A.
fn walk_away(a: &Subject, b: &Subject) -> PathScript {
    let away = horizontal_unit(&(b.position_m - a.position_m))
        .unwrap_or_else(|| direction(gaze_heading_rad(b)));
    let away_rad = compass_heading_rad(&away);
    let mut legs = Legs::new(BLEND_S);
    legs.face(gaze_heading_rad(b), away_rad);
    legs.go(WALK_S, WALK_M_S, 0.0);
    legs.stand(PAUSE_S);
    legs.face(away_rad, away_rad + PI);
    legs.script()
}

/// A turns to the camera and walks straight at it, stopping 1 m short (ground distance); none
/// when the camera is straight above it.
fn at_camera(a: &Subject, camera_m: Vec3) -> Option<PathScript> {
    let to_camera = horizontal(&(camera_m - a.position_m));
    let toward = horizontal_unit(&to_camera)?;
    let mut legs = Legs::new(BLEND_S);
    legs.face(gaze_heading_rad(a), compass_heading_rad(&toward));
    let distance_m = to_camera.norm() - AT_CAMERA_STOP_M;
    if distance_m > 0.0 {
        // Slower than the pace only when too close to reach it.
        let walk_s = (distance_m / WALK_M_S).max(BLEND_S);
        legs.go(walk_s, distance_m / walk_s, 0.0);
        legs.stand(BLEND_S);
    }
    Some(legs.script())
}

/// Both turn to the counter-clockwise tangent of the circle through them about their midpoint,
/// looking at the centre, and walk half of it.
fn circling(scene: &Scene) -> [Option<PathScript>; 2] {
    let [a, b] = &scene.subjects;
    let centre_m = 0.5 * (a.position_m + b.position_m);
    let radius_m = 0.5 * horizontal(&(b.position_m - a.position_m)).norm();
    let speed_m_s = CIRCLING_M_S.min(CIRCLING_MAX_YAW_RATE_RAD_S * radius_m);
    // Counter-clockwise seen from above is a compass turn to the left.
    let yaw_rate_rad_s = -speed_m_s / radius_m;
    let walk_s = PI / yaw_rate_rad_s.abs();
    [a, b].map(|subject| {
        let inward = horizontal(&(centre_m - subject.position_m));
        let gaze_turn_rad = wrap_pi(compass_heading_rad(&inward) - gaze_heading_rad(subject));
        // The tangent is a right angle right of the centre, so the gaze is a right angle left of
        // the walking heading.
        let mut legs = Legs::new(BLEND_S);
        legs.turn_on_the_spot(gaze_turn_rad, -FRAC_PI_2);
        legs.go(walk_s, speed_m_s, yaw_rate_rad_s);
        legs.stand(BLEND_S);
        Some(legs.script())
    })
}

/// A turns to its side away from the camera (right on a tie) and jogs, then eases to a stop.
fn jog(a: &Subject, camera_m: Vec3) -> PathScript {
    let gaze_rad = gaze_heading_rad(a);
    let right = right_of(&direction(gaze_rad));
    let to_camera = horizontal(&(camera_m - a.position_m));
    let turn_rad = if right.dot(&to_camera) > 0.0 {
        -FRAC_PI_2
    } else {
        FRAC_PI_2
    };
    let mut legs = Legs::new(BLEND_S);
    legs.turn_on_the_spot(turn_rad, 0.0);
    legs.blend_s = JOG_BLEND_S;
    legs.go(JOG_S, JOG_M_S, 0.0);
    legs.stand(JOG_BLEND_S);
    legs.script()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::model::{DEFAULT_ASPECT, SceneInput, SubjectInput};
    use crate::sim::piksi::jet::{rate3, value3};
    use crate::sim::piksi::motion::{HeadJets, Trajectory};

    fn subject(name: &str, position_m: [f64; 3], gaze: [f64; 3], height_m: f64) -> SubjectInput {
        SubjectInput {
            name: name.to_owned(),
            position_m,
            gaze,
            height_m,
            d_min_m: 2.0,
        }
    }

    /// Facing each other 8 m apart (playing catch), a turned pair 3 m apart on a slope, and a
    /// selfie pair 1 m apart; each with a camera.
    fn scenes() -> Vec<(Scene, Vec3)> {
        let scene = |a: SubjectInput, b: SubjectInput| {
            SceneInput {
                fov_max_deg: 64.4,
                aspect: DEFAULT_ASPECT,
                subjects: vec![a, b],
            }
            .validate()
            .unwrap()
        };
        vec![
            (
                scene(
                    subject("Sam", [0.0, 0.0, 1.64], [1.0, 0.0, 0.0], 1.76),
                    subject("Jo", [8.0, 0.0, 1.52], [-1.0, 0.0, 0.0], 1.63),
                ),
                Vec3::new(4.0, -9.0, 3.0),
            ),
            (
                scene(
                    subject("Ana", [2.0, -1.0, 11.6], [0.6, 0.8, 0.0], 1.70),
                    subject("Ben", [4.4, 0.8, 11.9], [-0.8, 0.0, -0.6], 1.85),
                ),
                Vec3::new(-5.0, 7.0, 14.0),
            ),
            (
                scene(
                    subject("Maya", [0.0, 0.0, 1.58], [0.0, 1.0, 0.0], 1.68),
                    subject("Theo", [1.0, 0.0, 1.70], [-0.1736482, 0.9848078, 0.0], 1.81),
                ),
                Vec3::new(0.5, 6.0, 2.5),
            ),
        ]
    }

    fn started(motions: [Motion; 2]) -> [Trajectory; 2] {
        motions.map(|motion| {
            let mut trajectory = Trajectory::new(motion);
            trajectory.start_path(0.0);
            trajectory
        })
    }

    /// Every pose from the start to a few seconds after the end, 20 Hz.
    fn poses(trajectory: &Trajectory, duration_s: f64) -> impl Iterator<Item = HeadJets> + '_ {
        (0..=((duration_s + 5.0) * 20.0) as usize).map(|i| trajectory.at(i as f64 * 0.05))
    }

    fn finite(pose: &HeadJets) -> bool {
        let angles = [pose.heading_rad, pose.pitch_rad, pose.roll_rad];
        pose.head_m
            .iter()
            .chain(&angles)
            .all(|j| j.value.is_finite() && j.rate.is_finite() && j.accel.is_finite())
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for script in SceneScript::ALL {
            assert_eq!(script.as_str().parse::<SceneScript>(), Ok(script));
            assert_eq!(script.to_string(), script.as_str());
            assert!(!script.describe().is_empty());
        }
        let error = "moonwalk".parse::<SceneScript>().unwrap_err().to_string();
        assert!(error.contains("moonwalk"), "{error}");
        for script in SceneScript::ALL {
            assert!(error.contains(script.as_str()), "{error}");
        }
    }

    #[test]
    fn every_script_starts_at_the_scene_and_moves_within_its_speed() {
        for (scene, camera_m) in scenes() {
            for script in SceneScript::ALL {
                let duration_s = script.duration_s(&scene, camera_m);
                assert!(duration_s > 0.0, "{script}");
                let trajectories = started(script.motions(&scene, camera_m));
                for (trajectory, subject) in trajectories.iter().zip(&scene.subjects) {
                    let start = trajectory.at(0.0);
                    assert!((value3(&start.head_m) - subject.position_m).norm() < 1e-12);
                    let heading_rad = compass_heading_rad(&subject.gaze);
                    assert!(wrap_pi(start.heading_rad.value - heading_rad).abs() < 1e-12);
                    let limit_m_s = script.speed_m_s() * 1.01;
                    for pose in poses(trajectory, duration_s) {
                        assert!(finite(&pose), "{script} {}", subject.name);
                        let speed_m_s = rate3(&pose.head_m).xy().norm();
                        assert!(speed_m_s <= limit_m_s, "{script} {speed_m_s} m/s");
                    }
                    // Standing at the end.
                    let end = trajectory.at(duration_s);
                    assert!(rate3(&end.head_m).norm() < 1e-9, "{script}");
                    assert!(end.heading_rad.rate.abs() < 1e-9, "{script}");
                    let later = value3(&trajectory.at(duration_s + 30.0).head_m);
                    assert!((later - value3(&end.head_m)).norm() < 1e-9, "{script}");
                }
            }
        }
    }

    #[test]
    fn side_by_side_scripts_keep_the_pair_side_by_side() {
        for (scene, camera_m) in scenes() {
            for script in [SceneScript::WalkTogether, SceneScript::StopAndGo] {
                let duration_s = script.duration_s(&scene, camera_m);
                let [a, b] = started(script.motions(&scene, camera_m));
                let start_m = (scene.subjects[1].position_m - scene.subjects[0].position_m).norm();
                let moved_m =
                    (value3(&a.at(duration_s).head_m) - scene.subjects[0].position_m).norm();
                assert!(moved_m > 10.0, "{script} moved only {moved_m} m");
                for (pa, pb) in poses(&a, duration_s).zip(poses(&b, duration_s)) {
                    let apart_m = (value3(&pb.head_m) - value3(&pa.head_m)).norm();
                    assert!(
                        (apart_m / start_m - 1.0).abs() < 0.02,
                        "{script}: {apart_m} m"
                    );
                }
            }
        }
    }

    #[test]
    fn at_camera_ends_a_metre_from_the_camera_and_the_other_stands() {
        for (scene, camera_m) in scenes() {
            let script = SceneScript::AtCamera;
            let duration_s = script.duration_s(&scene, camera_m);
            let [a, b] = started(script.motions(&scene, camera_m));
            let end_m = value3(&a.at(duration_s).head_m);
            let ground_m = horizontal(&(camera_m - end_m)).norm();
            assert!((ground_m - 1.0).abs() < 1e-6, "{ground_m} m");
            let to_camera = horizontal(&(camera_m - end_m));
            let heading_rad = a.at(duration_s).heading_rad.value;
            assert!((direction(heading_rad) - to_camera / ground_m).norm() < 1e-9);
            assert_eq!(b.motion().script, MotionScript::Standing);
        }
    }

    #[test]
    fn walk_away_turns_back_to_face_a() {
        for (scene, camera_m) in scenes() {
            let script = SceneScript::WalkAway;
            let duration_s = script.duration_s(&scene, camera_m);
            let [_, b] = started(script.motions(&scene, camera_m));
            let end = b.at(duration_s);
            let [pa, pb] = [scene.subjects[0].position_m, scene.subjects[1].position_m];
            let walked_m = horizontal(&(value3(&end.head_m) - pb)).norm();
            assert!((walked_m - WALK_M_S * WALK_S).abs() < 1e-6, "{walked_m} m");
            let to_a = horizontal_unit(&(pa - value3(&end.head_m))).unwrap();
            assert!((direction(end.heading_rad.value) - to_a).norm() < 1e-9);
        }
    }

    #[test]
    fn circlers_end_half_a_turn_round_looking_at_each_other() {
        for (scene, camera_m) in scenes() {
            let script = SceneScript::Circling;
            let duration_s = script.duration_s(&scene, camera_m);
            let [a, b] = started(script.motions(&scene, camera_m));
            let [pa, pb] = [scene.subjects[0].position_m, scene.subjects[1].position_m];
            let (end_a, end_b) = (a.at(duration_s), b.at(duration_s));
            // Swapped places (on the ground), each looking at the other.
            assert!(horizontal(&(value3(&end_a.head_m) - pb)).norm() < 1e-6);
            assert!(horizontal(&(value3(&end_b.head_m) - pa)).norm() < 1e-6);
            let a_to_b = horizontal_unit(&(pa - pb)).unwrap();
            assert!((direction(end_a.heading_rad.value) - a_to_b).norm() < 1e-9);
            assert!((direction(end_b.heading_rad.value) + a_to_b).norm() < 1e-9);
            // On the circle all the way, counter-clockwise.
            let centre_m = horizontal(&(0.5 * (pa + pb)));
            let radius_m = 0.5 * horizontal(&(pb - pa)).norm();
            for pose in poses(&a, duration_s) {
                let r = horizontal(&value3(&pose.head_m)) - centre_m;
                assert!((r.norm() - radius_m).abs() < 1e-6);
                assert!(r.x * pose.head_m[1].rate - r.y * pose.head_m[0].rate >= -1e-12);
            }
        }
    }
}
