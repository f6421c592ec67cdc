//! The transition planner's speed, per problem, over varied problems (one core).
//!
//! - `blend_n50`: 60 random blend problems whose averaged path is blocked (the ones that need a
//!   solve; the random generator's problems with a safe average return in about 20 us and would
//!   flatter the figures), N = 50, a fresh solver each time (as `cinepilot transition --problem`).
//! - `blend_n50_warm`: the same with one `BlendWorkspace` kept across problems (as the console).
//! - `blend_n200`: the first 20 of those problems at N = 200.
//! - `plan`: 60 shot-to-shot plans (blend + easing + duration search + 50 Hz samples) on the
//!   bundled and random scenes, cycling through shot pairs; failures are timed too.
//!
//! Each problem is its own benchmark; after criterion's own report, a table gives the median
//! and 95th percentile over the problems of each problem's median time.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use cinepilot::core::flight::VehicleProfile;
use cinepilot::core::model::{CameraPose, Scene};
use cinepilot::core::plan::{PlanSettings, plan_move};
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::transition::blend::BlendProblem;
use cinepilot::core::transition::solver::{BlendWorkspace, solve};
use cinepilot::files::{default_vehicle_path, load_shot_library, load_vehicle};
use criterion::Criterion;

#[path = "../tests/support/problems.rs"]
mod problems;
#[path = "support/scenes.rs"]
mod scenes;

thread_local! {
    /// Per group, per problem: the mean time per iteration of each measured batch.
    static TIMES: RefCell<BTreeMap<String, BTreeMap<usize, Vec<f64>>>> = RefCell::default();
}

fn record(group: &str, id: usize, per_iter: Duration) {
    TIMES.with(|t| {
        t.borrow_mut()
            .entry(group.to_string())
            .or_default()
            .entry(id)
            .or_default()
            .push(per_iter.as_secs_f64() * 1e3);
    });
}

/// Time `f` per problem in `group`, recording every batch for the summary.
fn bench_each<T>(c: &mut Criterion, group: &str, items: &[T], mut f: impl FnMut(&T)) {
    let mut g = c.benchmark_group(group);
    g.sample_size(10)
        .nresamples(2_000)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(600));
    for (id, item) in items.iter().enumerate() {
        g.bench_function(id.to_string(), |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    f(black_box(item));
                }
                let elapsed = start.elapsed();
                record(group, id, elapsed / iters.max(1) as u32);
                elapsed
            })
        });
    }
    g.finish();
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = (p * (sorted.len() - 1) as f64).round() as usize;
    sorted[rank]
}

fn summary() {
    println!("\n| group | problems | median (ms) | p95 (ms) | max (ms) |");
    println!("|---|---|---|---|---|");
    TIMES.with(|t| {
        for (group, per_problem) in t.borrow().iter() {
            let mut medians: Vec<f64> = per_problem.values().map(|v| median(v.clone())).collect();
            medians.sort_by(f64::total_cmp);
            println!(
                "| {group} | {} | {:.3} | {:.3} | {:.3} |",
                medians.len(),
                percentile(&medians, 0.5),
                percentile(&medians, 0.95),
                medians[medians.len() - 1]
            );
        }
    });
}

/// One shot-to-shot plan to time.
struct PlanCase {
    scene: Scene,
    from: CameraPose,
    to: CameraPose,
    side: cinepilot::core::geometry::Side,
}

const PAIRS: [(ShotType, Option<usize>, ShotType, Option<usize>); 6] = [
    (ShotType::Apex, None, ShotType::Internal, Some(0)),
    (ShotType::Internal, Some(0), ShotType::Internal, Some(1)),
    (ShotType::Internal, Some(1), ShotType::External, Some(0)),
    (ShotType::External, Some(0), ShotType::ApexAbove, None),
    (ShotType::CloseApex, None, ShotType::ExternalAbove, Some(1)),
    (ShotType::External, Some(1), ShotType::External, Some(0)),
];

/// 60 plans whose two shots compose, cycling through the scenes and the shot pairs.
fn plan_cases(library: &ShotLibrary) -> Vec<PlanCase> {
    let mut cases = Vec::new();
    let scenes = scenes::scenes();
    for i in 0.. {
        if cases.len() == 60 || i > 10_000 {
            break;
        }
        let scene = &scenes[i % scenes.len()];
        let (a, pa, b, pb) = PAIRS[i % PAIRS.len()];
        let Ok(side) = session_side(scene) else {
            continue;
        };
        let shot = |shot, primary| {
            compose(
                scene,
                library,
                &ShotRequest {
                    shot,
                    primary,
                    side: Some(side),
                },
            )
        };
        if let (Ok(from), Ok(to)) = (shot(a, pa), shot(b, pb)) {
            cases.push(PlanCase {
                scene: scene.clone(),
                from: from.pose,
                to: to.pose,
                side,
            });
        }
    }
    cases
}

fn main() {
    let mut c = Criterion::default().without_plots().configure_from_args();
    let blocked = problems::fixed_problems(60, 50, problems::average_blocked);
    bench_each(&mut c, "blend_n50", &blocked, |p| {
        black_box(solve(p));
    });
    let mut workspace = BlendWorkspace::default();
    bench_each(&mut c, "blend_n50_warm", &blocked, |p| {
        black_box(workspace.solve(p));
    });
    let n200: Vec<BlendProblem> = blocked
        .iter()
        .take(20)
        .map(|p| BlendProblem { samples: 200, ..*p })
        .collect();
    bench_each(&mut c, "blend_n200", &n200, |p| {
        black_box(solve(p));
    });
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let library = load_shot_library(&root.join("assets/shots.toml")).expect("the shot library");
    let profile: VehicleProfile = load_vehicle(&default_vehicle_path()).expect("the Solo profile");
    let cases = plan_cases(&library);
    let settings = PlanSettings::default();
    let mut workspace = BlendWorkspace::default();
    bench_each(&mut c, "plan", &cases, |case| {
        black_box(
            plan_move(
                &case.scene,
                &case.from,
                &case.to,
                case.side,
                &profile,
                &settings,
                &mut workspace,
            )
            .ok(),
        );
    });
    c.final_summary();
    summary();
}
