//! Moves that start while the camera moves: from a live shot, or a move re-planned in flight.
//!
//! A planned move (`core::plan`) starts and ends at rest. A camera at `(p0, v0, a0, j0)` is
//! handed over to one by an offset that dies away: the flown path is `q(t) = sigma(t) +
//! delta(t)`, `sigma` the plan from a rest point `r`, `delta` the degree-9 polynomial on
//! `[0, T_b]` with `delta = p0 - r`, `delta' = v0`, `delta'' = a0`, `delta''' = j0` and
//! `delta'''' = 0` at the start and its value and first four derivatives zero at `T_b`. So `q`
//! carries on from the camera's position, velocity, acceleration and jerk, and is C4 where the
//! offset ends. The rest point is the one whose offset costs the least acceleration
//! (`min integral |delta''|^2`): the camera brakes along its motion as it would by itself, and
//! does not come back. The look-at is handed over alike from the view's own motion (its yaw
//! and pitch rates), so a pan carries on smoothly into the move's.
//!
//! `T_b` starts at what a share of the vehicle's acceleration needs to absorb the motion, and
//! is lengthened until every sample keeps every vehicle and cinematic limit. Safety is checked
//! against people who move ([`MovingSphere`]s, predicted from now): the whole path in
//! continuous time (chords with a sag bound) and each sample's two stops (link loss and BRAKE,
//! `core::live::safety`); a move that fails either is refused, naming what failed.

use crate::core::flight::link_loss::Setpoint;
use crate::core::flight::{Limit, VehicleProfile, limit_usage};
use crate::core::geometry::{Side, Vec3};
use crate::core::live::safety::{MovingSphere, stop_clearance_m, tick_clearance_m};
use crate::core::model::{CameraPose, Scene};
use crate::core::plan::{Plan, PlanError, PlanSettings, camera_move, plan_move};
use crate::core::shots::{Shot, ShotLibrary, ShotRequest, compose};
use crate::core::timing::{
    TimedTrajectory, Timing, TimingError, TrajectorySample, ViewAngles, commanded,
};
use crate::core::transition::solver::BlendWorkspace;

/// The shortest hand-over, seconds.
const SHORTEST_HANDOVER_S: f64 = 1.0;
/// The share of the vehicle's acceleration the first hand-over tried may use.
const HANDOVER_ACCELERATION_SHARE: f64 = 0.4;
/// Each retry lengthens the hand-over by this factor.
const LENGTHEN: f64 = 1.4;
/// Hand-overs tried before the move is refused.
const TRIES: usize = 6;
/// Below this the camera's motion is none at all (m/s, m/s^2, m/s^3).
const AT_REST: f64 = 1e-6;
/// The oldest a prediction gets while a move flies, seconds: a move is planned again from
/// where it is whenever the prediction changes (twice a second), so its spheres grow with
/// the speed uncertainty for this long and no longer.
pub const PREDICTION_AGE_S: f64 = 2.0;
/// A subject slower than this stands (its stops are the plan's link-loss rule's), m/s.
const STANDING_M_S: f64 = 0.15;
/// Slack on the path-only limits for rounding, as the timing's.
const PATH_LIMIT_TOLERANCE: f64 = 1e-9;

/// What a move from a moving camera is planned and checked against.
#[derive(Clone, Copy)]
pub struct Handover<'a> {
    pub side: Side,
    pub profile: &'a VehicleProfile,
    pub settings: &'a PlanSettings,
    /// The subjects' spheres moving as predicted from the start of the move.
    pub moving: &'a [MovingSphere],
    /// How long past its rest a stop is followed (the people walk on), seconds.
    pub after_stop_s: f64,
    /// The frame the move is planned in: the subjects' common velocity where the shot goes
    /// live on arrival (the camera arrives moving with them), zero for a move that ends at
    /// rest.
    pub frame_velocity_m_s: Vec3,
}

/// A degree-9 offset `sum c_i s^i`, `s = t / T`, on `[0, T]`, zero after it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Decay {
    c: [Vec3; 10],
    duration_s: f64,
}

