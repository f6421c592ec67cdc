//! The live-shot controller: one tick at the stream rate from the subjects' tracks to the next
//! setpoint (see the module documentation of `core::live` for the steps).

use crate::core::estimation::UNCERTAINTY_SIGMAS;
use crate::core::flight::VehicleProfile;
use crate::core::flight::link_loss::Setpoint;
use crate::core::framing::FramingTarget;
use crate::core::geometry::Vec3;
use crate::core::live::aim::view_to;
use crate::core::live::anchor::{Anchor, wrap_rad};
use crate::core::live::follow::{
    Angle, AngleLimits, Kinematic, MotionLimits, Orbit, advance, clamp_norm, follow_angle,
    jerk_around, jerk_towards,
};
use crate::core::live::safety::{
    MovingSphere, escape_clearance_m, stop_clearance_m, tick_clearance_m,
};
use crate::core::live::{LiveParams, YieldOrder};
use crate::core::model::Scene;
use crate::core::shots::{Shot, ShotLibrary, ShotRequest, compose};
use crate::core::timing::TrajectorySample;

pub use crate::core::live::anchor::SubjectTrack;

/// Live (re-composed as the subjects move) or locked (the pose held where it was locked; the
/// safety filter still pushes the camera away from a subject who comes at it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LiveMode {
    Live,
    Locked,
}

/// How the tick kept the shot.
#[derive(Clone, Debug, PartialEq)]
pub enum LiveStatus {
    /// On its composition, within the limits.
    Keeping,
    /// The limits cannot keep up: the shot's size (the camera lags its pose) and/or its
    /// placement (the aim is rate-limited) give.
    Yielding { size: bool, placement: bool },
    /// A subject's predicted motion leaves no room on the followed path: the camera is pushed
    /// away (the shot gives); `short_m` where even the escape is short of the link-loss rule
    /// (escaping on keeps out of the spheres, but a stop now would not).
    Escaping { short_m: Option<f64> },
    /// The shot could not be composed where the subjects are now (the last pose is kept).
    NoShot(String),
    /// No motion keeps the camera out of every sphere: hold (BRAKE) now.
    Hold(String),
}

impl LiveStatus {
    /// One line for the console and the command line.
    pub fn describe(&self) -> String {
        match self {
            LiveStatus::Keeping => "live: keeping the shot".into(),
            LiveStatus::Yielding { size, placement } => format!(
                "live: the limits cannot keep up: {}",
                match (size, placement) {
                    (true, true) => "size and placement yield",
                    (true, false) => "size yields",
                    _ => "placement yields",
                }
            ),
            LiveStatus::Escaping { short_m: None } => {
                "live: a subject comes too close: the camera backs away".into()
            }
            LiveStatus::Escaping { short_m: Some(m) } => format!(
                "live: WARNING: a subject comes at the camera faster than it can back away \
                 ({m:.2} m short of the link-loss rule)"
            ),
            LiveStatus::NoShot(why) => format!("live: no shot where the subjects are: {why}"),
            LiveStatus::Hold(why) => format!("live: HOLD: {why}"),
        }
    }
}

/// One tick's output.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveTick {
    /// The setpoint to send now.
    pub sample: TrajectorySample,
    pub status: LiveStatus,
    /// The shot's target on the frame, its field of view and aspect.
    pub framing: FramingTarget,
    /// Where the shot's camera would be now (its re-composed pose), if any.
    pub goal_m: Option<Vec3>,
    /// The least clearance of the setpoint's stops to the moving spheres, metres.
    pub stop_clearance_m: f64,
}

/// A setpoint's clearances to the moving spheres, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clearance {
    /// The link-loss rule's: both stops followed until `after_stop_s` past rest.
    rule_m: f64,
    /// The rule's where it holds, else that of escaping on at the vehicle's acceleration with
    /// the stream alive (and the tick's): below 0, no safe motion is left.
    strict_m: f64,
}

