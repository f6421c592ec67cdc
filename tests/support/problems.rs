//! Random blend problems for property tests and benchmarks (shared with `#[path]`).
//!
//! Two people 0.3-12 m apart with safety radii 0.5-3 m (sometimes overlapping), and start and
//! end cameras 0.5-25 m from a subject or from the pair's midpoint at any bearing and at 0.3-15 m
//! above the ground, both outside every sphere. A third of the problems put the end on the far
//! side of a subject from the start (the average may then cut through that sphere), and a tenth
//! make the two vantage vectors about one subject nearly antipodal. Cameras are mostly within a
//! few metres of the spheres and near eye level, where the average is most often blocked.

#![allow(dead_code)]

use cinepilot::core::geometry::{Side, Vec3};
use cinepilot::core::transition::blend::{
    BlendProblem, BlendSubject, DEFAULT_LAMBDA, DEFAULT_SAMPLES, DEFAULT_V_MAX,
};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngSeed, TestRunner};

use std::f64::consts::{PI, TAU};

/// How the start and end cameras are placed relative to the subjects.
#[derive(Clone, Copy, Debug)]
enum Layout {
    /// Both anywhere.
    Free,
    /// The end on the far side of one subject from the start.
    Opposite,
    /// The end nearly antipodal to the start about one subject (within `1e-6..0.05` rad).
    NearAntipodal,
}

fn layout() -> impl Strategy<Value = Layout> {
    prop_oneof![
        11 => Just(Layout::Free),
        7 => Just(Layout::Opposite),
        2 => Just(Layout::NearAntipodal),
    ]
}

/// A camera position `dist` from `centre` at `bearing`, `height` above the ground at `ground_z`.
fn camera(centre: &Vec3, bearing: f64, dist: f64, z: f64) -> Vec3 {
    Vec3::new(
        centre.x + dist * bearing.cos(),
        centre.y + dist * bearing.sin(),
        z,
    )
}

/// Push `c` radially out of every sphere it is inside (plus 1 cm), away from that subject.
fn outside(mut c: Vec3, subjects: &[BlendSubject; 2]) -> Vec3 {
    for _ in 0..4 {
        for s in subjects {
            let d = c - s.position_m;
            if d.norm() < s.d_min_m + 0.01 {
                let dir = if d.norm() > 1e-9 {
                    d / d.norm()
                } else {
                    Vec3::new(0.0, 0.0, 1.0)
                };
                c = s.position_m + dir * (s.d_min_m + 0.01 + 1e-3);
            }
        }
    }
    c
}

fn valid(p: &BlendProblem) -> bool {
    p.validate().is_ok()
}

