//! Link-loss safety (DESIGN section 9, issue 5): if the setpoint stream dies at any sample of a
//! planned trajectory, ArduCopter 4 carries the last setpoint on for the profile's timeout
//! (position, velocity and acceleration: `p + v t + a t^2 / 2`) and then stops in a straight line
//! at the profile's deceleration; that whole excursion must stay outside every subject's safety
//! sphere. So must abort-and-hold's BRAKE run from any sample: straight on along the velocity
//! for `|v| (tau_b + |v| / (2 a_l))` (issue 14: ArduCopter's BRAKE decays the speed with a
//! 1.5 s time constant). Sections 2, 3 and 5 study the link-loss excursion itself and make the
//! BRAKE run negligible there ([`without_abort`]). Checked here with the test's own geometry (the drift walked in fine chords, each
//! allowed its largest gap to the arc, and the closest point of each chord and of the stop to
//! each sphere centre), not the product's:
//!
//! 1. on every sample of every trajectory planned for random blend problems (proptest over
//!    `tests/support/problems.rs`, with random look-at and lens at each end) and for every shot
//!    pair of the bundled and varied scenes (`benches/support/scenes.rs`);
//! 2. where the rule binds (a fast move straight at a subject) the move is longer than the
//!    vehicle limits alone make it, the binding limit says so, the rule is used to the full at
//!    the shortest duration and broken 2% faster, in the plan and in `cinepilot transition
//!    --scene`'s output;
//! 3. a profile with a zero timeout keeps only the braking segment, and on moves where that does
//!    not bind the timing is exactly the one without the rule;
//! 4. the last setpoint is at rest (zero velocity and acceleration), so the vehicle stays where
//!    the move ends;
//! 5. through the binary: the binding limit printed, the printed samples' excursions recomputed,
//!    and a bad `[link]` table refused naming the field.
//!
//! The normal run plans 1,000 random moves (N = 12) and every shot pair of 16 scenes (426
//! plans). Behind `--ignored`: 20,000 random moves at N = 50, every shot pair of all 64 scenes,
//! and the measured effect of the rule on them (how often it binds, how much longer the moves
//! get, for several timeouts and decelerations).

use std::cell::RefCell;

use cinepilot::core::flight::{Limit, VehicleProfile};
use cinepilot::core::geometry::{Vec3, segment_distance_m};
use cinepilot::core::model::Scene;
use cinepilot::core::plan::{PlanSettings, plan_move};
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::timing::{
    CameraMove, TimedTrajectory, TimingError, TrajectorySample, time_move, time_move_around,
};
use cinepilot::core::transition::blend::{BlendProblem, BlendSubject};
use cinepilot::core::transition::solver::{BlendOutcome, BlendWorkspace};
use cinepilot::files::{default_shots_path, default_vehicle_path, load_shot_library, load_vehicle};

#[path = "support/problems.rs"]
mod problems;
#[path = "../benches/support/scenes.rs"]
mod scenes;

// ---- the test's own model -------------------------------------------------------------------

fn solo() -> VehicleProfile {
    load_vehicle(&default_vehicle_path()).expect("the bundled Solo profile loads")
}

fn library() -> ShotLibrary {
    load_shot_library(&default_shots_path()).expect("the bundled shot library loads")
}

/// How far the test's own drift estimate may read below the true clearance: the gap a chord of
/// the finest walk leaves to the arc, for the largest accelerations and timeouts planned here.
const DRIFT_TOLERANCE_M: f64 = 1e-5;

/// The least clearance to `subject` of the drift `p + v t + a t^2 / 2`, `0 <= t <= T_g`, walked
/// in `chords` chords, each allowed its largest gap to the arc, `|a| h^2 / 8`.
fn drift_clearance(
    s: &TrajectorySample,
    timeout_s: f64,
    subject: &BlendSubject,
    chords: usize,
) -> f64 {
    let (p, v, a) = (s.look_from_m, s.velocity_m_s, s.acceleration_m_s2);
    let at = |t: f64| p + v * t + a * (t * t / 2.0);
    let h = timeout_s / chords as f64;
    let sag = a.norm() * h * h / 8.0;
    (0..chords)
        .map(|k| {
            let (q0, q1) = (at(k as f64 * h), at((k + 1) as f64 * h));
            segment_distance_m(&q0, &q1, &subject.position_m) - subject.d_min_m - sag
        })
        .fold(f64::INFINITY, f64::min)
}

