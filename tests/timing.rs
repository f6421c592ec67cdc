//! The timing and flyability layer (DESIGN sections 5 and 6) on moves between composed shots of
//! the bundled scenes, flown with the bundled 3DR Solo profile (or clones of it with one limit
//! changed):
//!
//! 1. the analytic derivatives of a timed move (velocity, acceleration, jerk, yaw rate, gimbal
//!    rate) match central finite differences, and look-at and field of view are the eased linear
//!    interpolation `lerp(start, end, e(t / T))` with `e` the degree-9 smoothstep;
//! 2. a timed trajectory runs from rest at the start pose to rest at the end pose;
//! 3. every output sample keeps every limit (recomputed here with `limit_usage`), the binding
//!    limit is used to within 2% of its bound at the shortest duration, 2% less time breaks a
//!    limit, and the duration is exactly the shortest times the pace factor;
//! 4. samples are `1 / rate` apart from `t = 0` to exactly `t = T`;
//! 5. limits that only depend on the path (geofence, gimbal pitch range) are reported as such,
//!    except that a view passing the gimbal's stop by at most 2 degrees is held at the stop;
//! 6. the binding limit really binds: halving it lengthens the move, while loosening a limit far
//!    from its bound changes nothing;
//! 7. a move of zero length takes no time and is one sample at rest, with no NaN;
//! 8. where BRAKE would stop the vehicle from any sample stays inside the geofence (the floor
//!    and the distance limit), the descent slowed where it would not.

use std::f64::consts::PI;

use cinepilot::core::flight::link_loss::{Setpoint, abort_stop_m};
use cinepilot::core::flight::{Limit, VehicleProfile, limit_usage};
use cinepilot::core::geometry::Vec3;
use cinepilot::core::model::{CameraPose, Scene};
use cinepilot::core::plan::{PlanError, PlanSettings, blend_problem, plan_move};
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::timing::duration::{DURATION_PRECISION, GIMBAL_SATURATION_MAX_RAD, sample};
use cinepilot::core::timing::easing::smoothstep9;
use cinepilot::core::timing::{
    CameraMove, TimedTrajectory, TimingError, TrajectorySample, time_move,
};
use cinepilot::core::transition::blend::BlendSubject;
use cinepilot::core::transition::solver::{BlendOutcome, BlendWorkspace};
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};

// ---- set-up ---------------------------------------------------------------------------------

fn solo() -> VehicleProfile {
    load_vehicle(&default_vehicle_path()).expect("the bundled Solo profile loads")
}

fn with_pace(profile: &VehicleProfile, pace: f64) -> VehicleProfile {
    VehicleProfile {
        pace_factor: pace,
        ..profile.clone()
    }
}

fn library() -> ShotLibrary {
    load_shot_library(&default_shots_path()).expect("the bundled shot library loads")
}