/// The setpoint chosen for the next tick.
#[derive(Clone, Copy, Debug)]
struct Next {
    state: Kinematic,
    jerk_m_s3: Vec3,
    clearance: Clearance,
    escaping: bool,
}

/// The re-composed pose the camera follows.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Goal {
    look_from_m: Vec3,
    velocity_m_s: Vec3,
    look_at_m: Vec3,
    fov_rad: f64,
    target: (f64, f64),
}

/// How far ahead of the lead the second composition is made (for the pose's velocity), s.
const VELOCITY_BASE_S: f64 = 0.5;
/// A camera further than this share of its distance to the framed point off its pose is
/// yielding size.
const SIZE_TOLERANCE: f64 = 0.05;
/// A view further than this off its aim is yielding placement, radians.
const PLACEMENT_TOLERANCE_RAD: f64 = 0.01;
/// Escape blends tried, from the nominal setpoint towards the full escape.
const ESCAPE_BLENDS: [f64; 5] = [0.2, 0.4, 0.6, 0.8, 1.0];
/// Weight of straight up in the escape direction (people stand on the ground).
const ESCAPE_UP: f64 = 0.3;
/// The time constant with which a motion allowance shrinks once a subject slows or turns
/// away, seconds.
const ALLOWANCE_DECAY_S: f64 = 3.0;
/// How far off its setpoints the flight margin expects the vehicle (`director::FLIGHT_MARGIN_M`
/// allows for 0.1 m of tracking in calm air), metres: beyond it the spheres grow.
const TRACKING_BUDGET_M: f64 = 0.1;
/// How far above the geofence's floor a live pose is held, metres: the vehicle's own height
/// wavers by a few decimetres while it follows, and the fence guard brakes on what it reports.
const GOAL_FLOOR_M: f64 = 1.0;
/// What a BRAKE run keeps above the geofence's floor, metres.
const FLOOR_MARGIN_M: f64 = 0.5;
/// The share of the vehicle's climb and descent rates a live camera uses.
const LIVE_VERTICAL_SHARE: f64 = 0.25;
/// Smoothing of the aim's rate feed-forward (per tick).
const AIM_RATE_SMOOTHING: f64 = 0.3;

/// How much further from a moving subject a shot stands, so that the stops of a camera at
/// `camera_m` moving with it stay clear: the ground a stop from the subject's speed loses to
/// it (the link-loss brake, `|u|^2 / (2 a_b)`), its speed towards the camera over the guided
/// timeout and the time after the stop, and the sphere's growth until the stop's check ends,
/// all as far as it walks (`motion_share`, `LiveParams::motion_share`), metres.
pub fn motion_allowance_m(
    profile: &VehicleProfile,
    params: &LiveParams,
    camera_m: &Vec3,
    track: &SubjectTrack,
    motion_share: f64,
) -> f64 {
    let speed = track.velocity_m_s.norm();
    let link = &profile.link;
    let stop_s = link.guid_timeout_s + speed / link.brake_deceleration_m_s2;
    // A subject walking at the camera closes on a stopped vehicle for the whole stop and
    // after it: its speed towards the camera counts for that long.
    let towards_m_s = (camera_m - track.position_m)
        .try_normalize(1e-9)
        .map_or(0.0, |d| track.velocity_m_s.dot(&d).max(0.0));
    motion_share
        * (speed * speed / (2.0 * link.brake_deceleration_m_s2)
            + towards_m_s * (link.guid_timeout_s + params.after_stop_s)
            + params.subject_speed_uncertainty_m_s * (stop_s + params.after_stop_s))
}

