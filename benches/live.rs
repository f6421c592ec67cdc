//! The live shot's per-tick planning time (issue 15's target: p99 <= 5 ms at 25 Hz on one
//! core): one `LiveController::step` (anchors, two compositions, the following, the safety
//! filter with its stop checks, the aim) while the selfie pair walks side by side
//! (`walk-together`), timed by criterion, then every tick of a whole walk (the script and
//! 2 s more) timed one by one for its p50 and p99, printed as a table.

use std::hint::black_box;
use std::time::Instant;

use cinepilot::core::geometry::Vec3;
use cinepilot::core::live::{LiveController, SubjectTrack};
use cinepilot::core::model::Scene;
use cinepilot::core::shots::{ShotLibrary, ShotRequest, ShotType, compose, session_side};
use cinepilot::core::stats::percentile;
use cinepilot::core::timing::TrajectorySample;
use cinepilot::files::{
    default_shots_path, default_vehicle_path, load_scene, load_shot_library, load_vehicle,
};
use cinepilot::sim::SceneScript;
use cinepilot::sim::piksi::jet::{rate3, value3};
use cinepilot::sim::piksi::motion::Trajectory;
use criterion::{Criterion, criterion_group, criterion_main};

const DT_S: f64 = 0.04;
const MARGIN_M: f64 = 0.3;

struct Setup {
    scene: Scene,
    library: ShotLibrary,
    controller: LiveController,
    walkers: [Trajectory; 2],
    duration_s: f64,
}

fn setup() -> Setup {
    let scene = load_scene(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/selfie-pair.toml"),
    )
    .expect("the scene");
    let library = load_shot_library(&default_shots_path()).expect("the shot library");
    let profile = load_vehicle(&default_vehicle_path()).expect("the profile");
    let side = session_side(&scene).expect("a side");
    let request = ShotRequest {
        shot: ShotType::Apex,
        primary: None,
        side: Some(side),
    };
    let mut planning = scene.clone();
    for s in &mut planning.subjects {
        s.d_min_m += MARGIN_M;
    }
    let shot = compose(&planning, &library, &request).expect("a shot");
    let start = TrajectorySample::at_rest(&shot.pose);
    let script = SceneScript::WalkTogether;
    let duration_s = script.duration_s(&scene, shot.pose.look_from_m) + 2.0;
    let mut walkers = script
        .motions(&scene, shot.pose.look_from_m)
        .map(Trajectory::new);
    for w in &mut walkers {
        w.start_path(0.0);
    }
    let controller = LiveController::new(request, &start, &profile, profile.live, MARGIN_M);
    Setup {
        scene,
        library,
        controller,
        walkers,
        duration_s,
    }
}

fn tracks_at(walkers: &[Trajectory; 2], t_s: f64) -> [SubjectTrack; 2] {
    walkers.each_ref().map(|w| {
        let jets = w.at(t_s);
        let heading = std::f64::consts::FRAC_PI_2 - jets.heading_rad.value;
        SubjectTrack {
            position_m: value3(&jets.head_m),
            velocity_m_s: rate3(&jets.head_m),
            gaze: Some(Vec3::new(heading.cos(), heading.sin(), 0.0)),
            sigma_m: 0.02,
        }
    })
}

fn bench_live(c: &mut Criterion) {
    let mut s = setup();
    // Walking: 10 s into the script (past the lead-in and the turn on the spot).
    let mut k = 0usize;
    c.bench_function("live/tick walking pair", |b| {
        b.iter(|| {
            let t = 10.0 + (k % 250) as f64 * DT_S;
            k += 1;
            let tracks = tracks_at(&s.walkers, t);
            black_box(s.controller.step(&s.scene, &tracks, None, &s.library, DT_S))
        })
    });
    // Every tick of a whole walk, one by one.
    let mut s = setup();
    let ticks = (s.duration_s / DT_S) as usize;
    let mut micros = Vec::with_capacity(ticks);
    for k in 1..=ticks {
        let tracks = tracks_at(&s.walkers, k as f64 * DT_S);
        let began = Instant::now();
        black_box(s.controller.step(&s.scene, &tracks, None, &s.library, DT_S));
        micros.push(began.elapsed().as_secs_f64() * 1e6);
    }
    println!(
        "\n| live tick (walk-together, apex) | ticks | p50 (us) | p99 (us) | max (us) | target |"
    );
    println!("|---|---|---|---|---|---|");
    println!(
        "| `LiveController::step` | {ticks} | {:.0} | {:.0} | {:.0} | p99 <= 5000 us |",
        percentile(&micros, 0.5),
        percentile(&micros, 0.99),
        micros.iter().copied().fold(0.0, f64::max)
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_live
}
criterion_main!(benches);