/// `i (i - 1) ... (i - k + 1)`: the `k`-th derivative of `s^i` is this times `s^(i - k)`.
fn falling(i: usize, k: usize) -> f64 {
    (0..k).map(|m| i as f64 - m as f64).product()
}

impl Decay {
    /// The offset from `c[0..5]` (in `s`) whose value and first four derivatives vanish at
    /// `s = 1`.
    #[allow(clippy::needless_range_loop)] // per axis, across the coefficients
    fn completed(mut c: [Vec3; 10], duration_s: f64) -> Self {
        let m = nalgebra::Matrix5::from_fn(|k, j| falling(5 + j, k));
        let lu = m.lu();
        for axis in 0..3 {
            let rhs = nalgebra::Vector5::from_fn(|k, _| {
                -(0..5).map(|i| c[i][axis] * falling(i, k)).sum::<f64>()
            });
            let high = lu.solve(&rhs).expect("the end conditions are independent");
            for j in 0..5 {
                c[5 + j][axis] = high[j];
            }
        }
        Self { c, duration_s }
    }

    /// The least-acceleration offset over `duration_s` that starts with velocity `v0`,
    /// acceleration `a0` and jerk `j0`: its start value is chosen (per axis) to minimise the
    /// integral of `|delta''|^2`.
    #[allow(clippy::needless_range_loop)] // per axis, across the coefficients
    fn least_effort(v0: &Vec3, a0: &Vec3, j0: &Vec3, duration_s: f64) -> Self {
        let t = duration_s;
        let mut start = [Vec3::zeros(); 10];
        start[1] = v0 * t;
        start[2] = a0 * (t * t / 2.0);
        start[3] = j0 * (t * t * t / 6.0);
        let motion = Self::completed(start, t);
        let mut unit = [Vec3::zeros(); 10];
        unit[0] = Vec3::repeat(1.0);
        let unit = Self::completed(unit, t);
        // <f'', g''> over s in [0, 1], for polynomials in s.
        let second = |d: &Decay, axis: usize| -> [f64; 8] {
            std::array::from_fn(|i| falling(i + 2, 2) * d.c[i + 2][axis])
        };
        let inner = |f: &[f64; 8], g: &[f64; 8]| -> f64 {
            let mut sum = 0.0;
            for (i, fi) in f.iter().enumerate() {
                for (j, gj) in g.iter().enumerate() {
                    sum += fi * gj / (i + j + 1) as f64;
                }
            }
            sum
        };
        let mut c = start;
        for axis in 0..3 {
            let b = second(&unit, axis);
            c[0][axis] = -inner(&second(&motion, axis), &b) / inner(&b, &b);
        }
        Self::completed(c, t)
    }

    /// The offset and its first three time derivatives at `t_s`.
    fn at(&self, t_s: f64) -> [Vec3; 4] {
        if t_s >= self.duration_s {
            return [Vec3::zeros(); 4];
        }
        let s = t_s / self.duration_s;
        let mut out = [Vec3::zeros(); 4];
        for (k, slot) in out.iter_mut().enumerate() {
            let scale = self.duration_s.powi(-(k as i32));
            for i in k..10 {
                *slot += self.c[i] * (falling(i, k) * s.powi((i - k) as i32) * scale);
            }
        }
        out
    }
}

/// The unit view direction at heading `yaw` and pitch `pitch`, and its derivatives in each.
fn direction(yaw: f64, pitch: f64) -> [Vec3; 3] {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    [
        Vec3::new(cp * cy, cp * sy, sp),
        Vec3::new(-cp * sy, cp * cy, 0.0),
        Vec3::new(-sp * cy, -sp * sy, cp),
    ]
}

/// Where the sample looks at `range_m` and how fast that point moves (from the view's yaw and
/// pitch rates).
fn look_at_motion(start: &TrajectorySample, range_m: f64) -> (Vec3, Vec3) {
    let [d, d_yaw, d_pitch] = direction(start.yaw_rad, start.gimbal_pitch_rad);
    let look_at = start.look_from_m + d * range_m;
    let rate = start.velocity_m_s
        + (d_yaw * start.yaw_rate_rad_s + d_pitch * start.gimbal_rate_rad_s) * range_m;
    (look_at, rate)
}