/// Keeps one shot live.
#[derive(Clone, Debug)]
pub struct LiveController {
    request: ShotRequest,
    params: LiveParams,
    profile: VehicleProfile,
    /// Added to every sphere the shot is composed around, metres.
    margin_m: f64,
    mode: LiveMode,
    anchors: Option<[Anchor; 2]>,
    motion: Kinematic,
    yaw: Angle,
    pitch: Angle,
    fov_rad: f64,
    goal: Option<Goal>,
    locked: Option<Goal>,
    aim_rates: (f64, f64),
    last_aim: Option<(f64, f64)>,
    /// Each subject's motion allowance now, metres: up at once, down slowly.
    allowances_m: [f64; 2],
    /// How far the vehicle has been off its setpoints beyond what the flight margin allows
    /// for, metres: up at once, down slowly. Every sphere is grown by it.
    tracking_allowance_m: f64,
    t_s: f64,
}

impl LiveController {
    /// Keep `request` (its side fixed: the session's) live from the setpoint `start` (the last
    /// sample of the move that reached the shot, or the vehicle's state).
    pub fn new(
        request: ShotRequest,
        start: &TrajectorySample,
        profile: &VehicleProfile,
        params: LiveParams,
        margin_m: f64,
    ) -> Self {
        Self {
            request,
            params,
            profile: profile.clone(),
            margin_m,
            mode: LiveMode::Live,
            anchors: None,
            motion: Kinematic {
                position_m: start.look_from_m,
                velocity_m_s: start.velocity_m_s,
                acceleration_m_s2: start.acceleration_m_s2,
            },
            yaw: Angle {
                angle_rad: start.yaw_rad,
                rate_rad_s: start.yaw_rate_rad_s,
            },
            pitch: Angle {
                angle_rad: start.gimbal_pitch_rad,
                rate_rad_s: start.gimbal_rate_rad_s,
            },
            fov_rad: start.fov_rad,
            goal: None,
            locked: None,
            aim_rates: (0.0, 0.0),
            last_aim: None,
            allowances_m: [0.0; 2],
            tracking_allowance_m: 0.0,
            t_s: start.t_s,
        }
    }

    /// Keep `request` live instead, from the setpoint `start` (the last of the move that
    /// reached it), with the same profile, parameters, margin and mode.
    pub fn retarget(&mut self, request: ShotRequest, start: &TrajectorySample) {
        let mode = self.mode;
        *self = Self::new(request, start, &self.profile, self.params, self.margin_m);
        self.set_mode(mode);
    }

    pub fn mode(&self) -> LiveMode {
        self.mode
    }

    /// Switch between live and locked; locking holds the pose being followed now.
    pub fn set_mode(&mut self, mode: LiveMode) {
        if mode == LiveMode::Locked && self.mode == LiveMode::Live {
            self.locked = self.goal.map(|g| Goal {
                velocity_m_s: Vec3::zeros(),
                ..g
            });
        }
        self.mode = mode;
    }

    /// The scene the shot is composed in: `template` (names, heights, spheres, camera) with
    /// each subject at its anchor `ahead_s` on, facing its anchor's gaze, its sphere grown by
    /// the margin, its tracker's uncertainty and its motion allowance.
    fn predicted_scene(&self, template: &Scene, tracks: &[SubjectTrack; 2], ahead_s: f64) -> Scene {
        let mut scene = template.clone();
        if let Some(anchors) = &self.anchors {
            for (i, subject) in scene.subjects.iter_mut().enumerate() {
                subject.position_m = anchors[i].predicted_m(&tracks[i], ahead_s);
                subject.gaze = anchors[i].gaze();
                subject.d_min_m += self.margin_m
                    + UNCERTAINTY_SIGMAS * tracks[i].sigma_m
                    + self.allowances_m[i]
                    + self.tracking_allowance_m;
            }
        }
        scene
    }

    /// The pose `ahead_s` on, held inside the geofence.
    fn compose_at(
        &self,
        template: &Scene,
        tracks: &[SubjectTrack; 2],
        library: &ShotLibrary,
        ahead_s: f64,
    ) -> Result<(Shot, Vec3), String> {
        let scene = self.predicted_scene(template, tracks, ahead_s);
        let shot = compose(&scene, library, &self.request).map_err(|e| e.to_string())?;
        let from = self.inside_fence(&shot.pose.look_from_m);
        Ok((shot, from))
    }