fn scene(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(format!("{name}.toml"));
    load_scene(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// One transition between composed shots of a bundled scene: `(primary, shot)` at each end.
#[derive(Clone, Copy, Debug)]
struct Case {
    scene: &'static str,
    from: ShotType,
    from_primary: usize,
    to: ShotType,
    to_primary: usize,
}

const fn case(scene: &'static str, from: ShotType, to: ShotType) -> Case {
    Case {
        scene,
        from,
        from_primary: 0,
        to,
        to_primary: 0,
    }
}

use ShotType::{Apex, ApexAbove, CloseApex, External, Internal};

/// Moves between the bundled scenes' shots that the Solo can fly, with different limits
/// binding: the camera yaw rate (apex to internal), the acceleration (close apex to apex,
/// internal to external), the gimbal rate (apex to apex-above).
const FLYABLE: [Case; 8] = [
    case("dance-duet", Apex, Internal),
    case("dance-duet", CloseApex, Apex),
    case("dance-duet", Apex, ApexAbove),
    case("dance-duet", Internal, External),
    Case {
        scene: "dance-duet",
        from: Internal,
        from_primary: 0,
        to: Internal,
        to_primary: 1,
    },
    case("graduation", CloseApex, External),
    case("playing-catch", Internal, External),
    case("selfie-pair", ApexAbove, Internal),
];

/// The composed end poses of a case, on the session side.
fn poses(c: &Case) -> (Scene, CameraPose, CameraPose) {
    let scene = scene(c.scene);
    let library = library();
    let side = session_side(&scene).expect("a line of action");
    let pose = |shot, primary| {
        let request = ShotRequest {
            shot,
            primary: Some(primary),
            side: Some(side),
        };
        compose(&scene, &library, &request)
            .unwrap_or_else(|e| panic!("{c:?}: {e}"))
            .pose
    };
    let (from, to) = (pose(c.from, c.from_primary), pose(c.to, c.to_primary));
    (scene, from, to)
}

/// The untimed move of a case: its optimal safe blend with the ends' look-at and field of view.
fn camera_move(c: &Case) -> CameraMove {
    let (scene, from, to) = poses(c);
    let side = session_side(&scene).expect("a line of action");
    let problem = blend_problem(&scene, &from, &to, side, &PlanSettings::default());
    let blend = match BlendWorkspace::default().solve(&problem) {
        BlendOutcome::Solved(s) => s,
        BlendOutcome::Infeasible { reason, .. } => panic!("{c:?}: no safe blend: {reason}"),
    };
    CameraMove {
        problem,
        paths: problem.basis(),
        w: blend.w,
        v: blend.v,
        look_at_m: [from.look_at_m, to.look_at_m],
        fov_rad: [from.fov_rad, to.fov_rad],
    }
}

fn timed(c: &Case, mv: &CameraMove, profile: &VehicleProfile, rate_hz: f64) -> TimedTrajectory {
    time_move(mv, profile, rate_hz).unwrap_or_else(|e| panic!("{c:?}: {e}"))
}

fn usage_of(usages: &[(Limit, f64)], limit: Limit) -> f64 {
    usages
        .iter()
        .find(|(l, _)| *l == limit)
        .map(|(_, u)| *u)
        .expect("every limit is listed")
}

/// Each limit's largest use over `samples`, recomputed from the samples.
fn peaks(
    samples: &[TrajectorySample],
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
) -> Vec<(Limit, f64)> {
    Limit::ALL
        .iter()
        .enumerate()
        .map(|(i, limit)| {
            let peak = samples
                .iter()
                .map(|s| {
                    let (l, u) = limit_usage(&s.flight(), profile, subjects)[i];
                    assert_eq!(l, *limit, "limit_usage is in Limit::ALL order");
                    assert!(!u.is_nan(), "{limit} usage is NaN at t = {}", s.t_s);
                    u
                })
                .fold(f64::NEG_INFINITY, f64::max);
            (*limit, peak)
        })
        .collect()
}

/// The largest use of any limit that scales with time.
fn worst_scaled(
    samples: &[TrajectorySample],
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
) -> (Limit, f64) {
    peaks(samples, profile, subjects)
        .into_iter()
        .filter(|(l, _)| l.scales_with_time())
        .fold((Limit::HorizontalSpeed, f64::NEG_INFINITY), |a, b| {
            if b.1 > a.1 { b } else { a }
        })
}

fn assert_vec_close(actual: &Vec3, expected: &Vec3, tolerance: f64, what: &str) {
    let d = (actual - expected).norm();
    assert!(
        d <= tolerance,
        "{what}: {actual:?} vs {expected:?} (off by {d:e}, tolerance {tolerance:e})"
    );
}

fn wrap_pi(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

// ---- 1. derivatives -------------------------------------------------------------------------

#[test]
fn derivatives_match_finite_differences_and_look_at_and_fov_follow_the_easing() {
    let solo = solo();
    for c in FLYABLE {
        let mv = camera_move(&c);
        let t_total = timed(&c, &mv, &solo, 50.0).timing.duration_s;
        assert!(t_total > 0.0, "{c:?}");
        let at = |t: f64| mv.geometry(t / t_total).at_duration(t_total);
        // Scales for the tolerances: the peaks over the move.
        let dense: Vec<TrajectorySample> =
            (0..=400).map(|i| at(t_total * i as f64 / 400.0)).collect();
        let peak = |f: &dyn Fn(&TrajectorySample) -> f64| dense.iter().map(f).fold(0.0, f64::max);
        let v_peak = peak(&|s| s.velocity_m_s.norm());
        let a_peak = peak(&|s| s.acceleration_m_s2.norm());
        let j_peak = peak(&|s| s.jerk_m_s3.norm());
        let yaw_peak = peak(&|s| s.yaw_rate_rad_s.abs());
        let gimbal_peak = peak(&|s| s.gimbal_rate_rad_s.abs());
        let dt = 1e-4 * t_total;
        for tau in [0.03, 0.11, 0.25, 0.37, 0.5, 0.58, 0.73, 0.9, 0.97] {
            let t = tau * t_total;
            let (here, up, down) = (at(t), at(t + dt), at(t - dt));
            let what = |q: &str| format!("{c:?} {q} at t = {t:.3} of {t_total:.3} s");
            assert!((here.t_s - t).abs() <= 1e-12 * t_total, "{}", what("t"));
            assert_vec_close(
                &here.velocity_m_s,
                &((up.look_from_m - down.look_from_m) / (2.0 * dt)),
                1e-5 * v_peak,
                &what("velocity"),
            );
            assert_vec_close(
                &here.acceleration_m_s2,
                &((up.velocity_m_s - down.velocity_m_s) / (2.0 * dt)),
                1e-5 * a_peak,
                &what("acceleration"),
            );
            assert_vec_close(
                &here.jerk_m_s3,
                &((up.acceleration_m_s2 - down.acceleration_m_s2) / (2.0 * dt)),
                1e-5 * j_peak,
                &what("jerk"),
            );
            // Acceleration from look-from alone, by the second difference. (Jerk is checked
            // against the acceleration's first difference above: a third difference of look-from
            // is swamped by its rounding, about 1e-14 m, at any step short enough for the
            // blend's fifth derivative, which jumps at the knots of w.)
            let h = 2e-4 * t_total;
            let x = |k: f64| at(t + k * h).look_from_m;
            assert_vec_close(
                &here.acceleration_m_s2,
                &((x(1.0) - 2.0 * x(0.0) + x(-1.0)) / (h * h)),
                1e-5 * a_peak,
                &what("acceleration from look_from"),
            );
            let yaw_rate = wrap_pi(up.yaw_rad - down.yaw_rad) / (2.0 * dt);
            assert!(
                (here.yaw_rate_rad_s - yaw_rate).abs() <= 1e-5 * yaw_peak + 1e-12,
                "{}: {} vs {yaw_rate}",
                what("yaw rate"),
                here.yaw_rate_rad_s
            );
            let pitch_rate = (up.view_pitch_rad - down.view_pitch_rad) / (2.0 * dt);
            assert!(
                (here.gimbal_rate_rad_s - pitch_rate).abs() <= 1e-5 * gimbal_peak + 1e-12,
                "{}: {} vs {pitch_rate}",
                what("gimbal rate"),
                here.gimbal_rate_rad_s
            );
            // Uncommanded, the gimbal points where the view does.
            assert_eq!(
                here.gimbal_pitch_rad,
                here.view_pitch_rad,
                "{}",
                what("pitch")
            );
            // The view direction, recomputed from look-from and look-at.
            let view = here.look_at_m - here.look_from_m;
            assert!(
                (here.yaw_rad - view.y.atan2(view.x)).abs() < 1e-12,
                "{}",
                what("yaw")
            );
            let pitch = view.z.atan2(view.x.hypot(view.y));
            assert!(
                (here.view_pitch_rad - pitch).abs() < 1e-12,
                "{}",
                what("view pitch")
            );
            // Look-at and field of view: linear in the eased u = e(t / T).
            let e = smoothstep9(tau)[0];
            let [at0, at1] = mv.look_at_m;
            assert_vec_close(
                &here.look_at_m,
                &(at0 + (at1 - at0) * e),
                1e-12,
                &what("look_at"),
            );
            let [f0, f1] = mv.fov_rad;
            assert!(
                (here.fov_rad - (f0 + (f1 - f0) * e)).abs() < 1e-12,
                "{}",
                what("fov")
            );
            // And the look-from path is the blend at u = e(t / T).
            let g = mv.geometry(tau);
            assert_eq!(g.ease[0], e, "{}", what("ease"));
            let w = mv.problem.w_at(&mv.w, &mv.v, e);
            assert_vec_close(
                &here.look_from_m,
                &mv.paths.blend(e, w),
                1e-12,
                &what("look_from"),
            );
        }
    }
}

// ---- 2. rest to rest ------------------------------------------------------------------------

#[test]
fn a_timed_move_runs_from_rest_at_the_start_pose_to_rest_at_the_end_pose() {
    let solo = solo();
    for c in FLYABLE {
        let (_, from, to) = poses(&c);
        let mv = camera_move(&c);
        let tt = timed(&c, &mv, &solo, 50.0);
        let (first, last) = (tt.samples[0], *tt.samples.last().expect("samples"));
        for (s, pose, end) in [(first, from, "start"), (last, to, "end")] {
            let what = |q: &str| format!("{c:?} {end} {q}");
            for (q, v) in [
                ("velocity", s.velocity_m_s),
                ("acceleration", s.acceleration_m_s2),
                ("jerk", s.jerk_m_s3),
            ] {
                assert!(v.norm() < 1e-9, "{}: {v:?}", what(q));
            }
            assert!(s.yaw_rate_rad_s.abs() < 1e-9, "{}", what("yaw rate"));
            assert!(s.gimbal_rate_rad_s.abs() < 1e-9, "{}", what("gimbal rate"));
            assert_vec_close(&s.look_from_m, &pose.look_from_m, 1e-9, &what("look_from"));
            assert_vec_close(&s.look_at_m, &pose.look_at_m, 1e-9, &what("look_at"));
            assert!((s.fov_rad - pose.fov_rad).abs() < 1e-12, "{}", what("fov"));
        }
        assert_eq!(first.t_s, 0.0, "{c:?}");
        assert_eq!(last.t_s, tt.timing.duration_s, "{c:?}");
    }
}

/// `plan_move` is the blend solved here, timed by `time_move`: the library path the command line
/// takes gives the same trajectory as the pieces.
#[test]
fn plan_move_times_the_blend_it_solves() {
    let solo = solo();
    for c in FLYABLE {
        let (scene, from, to) = poses(&c);
        let side = session_side(&scene).unwrap();
        let plan = plan_move(
            &scene,
            &from,
            &to,
            side,
            &solo,
            &PlanSettings::default(),
            &mut BlendWorkspace::default(),
        )
        .unwrap_or_else(|e| panic!("{c:?}: {e}"));
        let mv = camera_move(&c);
        assert_eq!(plan.blend.w, mv.w, "{c:?}");
        assert_eq!(plan.trajectory, timed(&c, &mv, &solo, 50.0), "{c:?}");
        assert!(plan.blend.min_clearance_m >= 0.0, "{c:?}");
    }
}

// ---- 3. duration ----------------------------------------------------------------------------

#[test]
fn every_sample_keeps_every_limit_and_the_binding_one_is_used_to_the_full() {
    let solo = solo();
    let pace_1 = with_pace(&solo, 1.0);
    for c in FLYABLE {
        let mv = camera_move(&c);
        let tt = timed(&c, &mv, &solo, 50.0);
        let timing = &tt.timing;
        // Every sample keeps every limit, and the reported peaks are the samples' own.
        let recomputed = peaks(&tt.samples, &solo, &mv.problem.subjects);
        for (limit, peak) in &recomputed {
            assert!(
                *peak <= 1.0,
                "{c:?}: {limit} used {peak} at duration {}",
                timing.duration_s
            );
        }
        assert_eq!(timing.peak_usage, recomputed, "{c:?}: peak_usage");
        let binding = timing
            .binding_limit
            .unwrap_or_else(|| panic!("{c:?}: no binding limit"));
        assert!(binding.scales_with_time(), "{c:?}: binding {binding}");

        // At the shortest duration (pace 1) the binding limit is used to within 2% of its bound,
        // and 2% less time breaks a limit.
        let fast = timed(&c, &mv, &pace_1, 50.0);
        let t_min = fast.timing.shortest_duration_s;
        assert_eq!(fast.timing.duration_s, t_min, "{c:?}");
        assert_eq!(fast.timing.binding_limit, Some(binding), "{c:?}");
        let used = usage_of(
            &peaks(&fast.samples, &pace_1, &mv.problem.subjects),
            binding,
        );
        assert!(
            (0.98..=1.0).contains(&used),
            "{c:?}: {binding} used {used} at the shortest duration {t_min} s"
        );
        for (limit, peak) in peaks(&fast.samples, &pace_1, &mv.problem.subjects) {
            assert!(
                peak <= 1.0,
                "{c:?}: {limit} used {peak} at the shortest duration"
            );
        }
        let hurried = sample(&mv, 0.98 * t_min, 50.0, &pace_1);
        let (limit, worst) = worst_scaled(&hurried, &pace_1, &mv.problem.subjects);
        assert!(
            worst > 1.0,
            "{c:?}: at {} s (2% under the shortest {t_min} s) the worst limit, {limit}, is only used {worst}",
            0.98 * t_min
        );
    }
}

#[test]
fn the_duration_is_the_shortest_times_the_pace_factor() {
    let solo = solo();
    for c in FLYABLE {
        let mv = camera_move(&c);
        for pace in [1.0, 1.25, 2.0] {
            let tt = timed(&c, &mv, &with_pace(&solo, pace), 50.0);
            let t = &tt.timing;
            assert_eq!(t.pace_factor, pace, "{c:?}");
            assert!(
                (t.duration_s - t.shortest_duration_s * pace).abs() <= 1e-12 * t.duration_s,
                "{c:?} pace {pace}: duration {} vs shortest {}",
                t.duration_s,
                t.shortest_duration_s
            );
        }
    }
}

/// The shortest duration is the move's, not the pace's: `shortest_duration_s` keeps every limit
/// at the output rate whatever the pace, so pace 2 takes exactly twice as long as pace 1.
#[test]
fn the_shortest_duration_does_not_depend_on_the_pace() {
    let solo = solo();
    for c in FLYABLE {
        let mv = camera_move(&c);
        let shortest: Vec<f64> = [1.0, 1.25, 2.0]
            .iter()
            .map(|pace| {
                timed(&c, &mv, &with_pace(&solo, *pace), 50.0)
                    .timing
                    .shortest_duration_s
            })
            .collect();
        let pace_1 = with_pace(&solo, 1.0);
        for s in &shortest {
            let (limit, used) = worst_scaled(
                &sample(&mv, *s, 50.0, &pace_1),
                &pace_1,
                &mv.problem.subjects,
            );
            assert!(
                (s / shortest[0] - 1.0).abs() <= 1e-12 && used <= 1.0,
                "{c:?}: shortest durations {shortest:?} at paces 1, 1.25 and 2; \
                 at {s} s the 50 Hz samples use {limit} {used}"
            );
        }
    }
}

// ---- 4. sample rate -------------------------------------------------------------------------

#[test]
fn samples_are_one_over_the_rate_apart_from_zero_to_the_duration() {
    let solo = solo();
    for c in FLYABLE {
        let mv = camera_move(&c);
        let mut counts = Vec::new();
        for rate in [50.0, 100.0, 7.3] {
            let tt = timed(&c, &mv, &solo, rate);
            assert_eq!(tt.rate_hz, rate);
            let t_total = tt.timing.duration_s;
            let n = tt.samples.len();
            assert_eq!(
                n,
                (t_total * rate).ceil() as usize + 1,
                "{c:?} at {rate} Hz over {t_total} s"
            );
            assert_eq!(tt.samples[0].t_s, 0.0);
            assert_eq!(
                tt.samples[n - 1].t_s,
                t_total,
                "{c:?}: the last sample is at T"
            );
            for (i, s) in tt.samples[..n - 1].iter().enumerate() {
                assert!(
                    (s.t_s - i as f64 / rate).abs() <= 1e-12 * t_total,
                    "{c:?} at {rate} Hz: sample {i} at {}",
                    s.t_s
                );
            }
            let last_step = tt.samples[n - 1].t_s - tt.samples[n - 2].t_s;
            assert!(
                last_step > 0.0 && last_step <= 1.0 / rate + 1e-12,
                "{c:?} at {rate} Hz: last step {last_step}"
            );
            counts.push((n, t_total));
        }
        let ((n50, t50), (n100, t100)) = (counts[0], counts[1]);
        assert!(
            (t100 / t50 - 1.0).abs() <= DURATION_PRECISION,
            "{c:?}: {t50} s at 50 Hz, {t100} s at 100 Hz"
        );
        let ratio = (n100 - 1) as f64 / (n50 - 1) as f64;
        assert!(
            (ratio - 2.0).abs() <= 0.02,
            "{c:?}: {n50} samples at 50 Hz, {n100} at 100 Hz"
        );
    }
}

#[test]
fn a_bad_rate_is_refused() {
    let c = FLYABLE[0];
    let mv = camera_move(&c);
    for rate in [0.0, -50.0, f64::NAN, f64::INFINITY] {
        match time_move(&mv, &solo(), rate) {
            Err(TimingError::BadRate(r)) => assert!(r == rate || (r.is_nan() && rate.is_nan())),
            other => panic!("rate {rate}: {other:?}"),
        }
    }
}

// ---- 5. path-only limits --------------------------------------------------------------------

/// The playing-catch move from internal to external sags 0.22 m below both ends (down to
/// 1.187 m, from 1.493 and 1.405 m) as it swings around Sam.
const SAGGING: Case = case("playing-catch", Internal, External);

fn path_extremes(mv: &CameraMove, f: impl Fn(&TrajectorySample) -> f64) -> (f64, f64) {
    (0..=4000)
        .map(|i| f(&mv.geometry(i as f64 / 4000.0).at_duration(1.0)))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

#[test]
fn a_path_below_the_geofence_floor_is_not_flyable_at_any_duration() {
    let mv = camera_move(&SAGGING);
    let (low, _) = path_extremes(&mv, |s| s.look_from_m.z);
    let ends = mv.problem.start_m.z.min(mv.problem.end_m.z);
    assert!(
        low < ends - 0.1,
        "the path sags: lowest {low}, ends at {ends}"
    );
    let mut profile = solo();
    profile.geofence.min_altitude_m = 0.5 * (low + ends);
    match time_move(&mv, &profile, 50.0) {
        Err(TimingError::PathLimit {
            limit: Limit::MinAltitude,
            percent,
            usage,
        }) => {
            assert!(percent > 0.0 && percent < 100.0, "at {percent}%");
            assert!(usage > 1.0, "usage {usage}");
        }
        other => panic!("floor at {} m: {other:?}", profile.geofence.min_altitude_m),
    }
    // Just under the lowest point, the same path flies.
    profile.geofence.min_altitude_m = low - 0.01;
    let tt = timed(&SAGGING, &mv, &profile, 50.0);
    assert!(usage_of(&tt.timing.peak_usage, Limit::MinAltitude) <= 1.0);

    // Through the command line's path too.
    let (scene, from, to) = poses(&SAGGING);
    profile.geofence.min_altitude_m = 0.5 * (low + ends);
    let planned = plan_move(
        &scene,
        &from,
        &to,
        session_side(&scene).unwrap(),
        &profile,
        &PlanSettings::default(),
        &mut BlendWorkspace::default(),
    );
    assert!(
        matches!(
            planned,
            Err(PlanError::NotFlyable(TimingError::PathLimit {
                limit: Limit::MinAltitude,
                ..
            }))
        ),
        "{planned:?}"
    );
}

/// Every sample's abort-and-hold BRAKE stop, as the geofence guard predicts it.
fn brake_stops(tt: &TimedTrajectory, profile: &VehicleProfile) -> Vec<Vec3> {
    tt.samples
        .iter()
        .map(|s| {
            let setpoint = Setpoint {
                position_m: s.look_from_m,
                velocity_m_s: s.velocity_m_s,
                acceleration_m_s2: s.acceleration_m_s2,
            };
            abort_stop_m(&setpoint, &profile.link).1
        })
        .collect()
}

#[test]
fn where_braking_would_stop_stays_above_the_floor_and_inside_the_fence() {
    // A descent from 3 m above the apex (as after a take-off) with the floor just under its lowest point: the path keeps the
    // floor, but BRAKE from the descent runs on below it (ArduCopter's BRAKE also runs on
    // vertically, ~1.5 s times the descent rate on SITL), and the geofence guard would stop
    // the stream.
    let descent = case("dance-duet", Apex, Apex);
    let (scene, _, to) = poses(&descent);
    let from = CameraPose {
        look_from_m: to.look_from_m + Vec3::new(0.0, 0.0, 3.0),
        ..to
    };
    let side = session_side(&scene).expect("a line of action");
    let problem = blend_problem(&scene, &from, &to, side, &PlanSettings::default());
    let BlendOutcome::Solved(blend) = BlendWorkspace::default().solve(&problem) else {
        panic!("no blend straight down to the apex");
    };
    let mv = CameraMove {
        problem,
        paths: problem.basis(),
        w: blend.w,
        v: blend.v,
        look_at_m: [from.look_at_m, to.look_at_m],
        fov_rad: [from.fov_rad, to.fov_rad],
    };
    let (low, _) = path_extremes(&mv, |s| s.look_from_m.z);
    let mut profile = solo();
    let lowest_stop = |tt: &TimedTrajectory, profile: &VehicleProfile| {
        brake_stops(tt, profile)
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min)
    };
    let free = timed(&descent, &mv, &profile, 50.0);
    let free_stop = lowest_stop(&free, &profile);
    assert!(
        free_stop < low - 0.01,
        "at its unfenced timing, BRAKE stops {free_stop} m up, hardly under the path's {low} m"
    );
    // The floor halfway between: the path keeps it, the unfenced timing's BRAKE would not.
    profile.geofence.min_altitude_m = 0.5 * (free_stop + low);
    let fenced = timed(&descent, &mv, &profile, 50.0);
    assert!(
        lowest_stop(&fenced, &profile) >= profile.geofence.min_altitude_m - 1e-6,
        "BRAKE stops {} m up, below the {} m floor",
        lowest_stop(&fenced, &profile),
        profile.geofence.min_altitude_m
    );
    assert_eq!(
        fenced.timing.binding_limit,
        Some(Limit::StopInsideFence),
        "{:?}",
        fenced.timing
    );
    assert!(fenced.timing.duration_s > free.timing.duration_s);

    // The same for the horizontal fence: a fence just beyond the path's farthest point.
    let mv = camera_move(&SAGGING);
    let mut profile = solo();
    let (_, far) = path_extremes(&mv, |s| s.look_from_m.xy().norm());
    profile.geofence.max_distance_m = far + 0.05;
    let farthest_stop = |tt: &TimedTrajectory| {
        brake_stops(tt, &profile)
            .iter()
            .map(|p| p.xy().norm())
            .fold(0.0, f64::max)
    };
    let fenced = timed(&SAGGING, &mv, &profile, 50.0);
    assert!(
        farthest_stop(&fenced) <= profile.geofence.max_distance_m + 1e-6,
        "BRAKE stops {} m out, beyond the {} m fence",
        farthest_stop(&fenced),
        profile.geofence.max_distance_m
    );
}

/// Held at the stop: every sample's gimbal pitch is the view's, clamped to the range, with zero
/// rate where clamped; the saturation is the largest clamp.
fn assert_held_at_the_stop(
    tt: &TimedTrajectory,
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
    what: &str,
) {
    let (lo, hi) = (profile.gimbal_pitch_min_rad, profile.gimbal_pitch_max_rad);
    let mut largest: f64 = 0.0;
    for s in &tt.samples {
        let held = s.view_pitch_rad.clamp(lo, hi);
        assert_eq!(s.gimbal_pitch_rad, held, "{what}: at t = {}", s.t_s);
        if held != s.view_pitch_rad {
            assert_eq!(s.gimbal_rate_rad_s, 0.0, "{what}: at t = {}", s.t_s);
        }
        largest = largest.max((s.view_pitch_rad - held).abs());
    }
    assert_eq!(tt.timing.gimbal_saturation_rad, largest, "{what}");
    for (limit, peak) in peaks(&tt.samples, profile, subjects) {
        assert!(peak <= 1.0, "{what}: {limit} used {peak}");
    }
}

#[test]
fn a_view_past_the_gimbal_stop_is_held_within_2_degrees_and_refused_beyond() {
    // Looking down: apex to apex-above tilts the view from level to 40 degrees down.
    let c = case("dance-duet", Apex, ApexAbove);
    let mv = camera_move(&c);
    let (lowest, _) = path_extremes(&mv, |s| s.view_pitch_rad);
    assert!(
        (lowest - deg(-40.0)).abs() < deg(1.0),
        "lowest pitch {}",
        lowest.to_degrees()
    );
    let mut profile = solo();
    profile.gimbal_pitch_min_rad = lowest + deg(1.0);
    let tt = timed(&c, &mv, &profile, 50.0);
    assert_held_at_the_stop(
        &tt,
        &profile,
        &mv.problem.subjects,
        "1 deg past the lower stop",
    );
    let saturation = tt.timing.gimbal_saturation_rad;
    assert!(
        saturation > 0.0 && saturation <= GIMBAL_SATURATION_MAX_RAD,
        "saturation {} deg",
        saturation.to_degrees()
    );
    assert!(
        (saturation - deg(1.0)).abs() < deg(0.05),
        "saturation {} deg",
        saturation.to_degrees()
    );
    profile.gimbal_pitch_min_rad = lowest + deg(3.0);
    match time_move(&mv, &profile, 50.0) {
        Err(TimingError::PathLimit {
            limit: Limit::GimbalPitchMin,
            usage,
            ..
        }) => assert!(usage > 1.0),
        other => panic!("3 deg past the lower stop: {other:?}"),
    }

    // Looking up: the sagging move looks up to 1.85 degrees past the Solo's level stop, which is
    // held; a stop 0.3 degrees lower is passed by 2.15 degrees, which is not.
    let mv = camera_move(&SAGGING);
    let (_, highest) = path_extremes(&mv, |s| s.view_pitch_rad);
    assert!(
        highest > deg(1.5) && highest < deg(1.95),
        "highest pitch {}",
        highest.to_degrees()
    );
    let solo = solo();
    let tt = timed(&SAGGING, &mv, &solo, 50.0);
    assert_held_at_the_stop(&tt, &solo, &mv.problem.subjects, "the Solo's level stop");
    let saturation = tt.timing.gimbal_saturation_rad;
    assert!(
        (saturation - highest).abs() < deg(0.01),
        "saturation {} deg",
        saturation.to_degrees()
    );
    let mut profile = solo.clone();
    profile.gimbal_pitch_max_rad = highest - deg(1.9);
    let tt = timed(&SAGGING, &mv, &profile, 50.0);
    assert_held_at_the_stop(
        &tt,
        &profile,
        &mv.problem.subjects,
        "1.9 deg past the upper stop",
    );
    assert!(tt.timing.gimbal_saturation_rad <= GIMBAL_SATURATION_MAX_RAD);
    profile.gimbal_pitch_max_rad = highest - deg(2.1);
    match time_move(&mv, &profile, 50.0) {
        Err(TimingError::PathLimit {
            limit: Limit::GimbalPitchMax,
            percent,
            usage,
        }) => assert!(
            usage > 1.0 && percent > 0.0 && percent < 100.0,
            "{usage} at {percent}%"
        ),
        other => panic!("2.1 deg past the upper stop: {other:?}"),
    }
}

/// A bundled move the Solo cannot fly: playing catch, apex to external looks up more than 2
/// degrees past the level stop.
#[test]
fn the_bundled_apex_to_external_of_playing_catch_passes_the_level_stop() {
    let c = case("playing-catch", Apex, External);
    let mv = camera_move(&c);
    let (_, highest) = path_extremes(&mv, |s| s.view_pitch_rad);
    assert!(
        highest > GIMBAL_SATURATION_MAX_RAD,
        "highest pitch {}",
        highest.to_degrees()
    );
    match time_move(&mv, &solo(), 50.0) {
        Err(TimingError::PathLimit {
            limit: Limit::GimbalPitchMax,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
}

// ---- 6. the binding limit binds -------------------------------------------------------------

/// `profile` with `limit` scaled by `factor` toward its tighter side (factor < 1) or away from
/// it (factor > 1). Thrust-to-weight bounds scale their distance from hover (the minimum by at
/// most 1.5, so that it stays above 0).
fn scaled(profile: &VehicleProfile, limit: Limit, factor: f64) -> VehicleProfile {
    let mut p = profile.clone();
    match limit {
        Limit::HorizontalSpeed => p.max_horizontal_speed_m_s *= factor,
        Limit::ClimbRate => p.max_climb_rate_m_s *= factor,
        Limit::DescentRate => p.max_descent_rate_m_s *= factor,
        Limit::Acceleration => p.max_acceleration_m_s2 *= factor,
        Limit::Tilt => p.max_tilt_rad *= factor,
        Limit::ThrustToWeightMax => {
            p.thrust_to_weight_max = 1.0 + (p.thrust_to_weight_max - 1.0) * factor
        }
        Limit::ThrustToWeightMin => {
            p.thrust_to_weight_min = 1.0 - (1.0 - p.thrust_to_weight_min) * factor.min(1.5)
        }
        Limit::BodyRate => p.max_body_rate_rad_s *= factor,
        Limit::YawRate => p.max_yaw_rate_rad_s *= factor,
        Limit::GimbalRate => p.max_gimbal_rate_rad_s *= factor,
        Limit::CinematicYawRate => p.cinematic.max_camera_yaw_rate_rad_s *= factor,
        Limit::CinematicGimbalRate => p.cinematic.max_gimbal_rate_rad_s *= factor,
        // Tighter: a longer timeout and a softer brake, both by the factor.
        Limit::LinkLossRestPoint => {
            p.link.guid_timeout_s /= factor;
            p.link.brake_deceleration_m_s2 *= factor;
            p.link.brake_mode_time_constant_s /= factor;
            p.link.brake_mode_lean_decel_m_s2 *= factor;
        }
        // Tighter: the fence drawn in around the stops, by the factor.
        Limit::StopInsideFence => {
            p.geofence.min_altitude_m /= factor;
            p.geofence.max_altitude_m *= factor;
            p.geofence.max_distance_m *= factor;
        }
        other => panic!("{other} does not scale with time"),
    }
    p
}

#[test]
fn halving_the_binding_limit_lengthens_the_move_and_loosening_another_changes_nothing() {
    let pace_1 = with_pace(&solo(), 1.0);
    for c in FLYABLE {
        let mv = camera_move(&c);
        let base = timed(&c, &mv, &pace_1, 50.0);
        let t_min = base.timing.shortest_duration_s;
        let binding = base.timing.binding_limit.expect("a binding limit");

        let tight = scaled(&pace_1, binding, 0.5);
        let t_tight = timed(&c, &mv, &tight, 50.0).timing.shortest_duration_s;
        assert!(
            t_tight > t_min * (1.0 + DURATION_PRECISION),
            "{c:?}: halving {binding} took the shortest duration from {t_min} to {t_tight} s"
        );

        let mut loosened = 0;
        for (limit, peak) in &base.timing.peak_usage {
            if *limit == binding || !limit.scales_with_time() || *peak > 0.5 {
                continue;
            }
            let loose = scaled(&pace_1, *limit, 4.0);
            let t_loose = timed(&c, &mv, &loose, 50.0).timing.shortest_duration_s;
            assert!(
                (t_loose / t_min - 1.0).abs() <= DURATION_PRECISION,
                "{c:?}: loosening {limit} (used {peak}) moved the shortest duration from {t_min} to {t_loose} s"
            );
            loosened += 1;
        }
        assert!(
            loosened >= 3,
            "{c:?}: only {loosened} limits far from their bound"
        );
    }
}

// ---- 7. no move at all ----------------------------------------------------------------------

fn assert_finite(s: &TrajectorySample) {
    let numbers = [
        s.t_s,
        s.yaw_rad,
        s.yaw_rate_rad_s,
        s.gimbal_pitch_rad,
        s.gimbal_rate_rad_s,
        s.view_pitch_rad,
        s.fov_rad,
    ];
    let vectors = [
        s.look_from_m,
        s.velocity_m_s,
        s.acceleration_m_s2,
        s.jerk_m_s3,
        s.look_at_m,
    ];
    assert!(
        numbers.iter().all(|x| x.is_finite()) && vectors.iter().flatten().all(|x| x.is_finite()),
        "{s:?}"
    );
}

#[test]
fn a_move_of_zero_length_takes_no_time() {
    let solo = solo();
    for c in [
        case("dance-duet", Apex, Apex),
        case("dance-duet", Internal, Internal),
        case("graduation", ApexAbove, ApexAbove),
    ] {
        let (scene, from, _) = poses(&c);
        let plan = plan_move(
            &scene,
            &from,
            &from,
            session_side(&scene).unwrap(),
            &solo,
            &PlanSettings::default(),
            &mut BlendWorkspace::default(),
        )
        .unwrap_or_else(|e| panic!("{c:?}: {e}"));
        let tt = &plan.trajectory;
        assert_eq!(tt.timing.duration_s, 0.0, "{c:?}");
        assert_eq!(tt.timing.shortest_duration_s, 0.0, "{c:?}");
        assert_eq!(tt.timing.binding_limit, None, "{c:?}");
        assert_eq!(tt.samples.len(), 1, "{c:?}");
        let s = &tt.samples[0];
        assert_finite(s);
        assert_eq!(s.t_s, 0.0);
        assert_vec_close(&s.look_from_m, &from.look_from_m, 1e-9, "look_from");
        assert_vec_close(&s.look_at_m, &from.look_at_m, 1e-9, "look_at");
        assert_eq!(s.velocity_m_s, Vec3::zeros());
        assert_eq!(s.acceleration_m_s2, Vec3::zeros());
        assert_eq!(s.jerk_m_s3, Vec3::zeros());
        assert_eq!((s.yaw_rate_rad_s, s.gimbal_rate_rad_s), (0.0, 0.0));
        for (limit, peak) in &tt.timing.peak_usage {
            assert!(
                peak.is_finite() && *peak <= 1.0,
                "{c:?}: {limit} used {peak}"
            );
        }
        assert_eq!(
            tt.timing.peak_usage,
            peaks(&tt.samples, &solo, &plan.problem.subjects)
        );
        // And the same from the samples of any duration: at rest at the pose.
        let mv = camera_move(&Case { to: c.from, ..c });
        for s in sample(&mv, 0.0, 50.0, &solo) {
            assert_finite(&s);
        }
    }
}