/// Random blend problems at the given `samples` with the default `lambda` and `v_max`.
pub fn problem_strategy(samples: usize) -> impl Strategy<Value = BlendProblem> {
    (
        (0.3f64..12.0, 0.0f64..TAU, -0.3f64..0.3), // separation, bearing, height step
        (0.5f64..3.0, 0.5f64..3.0),                // radii
        layout(),
        (0usize..3, 0.0f64..TAU, 0.0f64..1.0, 0.0f64..1.0), // start: centre, bearing, reach, height
        (0usize..3, 0.0f64..TAU, 0.0f64..1.0, 0.0f64..1.0), // end
        (
            0.0f64..0.05,
            prop_oneof![Just(Side::Positive), Just(Side::Negative)],
        ),
    )
        .prop_map(
            move |((sep, bearing, step), (ra, rb), layout, s, e, (tilt, side))| {
                let a = Vec3::new(0.0, 0.0, 1.6);
                let b = a + Vec3::new(sep * bearing.cos(), sep * bearing.sin(), step);
                let subjects = [
                    BlendSubject {
                        position_m: a,
                        d_min_m: ra,
                    },
                    BlendSubject {
                        position_m: b,
                        d_min_m: rb,
                    },
                ];
                let mid = (a + b) / 2.0;
                let centre = |i: usize| [a, b, mid][i];
                let reach = |i: usize, f: f64| {
                    let floor = if i == 2 {
                        0.5 * sep + ra.max(rb)
                    } else {
                        [ra, rb][i]
                    };
                    floor + 0.2 + f * f * 15.0
                };
                // Heights 0.3-12.3 m, most of them near eye level.
                let height = |f: f64| 0.3 + f * f * 12.0;
                let start = outside(
                    camera(&centre(s.0), s.1, reach(s.0, s.2), height(s.3)),
                    &subjects,
                );
                let end = match layout {
                    Layout::Free => camera(&centre(e.0), e.1, reach(e.0, e.2), height(e.3)),
                    Layout::Opposite => {
                        // Turn the start half a circle (give or take 25 degrees) about one
                        // subject, at 0.7-1.4 times its horizontal distance and within a metre
                        // of its height.
                        let p = subjects[s.0 % 2].position_m;
                        let turn = nalgebra::Rotation3::from_axis_angle(
                            &Vec3::z_axis(),
                            PI + (e.1 / TAU - 0.5) * 0.9,
                        );
                        let d = turn * (start - p);
                        let scale = 0.7 + 0.7 * e.2;
                        p + Vec3::new(d.x * scale, d.y * scale, d.z + (2.0 * e.3 - 1.0))
                    }
                    Layout::NearAntipodal => {
                        // Mirror the start through the subject, then turn it by a small angle.
                        let p = subjects[s.0 % 2].position_m;
                        let d = start - p;
                        let mirrored = p - d;
                        let turn =
                            nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), tilt.max(1e-6));
                        p + turn * (mirrored - p) * (1.0 + 0.5 * e.2)
                    }
                };
                BlendProblem {
                    subjects,
                    start_m: start,
                    end_m: outside(end, &subjects),
                    samples,
                    lambda: DEFAULT_LAMBDA,
                    v_max: DEFAULT_V_MAX,
                    side,
                }
            },
        )
        .prop_filter("start and end outside every sphere", valid)
}

/// `count` problems drawn deterministically (the same every run) that pass `keep`, for
/// benchmarks.
pub fn fixed_problems(
    count: usize,
    samples: usize,
    keep: impl Fn(&BlendProblem) -> bool,
) -> Vec<BlendProblem> {
    let mut runner = TestRunner::deterministic();
    let strategy = problem_strategy(samples);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let p = strategy
            .new_tree(&mut runner)
            .expect("the strategy generates problems")
            .current();
        if keep(&p) {
            out.push(p);
        }
    }
    out
}

/// Whether the averaged path `w = 1/2` dips into a sphere (checked every centimetre).
pub fn average_blocked(p: &BlendProblem) -> bool {
    let n = p.samples;
    let average = vec![[0.5, 0.0, 0.0, 0.0, 0.0]; n + 1];
    p.dense_clearance(&p.basis(), &average, &vec![0.0; n], 0.01)
        .clearance_m
        < 0.0
}

/// The default `N`, for callers that do not vary it.
pub const SAMPLES: usize = DEFAULT_SAMPLES;

/// A runner for `cases` cases that may reject a hundred draws per case (filters that keep only
/// blocked averages keep about one in twenty), shrinks at most 200 times and persists nothing.
/// It draws from `seed` where one is given (a reproducible normal run) unless
/// `PROPTEST_RNG_SEED` names another, and from a fresh seed otherwise; the seed is returned to
/// be printed.
pub fn seeded_runner(cases: u32, seed: Option<u64>) -> (TestRunner, RngSeed) {
    let defaults = Config::default();
    let rng_seed = match (defaults.rng_seed, seed) {
        (RngSeed::Random, Some(seed)) => RngSeed::Fixed(seed),
        (from_env, _) => from_env,
    };
    let config = Config {
        cases,
        max_global_rejects: 100 * cases,
        max_local_rejects: 100 * cases,
        max_shrink_iters: 200,
        failure_persistence: None,
        rng_seed,
        ..defaults
    };
    (TestRunner::new(config), rng_seed)
}