/// The look-at a move from `look_from_m` to `to` keeps (as a move from rest does): `to`'s,
/// no higher than the camera starts (so the gimbal starts level or looking down).
fn move_look_at(look_from_m: &Vec3, to: &CameraPose) -> Vec3 {
    let mut look_at = to.look_at_m;
    look_at.z = look_at.z.min(look_from_m.z);
    look_at
}

fn at_rest(start: &TrajectorySample, look_at_rate: &Vec3) -> bool {
    [
        start.velocity_m_s,
        start.acceleration_m_s2,
        start.jerk_m_s3,
        *look_at_rate - start.velocity_m_s,
    ]
    .iter()
    .all(|v| v.norm() < AT_REST)
}

/// `profile` for the motion relative to a frame moving at `frame_m_s`: its speeds less the
/// frame's, so that the motion over the ground keeps the profile's own (accelerations and
/// rates do not change with a constant frame velocity).
fn relative_profile(profile: &VehicleProfile, frame_m_s: &Vec3) -> VehicleProfile {
    let mut out = profile.clone();
    let horizontal = frame_m_s.xy().norm();
    out.max_horizontal_speed_m_s = (profile.max_horizontal_speed_m_s - horizontal).max(0.1);
    out.max_climb_rate_m_s = (profile.max_climb_rate_m_s - frame_m_s.z.abs()).max(0.1);
    out.max_descent_rate_m_s = (profile.max_descent_rate_m_s - frame_m_s.z.abs()).max(0.1);
    out
}

/// Plan the move to `to` (composed where the subjects are now) from a camera whose setpoint
/// now is `start` (position, velocity, acceleration, jerk, view and its rates), as the
/// module's doc says, in the frame moving with [`Handover::frame_velocity_m_s`]: the move
/// ends on `to` carried on by that frame, moving with it. Its first sample is `start`'s
/// motion, at `t = 0`.
pub fn plan_from_motion(
    h: &Handover,
    scene: &Scene,
    start: &TrajectorySample,
    to: &CameraPose,
    workspace: &mut BlendWorkspace,
) -> Result<Plan, PlanError> {
    let u = h.frame_velocity_m_s;
    let relative = TrajectorySample {
        velocity_m_s: start.velocity_m_s - u,
        ..*start
    };
    let profile = relative_profile(h.profile, &u);
    let plan_look_at = move_look_at(&start.look_from_m, to);
    let range_m = (plan_look_at - start.look_from_m).norm().max(1e-3);
    let (look_at0, look_at_rate0) = look_at_motion(&relative, range_m);
    if at_rest(&relative, &look_at_rate0) && (look_at0 - plan_look_at).norm() < AT_REST {
        let from = CameraPose {
            look_at_m: plan_look_at,
            ..start.pose()
        };
        let (plan, from) = plan_from_rest(h, &profile, scene, from, to, workspace)?;
        let none = Decay::completed([Vec3::zeros(); 10], 0.0);
        let samples = handed_over(h, &plan, &from, to, &none, &none);
        let peaks = check(h, &samples)?;
        return Ok(with_samples(plan, samples, peaks));
    }
    let speed = relative.velocity_m_s.norm().max(look_at_rate0.norm());
    let share = HANDOVER_ACCELERATION_SHARE * h.profile.max_acceleration_m_s2;
    let mut handover_s = f64::max(SHORTEST_HANDOVER_S, 2.0 * speed / share);
    let mut last_failure = String::new();
    for _ in 0..TRIES {
        let motion = Decay::least_effort(
            &relative.velocity_m_s,
            &relative.acceleration_m_s2,
            &relative.jerk_m_s3,
            handover_s,
        );
        let motion = within_fence(h.profile, start, motion);
        let rest_m = start.look_from_m - motion.c[0];
        let from = CameraPose {
            look_from_m: rest_m,
            look_at_m: move_look_at(&rest_m, to),
            fov_rad: start.fov_rad,
        };
        // The view pans from where it looks now (at the move's look-at range) to the move's
        // look-at, carrying its rates on.
        let mut pan = [Vec3::zeros(); 10];
        pan[0] = look_at0 - from.look_at_m;
        pan[1] = look_at_rate0 * handover_s;
        let look = Decay::completed(pan, handover_s);
        let (plan, from) = plan_from_rest(h, &profile, scene, from, to, workspace)?;
        let samples = handed_over(h, &plan, &from, to, &motion, &look);
        match check(h, &samples) {
            Ok(peaks) => return Ok(with_samples(plan, samples, peaks)),
            Err(PlanError::MovingStart(why)) if why.contains("limit") => last_failure = why,
            Err(e) => return Err(e),
        }
        handover_s *= LENGTHEN;
    }
    Err(PlanError::MovingStart(format!(
        "{last_failure}, even over a {handover_s:.1} s hand-over"
    )))
}