/// The least clearance of the excursion from sample `s` to `subject`: the drift (16 chords,
/// walked again where that reads within 1 cm in chords that stray at most 1 um from the arc, up
/// to 4,096), then the stop from `q(T_g)` along `w = v + a T_g` for `|w|^2 / (2 a_b)`.
fn excursion_clearance(
    s: &TrajectorySample,
    profile: &VehicleProfile,
    subject: &BlendSubject,
) -> f64 {
    let link = &profile.link;
    let timeout = link.guid_timeout_s;
    let coarse = drift_clearance(s, timeout, subject, 16);
    let drift = if coarse < 0.01 {
        let fine = timeout * (s.acceleration_m_s2.norm() / 8e-6).sqrt();
        drift_clearance(s, timeout, subject, (fine.ceil() as usize).clamp(16, 4096))
    } else {
        coarse
    };
    let (p, v, a) = (s.look_from_m, s.velocity_m_s, s.acceleration_m_s2);
    let q = p + v * timeout + a * (timeout * timeout / 2.0);
    let w = v + a * timeout;
    let speed = w.norm();
    let rest = if speed > 0.0 {
        q + w / speed * (speed * speed / (2.0 * link.brake_deceleration_m_s2))
    } else {
        q
    };
    let abort = {
        let reach_s =
            link.brake_mode_time_constant_s + v.norm() / (2.0 * link.brake_mode_lean_decel_m_s2);
        segment_distance_m(&p, &(p + v * reach_s), &subject.position_m) - subject.d_min_m
    };
    drift
        .min(segment_distance_m(&q, &rest, &subject.position_m) - subject.d_min_m)
        .min(abort)
}

/// The profile with abort-and-hold's BRAKE run too short to matter, so that the link-loss
/// excursion alone is what the rule keeps.
fn without_abort(profile: &VehicleProfile) -> VehicleProfile {
    let mut p = profile.clone();
    p.link.brake_mode_time_constant_s = 1e-9;
    p.link.brake_mode_lean_decel_m_s2 = 1e12;
    p
}

/// The deepest any sample's excursion reaches into a sphere (negative: the least clearance),
/// with the sample's time.
fn worst_segment_clearance(
    samples: &[TrajectorySample],
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
) -> (f64, f64) {
    let mut worst = (f64::INFINITY, 0.0);
    for s in samples {
        for subject in subjects {
            let clearance = excursion_clearance(s, profile, subject);
            if clearance < worst.0 {
                worst = (clearance, s.t_s);
            }
        }
    }
    worst
}

/// Every sample's excursion stays outside every sphere (to the test's drift tolerance: the rule
/// lets an excursion end exactly on a surface).
fn assert_segments_clear(
    tt: &TimedTrajectory,
    profile: &VehicleProfile,
    subjects: &[BlendSubject],
    what: &str,
) {
    let (clearance, t) = worst_segment_clearance(&tt.samples, profile, subjects);
    assert!(
        clearance >= -DRIFT_TOLERANCE_M,
        "{what}: the drift-and-brake excursion at t = {t} of {} s reaches {clearance} m into a sphere",
        tt.timing.duration_s
    );
    let last = tt.samples.last().expect("samples");
    assert_eq!(
        last.velocity_m_s,
        Vec3::zeros(),
        "{what}: the last setpoint moves"
    );
    assert_eq!(
        last.acceleration_m_s2,
        Vec3::zeros(),
        "{what}: the last setpoint accelerates"
    );
}

fn usage_of(tt: &TimedTrajectory, limit: Limit) -> f64 {
    let found = tt.timing.peak_usage.iter().find(|(l, _)| *l == limit);
    found.map(|(_, u)| *u).expect("every limit is reported")
}

fn with_link(profile: &VehicleProfile, timeout_s: f64, brake_m_s2: f64) -> VehicleProfile {
    let mut p = profile.clone();
    p.link.guid_timeout_s = timeout_s;
    p.link.brake_deceleration_m_s2 = brake_m_s2;
    p
}

fn with_pace(profile: &VehicleProfile, pace: f64) -> VehicleProfile {
    VehicleProfile {
        pace_factor: pace,
        ..profile.clone()
    }
}

/// A move for a blend problem: looking from each end at the subjects' midpoint, lens eased from
/// `fov_deg[0]` to `fov_deg[1]`. `None` when the problem has no safe blend.
fn camera_move(
    problem: &BlendProblem,
    workspace: &mut BlendWorkspace,
    look_at_m: [Vec3; 2],
    fov_deg: [f64; 2],
) -> Option<CameraMove> {
    let BlendOutcome::Solved(blend) = workspace.solve(problem) else {
        return None;
    };
    Some(CameraMove {
        problem: *problem,
        paths: problem.basis(),
        w: blend.w,
        v: blend.v,
        look_at_m,
        fov_rad: fov_deg.map(f64::to_radians),
    })
}

