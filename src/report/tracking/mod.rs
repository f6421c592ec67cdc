//! The tracking evaluation of the paper (section 8, Table 1 and the world- and screen-space
//! error figure), reproduced in simulation on the product's own tracking path.
//!
//! Files, one concern each:
//! - `pipeline`: a simulated Piksi run through `sbp::to_vec`, [`Framer`](crate::tracking::decode::Framer)
//!   and [`Tracker`](crate::tracking::Tracker), each estimate paired with the ground truth;
//! - `stats`: CEP95, standard deviation, percentiles and summaries;
//! - `table1`: Table 1's trials (stationary noise, loop closure) and their statistics;
//! - `screen`: the screen-space experiment (two tracked subjects, a shot planned every 4 s from
//!   each profile's estimates, the true eye points projected through it);
//! - `plots`: the PNG figures (plotters, the bundled DejaVu font);
//! - `tables`: the markdown tables (report.md and stdout) and the CSV files.
//!
//! This file holds what they share: the two receiver [`Profile`]s with the paper's values, the
//! seed derivation, and [`run`] / [`write_outputs`], which the CLI calls.

pub mod pipeline;
pub mod plots;
pub mod screen;
pub mod stats;
pub mod table1;
pub mod tables;

use std::io;
use std::path::{Path, PathBuf};

use crate::core::model::Scene;
use crate::core::shots::ShotLibrary;
use crate::sim::piksi::NoiseProfile;

pub use pipeline::{Estimate, REPORT_ORIGIN, SimulatedTracker, run_pipeline, tracker_settings};
pub use screen::{ScreenConfig, ScreenExperiment, run_screen_experiment};
pub use stats::{Summary, cep95_m, mean, percentile, std_dev};
pub use table1::{
    LoopClosure, Table1Config, Table1Row, loop_closure_trial, stationary_stats, stationary_trial,
    table1,
};

/// Which receiver a tracker carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Profile {
    /// The paper's Piksi RTK GPS.
    Rtk,
    /// The consumer quadrotor's GPS fused with an IMU and a barometer.
    Conventional,
}

/// A profile's column of the paper's Table 1, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperTable1 {
    pub cep95_m: f64,
    pub altitude_std_m: f64,
    pub loop_closure_m: f64,
}

impl Profile {
    pub const BOTH: [Profile; 2] = [Profile::Rtk, Profile::Conventional];

    pub fn name(self) -> &'static str {
        match self {
            Profile::Rtk => "rtk",
            Profile::Conventional => "conventional",
        }
    }

    /// The simulator's error model of this receiver.
    pub fn noise(self) -> NoiseProfile {
        match self {
            Profile::Rtk => NoiseProfile::rtk(),
            Profile::Conventional => NoiseProfile::conventional(),
        }
    }

    /// Table 1 of the paper.
    pub fn paper(self) -> PaperTable1 {
        match self {
            Profile::Rtk => PaperTable1 {
                cep95_m: 0.017,
                altitude_std_m: 0.020,
                loop_closure_m: 0.011,
            },
            Profile::Conventional => PaperTable1 {
                cep95_m: 1.68,
                altitude_std_m: 0.108,
                loop_closure_m: 1.058,
            },
        }
    }

    fn index(self) -> u64 {
        match self {
            Profile::Rtk => 0,
            Profile::Conventional => 1,
        }
    }
}

/// Independent seeds from one: SplitMix64 of the seed, a stream tag and an index, so every
/// trial and receiver has its own generator and changing one count moves nothing else.
pub fn derived_seed(seed: u64, stream: u64, index: u64) -> u64 {
    let mut z = seed
        ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03);
    for _ in 0..2 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

/// Everything the report runs.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportConfig {
    pub table1: Table1Config,
    pub screen: ScreenConfig,
}

impl ReportConfig {
    /// The paper's protocol: five 5-minute trials per profile, loops of about a minute, an
    /// 8-minute session with a shot every 4 s.
    pub fn paper(seed: u64) -> Self {
        Self {
            table1: Table1Config::paper(seed),
            screen: ScreenConfig::paper(seed),
        }
    }
}

/// The measured report.
#[derive(Clone, Debug)]
pub struct TrackingReport {
    pub config: ReportConfig,
    pub table1: Vec<Table1Row>,
    pub screen: ScreenExperiment,
}

/// Run both experiments. `scene` gives the subjects' templates (height, `d_min`) and the camera;
/// `library` the canonical shots.
pub fn run(config: &ReportConfig, scene: &Scene, library: &ShotLibrary) -> TrackingReport {
    TrackingReport {
        config: config.clone(),
        table1: table1(&config.table1),
        screen: run_screen_experiment(scene, library, &config.screen),
    }
}

/// The files [`write_outputs`] writes, in order.
pub const OUTPUT_FILES: [&str; 7] = [
    "report.md",
    "table1.csv",
    "screen-error.csv",
    "world-error.csv",
    "world-error.png",
    "screen-error.png",
    "table1-scatter.png",
];

/// Write report.md, the CSVs and the plots into `dir` (created if need be); their paths.
pub fn write_outputs(report: &TrackingReport, dir: &Path) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let path = |name: &str| dir.join(name);
    std::fs::write(path("report.md"), tables::markdown(report))?;
    std::fs::write(path("table1.csv"), tables::table1_csv(&report.table1))?;
    std::fs::write(path("screen-error.csv"), tables::screen_csv(&report.screen))?;
    std::fs::write(path("world-error.csv"), tables::world_csv(&report.screen))?;
    plots::world_error(&report.screen, &path("world-error.png"))?;
    plots::screen_error(&report.screen, &path("screen-error.png"))?;
    plots::table1_scatter(&report.table1, &path("table1-scatter.png"))?;
    Ok(OUTPUT_FILES.iter().map(|n| path(n)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_differ_by_stream_and_index() {
        let a = derived_seed(1, 0, 0);
        assert_ne!(a, derived_seed(1, 0, 1));
        assert_ne!(a, derived_seed(1, 1, 0));
        assert_ne!(a, derived_seed(2, 0, 0));
        assert_eq!(a, derived_seed(1, 0, 0));
    }
}