/// How far above the geofence's floor a rest point is kept, metres.
const REST_FLOOR_M: f64 = 0.5;
/// Each retry of a move whose view would look up past the gimbal's stop starts its look-at
/// this much lower, metres.
const LOOK_AT_LOWER_M: f64 = 0.3;

/// `motion` with its rest point moved into the geofence's heights (a camera sinking towards
/// the floor stops above it), its offset completed again.
fn within_fence(profile: &VehicleProfile, start: &TrajectorySample, motion: Decay) -> Decay {
    let fence = &profile.geofence;
    let rest_z = start.look_from_m.z - motion.c[0].z;
    let low = fence.min_altitude_m + REST_FLOOR_M;
    let high = (fence.max_altitude_m - REST_FLOOR_M).max(low);
    if (low..=high).contains(&rest_z) {
        return motion;
    }
    let mut c = motion.c;
    c[0].z = start.look_from_m.z - rest_z.clamp(low, high);
    for x in &mut c[5..] {
        x.z = 0.0;
    }
    Decay::completed(c, motion.duration_s)
}

/// The move from rest at `from` to `to`; where its view would look up past the gimbal's stop
/// between two level poses, the look-at it starts with is lowered a little at a time (the end's
/// is the shot's). The plan and the pose it starts from.
fn plan_from_rest(
    h: &Handover,
    profile: &VehicleProfile,
    scene: &Scene,
    mut from: CameraPose,
    to: &CameraPose,
    workspace: &mut BlendWorkspace,
) -> Result<(Plan, CameraPose), PlanError> {
    let mut tries = 0;
    loop {
        match plan_move(scene, &from, to, h.side, profile, h.settings, workspace) {
            Err(PlanError::NotFlyable(TimingError::PathLimit {
                limit: Limit::GimbalPitchMax,
                ..
            })) if tries < 4 => {
                from.look_at_m.z -= LOOK_AT_LOWER_M;
                tries += 1;
            }
            other => return other.map(|plan| (plan, from)),
        }
    }
}