/// Every composable shot pair of `scene` on its session side, each end's primary the first
/// subject (and for internal to internal, from one subject to the other).
fn shot_pairs(scene: &Scene, library: &ShotLibrary) -> Vec<(String, PlanEnds)> {
    let Ok(side) = session_side(scene) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for from in ShotType::ALL {
        for to in ShotType::ALL {
            let primaries: &[(usize, usize)] = if from == to { &[(0, 1)] } else { &[(0, 0)] };
            for &(a, b) in primaries {
                let pose = |shot, primary| {
                    let request = ShotRequest {
                        shot,
                        primary: Some(primary),
                        side: Some(side),
                    };
                    compose(scene, library, &request).ok().map(|s| s.pose)
                };
                if let (Some(start), Some(end)) = (pose(from, a), pose(to, b)) {
                    let name = format!("{} -> {}", from.as_str(), to.as_str());
                    out.push((name, PlanEnds { start, end, side }));
                }
            }
        }
    }
    out
}

struct PlanEnds {
    start: cinepilot::core::model::CameraPose,
    end: cinepilot::core::model::CameraPose,
    side: cinepilot::core::geometry::Side,
}

/// The Solo with room to fly anywhere the random problems put the camera (geofence and gimbal
/// range opened up), so that the moves are timed rather than refused for their path, and with
/// no yaw or gimbal rate limits: a random look-at can swing the view at any rate (a camera
/// passing under it), which would make the move take an hour and test nothing here.
fn roomy(profile: &VehicleProfile) -> VehicleProfile {
    let mut p = profile.clone();
    let fast = 1e3;
    p.max_yaw_rate_rad_s = fast;
    p.max_gimbal_rate_rad_s = fast;
    p.cinematic.max_camera_yaw_rate_rad_s = fast;
    p.cinematic.max_gimbal_rate_rad_s = fast;
    p.geofence.min_altitude_m = -1e3;
    p.geofence.max_altitude_m = 1e4;
    p.geofence.max_distance_m = 1e5;
    p.gimbal_pitch_min_rad = -std::f64::consts::FRAC_PI_2;
    p.gimbal_pitch_max_rad = std::f64::consts::FRAC_PI_2;
    p
}

// ---- 1. every sample of every plan ----------------------------------------------------------

/// Look-at choices for a random move's ends: the pair's midpoint or either subject.
fn look_at(problem: &BlendProblem, which: usize) -> Vec3 {
    let [a, b] = problem.subjects.map(|s| s.position_m);
    [(a + b) / 2.0, a, b][which]
}

/// `problem` with its end pulled in radially to 1 mm outside the nearer sphere (where a shot
/// pushed back out of a sphere puts the camera), if that is outside the other sphere too.
fn snug_end(problem: &BlendProblem) -> BlendProblem {
    let clearance = |s: &BlendSubject| (problem.end_m - s.position_m).norm() - s.d_min_m;
    let [a, b] = problem.subjects;
    let near = if clearance(&a) <= clearance(&b) { a } else { b };
    let out = problem.end_m - near.position_m;
    if out.norm() == 0.0 {
        return *problem;
    }
    let end_m = near.position_m + out / out.norm() * (near.d_min_m + 1e-3);
    let snug = BlendProblem { end_m, ..*problem };
    if snug.validate().is_ok() {
        snug
    } else {
        *problem
    }
}

