//! Varied scenes for benchmarks (shared with `#[path]`): the four bundled scenes plus 60 drawn
//! from a fixed pseudo-random sequence (people 0.5-10 m apart, any heading, 40-100 degree
//! lenses, safety radii 1-3 m), the same every run.

#![allow(dead_code)]

use std::path::Path;

use cinepilot::core::model::{Scene, SceneInput, SubjectInput};
use cinepilot::files::load_scene;
use proptest::prelude::RngExt;
use proptest::test_runner::{RngAlgorithm, TestRng};

fn random_scene(rng: &mut TestRng) -> Scene {
    let sep = rng.random_range(0.5..10.0);
    let bearing = rng.random_range(0.0..std::f64::consts::TAU);
    let subject = |name: &str, x: f64, y: f64, rng: &mut TestRng| {
        let heading = rng.random_range(0.0..std::f64::consts::TAU);
        SubjectInput {
            name: name.into(),
            position_m: [x, y, rng.random_range(1.4..2.4)],
            gaze: [heading.cos(), heading.sin(), 0.0],
            height_m: rng.random_range(1.5..1.95),
            d_min_m: rng.random_range(1.0..3.0),
        }
    };
    let a = subject("A", 0.0, 0.0, rng);
    let b = subject("B", sep * bearing.cos(), sep * bearing.sin(), rng);
    SceneInput {
        fov_max_deg: rng.random_range(40.0..100.0),
        aspect: 16.0 / 9.0,
        subjects: vec![a, b],
    }
    .validate()
    .expect("generated scenes are valid")
}

pub fn scenes() -> Vec<Scene> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut scenes: Vec<Scene> = ["selfie-pair", "playing-catch", "dance-duet", "graduation"]
        .iter()
        .map(|n| load_scene(&dir.join(format!("{n}.toml"))).expect("bundled scenes load"))
        .collect();
    // proptest's seeded generator, so every run times the same scenes.
    let mut rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    scenes.extend((0..60).map(|_| random_scene(&mut rng)));
    scenes
}