/// The plan's samples with the hand-over's offsets added, over the longer of the two.
fn handed_over(
    h: &Handover,
    plan: &Plan,
    from: &CameraPose,
    to: &CameraPose,
    motion: &Decay,
    look: &Decay,
) -> Vec<TrajectorySample> {
    let mv = camera_move(&plan.problem, &plan.blend, from, to);
    let frame = h.frame_velocity_m_s;
    let rate_hz = plan.trajectory.rate_hz;
    let plan_s = plan.trajectory.timing.duration_s;
    let total_s = plan_s.max(motion.duration_s);
    let intervals = (total_s * rate_hz).ceil() as usize;
    (0..=intervals)
        .map(|i| {
            let t = (i as f64 / rate_hz).min(total_s);
            let tau = if plan_s > 0.0 {
                (t / plan_s).min(1.0)
            } else {
                1.0
            };
            let g = mv.geometry(tau);
            let base = g.at_duration(plan_s);
            let look_at_rate = if tau < 1.0 {
                g.look_at_rate_m_s(plan_s)
            } else {
                Vec3::zeros()
            };
            let (base_velocity, base_acceleration, base_jerk) = if tau < 1.0 {
                (base.velocity_m_s, base.acceleration_m_s2, base.jerk_m_s3)
            } else {
                (Vec3::zeros(), Vec3::zeros(), Vec3::zeros())
            };
            let [dp, dv, da, dj] = motion.at(t);
            let [dl, dl_rate, _, _] = look.at(t);
            // The view's angles and rates are the same in the moving frame and over the ground.
            let look_from_m = base.look_from_m + dp;
            let velocity_m_s = base_velocity + dv;
            let look_at_m = base.look_at_m + dl;
            let view = ViewAngles::of(
                &look_from_m,
                &velocity_m_s,
                &look_at_m,
                &(look_at_rate + dl_rate),
            );
            let carried_m = frame * t;
            commanded(
                TrajectorySample {
                    t_s: t,
                    look_from_m: look_from_m + carried_m,
                    velocity_m_s: velocity_m_s + frame,
                    acceleration_m_s2: base_acceleration + da,
                    jerk_m_s3: base_jerk + dj,
                    look_at_m: look_at_m + carried_m,
                    yaw_rad: view.yaw_rad,
                    yaw_rate_rad_s: view.yaw_rate_rad_s,
                    gimbal_pitch_rad: view.pitch_rad,
                    gimbal_rate_rad_s: view.pitch_rate_rad_s,
                    view_pitch_rad: view.pitch_rad,
                    fov_rad: base.fov_rad,
                },
                h.profile,
            )
        })
        .collect()
}

/// Whether `samples` keep every limit (the link-loss rule aside), and the path and each
/// sample's stops stay out of the moving spheres; each limit's largest use, in `Limit::ALL`
/// order, where they do.
fn check(h: &Handover, samples: &[TrajectorySample]) -> Result<Vec<(Limit, f64)>, PlanError> {
    let duration_s = samples.last().map_or(0.0, |s| s.t_s).max(1e-9);
    let mut peak_usage: Vec<(Limit, f64)> = Limit::ALL.iter().map(|l| (*l, 0.0)).collect();
    for s in samples {
        let usages = limit_usage(&s.flight(), h.profile, &[]);
        for (slot, (limit, usage)) in peak_usage.iter_mut().zip(usages) {
            slot.1 = slot.1.max(usage);
            let bound = if limit.scales_with_time() {
                1.0
            } else {
                1.0 + PATH_LIMIT_TOLERANCE
            };
            if usage.is_nan() || usage > bound {
                return Err(PlanError::MovingStart(breaks(limit, usage, s, duration_s)));
            }
        }
    }
    let peak_acceleration = samples
        .windows(2)
        .map(|w| {
            let dt = w[1].t_s - w[0].t_s;
            w[0].acceleration_m_s2
                .norm()
                .max(w[1].acceleration_m_s2.norm())
                + w[0].jerk_m_s3.norm().max(w[1].jerk_m_s3.norm()) * dt
        })
        .fold(0.0, f64::max);
    let at = |t_s: f64| -> Vec<MovingSphere> {
        h.moving
            .iter()
            .map(|m| MovingSphere {
                centre_m: m.centre_m + m.velocity_m_s * t_s,
                radius_m: m.radius_m + m.growth_m_s * t_s.min(PREDICTION_AGE_S),
                ..*m
            })
            .collect()
    };
    let walking: Vec<&MovingSphere> = h
        .moving
        .iter()
        .filter(|m| m.velocity_m_s.norm() >= STANDING_M_S)
        .collect();
    for w in samples.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        let spheres = at(w[0].t_s);
        let path_m = tick_clearance_m(
            &w[0].look_from_m,
            &w[1].look_from_m,
            dt,
            peak_acceleration,
            &spheres,
        );
        if path_m < 0.0 {
            return Err(PlanError::MovingStart(format!(
                "the path meets a subject's predicted walk {:.1} s in ({:.2} m inside)",
                w[1].t_s, -path_m
            )));
        }
    }
    for s in samples.iter().filter(|_| !walking.is_empty()) {
        let setpoint = Setpoint {
            position_m: s.look_from_m,
            velocity_m_s: s.velocity_m_s,
            acceleration_m_s2: s.acceleration_m_s2,
        };
        // The stops keep the spheres of those who walk as they move, without the
        // uncertainty's growth (the flight margin covers the trackers' error); those who stand
        // are kept by the plan's own link-loss rule.
        let spheres: Vec<MovingSphere> = at(s.t_s)
            .into_iter()
            .filter(|m| m.velocity_m_s.norm() >= STANDING_M_S)
            .map(|m| MovingSphere {
                growth_m_s: 0.0,
                ..m
            })
            .collect();
        let stop_m = stop_clearance_m(&setpoint, &h.profile.link, &spheres, h.after_stop_s);
        if stop_m < 0.0 {
            return Err(PlanError::MovingStart(format!(
                "a stop {:.1} s in would meet a subject's predicted walk ({:.2} m inside)",
                s.t_s, -stop_m
            )));
        }
    }
    Ok(peak_usage)
}

