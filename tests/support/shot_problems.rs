//! Blend problems posed the way the director poses them (shared with `#[path]`): a random
//! two-person scene, every `d_min` grown by the director's 0.3 m flight margin, two canonical
//! shots composed on the session side (any of the nine: apex, close apex and apex from above, and
//! internal, external and external from above with either subject as primary), and the blend
//! problem between their look-froms. A shot that had to be pushed back stands 1 mm outside the
//! grown sphere it left; the generator then puts each end, at random, where it was composed,
//! exactly on that sphere, or 0-5 mm outside it (moved along the radius of the sphere it is
//! nearest), the shapes where a planner's choice of side next to an end is easiest to get wrong.
//!
//! People 0.4-8 m apart at any bearing, on level ground or up to 0.3 m apart in height, facing
//! anywhere, 1.5-1.95 m tall, true safety radii 0.7-2.7 m, lenses of 40-100 degrees.

#![allow(dead_code)]

use std::f64::consts::TAU;
use std::path::Path;

use cinepilot::core::geometry::Vec3;
use cinepilot::core::model::{Scene, SceneInput, SubjectInput};
use cinepilot::core::plan::{PlanSettings, blend_problem};
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::transition::blend::BlendProblem;
use cinepilot::files::load_shot_library;
use proptest::prelude::*;

/// The director's flight margin, metres (`director::FLIGHT_MARGIN_M`, written out again).
pub const FLIGHT_MARGIN_M: f64 = 0.3;

/// The nine shots of a session: each type, single-subject types once per primary.
pub const SHOTS: [(ShotType, Option<usize>); 9] = [
    (ShotType::Apex, None),
    (ShotType::CloseApex, None),
    (ShotType::ApexAbove, None),
    (ShotType::Internal, Some(0)),
    (ShotType::Internal, Some(1)),
    (ShotType::External, Some(0)),
    (ShotType::External, Some(1)),
    (ShotType::ExternalAbove, Some(0)),
    (ShotType::ExternalAbove, Some(1)),
];

/// Where an end is put relative to the sphere it is nearest.
#[derive(Clone, Copy, Debug)]
pub enum EndPlacement {
    /// Where the shot was composed.
    AsComposed,
    /// Exactly on the sphere.
    OnSphere,
    /// This far outside it, metres (0-5 mm).
    Outside(f64),
}

fn placement() -> impl Strategy<Value = EndPlacement> {
    prop_oneof![
        2 => Just(EndPlacement::AsComposed),
        1 => Just(EndPlacement::OnSphere),
        2 => (0.0f64..0.005).prop_map(EndPlacement::Outside),
    ]
}

