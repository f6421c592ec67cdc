//! Composing each canonical shot type on varied scenes: the four bundled scenes plus 60 scenes
//! drawn from a fixed pseudo-random sequence (people 0.5-10 m apart, any heading, 40-100 degree
//! lenses, safety radii 1-3 m). Each iteration composes one scene, cycling through the set, so
//! the reported time is per composition. Failed compositions (no safe shot) are timed too: the
//! console pays for them as well.

use std::hint::black_box;
use std::path::Path;

use cinepilot::core::shots::{ShotRequest, ShotType, compose};
use cinepilot::files::load_shot_library;
use criterion::{Criterion, criterion_group, criterion_main};

#[path = "support/scenes.rs"]
mod scenes;
use scenes::scenes;

fn bench_shots(c: &mut Criterion) {
    let library =
        load_shot_library(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shots.toml"))
            .expect("the bundled shot library loads");
    let scenes = scenes();
    let mut group = c.benchmark_group("compose");
    for shot in ShotType::ALL {
        let mut i = 0usize;
        group.bench_function(shot.as_str(), |b| {
            b.iter(|| {
                let scene = &scenes[i % scenes.len()];
                let request = ShotRequest {
                    shot,
                    primary: Some(i / scenes.len() % 2),
                    side: None,
                };
                i += 1;
                black_box(compose(black_box(scene), &library, &request))
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: plotters finds no system font on a bare machine.
    config = Criterion::default().without_plots();
    targets = bench_shots
}
criterion_main!(benches);