    fn inside_fence(&self, p: &Vec3) -> Vec3 {
        let fence = &self.profile.geofence;
        let mut q = *p;
        q.z = q.z.clamp(
            fence.min_altitude_m + GOAL_FLOOR_M,
            fence.max_altitude_m - 1.0,
        );
        let reach = fence.max_distance_m - 5.0;
        let horizontal = q.x.hypot(q.y);
        if horizontal > reach && horizontal > 0.0 {
            q.x *= reach / horizontal;
            q.y *= reach / horizontal;
        }
        q
    }

    /// `state` with its sink held to what the BRAKE run can stop above the geofence's floor
    /// (with a margin: the run goes on along the velocity for the profile's time), and its
    /// climb and sink to a share of the vehicle's rates (a live camera rises and sinks gently).
    fn above_floor(&self, mut state: Kinematic) -> Kinematic {
        let link = &self.profile.link;
        let reach_s = link.brake_mode_time_constant_s
            + state.velocity_m_s.norm() / (2.0 * link.brake_mode_lean_decel_m_s2);
        let room_m = state.position_m.z - self.profile.geofence.min_altitude_m - FLOOR_MARGIN_M;
        let sink_m_s = (room_m.max(0.0) / reach_s)
            .min(LIVE_VERTICAL_SHARE * self.profile.max_descent_rate_m_s);
        if state.velocity_m_s.z < -sink_m_s {
            state.velocity_m_s.z = -sink_m_s;
            state.acceleration_m_s2.z = state.acceleration_m_s2.z.max(0.0);
        }
        let climb_m_s = LIVE_VERTICAL_SHARE * self.profile.max_climb_rate_m_s;
        if state.velocity_m_s.z > climb_m_s {
            state.velocity_m_s.z = climb_m_s;
            state.acceleration_m_s2.z = state.acceleration_m_s2.z.min(0.0);
        }
        state
    }

    /// The spheres the setpoint's stops must clear: each subject's (its radius grown by its
    /// tracker's uncertainty) moving with its filtered velocity.
    fn spheres(&self, template: &Scene, tracks: &[SubjectTrack; 2]) -> [MovingSphere; 2] {
        std::array::from_fn(|i| {
            let share = self.params.motion_share(tracks[i].velocity_m_s.norm());
            MovingSphere {
                centre_m: tracks[i].position_m,
                velocity_m_s: tracks[i].velocity_m_s,
                radius_m: template.subjects[i].d_min_m
                    + UNCERTAINTY_SIGMAS * tracks[i].sigma_m
                    + self.tracking_allowance_m,
                growth_m_s: self.params.subject_speed_uncertainty_m_s * share,
            }
        })
    }

    fn follow_limits(&self) -> MotionLimits {
        MotionLimits {
            bandwidth_rad_s: self.params.follow_bandwidth_rad_s,
            max_speed_m_s: self
                .params
                .max_speed_m_s
                .min(self.profile.max_horizontal_speed_m_s),
            max_acceleration_m_s2: self
                .params
                .max_acceleration_m_s2
                .min(self.profile.max_acceleration_m_s2),
            max_jerk_m_s3: self.params.max_jerk_m_s3,
        }
    }

    fn escape_limits(&self) -> MotionLimits {
        MotionLimits {
            bandwidth_rad_s: self.params.follow_bandwidth_rad_s,
            max_speed_m_s: self.profile.max_horizontal_speed_m_s,
            max_acceleration_m_s2: self.profile.max_acceleration_m_s2,
            max_jerk_m_s3: self.params.escape_jerk_m_s3,
        }
    }