fn breaks(limit: Limit, usage: f64, s: &TrajectorySample, duration_s: f64) -> String {
    format!(
        "the {limit} limit breaks at {:.0}% of the move (use {usage:.2})",
        100.0 * s.t_s / duration_s
    )
}

/// A move planned to a shot as it will be when the camera arrives.
#[derive(Clone, Debug, PartialEq)]
pub struct ArrivalPlan {
    pub plan: Plan,
    /// The shot composed on the subjects where they are predicted at the arrival (its pose
    /// where the camera arrives).
    pub shot: Shot,
    /// The planning scene at the arrival (the subjects carried on by their velocities).
    pub scene: Scene,
    /// When the move arrives, seconds from its start.
    pub arrival_s: f64,
}

/// The arrival predicted agrees with the move's duration to within this, seconds.
pub const ARRIVAL_TOLERANCE_S: f64 = 0.25;
/// Compositions tried before the last is flown.
const ARRIVAL_PASSES: usize = 4;

/// `scene` with each subject moved on by its velocity for `after_s`.
pub fn scene_after(scene: &Scene, velocities_m_s: &[Vec3; 2], after_s: f64) -> Scene {
    let mut out = scene.clone();
    for (subject, v) in out.subjects.iter_mut().zip(velocities_m_s) {
        subject.position_m += v * after_s;
    }
    out
}

/// Plan the move to `request` from `start` as the shot will be composed on arrival: planned
/// in the frame moving with [`Handover::frame_velocity_m_s`], in which each subject of the
/// planning scene `now` moves by what its velocity differs from the frame's; composed on
/// the subjects so carried on for the move's duration, and planned again until the duration
/// agrees with the arrival it was composed for (within [`ARRIVAL_TOLERANCE_S`]; the last of a
/// few passes otherwise).
pub fn plan_to_arrival(
    h: &Handover,
    now: &Scene,
    velocities_m_s: &[Vec3; 2],
    library: &ShotLibrary,
    request: &ShotRequest,
    start: &TrajectorySample,
    workspace: &mut BlendWorkspace,
) -> Result<ArrivalPlan, PlanError> {
    let frame = h.frame_velocity_m_s;
    let relative = velocities_m_s.map(|v| v - frame);
    let still = relative.iter().all(|v| v.norm() < AT_REST);
    let mut arrival_s = 0.0;
    let mut last = None;
    for _ in 0..ARRIVAL_PASSES {
        let scene = scene_after(now, &relative, arrival_s);
        let mut shot = compose(&scene, library, request)
            .map_err(|e| PlanError::MovingStart(format!("no shot on arrival: {e}")))?;
        let plan = plan_from_motion(h, &scene, start, &shot.pose, workspace)?;
        let duration_s = plan.trajectory.timing.duration_s;
        let settled = (duration_s - arrival_s).abs() <= ARRIVAL_TOLERANCE_S;
        shot.pose.look_from_m += frame * duration_s;
        shot.pose.look_at_m += frame * duration_s;
        last = Some(ArrivalPlan {
            plan,
            shot,
            scene: scene_after(now, velocities_m_s, duration_s),
            arrival_s: duration_s,
        });
        if settled || still {
            break;
        }
        arrival_s = duration_s;
    }
    Ok(last.expect("at least one pass"))
}