/// Plans for random problems: random ends (a third pulled in to 1 mm outside a sphere), lenses and link settings; every sample's segment of
/// every flyable plan clear of both spheres, at the paced duration and at the shortest.
fn random_moves_keep_every_segment_clear(cases: u32, samples: usize) {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestRunner};
    let base = roomy(&solo());
    let strategy = (
        problems::problem_strategy(samples),
        (0usize..3, 0usize..3, 40.0f64..90.0, 40.0f64..90.0),
        (
            prop_oneof![Just(0.0), 0.1f64..3.0],
            prop_oneof![Just(0.8), 0.5f64..7.5],
            prop_oneof![Just(1.0), Just(1.25), 1.0f64..2.0],
        ),
        prop_oneof![2 => Just(false), 1 => Just(true)],
    );
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let workspace = RefCell::new(BlendWorkspace::default());
    let counts = RefCell::new([0usize; 3]); // planned, binding, not flyable
    runner
        .run(
            &strategy,
            |(problem, (at0, at1, fov0, fov1), (timeout, brake, pace), snug)| {
                let problem = if snug { snug_end(&problem) } else { problem };
                let looks = [look_at(&problem, at0), look_at(&problem, at1)];
                let solved =
                    camera_move(&problem, &mut workspace.borrow_mut(), looks, [fov0, fov1]);
                let Some(mv) = solved else {
                    return Ok(());
                };
                let profile = with_pace(&with_link(&base, timeout, brake), pace);
                let tt = match time_move(&mv, &profile, 50.0) {
                    Ok(tt) => tt,
                    Err(TimingError::TooSlow { .. }) | Err(TimingError::PathLimit { .. }) => {
                        counts.borrow_mut()[2] += 1;
                        return Ok(());
                    }
                    Err(e) => panic!("{e}"),
                };
                let mut c = counts.borrow_mut();
                c[0] += 1;
                if tt.timing.binding_limit == Some(Limit::LinkLossRestPoint) {
                    c[1] += 1;
                }
                let what = format!("{problem:?} timeout {timeout} brake {brake} pace {pace}");
                assert_segments_clear(&tt, &profile, &problem.subjects, &what);
                prop_assert!(usage_of(&tt, Limit::LinkLossRestPoint) <= 1.0, "{}", what);
                let fastest = cinepilot::core::timing::duration::sample(
                    &mv,
                    tt.timing.shortest_duration_s,
                    50.0,
                    &profile,
                );
                let (clearance, t) = worst_segment_clearance(&fastest, &profile, &problem.subjects);
                prop_assert!(
                    clearance >= -DRIFT_TOLERANCE_M,
                    "{}: at the shortest duration the excursion at t = {} reaches {} m in",
                    what,
                    t,
                    clearance
                );
                Ok(())
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let [planned, binding, refused] = counts.into_inner();
    println!("{planned} planned ({binding} bound by the rule), {refused} not flyable");
    assert!(
        planned as f64 >= 0.5 * cases as f64,
        "only {planned} of {cases} random moves were planned"
    );
    assert!(
        binding > 0,
        "the rule never bound in {planned} random moves"
    );
}

#[test]
fn random_moves_keep_every_drift_and_brake_segment_outside_every_sphere() {
    random_moves_keep_every_segment_clear(1_000, 12);
}

#[test]
#[ignore]
fn random_moves_keep_every_drift_and_brake_segment_outside_every_sphere_at_length() {
    random_moves_keep_every_segment_clear(20_000, problems::SAMPLES);
}

/// One shot pair of a scene with its plan's untimed move.
fn shot_pair_moves(
    scenes: &[Scene],
    library: &ShotLibrary,
    profile: &VehicleProfile,
) -> Vec<(String, CameraMove)> {
    let settings = PlanSettings::default();
    let mut workspace = BlendWorkspace::default();
    let mut out = Vec::new();
    for (k, scene) in scenes.iter().enumerate() {
        for (name, ends) in shot_pairs(scene, library) {
            let Ok(plan) = plan_move(
                scene,
                &ends.start,
                &ends.end,
                ends.side,
                profile,
                &settings,
                &mut workspace,
            ) else {
                continue;
            };
            let mv = CameraMove {
                problem: plan.problem,
                paths: plan.problem.basis(),
                w: plan.blend.w,
                v: plan.blend.v,
                look_at_m: [ends.start.look_at_m, ends.end.look_at_m],
                fov_rad: [ends.start.fov_rad, ends.end.fov_rad],
            };
            out.push((format!("scene {k}: {name}"), mv));
        }
    }
    out
}

/// Every shot pair of `scenes` planned for the Solo: every sample's segment clear, and the plan
/// never shorter than the vehicle limits alone allow. Returns (planned, bound by the rule).
fn shot_pairs_keep_every_segment_clear(scenes: &[Scene]) -> (usize, usize) {
    let solo = solo();
    let library = library();
    let moves = shot_pair_moves(scenes, &library, &solo);
    let mut binding = 0;
    for (name, mv) in &moves {
        let tt = time_move(mv, &solo, 50.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_segments_clear(&tt, &solo, &mv.problem.subjects, name);
        let before = time_move_around(mv, &solo, 50.0, &[]).expect("flyable without the rule");
        let (with, without) = (
            tt.timing.shortest_duration_s,
            before.timing.shortest_duration_s,
        );
        if tt.timing.binding_limit == Some(Limit::LinkLossRestPoint) {
            binding += 1;
            assert!(
                with >= without,
                "{name}: {with} s with the rule, {without} s without"
            );
        } else {
            assert_eq!(
                tt.timing.binding_limit, before.timing.binding_limit,
                "{name}"
            );
            assert!(
                (with - without).abs() <= 0.011 * without,
                "{name}: {with} s with the rule, {without} s without, bound by {:?}",
                tt.timing.binding_limit
            );
        }
    }
    (moves.len(), binding)
}

#[test]
fn every_shot_pair_of_the_bundled_and_varied_scenes_keeps_its_segments_clear() {
    let scenes: Vec<Scene> = scenes::scenes().into_iter().take(16).collect();
    let (planned, binding) = shot_pairs_keep_every_segment_clear(&scenes);
    println!("{planned} shot pairs planned, {binding} bound by the rule");
    // 327 when written: fewer since over-the-shoulder shots must frame both people, which from
    // above rules out most pairs standing more than about 2 m apart.
    assert!(planned >= 300, "only {planned} shot pairs planned");
    assert!(binding > 0, "the rule never bound in {planned} shot pairs");
}

#[test]
#[ignore]
fn every_shot_pair_of_all_64_benchmark_scenes_keeps_its_segments_clear() {
    let (planned, binding) = shot_pairs_keep_every_segment_clear(&scenes::scenes());
    println!("{planned} shot pairs planned, {binding} bound by the rule");
}

// ---- 2. where the rule binds ----------------------------------------------------------------

/// A subject at the origin (2.5 m sphere) and another 60 m down the x axis; the camera flies
/// 22 m straight at the first along the axis, from 25 m to 3 m (0.5 m outside its sphere),
/// looking at it. Both basis paths run along the axis, so the path is that straight line.
fn straight_at_a_subject() -> (
    Scene,
    cinepilot::core::model::CameraPose,
    cinepilot::core::model::CameraPose,
) {
    use cinepilot::core::model::{CameraPose, SceneInput, SubjectInput};
    let subject = |name: &str, x: f64, gaze_x: f64| SubjectInput {
        name: name.into(),
        position_m: [x, 0.0, 1.6],
        gaze: [gaze_x, 0.0, 0.0],
        height_m: 1.7,
        d_min_m: 2.5,
    };
    let scene = SceneInput {
        fov_max_deg: 64.4,
        aspect: 16.0 / 9.0,
        subjects: vec![subject("Near", 0.0, 1.0), subject("Far", 60.0, -1.0)],
    }
    .validate()
    .expect("a valid scene");
    let pose = |x: f64| CameraPose {
        look_from_m: Vec3::new(x, 0.0, 1.6),
        look_at_m: Vec3::new(0.0, 0.0, 1.6),
        fov_rad: 50f64.to_radians(),
    };
    (scene, pose(25.0), pose(3.0))
}

fn straight_move(profile: &VehicleProfile) -> (CameraMove, TimedTrajectory) {
    let (scene, from, to) = straight_at_a_subject();
    let side = cinepilot::core::geometry::Side::Positive;
    let plan = plan_move(
        &scene,
        &from,
        &to,
        side,
        profile,
        &PlanSettings::default(),
        &mut BlendWorkspace::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mv = CameraMove {
        problem: plan.problem,
        paths: plan.problem.basis(),
        w: plan.blend.w.clone(),
        v: plan.blend.v.clone(),
        look_at_m: [from.look_at_m, to.look_at_m],
        fov_rad: [from.fov_rad, to.fov_rad],
    };
    (mv, plan.trajectory)
}

#[test]
fn a_fast_move_straight_at_a_subject_is_slowed_until_its_rest_points_clear_the_sphere() {
    let solo = with_pace(&solo(), 1.0);
    let (mv, tt) = straight_move(&solo);
    // The path is the straight line.
    for s in &tt.samples {
        let p = s.look_from_m;
        assert!(p.y.abs() < 1e-9 && (p.z - 1.6).abs() < 1e-9, "{p:?}");
    }
    let subjects = mv.problem.subjects;
    let before = time_move_around(&mv, &solo, 50.0, &[]).expect("flyable without the rule");
    assert_ne!(before.timing.binding_limit, Some(Limit::LinkLossRestPoint));
    // Without the rule the vehicle would fly into the sphere if the link died on the way in.
    let (clearance, _) = worst_segment_clearance(&before.samples, &solo, &subjects);
    assert!(
        clearance < -1.0,
        "without the rule the segments clear by {clearance} m"
    );

    let timing = &tt.timing;
    assert_eq!(timing.binding_limit, Some(Limit::LinkLossRestPoint));
    let (t_min, t_before) = (
        timing.shortest_duration_s,
        before.timing.shortest_duration_s,
    );
    assert!(
        t_min > 1.5 * t_before,
        "{t_min} s with the rule, {t_before} s without"
    );
    assert_segments_clear(&tt, &solo, &subjects, "straight at a subject");
    // Used to the full at the shortest duration, and broken 2% faster.
    let used = usage_of(&tt, Limit::LinkLossRestPoint);
    assert!(
        (0.98..=1.0).contains(&used),
        "the rule used {used} at {t_min} s"
    );
    let hurried = cinepilot::core::timing::duration::sample(&mv, 0.98 * t_min, 50.0, &solo);
    let (clearance, t) = worst_segment_clearance(&hurried, &solo, &subjects);
    assert!(
        clearance < 0.0,
        "2% faster ({} s) every segment still clears (least {clearance} m at t = {t})",
        0.98 * t_min
    );
    // The other limits are left well inside.
    for (limit, peak) in &timing.peak_usage {
        if *limit != Limit::LinkLossRestPoint && limit.scales_with_time() {
            assert!(*peak < 0.9, "{limit} used {peak}");
        }
    }
}

#[test]
fn a_longer_timeout_or_a_softer_brake_lengthens_a_move_the_rule_binds() {
    let solo = without_abort(&with_pace(&solo(), 1.0));
    let (mv, base) = straight_move(&solo);
    let t = |timeout: f64, brake: f64| {
        time_move(&mv, &with_link(&solo, timeout, brake), 50.0)
            .expect("flyable")
            .timing
            .shortest_duration_s
    };
    let (timeout, brake) = (solo.link.guid_timeout_s, solo.link.brake_deceleration_m_s2);
    assert_eq!(t(timeout, brake), base.timing.shortest_duration_s);
    // (Measured: 15.6 s at the Solo's 1 s and 0.8 m/s^2, 21.6 s at 3 s, 29.5 s at 0.2 m/s^2,
    // 9.1 s at 0.25 s and 3.2 m/s^2. The arrival's deceleration carries on through the timeout
    // too, which shortens the drift, so a longer timeout costs less than in proportion.)
    assert!(t(3.0 * timeout, brake) > 1.25 * t(timeout, brake));
    assert!(t(timeout, brake / 4.0) > t(timeout, brake));
    assert!(t(timeout / 4.0, 4.0 * brake) < t(timeout, brake) / 1.5);
    // A timeout no duration can absorb is reported against the rule.
    match time_move(&mv, &with_link(&solo, 1e5, brake), 50.0) {
        Err(TimingError::TooSlow { limit }) => assert_eq!(limit, Limit::LinkLossRestPoint),
        other => panic!("{other:?}"),
    }
}

// ---- 3. a zero timeout ----------------------------------------------------------------------

use ShotType::{Apex, ApexAbove, CloseApex, External, Internal};

/// The moves `tests/timing.rs` flies (scene, from, from primary, to, to primary).
const FLYABLE: [(&str, ShotType, usize, ShotType, usize); 8] = [
    ("dance-duet", Apex, 0, Internal, 0),
    ("dance-duet", CloseApex, 0, Apex, 0),
    ("dance-duet", Apex, 0, ApexAbove, 0),
    ("dance-duet", Internal, 0, External, 0),
    ("dance-duet", Internal, 0, Internal, 1),
    ("graduation", CloseApex, 0, External, 0),
    ("playing-catch", Internal, 0, External, 0),
    ("selfie-pair", ApexAbove, 0, Internal, 0),
];

fn bundled_move(
    case: (&str, ShotType, usize, ShotType, usize),
    library: &ShotLibrary,
) -> CameraMove {
    let (name, from, a, to, b) = case;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(format!("{name}.toml"));
    let scene = cinepilot::files::load_scene(&path).expect("bundled scene");
    let side = session_side(&scene).expect("a side");
    let pose = |shot, primary| {
        let request = ShotRequest {
            shot,
            primary: Some(primary),
            side: Some(side),
        };
        compose(&scene, library, &request).expect("a shot").pose
    };
    let (start, end) = (pose(from, a), pose(to, b));
    let plan = plan_move(
        &scene,
        &start,
        &end,
        side,
        &solo(),
        &PlanSettings::default(),
        &mut BlendWorkspace::default(),
    )
    .expect("a plan");
    CameraMove {
        problem: plan.problem,
        paths: plan.problem.basis(),
        w: plan.blend.w,
        v: plan.blend.v,
        look_at_m: [start.look_at_m, end.look_at_m],
        fov_rad: [start.fov_rad, end.fov_rad],
    }
}

#[test]
fn a_zero_timeout_times_the_bundled_moves_as_the_vehicle_limits_alone_do() {
    let solo = without_abort(&solo());
    let library = library();
    let zero = with_link(&solo, 0.0, solo.link.brake_deceleration_m_s2);
    let mut bound_at_one_second = 0;
    for case in FLYABLE {
        let mv = bundled_move(case, &library);
        // Without spheres to keep the excursion from (the fence still holds where it ends).
        let before = time_move_around(&mv, &zero, 50.0, &[]).expect("flyable");
        let tt = time_move(&mv, &zero, 50.0).expect("flyable");
        let what = format!("{case:?}");
        assert_eq!(tt.samples, before.samples, "{what}");
        assert_eq!(
            tt.timing.shortest_duration_s,
            before.timing.shortest_duration_s
        );
        assert_eq!(
            tt.timing.binding_limit, before.timing.binding_limit,
            "{what}"
        );
        // Only the braking segment is left, and it clears.
        assert_segments_clear(&tt, &zero, &mv.problem.subjects, &what);
        assert!(usage_of(&tt, Limit::LinkLossRestPoint) < 1.0, "{what}");
        let one_second = time_move(&mv, &solo, 50.0).expect("flyable");
        if one_second.timing.binding_limit == Some(Limit::LinkLossRestPoint) {
            bound_at_one_second += 1;
        }
    }
    // With the Solo's 1 s the same moves are bound by the rule (so the comparison means
    // something).
    assert!(bound_at_one_second >= 3, "{bound_at_one_second}");
}

#[test]
fn a_zero_timeout_still_keeps_the_braking_segment_clear() {
    let solo = without_abort(&with_pace(&solo(), 1.0));
    let zero = with_link(&solo, 0.0, solo.link.brake_deceleration_m_s2);
    let (mv, _) = straight_move(&zero);
    let tt = time_move(&mv, &zero, 50.0).expect("flyable");
    let before = time_move_around(&mv, &zero, 50.0, &[]).expect("flyable");
    // Flying straight at the subject, the braking distance alone binds.
    assert_eq!(tt.timing.binding_limit, Some(Limit::LinkLossRestPoint));
    assert!(tt.timing.shortest_duration_s > before.timing.shortest_duration_s);
    assert_segments_clear(&tt, &zero, &mv.problem.subjects, "zero timeout");
    // And without braking either there is nothing left to check.
    let nothing = with_link(&solo, 0.0, f64::INFINITY);
    let tt = time_move(&mv, &nothing, 50.0).expect("flyable");
    assert_eq!(tt.samples, before.samples);
    // (the BRAKE run left is a nanosecond's)
    assert!(usage_of(&tt, Limit::LinkLossRestPoint) < 1e-6);
}

// ---- 4. the end is at rest ------------------------------------------------------------------

#[test]
fn the_last_setpoint_of_every_bundled_move_is_at_rest_where_the_move_ends() {
    let solo = solo();
    let library = library();
    for case in FLYABLE {
        let mv = bundled_move(case, &library);
        let tt = time_move(&mv, &solo, 50.0).expect("flyable");
        let last = tt.samples.last().expect("samples");
        assert_eq!(last.velocity_m_s, Vec3::zeros(), "{case:?}");
        assert_eq!(last.acceleration_m_s2, Vec3::zeros(), "{case:?}");
        assert!(
            (last.look_from_m - mv.problem.end_m).norm() < 1e-9,
            "{case:?}"
        );
        // So its excursion is nothing: its clearance is the pose's own.
        for subject in &mv.problem.subjects {
            let own = (last.look_from_m - subject.position_m).norm() - subject.d_min_m;
            assert_eq!(excursion_clearance(last, &solo, subject), own, "{case:?}");
        }
    }
}

// ---- 5. through the command line -----------------------------------------------------------

#[path = "support/binary.rs"]
mod binary;
#[path = "support/temp_dir.rs"]
mod temp_dir;

fn planned_json(args: &[&str]) -> serde_json::Value {
    let args = [&["transition"], args].concat();
    let out = binary::cinepilot(&args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        binary::text(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(binary::text(&out.stdout).trim()).expect("one JSON object");
    assert_eq!(v["status"], "planned", "{v}");
    v
}

fn vec3(v: &serde_json::Value) -> Vec3 {
    let a = v.as_array().expect("an array");
    Vec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

/// The dance duet's apex to internal: the internal shot's camera stands 1 mm outside Ana's
/// sphere, and the Solo's 1 s timeout would carry the arriving camera into it, so the rule binds
/// and says so; with a zero timeout (and no BRAKE run) the cinematic yaw rate binds, as before, and the move is
/// shorter. The printed samples' segments, recomputed from the vehicle file's link values and
/// the scene's spheres, clear both spheres.
#[test]
fn the_command_line_reports_the_rule_as_the_binding_limit() {
    let base = [
        "--scene",
        "assets/scenes/dance-duet.toml",
        "--from",
        "apex",
        "--to",
        "internal",
    ];
    let v = planned_json(&base);
    assert_eq!(
        v["binding_limit"], "link_loss_rest_point",
        "{}",
        v["binding_limit"]
    );
    let used = v["peak_usage"]["link_loss_rest_point"]
        .as_f64()
        .expect("a number");
    assert!(used > 0.0 && used <= 1.0, "{used}");

    let solo = solo();
    let subjects = [([0.0, 0.0, 1.56], 2.5), ([1.3, 0.0, 1.71], 2.5)].map(|(p, r)| BlendSubject {
        position_m: Vec3::from(p),
        d_min_m: r,
    });
    let samples: Vec<TrajectorySample> = v["samples"]
        .as_array()
        .expect("samples")
        .iter()
        .map(|x| TrajectorySample {
            t_s: x["t"].as_f64().unwrap(),
            look_from_m: vec3(&x["look_from"]),
            velocity_m_s: vec3(&x["velocity"]),
            acceleration_m_s2: vec3(&x["acceleration"]),
            jerk_m_s3: vec3(&x["jerk"]),
            look_at_m: vec3(&x["look_at"]),
            yaw_rad: 0.0,
            yaw_rate_rad_s: 0.0,
            gimbal_pitch_rad: 0.0,
            gimbal_rate_rad_s: 0.0,
            view_pitch_rad: 0.0,
            fov_rad: 0.0,
        })
        .collect();
    let (clearance, t) = worst_segment_clearance(&samples, &solo, &subjects);
    assert!(
        clearance >= -DRIFT_TOLERANCE_M,
        "the printed excursion at t = {t} reaches {clearance} m in"
    );

    let dir = temp_dir::TempDir::new("link_loss_safety", "zero_timeout");
    let text = std::fs::read_to_string(default_vehicle_path()).expect("the vehicle file");
    let zero = text
        .replacen("guid_timeout_s = 1.0", "guid_timeout_s = 0.0", 1)
        .replacen(
            "brake_mode_time_constant_s = 1.6",
            "brake_mode_time_constant_s = 0.000001",
            1,
        );
    assert_ne!(zero, text);
    let file = dir.write("zero-timeout.toml", &zero);
    let w = planned_json(&[&base[..], &["--vehicle", temp_dir::path_str(&file)]].concat());
    assert_eq!(
        w["binding_limit"], "cinematic_yaw_rate",
        "{}",
        w["binding_limit"]
    );
    let (with, without) = (
        v["shortest_duration_s"].as_f64().unwrap(),
        w["shortest_duration_s"].as_f64().unwrap(),
    );
    // (Measured: 8.1 s and 5.9 s.)
    assert!(
        with > 1.2 * without,
        "{with} s with the 1 s timeout, {without} s with none"
    );
}

#[test]
fn a_bad_link_table_exits_2_naming_the_field() {
    let dir = temp_dir::TempDir::new("link_loss_safety", "bad_link");
    let text = std::fs::read_to_string(default_vehicle_path()).expect("the vehicle file");
    for (from, to, words) in [
        (
            "guid_timeout_s = 1.0",
            "guid_timeout_s = -1.0",
            ["link.guid_timeout_s", "at least 0"],
        ),
        (
            "brake_deceleration_m_s2 = 0.8",
            "brake_deceleration_m_s2 = 0",
            ["link.brake_deceleration_m_s2", "positive"],
        ),
        (
            "gimbal_protocol = \"mount_control\"",
            "gimbal_protocol = \"pan_tilt\"",
            ["gimbal_protocol", "mount_control"],
        ),
    ] {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text, "{from}");
        let file = dir.write("bad.toml", &bad);
        let e = binary::bad_input(&[
            "transition",
            "--scene",
            "assets/scenes/dance-duet.toml",
            "--from",
            "apex",
            "--to",
            "internal",
            "--vehicle",
            temp_dir::path_str(&file),
        ]);
        binary::assert_mentions(&e, &words);
    }
}

// ---- measured effect (behind --ignored) -----------------------------------------------------

/// How often the rule binds on the shot pairs of the 64 benchmark scenes, and how much longer
/// it makes the shortest durations, for a few link settings; and how many of the plans would
/// still reach into a sphere if the vehicle kept the last acceleration during the timeout (as
/// ArduCopter 4 does with acceleration feed-forward). Prints a table.
#[test]
#[ignore]
fn measured_effect_on_shot_pairs() {
    let solo = with_pace(&solo(), 1.0);
    let moves = shot_pair_moves(&scenes::scenes(), &library(), &solo);
    let links = [(1.0, 0.8), (1.0, 2.5), (0.5, 0.8), (3.0, 0.8), (0.0, 0.8)];
    println!("{} shot pairs planned", moves.len());
    println!(
        "| timeout s | brake m/s2 | bound by the rule | median / p90 / max longer | \
         mean longer when bound | least excursion clearance at the shortest duration |"
    );
    println!("|---|---|---|---|---|---|");
    for (timeout, brake) in links {
        let profile = with_link(&solo, timeout, brake);
        let (mut ratios, mut bound_ratios, mut least) = (Vec::new(), Vec::new(), f64::INFINITY);
        for (name, mv) in &moves {
            let before = time_move_around(mv, &profile, 50.0, &[]).expect("flyable");
            let tt = time_move(mv, &profile, 50.0).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_segments_clear(&tt, &profile, &mv.problem.subjects, name);
            if before.timing.shortest_duration_s == 0.0 {
                continue;
            }
            let ratio = tt.timing.shortest_duration_s / before.timing.shortest_duration_s;
            ratios.push(ratio);
            if tt.timing.binding_limit == Some(Limit::LinkLossRestPoint) {
                bound_ratios.push(ratio);
            }
            let fastest = cinepilot::core::timing::duration::sample(
                mv,
                tt.timing.shortest_duration_s,
                50.0,
                &profile,
            );
            least = least.min(worst_segment_clearance(&fastest, &profile, &mv.problem.subjects).0);
        }
        ratios.sort_by(f64::total_cmp);
        let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
        let mean_bound = bound_ratios.iter().sum::<f64>() / bound_ratios.len().max(1) as f64;
        println!(
            "| {timeout} | {brake} | {} of {} | {:.2} / {:.2} / {:.2} | {mean_bound:.2} | {least:.4} m |",
            bound_ratios.len(),
            ratios.len(),
            at(0.5),
            at(0.9),
            ratios.last().expect("moves")
        );
    }
}