    /// The clearances of the next setpoint `next` (reached from the current one in `dt_s`):
    /// the link-loss rule's (its stops followed `after_stop_s` past rest) and, where that
    /// fails, whether escaping on would still keep out of the spheres.
    fn clearance_of(&self, next: &Kinematic, spheres: &[MovingSphere], dt_s: f64) -> Clearance {
        let setpoint = Setpoint {
            position_m: next.position_m,
            velocity_m_s: next.velocity_m_s,
            acceleration_m_s2: next.acceleration_m_s2,
        };
        let link = &self.profile.link;
        let tick = tick_clearance_m(
            &self.motion.position_m,
            &next.position_m,
            dt_s,
            self.profile.max_acceleration_m_s2,
            spheres,
        );
        let rule = stop_clearance_m(&setpoint, link, spheres, self.params.after_stop_s);
        let strict = if rule >= 0.0 {
            rule
        } else {
            // Short of the rule: is there still a safe motion, escaping on with the stream
            // alive?
            let escape = self.escape_direction(spheres) * self.profile.max_acceleration_m_s2;
            escape_clearance_m(
                &next.position_m,
                &next.velocity_m_s,
                &escape,
                spheres,
                link.guid_timeout_s + self.params.after_stop_s,
            )
        };
        Clearance {
            rule_m: rule.min(tick),
            strict_m: strict.min(tick),
        }
    }

    /// The unit direction away from the spheres (nearest weighing most) and a little up.
    fn escape_direction(&self, spheres: &[MovingSphere]) -> Vec3 {
        let p = self.motion.position_m;
        let mut away = Vec3::new(0.0, 0.0, ESCAPE_UP);
        for s in spheres {
            let off = p - s.centre_m;
            let distance = off.norm();
            if distance > 1e-9 {
                let gap = (distance - s.radius_m).max(0.1);
                away += off / (distance * gap);
            }
        }
        away.try_normalize(1e-12).unwrap_or_else(Vec3::z)
    }