/// `plan` with its trajectory's samples replaced by `samples` (its timing following them).
fn with_samples(
    mut plan: Plan,
    samples: Vec<TrajectorySample>,
    peak_usage: Vec<(Limit, f64)>,
) -> Plan {
    let duration_s = samples.last().map_or(0.0, |s| s.t_s);
    let old = &plan.trajectory.timing;
    plan.trajectory = TimedTrajectory {
        timing: Timing {
            shortest_duration_s: old.shortest_duration_s + (duration_s - old.duration_s),
            duration_s,
            pace_factor: old.pace_factor,
            binding_limit: old.binding_limit,
            peak_usage,
            gimbal_saturation_rad: old.gimbal_saturation_rad,
        },
        rate_hz: plan.trajectory.rate_hz,
        samples,
    };
    plan
}

#[cfg(test)]
mod tests {
    use super::*;

    fn energy(d: &Decay) -> f64 {
        let n = 4000;
        let h = d.duration_s / n as f64;
        (0..n)
            .map(|i| d.at((i as f64 + 0.5) * h)[2].norm_squared() * h)
            .sum()
    }

    #[test]
    fn the_offset_carries_the_motion_on_and_dies_away_in_four_derivatives() {
        let v0 = Vec3::new(1.4, -0.3, 0.2);
        let a0 = Vec3::new(0.5, 0.8, -0.1);
        let j0 = Vec3::new(-0.2, 0.1, 0.3);
        let d = Decay::least_effort(&v0, &a0, &j0, 2.5);
        let [_, v, a, j] = d.at(0.0);
        assert!((v - v0).norm() < 1e-12 && (a - a0).norm() < 1e-12 && (j - j0).norm() < 1e-12);
        // At the end: value and four derivatives (the fourth from the coefficients) vanish.
        let end = d.at(2.5 - 1e-9);
        for x in end {
            assert!(x.norm() < 1e-6, "{end:?}");
        }
        let fourth: Vec3 = (4..10)
            .map(|i| d.c[i] * falling(i, 4))
            .fold(Vec3::zeros(), |s, x| s + x);
        assert!(fourth.norm() < 1e-9, "{fourth}");
        // The derivatives are those of the value (central differences).
        let e = 1e-5;
        for t in [0.3, 1.1, 2.0] {
            let [p0, _, _, _] = d.at(t - e);
            let [p1, v1, _, _] = d.at(t);
            let [p2, _, _, _] = d.at(t + e);
            assert!(((p2 - p0) / (2.0 * e) - v1).norm() < 1e-6);
            assert!(((p2 - 2.0 * p1 + p0) / (e * e) - d.at(t)[2]).norm() < 1e-3);
        }
    }

    #[test]
    fn the_rest_point_is_the_least_effort_one_and_lies_ahead_of_the_motion() {
        let v0 = Vec3::new(1.4, 0.0, 0.0);
        let d = Decay::least_effort(&v0, &Vec3::zeros(), &Vec3::zeros(), 2.0);
        // delta(0) = p0 - r: the rest point is ahead along the velocity.
        assert!(d.c[0].x < -0.5, "{}", d.c[0]);
        let best = energy(&d);
        for nudge in [-0.05, 0.05] {
            let mut c = d.c;
            c[0].x += nudge;
            let other = Decay::completed(c, d.duration_s);
            assert!(energy(&other) > best, "{nudge}");
        }
        // It does not come back: the offset's velocity keeps the motion's sign.
        for i in 0..100 {
            let t = 2.0 * i as f64 / 100.0;
            assert!(d.at(t)[1].x >= -1e-9, "at {t}: {}", d.at(t)[1]);
        }
    }
}
