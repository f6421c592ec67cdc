//! Property test of live-shot safety (issue 15): over a thousand random scenes whose subjects
//! start walking or jogging in random directions (at the camera among them), a live shot flown
//! by a vehicle that follows its setpoints exactly keeps the camera outside every subject's
//! true sphere in continuous time (each tick's straight segment against the subjects' straight
//! motion over it) for as long as the shot stays live; where no safe motion is left, the
//! controller holds first. The holds are counted and bounded, so a controller that gives up
//! too easily fails too.

use std::cell::Cell;

use cinepilot::core::geometry::Vec3;
use cinepilot::core::live::{LiveController, LiveStatus, SubjectTrack};
use cinepilot::core::model::{Scene, SceneInput, SubjectInput};
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::timing::TrajectorySample;
use cinepilot::files::{default_shots_path, default_vehicle_path, load_shot_library, load_vehicle};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

const CASES: u32 = 1000;
const DT_S: f64 = 0.04;
const SECONDS: f64 = 8.0;
const MARGIN_M: f64 = 0.3;

/// One subject's motion: standing, then from `start_s` ramping over 1 s to `velocity`.
#[derive(Clone, Copy, Debug)]
struct Walk {
    start_s: f64,
    speed_m_s: f64,
    /// Heading (ENU), or `None`: straight at the camera's first position.
    heading_rad: Option<f64>,
}

impl Walk {
    /// Distance covered and speed at `t`.
    fn progress(&self, t: f64) -> (f64, f64) {
        let tau = t - self.start_s;
        if tau <= 0.0 {
            return (0.0, 0.0);
        }
        if tau < 1.0 {
            // Speed rises as 3u^2 - 2u^3 over the first second.
            let u = tau;
            return (
                self.speed_m_s * (u * u * u - 0.5 * u * u * u * u),
                self.speed_m_s * (3.0 * u * u - 2.0 * u * u * u),
            );
        }
        (self.speed_m_s * (tau - 0.5), self.speed_m_s)
    }
}

fn walk() -> impl Strategy<Value = Walk> {
    (
        0.0f64..2.0,
        prop_oneof![Just(0.0), 0.3f64..1.6, 1.6f64..3.0],
        prop_oneof![Just(None), (0.0f64..std::f64::consts::TAU).prop_map(Some)],
    )
        .prop_map(|(start_s, speed_m_s, heading_rad)| Walk {
            start_s,
            speed_m_s,
            heading_rad,
        })
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        (0.5f64..6.0, 0.0f64..std::f64::consts::TAU),
        (0.0f64..std::f64::consts::TAU, 0.0f64..std::f64::consts::TAU),
        (1.0f64..3.0, 1.0f64..3.0),
        40.0f64..100.0,
    )
        .prop_map(|((sep, bearing), (ga, gb), (da, db), fov)| {
            let make = |name: &str, x: f64, y: f64, heading: f64, d: f64| SubjectInput {
                name: name.into(),
                position_m: [x, y, 1.6],
                gaze: [heading.cos(), heading.sin(), 0.0],
                height_m: 1.75,
                d_min_m: d,
            };
            SceneInput {
                fov_max_deg: fov,
                aspect: 16.0 / 9.0,
                subjects: vec![
                    make("A", 0.0, 0.0, ga, da),
                    make("B", sep * bearing.cos(), sep * bearing.sin(), gb, db),
                ],
            }
            .validate()
            .expect("generated scenes are valid")
        })
}

/// Least distance over `t` in [0, 1] between `p0 -> p1` and `c0 -> c1` (both straight).
fn moving_distance_m(p0: &Vec3, p1: &Vec3, c0: &Vec3, c1: &Vec3) -> f64 {
    let r0 = p0 - c0;
    let dr = (p1 - c1) - r0;
    let t = if dr.norm_squared() > 0.0 {
        (-r0.dot(&dr) / dr.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (r0 + dr * t).norm()
}

#[test]
fn live_shots_keep_out_of_the_spheres_of_moving_subjects() {
    let library: ShotLibrary = load_shot_library(&default_shots_path()).expect("shots");
    let profile = load_vehicle(&default_vehicle_path()).expect("profile");
    let flown = Cell::new(0u32);
    let held = Cell::new(0u32);
    // The shares asserted below are figures of one draw, so the draw is fixed (random seeds
    // would flutter around them); PROPTEST_RNG_SEED picks another.
    let rng_seed = match Config::default().rng_seed {
        RngSeed::Random => RngSeed::Fixed(1),
        chosen => chosen,
    };
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        rng_seed,
        ..Config::default()
    });
    let strategy = (
        scene(),
        walk(),
        walk(),
        prop_oneof![
            Just(ShotType::Apex),
            Just(ShotType::CloseApex),
            Just(ShotType::External)
        ],
    );
    runner
        .run(&strategy, |(scene, wa, wb, shot)| {
            let Ok(side) = session_side(&scene) else {
                return Ok(());
            };
            let request = ShotRequest {
                shot,
                primary: Some(0),
                side: Some(side),
            };
            let mut planning = scene.clone();
            for s in &mut planning.subjects {
                s.d_min_m += MARGIN_M;
            }
            let Ok(first) = compose(&planning, &library, &request) else {
                return Ok(());
            };
            let camera0 = first.pose.look_from_m;
            let start = TrajectorySample::at_rest(&first.pose);
            let walks = [wa, wb];
            let starts = scene.subjects.each_ref().map(|s| s.position_m);
            let directions: [Vec3; 2] = std::array::from_fn(|i| match walks[i].heading_rad {
                Some(h) => Vec3::new(h.cos(), h.sin(), 0.0),
                None => {
                    let d = camera0 - starts[i];
                    Vec3::new(d.x, d.y, 0.0)
                        .try_normalize(1e-9)
                        .unwrap_or_else(Vec3::x)
                }
            });
            let at = |t: f64| -> [(Vec3, Vec3); 2] {
                std::array::from_fn(|i| {
                    let (s, v) = walks[i].progress(t);
                    (starts[i] + directions[i] * s, directions[i] * v)
                })
            };
            let mut controller =
                LiveController::new(request, &start, &profile, profile.live, MARGIN_M);
            let mut camera = camera0;
            let mut subjects = at(0.0);
            flown.set(flown.get() + 1);
            for k in 1..=(SECONDS / DT_S) as usize {
                let now = at(k as f64 * DT_S);
                let tracks = now.map(|(p, v)| SubjectTrack {
                    position_m: p,
                    velocity_m_s: v,
                    gaze: v.try_normalize(1e-9),
                    sigma_m: 0.02,
                });
                let tick = controller.step(&scene, &tracks, None, &library, DT_S);
                if matches!(tick.status, LiveStatus::Hold(_)) {
                    held.set(held.get() + 1);
                    break;
                }
                let next = tick.sample.look_from_m;
                for i in 0..2 {
                    let d = moving_distance_m(&camera, &next, &subjects[i].0, &now[i].0);
                    prop_assert!(
                        d >= scene.subjects[i].d_min_m,
                        "tick {k}: {:.3} m from subject {i}, inside its {:.2} m sphere",
                        d,
                        scene.subjects[i].d_min_m
                    );
                }
                camera = next;
                subjects = now;
            }
            Ok(())
        })
        .expect("live shots stay out of every sphere");
    let (flown, held) = (flown.get(), held.get());
    eprintln!("{flown} live shots flown, {held} held");
    assert!(
        flown >= CASES / 2,
        "only {flown} of {CASES} scenes composed a shot"
    );
    assert!(held * 10 <= flown, "{held} of {flown} live shots held");
}