    /// The next setpoint after `dt_s`: the nominal one where its stops clear the spheres by
    /// the escape margin, else the least bent towards the escape that keeps the link-loss
    /// rule, else the one that comes closest to keeping it.
    fn safe_next(
        &self,
        goal: Option<&Goal>,
        orbit: &Orbit,
        spheres: &[MovingSphere],
        dt_s: f64,
    ) -> Next {
        let limits = self.follow_limits();
        let nominal_jerk = match goal {
            Some(g) => jerk_around(
                &self.motion,
                &g.look_from_m,
                &g.velocity_m_s,
                orbit,
                &limits,
            ),
            None => jerk_towards(
                &self.motion,
                &self.motion.position_m,
                &Vec3::zeros(),
                &limits,
            ),
        };
        let nominal = advance(&self.motion, &nominal_jerk, dt_s, &limits, Some(orbit));
        let clearance = self.clearance_of(&nominal, spheres, dt_s);
        // Within the escape margin the setpoint already bends towards the escape, the more the
        // closer: a subject who comes on is met early, not at the last tick.
        let margin = self.params.escape_margin_m;
        let soft = if margin > 0.0 {
            ((margin - clearance.rule_m) / margin).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut best = Next {
            state: nominal,
            jerk_m_s3: nominal_jerk,
            clearance,
            escaping: false,
        };
        if clearance.rule_m >= 0.0 && soft == 0.0 {
            return best;
        }
        let escape = self.escape_limits();
        let away = self.escape_direction(spheres);
        let wanted = away * escape.max_acceleration_m_s2;
        let escape_jerk = clamp_norm(
            (wanted - self.motion.acceleration_m_s2) / dt_s,
            escape.max_jerk_m_s3,
        );
        let blends = std::iter::once(soft).chain(ESCAPE_BLENDS.into_iter().filter(|&b| b > soft));
        // Each blend is tried with the bearing rate held (the aim keeps the placement) and,
        // where that fails the rule and the hold binds, free (safety first).
        for blend in blends {
            let jerk = nominal_jerk * (1.0 - blend) + escape_jerk * blend;
            let held = advance(&self.motion, &jerk, dt_s, &escape, Some(orbit));
            let free = advance(&self.motion, &jerk, dt_s, &escape, None);
            let tried = [Some(held), (free != held).then_some(free)];
            for state in tried.into_iter().flatten() {
                let clearance = self.clearance_of(&state, spheres, dt_s);
                let candidate = Next {
                    state,
                    jerk_m_s3: jerk,
                    clearance,
                    escaping: true,
                };
                if clearance.rule_m >= 0.0 {
                    return candidate;
                }
                if clearance.rule_m > best.clearance.rule_m || !best.escaping {
                    best = candidate;
                }
            }
        }
        best
    }

    /// One tick: the subjects as tracked now, `dt_s` after the last tick, and where the vehicle
    /// reports itself (position and velocity), where known.
    pub fn step(
        &mut self,
        template: &Scene,
        tracks: &[SubjectTrack; 2],
        vehicle: Option<(Vec3, Vec3)>,
        library: &ShotLibrary,
        dt_s: f64,
    ) -> LiveTick {
        self.t_s += dt_s;
        match &mut self.anchors {
            Some(anchors) => {
                for (anchor, track) in anchors.iter_mut().zip(tracks) {
                    anchor.follow(track, &self.params);
                }
            }
            None => {
                self.anchors = Some(std::array::from_fn(|i| {
                    Anchor::new(&tracks[i], &template.subjects[i].gaze)
                }));
            }
        }
        // The allowances grow at once (safety) and shrink slowly (no back-and-forth).
        let keep = (-dt_s / ALLOWANCE_DECAY_S).exp();
        if let Some((reported_m, _)) = vehicle {
            // The setpoints keep the spheres; the vehicle flies them only so closely.
            let off_m = (reported_m - self.motion.position_m).norm() - TRACKING_BUDGET_M;
            if off_m.is_finite() {
                self.tracking_allowance_m = off_m.max(self.tracking_allowance_m * keep).max(0.0);
            }
        }
        if let Some(anchors) = self.anchors {
            for (i, anchor) in anchors.iter().enumerate() {
                let wanted = motion_allowance_m(
                    &self.profile,
                    &self.params,
                    &self.motion.position_m,
                    &tracks[i],
                    anchor.motion_share,
                );
                self.allowances_m[i] = wanted.max(self.allowances_m[i] * keep);
            }
        }
        let lead_s = self.params.lead_s;
        let mut status = LiveStatus::Keeping;
        let composed =
            self.compose_at(template, tracks, library, lead_s)
                .and_then(|(shot, from)| {
                    let (_, later) =
                        self.compose_at(template, tracks, library, lead_s + VELOCITY_BASE_S)?;
                    Ok(Goal {
                        look_from_m: from,
                        velocity_m_s: (later - from) / VELOCITY_BASE_S,
                        look_at_m: shot.pose.look_at_m,
                        fov_rad: shot.pose.fov_rad,
                        target: shot.framed_target,
                    })
                });
        match composed {
            Ok(goal) => self.goal = Some(goal),
            Err(why) => {
                status = LiveStatus::NoShot(why);
                if let Some(g) = &mut self.goal {
                    g.velocity_m_s = Vec3::zeros();
                }
            }
        }
        if self.mode == LiveMode::Locked && self.locked.is_none() {
            // Locked before any pose was composed: held at the first one.
            self.locked = self.goal.map(|g| Goal {
                velocity_m_s: Vec3::zeros(),
                ..g
            });
        }
        let followed = match self.mode {
            LiveMode::Live => self.goal,
            LiveMode::Locked => self.locked.or(self.goal),
        };
        // The framed point where the subjects will be, and how it moves.
        let aim_scene = self.predicted_scene(template, tracks, self.params.aim_lead_s);
        let (framed_m, framed_m_s) = self.framed_point(&aim_scene, tracks, library);
        let orbit = Orbit {
            pivot_m: framed_m,
            pivot_m_s: framed_m_s,
            max_bearing_rate_rad_s: self.params.bearing_rate_share
                * self.profile.cinematic.max_camera_yaw_rate_rad_s,
        };
        let spheres = self.spheres(template, tracks);
        let chosen = self.safe_next(followed.as_ref(), &orbit, &spheres, dt_s);
        let (next, jerk) = (self.above_floor(chosen.state), chosen.jerk_m_s3);
        let stop_clearance_m = chosen.clearance.rule_m;
        if chosen.clearance.strict_m < 0.0 {
            status = LiveStatus::Hold(format!(
                "no motion keeps the camera out of the spheres of moving subjects ({:.2} m short)",
                -chosen.clearance.strict_m
            ));
        } else if chosen.escaping {
            status = LiveStatus::Escaping {
                short_m: (stop_clearance_m < 0.0).then_some(-stop_clearance_m),
            };
        }
        // The view: aimed from where the camera will be, at the framed point where the
        // subjects will be, or along the pose's own view.
        let target = followed.map_or((0.5, 1.0 / 3.0), |g| g.target);
        // The tightest crop allowed (min_resolution is at most 1: never wider than the sensor).
        let min_fov_rad =
            2.0 * (self.params.min_resolution * (0.5 * template.camera.fov_max_rad).tan()).atan();
        let composed_fov_rad = followed.map_or(self.fov_rad, |g| g.fov_rad);
        let fov_goal = composed_fov_rad.max(min_fov_rad);
        let crop_yields = fov_goal > composed_fov_rad + 1e-9;
        let zoom_step = self.params.max_zoom_rate_rad_s * dt_s;
        self.fov_rad += (fov_goal - self.fov_rad).clamp(-zoom_step, zoom_step);
        // Aimed from where the vehicle is (as it reports), else from the setpoint: a vehicle
        // that lags keeps the framed point at its target all the same.
        let (from_m, from_m_s) = vehicle.unwrap_or((next.position_m, next.velocity_m_s));
        let aim_from = from_m + from_m_s * self.params.aim_lead_s;
        let wanted_view = match (self.params.yield_order, followed) {
            (YieldOrder::PlacementFirst, Some(g)) => {
                let f = g.look_at_m - g.look_from_m;
                Some((f.y.atan2(f.x), (f.z / f.norm()).asin()))
            }
            _ => view_to(
                &aim_from,
                &framed_m,
                target,
                (0.5 * self.fov_rad).tan(),
                template.camera.aspect,
            )
            .map(|v| (v.yaw_rad, v.pitch_rad)),
        };
        let (yaw_goal, pitch_goal) =
            wanted_view.unwrap_or((self.yaw.angle_rad, self.pitch.angle_rad));
        if let Some((last_yaw, last_pitch)) = self.last_aim {
            let k = AIM_RATE_SMOOTHING;
            self.aim_rates = (
                (1.0 - k) * self.aim_rates.0 + k * wrap_rad(yaw_goal - last_yaw) / dt_s,
                (1.0 - k) * self.aim_rates.1 + k * (pitch_goal - last_pitch) / dt_s,
            );
        }
        self.last_aim = Some((yaw_goal, pitch_goal));
        let pitch_goal = pitch_goal.clamp(
            self.profile.gimbal_pitch_min_rad,
            self.profile.gimbal_pitch_max_rad,
        );
        let cinematic = &self.profile.cinematic;
        let angular = |max_rate_rad_s: f64, wraps: bool| AngleLimits {
            bandwidth_rad_s: self.params.aim_bandwidth_rad_s,
            max_rate_rad_s,
            max_acceleration_rad_s2: self.params.max_angular_acceleration_rad_s2,
            wraps,
        };
        self.yaw = follow_angle(
            &self.yaw,
            yaw_goal,
            self.aim_rates.0,
            dt_s,
            &angular(cinematic.max_camera_yaw_rate_rad_s, true),
        );
        self.pitch = follow_angle(
            &self.pitch,
            pitch_goal,
            self.aim_rates.1,
            dt_s,
            &angular(cinematic.max_gimbal_rate_rad_s, false),
        );
        self.pitch.angle_rad = self.pitch.angle_rad.clamp(
            self.profile.gimbal_pitch_min_rad,
            self.profile.gimbal_pitch_max_rad,
        );
        if status == LiveStatus::Keeping {
            let depth_m = (framed_m - next.position_m).norm().max(1.0);
            let size = crop_yields
                || followed.is_some_and(|g| {
                    (g.look_from_m - next.position_m).norm() > SIZE_TOLERANCE * depth_m
                });
            let placement = wrap_rad(yaw_goal - self.yaw.angle_rad).abs() > PLACEMENT_TOLERANCE_RAD
                || (pitch_goal - self.pitch.angle_rad).abs() > PLACEMENT_TOLERANCE_RAD;
            if size || placement {
                status = LiveStatus::Yielding { size, placement };
            }
        }
        self.motion = next;
        let (sy, cy) = self.yaw.angle_rad.sin_cos();
        let (sp, cp) = self.pitch.angle_rad.sin_cos();
        let depth_m = (framed_m - next.position_m).norm().max(1.0);
        let sample = TrajectorySample {
            t_s: self.t_s,
            look_from_m: next.position_m,
            velocity_m_s: next.velocity_m_s,
            acceleration_m_s2: next.acceleration_m_s2,
            jerk_m_s3: jerk,
            look_at_m: next.position_m + Vec3::new(cp * cy, cp * sy, sp) * depth_m,
            yaw_rad: self.yaw.angle_rad,
            yaw_rate_rad_s: self.yaw.rate_rad_s,
            gimbal_pitch_rad: self.pitch.angle_rad,
            gimbal_rate_rad_s: self.pitch.rate_rad_s,
            view_pitch_rad: self.pitch.angle_rad,
            fov_rad: self.fov_rad,
        };
        LiveTick {
            sample,
            status,
            framing: FramingTarget {
                target_x: target.0,
                target_y: target.1,
                fov_rad: self.fov_rad,
                aspect: template.camera.aspect,
            },
            goal_m: followed.map(|g| g.look_from_m),
            stop_clearance_m,
        }
    }

    /// The framed point in `aim_scene` (the subjects as the aim takes them) and its velocity
    /// (as far as its subjects walk).
    fn framed_point(
        &self,
        aim_scene: &Scene,
        tracks: &[SubjectTrack; 2],
        library: &ShotLibrary,
    ) -> (Vec3, Vec3) {
        let led = |i: usize| {
            let share = self.anchors.map_or(0.0, |a| a[i].motion_share);
            tracks[i].velocity_m_s * share
        };
        match self.framed_subject(library) {
            Some(p) => (aim_scene.subjects[p].position_m, led(p)),
            None => (
                0.5 * (aim_scene.subjects[0].position_m + aim_scene.subjects[1].position_m),
                0.5 * (led(0) + led(1)),
            ),
        }
    }

    /// Whether the shot frames its primary (a single-subject or over-the-shoulder shot) rather
    /// than the pair.
    fn shot_frames_primary(&self, library: &ShotLibrary) -> bool {
        library
            .spec(self.request.shot)
            .is_some_and(|spec| spec.frame != crate::core::shots::Frame::Both)
    }

    /// The subject whose eye point is the framed point (`None`: the pair's mean eye point).
    pub fn framed_subject(&self, library: &ShotLibrary) -> Option<usize> {
        self.shot_frames_primary(library)
            .then(|| self.request.primary.unwrap_or(0))
    }
}
