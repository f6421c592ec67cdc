//! Varied scenes for benchmarks (shared with `#[path]`): the four bundled scenes plus 60 drawn
//! from a fixed pseudo-random sequence (people 0.5-10 m apart, any heading, 40-100 degree
//! lenses, safety radii 1-3 m), the same every run.

#![allow(dead_code)]

use std::path::Path;

use cinepilot::core::model::{Scene, SceneInput, SubjectInput};
use cinepilot::files::load_scene;

/// A tiny deterministic generator (SplitMix64) so every run times the same scenes.
struct SplitMix(u64);

impl SplitMix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn random_scene(rng: &mut SplitMix) -> Scene {
    let sep = rng.range(0.5, 10.0);
    let bearing = rng.range(0.0, std::f64::consts::TAU);
    let subject = |name: &str, x: f64, y: f64, rng: &mut SplitMix| {
        let heading = rng.range(0.0, std::f64::consts::TAU);
        SubjectInput {
            name: name.into(),
            position_m: [x, y, rng.range(1.4, 2.4)],
            gaze: [heading.cos(), heading.sin(), 0.0],
            height_m: rng.range(1.5, 1.95),
            d_min_m: rng.range(1.0, 3.0),
        }
    };
    let a = subject("A", 0.0, 0.0, rng);
    let b = subject("B", sep * bearing.cos(), sep * bearing.sin(), rng);
    SceneInput {
        fov_max_deg: rng.range(40.0, 100.0),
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
    let mut rng = SplitMix(0x00C1_0E91_1077);
    scenes.extend((0..60).map(|_| random_scene(&mut rng)));
    scenes
}