pub fn library() -> ShotLibrary {
    load_shot_library(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shots.toml"))
        .expect("the bundled shot library loads")
}

/// A planning scene: the subjects with their safety radii grown by [`FLIGHT_MARGIN_M`].
fn scene_strategy() -> impl Strategy<Value = Scene> {
    let subject = (0.0f64..TAU, 1.5f64..1.95, 0.7f64..2.7); // gaze heading, height, d_min
    (
        (0.4f64..8.0, 0.0f64..TAU, -0.3f64..0.3), // separation, bearing, height step
        subject.clone(),
        subject,
        40.0f64..100.0,
    )
        .prop_map(|((sep, bearing, step), sa, sb, fov)| {
            let make =
                |name: &str, at: Vec3, (heading, height, d_min): (f64, f64, f64)| SubjectInput {
                    name: name.into(),
                    position_m: [at.x, at.y, height - 0.5 * height / 7.5],
                    gaze: [heading.cos(), heading.sin(), 0.0],
                    height_m: height,
                    d_min_m: d_min + FLIGHT_MARGIN_M,
                };
            let b = Vec3::new(sep * bearing.cos(), sep * bearing.sin(), step);
            SceneInput {
                fov_max_deg: fov,
                aspect: 16.0 / 9.0,
                subjects: vec![make("A", Vec3::zeros(), sa), make("B", b, sb)],
            }
            .validate()
            .expect("generated scenes are valid")
        })
}

/// `end` moved along the radius of the sphere it is nearest to `offset_m` outside it, unless
/// that would put it inside the other sphere.
fn place_end(problem: &BlendProblem, end: &Vec3, placement: EndPlacement) -> Vec3 {
    let offset_m = match placement {
        EndPlacement::AsComposed => return *end,
        EndPlacement::OnSphere => 0.0,
        EndPlacement::Outside(m) => m,
    };
    let clearance = problem
        .subjects
        .map(|s| (end - s.position_m).norm() - s.d_min_m);
    let (i, j) = if clearance[0] <= clearance[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let s = &problem.subjects[i];
    let moved = s.position_m + (end - s.position_m).normalize() * (s.d_min_m + offset_m);
    let other = &problem.subjects[j];
    if (moved - other.position_m).norm() >= other.d_min_m {
        moved
    } else {
        *end
    }
}

/// The blend problem between shots `from` and `to` of [`SHOTS`] in `scene` on its session side,
/// with the ends placed as given, or `None` where a shot cannot be composed.
pub fn shot_problem(
    library: &ShotLibrary,
    scene: &Scene,
    (from, to): (usize, usize),
    (start_at, end_at): (EndPlacement, EndPlacement),
    samples: usize,
) -> Option<BlendProblem> {
    let side = session_side(scene).ok()?;
    let pose = |i: usize| {
        let (shot, primary) = SHOTS[i];
        compose(
            scene,
            library,
            &ShotRequest {
                shot,
                primary,
                side: Some(side),
            },
        )
        .ok()
        .map(|s| s.pose)
    };
    let settings = PlanSettings {
        samples,
        ..PlanSettings::default()
    };
    let mut problem = blend_problem(scene, &pose(from)?, &pose(to)?, side, &settings);
    problem.start_m = place_end(&problem, &problem.start_m, start_at);
    problem.end_m = place_end(&problem, &problem.end_m, end_at);
    problem.validate().ok().map(|()| problem)
}

/// One of the director's problems and how it was made.
#[derive(Clone, Debug)]
pub struct ShotProblem {
    pub problem: BlendProblem,
    /// Indices into [`SHOTS`].
    pub shots: (usize, usize),
    pub placements: (EndPlacement, EndPlacement),
}

impl std::fmt::Display for ShotProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = |i: usize| match SHOTS[i] {
            (shot, Some(p)) => format!("{}({})", shot.as_str(), ["A", "B"][p]),
            (shot, None) => shot.as_str().to_string(),
        };
        write!(
            f,
            "{} -> {}, ends {:?} / {:?}",
            name(self.shots.0),
            name(self.shots.1),
            self.placements.0,
            self.placements.1
        )
    }
}

/// Random director's blend problems at `samples` (pairs of different shots that both compose;
/// only the pairs `keep` accepts).
pub fn shot_problem_strategy_where(
    samples: usize,
    keep: impl Fn(usize, usize) -> bool + 'static,
) -> impl Strategy<Value = ShotProblem> {
    let library = library();
    (
        scene_strategy(),
        (0..SHOTS.len(), 1..SHOTS.len()),
        (placement(), placement()),
    )
        .prop_filter_map(
            "both shots compose",
            move |(scene, (from, step), placements)| {
                let to = (from + step) % SHOTS.len();
                if !keep(from, to) {
                    return None;
                }
                shot_problem(&library, &scene, (from, to), placements, samples).map(|problem| {
                    ShotProblem {
                        problem,
                        shots: (from, to),
                        placements,
                    }
                })
            },
        )
}

/// Random director's blend problems at `samples`, every pair of different shots.
pub fn shot_problem_strategy(samples: usize) -> impl Strategy<Value = ShotProblem> {
    shot_problem_strategy_where(samples, |_, _| true)
}

/// The director's problems at `samples` whose averaged path dips into a sphere (the ones that
/// need a solve). The including test must include `support/problems.rs` as `problems` too.
pub fn blocked_shot_problem_strategy(samples: usize) -> impl Strategy<Value = ShotProblem> {
    shot_problem_strategy(samples).prop_filter("the average dips into a sphere", |sp| {
        super::problems::average_blocked(&sp.problem)
    })
}

/// Runs `check` on `cases` of the director's problems whose average is blocked, drawn by
/// `problems::seeded_runner` (see there for `seed`), and passes `report` a label naming the seed
/// before panicking on the first failure (shrunk), if any. The including test must include
/// `support/problems.rs` as `problems` too.
pub fn check_blocked_shot_problems(
    cases: u32,
    seed: Option<u64>,
    check: impl Fn(&ShotProblem) -> Result<(), String>,
    report: impl FnOnce(&str),
) {
    let (mut runner, rng_seed) = super::problems::seeded_runner(cases, seed);
    let result = runner.run(
        &blocked_shot_problem_strategy(super::problems::SAMPLES),
        |sp| {
            check(&sp).map_err(|e| proptest::test_runner::TestCaseError::fail(format!("{e}; {sp}")))
        },
    );
    report(&format!(
        "director's problems with a blocked average (seed {rng_seed})"
    ));
    if let Err(e) = result {
        panic!("{e}");
    }
}
